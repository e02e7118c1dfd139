"""aehrl_core.signals: SIGTERM as Ctrl-C within the block, the previous handler back after it."""

from __future__ import annotations

import os
import signal

import pytest

from aehrl_core.signals import interrupt_on_sigterm
from helpers import CtrlCInItsFinaliser

pytestmark = pytest.mark.skipif(os.name != "posix", reason="SIGTERM is POSIX's")


def test_sigterm_raises_keyboard_interrupt_inside_and_the_old_handler_is_back_after():
    seen = []
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: seen.append(signum))
    try:
        with pytest.raises(KeyboardInterrupt), interrupt_on_sigterm():
            os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGTERM)
        assert seen == [signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_ctrl_c_raises_inside_keyboard_interrupts_even_where_the_process_began_with_it_ignored():
    from aehrl_core.signals import keyboard_interrupts

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a shell's background job starts
    try:
        with pytest.raises(KeyboardInterrupt), keyboard_interrupts():
            os.kill(os.getpid(), signal.SIGINT)
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
        os.kill(os.getpid(), signal.SIGINT)  # ignored again after the block
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_deferred_block_runs_to_its_end_then_raises_and_stop_requests_only_record():
    from aehrl_core.signals import deferred_interrupts, stop_requests

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    done = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with deferred_interrupts():
                os.kill(os.getpid(), signal.SIGINT)
                os.kill(os.getpid(), signal.SIGTERM)
                done.append("the rest of the block")
        assert done == ["the rest of the block"]
        with stop_requests() as stop:
            os.kill(os.getpid(), signal.SIGINT)
            assert stop.is_set()
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)


def test_a_ctrl_c_dropped_in_a_finaliser_is_raised_again_at_the_next_step_and_forgotten_after_the_block():
    from aehrl_core.signals import keyboard_interrupts, raise_dropped_interrupt

    with keyboard_interrupts():
        raise_dropped_interrupt()  # nothing came: nothing raised
        CtrlCInItsFinaliser()  # Python prints its KeyboardInterrupt and drops it
        with pytest.raises(KeyboardInterrupt):
            raise_dropped_interrupt()
    raise_dropped_interrupt()  # the block is over: nothing left to raise
    with pytest.raises(KeyboardInterrupt), keyboard_interrupts():
        os.kill(os.getpid(), signal.SIGINT)  # raised where it came, as always
    with keyboard_interrupts():
        raise_dropped_interrupt()  # and not again in a later block


def test_keyboard_interrupts_once_raises_on_the_first_ctrl_c_only_and_says_it_came():
    from aehrl_core.signals import interrupted, keyboard_interrupts

    saved = []
    with keyboard_interrupts(once=True):
        assert not interrupted()
        try:
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                pass
        except KeyboardInterrupt:
            os.kill(os.getpid(), signal.SIGINT)  # a second, while the first one's work is saved
            saved.append("the save")
        assert saved == ["the save"] and interrupted()
    assert not interrupted()

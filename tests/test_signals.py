"""aehrl_core.signals: SIGTERM as Ctrl-C within the block, the previous handler back after it."""

from __future__ import annotations

import os
import signal

import pytest

from aehrl_core.signals import interrupt_on_sigterm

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

"""Ctrl-C and SIGTERM, the same way everywhere.

- :func:`keyboard_interrupts`: Ctrl-C raises :class:`KeyboardInterrupt` within the block, however the process
  was started (one started with SIGINT ignored would otherwise never see it).
- :func:`interrupt_on_sigterm`: a process told to stop by ``kill`` (or a cluster's scheduler) cleans up as
  on Ctrl-C: SIGTERM raises :class:`KeyboardInterrupt` within the block.
- :func:`stop_requests`: a loop that waits on other processes records Ctrl-C and SIGTERM in an event and
  looks at it between its waits, instead of having :class:`KeyboardInterrupt` raised wherever the main thread
  happens to be (inside a finaliser or a library that catches it, the exception would be lost).
- :func:`deferred_interrupts`: a few steps that must happen together (start an MLflow run and record its id,
  end a run and mark it finished, remove an evaluation's parts) are not cut in the middle: Ctrl-C or
  SIGTERM during the block is remembered and raised as :class:`KeyboardInterrupt` once the block is done.
- :func:`raise_dropped_interrupt`: a loop's step boundary. Python prints and drops a :class:`KeyboardInterrupt`
  raised while a finaliser (``__del__``, a weakref callback) runs, and a library may catch one; the work would
  go on as if Ctrl-C had not been pressed. The handlers above remember that they raised, and the loops of
  ``aehrl train``, ``evaluate``, ``generate`` and ``sweep`` call this between their steps, where it raises
  the interrupt again.

Only the main thread may set a handler (CPython's rule), and only POSIX has SIGTERM to catch: elsewhere the
blocks run as they are.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM stopped the work, its finished part saved; ``resume`` is the command line that goes on
    (None: running the same command again does)."""

    def __init__(self, resume: str | None = None) -> None:
        super().__init__(resume or "")
        self.resume = resume


def interrupted_message(exc: BaseException) -> str:
    """What a command prints when Ctrl-C stopped it: how to go on."""
    resume = getattr(exc, "resume", None)
    return f"interrupted; resume it with `{resume}`" if resume else "interrupted; run it again to resume"


_deferring = False  #: a deferred block is open in this process (the main thread's; nested blocks join it)
_blocks = 0  #: open blocks of :func:`keyboard_interrupts` and :func:`interrupt_on_sigterm` (the main thread's)
_raised = False  #: their handler raised within the outermost open block


def _interrupt(signum, frame) -> None:  # noqa: ARG001 -- signal handler signature
    global _raised
    _raised = True
    raise KeyboardInterrupt


def _interrupt_once(signum, frame) -> None:
    """The block's first signal raises; those after it do nothing (they must not cut the save the first began)."""
    if not _raised:
        _interrupt(signum, frame)


def interrupted() -> bool:
    """Whether Ctrl-C or SIGTERM raised within the open blocks (dropped or not)."""
    return _raised


def raise_dropped_interrupt() -> None:
    """Raise :class:`KeyboardInterrupt` again where Ctrl-C or SIGTERM raised one within the open blocks and the
    work went on (dropped in a finaliser, or caught inside a library). Call it only between a loop's steps:
    an interrupt that propagates never reaches the next step."""
    if _raised:
        raise KeyboardInterrupt


def _can_handle() -> bool:
    return os.name == "posix" and threading.current_thread() is threading.main_thread()


@contextmanager
def _raising(sig: int, handler=_interrupt) -> Iterator[None]:
    """``sig`` raises :class:`KeyboardInterrupt` within the block (remembered for :func:`raise_dropped_interrupt`
    until the outermost such block ends); the previous handler is back after it."""
    global _blocks, _raised
    if not _can_handle():
        yield
        return
    previous = signal.signal(sig, handler)
    _blocks += 1
    try:
        yield
    finally:
        signal.signal(sig, previous)
        _blocks -= 1
        if not _blocks:
            _raised = False


def keyboard_interrupts(*, once: bool = False):
    """Within the block SIGINT raises :class:`KeyboardInterrupt`, even in a process that was started with SIGINT
    ignored (a shell's background job, some CI runners: Python then never installs its own handler, and a
    ``kill -INT`` would be lost); the previous handler is back after it. ``once``: only the block's first
    SIGINT raises (a job that saves its work on the first must not be cut by a second)."""
    return _raising(signal.SIGINT, _interrupt_once if once else _interrupt)


def interrupt_on_sigterm():
    """Within the block SIGTERM raises :class:`KeyboardInterrupt`; the previous handler is back after it."""
    return _raising(signal.SIGTERM)


@contextmanager
def _recorded(record: Callable[[int], Any]) -> Iterator[dict[int, Any]]:
    """Within the block SIGINT and SIGTERM call ``record(signum)`` and raise nothing; yields the handlers they had
    before it, which are back after it. Main thread only (the callers check :func:`_can_handle`)."""
    previous = {sig: signal.signal(sig, lambda signum, frame: record(signum))  # noqa: ARG005
                for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield previous
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Run the block to its end whatever SIGINT or SIGTERM arrives; then raise :class:`KeyboardInterrupt` if
    one did (and the handler before the block would have been called: an ignored signal stays ignored).

    The block must be short (it holds Ctrl-C back) and end on its own. An exception from the block itself
    wins over the remembered signal."""
    global _deferring
    if not _can_handle() or _deferring:
        yield
        return
    seen: list[int] = []
    _deferring = True
    try:
        with _recorded(seen.append) as previous:
            yield
    finally:
        _deferring = False
    for sig in seen:
        handler = previous[sig]
        if handler not in (signal.SIG_IGN, None):
            if callable(handler):
                handler(sig, None)  # KeyboardInterrupt from Python's default, or the caller's own handler
            else:  # SIG_DFL: what the signal would have done (SIGINT's default is Python's, so this is SIGTERM)
                os.kill(os.getpid(), sig)


@contextmanager
def stop_requests() -> Iterator[threading.Event]:
    """Within the block SIGINT and SIGTERM set the event it yields (and raise nothing); the previous handlers
    are back after it. Where handlers cannot be set the event is never set: Ctrl-C acts as before."""
    stop = threading.Event()
    if not _can_handle():
        yield stop
        return
    with _recorded(lambda signum: stop.set()):  # noqa: ARG005
        yield stop

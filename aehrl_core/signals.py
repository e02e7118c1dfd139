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


def _interrupt(signum, frame) -> None:  # noqa: ARG001 -- signal handler signature
    raise KeyboardInterrupt


def _can_handle() -> bool:
    return os.name == "posix" and threading.current_thread() is threading.main_thread()


@contextmanager
def _handled(sig: int, handler) -> Iterator[None]:
    """``handler`` for ``sig`` within the block, the previous one back after it."""
    if not _can_handle():
        yield
        return
    previous = signal.signal(sig, handler)
    try:
        yield
    finally:
        signal.signal(sig, previous)


def keyboard_interrupts():
    """Within the block SIGINT raises :class:`KeyboardInterrupt`, even in a process that was started with SIGINT
    ignored (a shell's background job, some CI runners: Python then never installs its own handler, and a
    ``kill -INT`` would be lost); the previous handler is back after it."""
    return _handled(signal.SIGINT, signal.default_int_handler)


def interrupt_on_sigterm():
    """Within the block SIGTERM raises :class:`KeyboardInterrupt`; the previous handler is back after it."""
    return _handled(signal.SIGTERM, _interrupt)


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

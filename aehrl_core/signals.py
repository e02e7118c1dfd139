"""SIGTERM as Ctrl-C: a process told to stop by ``kill`` (or a cluster's scheduler) cleans up as on Ctrl-C."""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager


def _interrupt(signum, frame) -> None:  # noqa: ARG001 -- signal handler signature
    raise KeyboardInterrupt


@contextmanager
def interrupt_on_sigterm() -> Iterator[None]:
    """Within the block SIGTERM raises :class:`KeyboardInterrupt`; the previous handler is back after it.

    Only the main thread may set a handler (CPython's rule), and only POSIX has SIGTERM to catch: elsewhere
    the block runs as it is.
    """
    if os.name != "posix" or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)

"""Checks on the paths a command will write, made before any work: a bad ``--out`` is one line, at once."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from aehrl_core.errors import ArgumentError


def writable(value: str | os.PathLike, *, option: str = "--out", directory: bool = False) -> Path:
    """``value`` as a Path, once it is certain that it can be written (a file, or a folder with ``directory``).

    Nothing is created: the nearest existing folder above it must be a folder that accepts a new file
    (probed with a temporary file, removed at once: ``/proc`` or a read-only mount say no only then).
    """
    path = Path(value)
    if path.exists():
        if directory and not path.is_dir():
            raise ArgumentError(f"{option} {value}: exists and is not a folder")
        if not directory and path.is_dir():
            raise ArgumentError(f"{option} {value}: is a folder, expected a file name")
    folder = path if directory else path.parent
    folder = folder if str(folder) else Path(".")
    existing = folder
    while not existing.exists():
        if existing.is_symlink():  # a dangling link: the write would fail
            raise ArgumentError(f"{option} {value}: {existing} is a broken link")
        existing = existing.parent
    if not existing.is_dir():
        raise ArgumentError(f"{option} {value}: {existing} is a file, not a folder")
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        raise ArgumentError(f"{option} {value}: cannot write in {existing} ({(exc.strerror or str(exc)).lower()})") \
            from None
    return path

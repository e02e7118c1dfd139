"""Atomic file writes that honour the user's umask.

``tempfile.mkstemp`` creates its file with mode 0600 whatever the umask, and ``os.replace``
keeps that mode: every report, plan and checkpoint came out private to its owner. Here the
temporary file gets the mode ``open()`` would have given (``0666 & ~umask``) before the rename.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml


def umask() -> int:
    """The process's umask (from ``/proc/self/status`` where it is, so no other thread sees it change)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, write: Callable[[str], None]) -> None:
    """``write(tmp)`` a temporary file beside ``path``, give it the umask's mode, then rename it over ``path``.

    A reader never sees half a file, and an error or Ctrl-C leaves no temporary file behind.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        try:
            os.fchmod(fd, 0o666 & ~umask())
        finally:
            os.close(fd)
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def dump_data(data: Any, path: str | Path) -> None:
    """Write JSON (``.json``) or YAML atomically (a reader never sees half a file), with the umask's mode."""
    path = Path(path)
    text = (json.dumps(data, indent=1) + "\n" if path.suffix.lower() == ".json"
            else yaml.safe_dump(data, sort_keys=False))
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))

"""The project's own ``scenarios/`` and ``hierarchies/``: the checkout's root folders, or a wheel's copy.

The canonical files live at the repository root. A built wheel carries a copy of them as package
data under ``aehrl_core/_bundled/`` (``setup.py`` copies them at build time); an editable install
or a plain checkout has no such folder and reads the root folders in place. Names are looked up in
``./<kind>`` of the working directory first, then in the project's folder.
"""

from __future__ import annotations

from pathlib import Path

KINDS = ("scenarios", "hierarchies")
_PACKAGE = Path(__file__).resolve().parent.parent  # aehrl_core/
PACKAGE_DATA = _PACKAGE / "_bundled"  #: present only in a built (wheel) install
SOURCE_ROOT = _PACKAGE.parent  #: the checkout's root, for a source or editable install


def bundled_folder(kind: str) -> Path:
    """The project's ``kind`` folder (``scenarios`` or ``hierarchies``): the wheel's copy, else the checkout's."""
    if kind not in KINDS:
        raise ValueError(f"unknown bundled folder {kind!r} (known: {', '.join(KINDS)})")
    installed = PACKAGE_DATA / kind
    return installed if installed.is_dir() else SOURCE_ROOT / kind


def search_folders(kind: str) -> tuple[Path, Path]:
    """Where a name is looked up, in order: ``./<kind>`` in the working directory, then the project's."""
    return Path.cwd() / kind, bundled_folder(kind)


def known_names(kind: str) -> list[str]:
    """The stems of every ``*.yaml`` in :func:`search_folders` (top level only), sorted."""
    return sorted({p.stem for folder in search_folders(kind) if folder.is_dir() for p in folder.glob("*.yaml")})

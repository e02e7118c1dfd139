"""Build hook: the wheel carries a copy of the root ``scenarios/`` and ``hierarchies/`` as package data.

The canonical files stay at the repository root. ``build_py`` copies them to
``aehrl_core/_bundled/`` in the build folder, so a wheel finds them through
:func:`aehrl_core.config.bundled.bundled_folder`; an editable install skips the copy and reads the
root folders in place. Everything else is configured in ``pyproject.toml``.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
BUNDLED = ("scenarios", "hierarchies")


class BuildPyWithBundled(build_py):
    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for kind in BUNDLED:
            target = Path(self.build_lib) / "aehrl_core" / "_bundled" / kind
            shutil.rmtree(target, ignore_errors=True)  # a stale copy must not outlive a deleted file
            shutil.copytree(ROOT / kind, target, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".*"))


setup(cmdclass={"build_py": BuildPyWithBundled})

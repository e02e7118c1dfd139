"""``import aehrl_core`` registers the plugins' gymnasium environments, as ale-py and highway-env do on import."""

from __future__ import annotations

import os
import subprocess
import sys

from helpers import ROOT


def _python(code: str, env: dict | None = None) -> subprocess.CompletedProcess:
    """``code`` in a fresh interpreter (nothing imported or registered by this test process)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120,
                          env={**os.environ, **(env or {})})


def test_make_works_after_import_aehrl_core_and_imports_no_torch():
    proc = _python("import sys, aehrl_core, gymnasium\n"
                   "assert 'torch' not in sys.modules, 'import aehrl_core pulled in torch'\n"
                   "assert 'aehrl_surveillance.env' not in sys.modules, 'registering imported the env'\n"
                   "env = gymnasium.make('aehrl/Surveillance-v0')\n"
                   "obs, info = env.reset(seed=0)\n"
                   "assert 'action_mask' in info\n"
                   "print(env.unwrapped, 'aehrl/SurveillanceHierarchical-v0' in gymnasium.registry)")
    assert proc.returncode == 0, proc.stderr  # an env prints as <Class<its registered id>>
    assert proc.stdout.split() == ["<SurveillanceEnv<aehrl/Surveillance-v0>>", "True"]


def test_make_with_the_module_prefix_imports_aehrl_core_first():
    proc = _python("import sys, gymnasium\n"
                   "assert 'aehrl_core' not in sys.modules\n"
                   "env = gymnasium.make('aehrl_core:aehrl/Surveillance-v0')\n"
                   "env.reset(seed=1)\n"
                   "print(env.unwrapped)")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "<SurveillanceEnv<aehrl/Surveillance-v0>>"


def test_a_broken_plugin_does_not_break_the_import(tmp_path):
    info = tmp_path / "aehrl_broken_ep-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: aehrl-broken-ep\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[aehrl]\nbroken = aehrl_broken_ep\n")
    (tmp_path / "aehrl_broken_ep.py").write_text("import no_such_module_xyz\n")
    proc = _python("import aehrl_core\n"
                   "from aehrl_core.errors import RegistryError\n"
                   "from aehrl_core.plugins import default_plugins\n"
                   "try:\n    default_plugins()\n"
                   "except RegistryError as exc:\n    print('raised on use:', exc)",
                   env={"PYTHONPATH": str(tmp_path)})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("raised on use: plugin 'broken'")

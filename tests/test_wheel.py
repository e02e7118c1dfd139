"""The built wheel: it carries the bundled scenarios and hierarchies and a ``py.typed``, and runs from anywhere."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from helpers import ROOT, TINY

#: what a wheel is built from (a copy, so no build/ or egg-info is left in the checkout)
SOURCES = ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "aehrl_core", "scenarios", "hierarchies")


def _build_wheel(tmp_path: Path) -> Path:
    src = tmp_path / "src"
    for name in SOURCES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            src.mkdir(exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    out = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
                    "--wheel-dir", str(out), str(src)], check=True, capture_output=True, timeout=300)
    (wheel,) = out.glob("aehrl-*.whl")
    return wheel


@pytest.mark.slow(seconds=17)  # build + install + a one-iteration training run
def test_wheel_carries_the_bundled_files_and_runs_outside_the_checkout(tmp_path):
    wheel = _build_wheel(tmp_path)
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "aehrl_core/py.typed" in names
    for folder in ("scenarios", "hierarchies"):
        for path in (ROOT / folder).rglob("*.yaml"):
            assert f"aehrl_core/_bundled/{path.relative_to(ROOT).as_posix()}" in names

    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target),
                    str(wheel)], check=True, capture_output=True, timeout=300)
    work = tmp_path / "elsewhere"  # no scenarios/ or hierarchies/ here: only the wheel's copies can be found
    work.mkdir()
    env = {**os.environ, "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join([str(target), str(ROOT / "plugins" / "surveillance")])}

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, *args], cwd=work, env=env, capture_output=True, text=True,
                              timeout=300)

    where = run("-c", "import json, aehrl_core; from aehrl_core.config.bundled import bundled_folder; "
                      "print(json.dumps([aehrl_core.__file__, str(bundled_folder('hierarchies'))]))")
    assert where.returncode == 0, where.stderr
    module, hierarchies = (Path(p) for p in json.loads(where.stdout))
    assert module.is_relative_to(target) and hierarchies == target / "aehrl_core" / "_bundled" / "hierarchies"

    generated = run("-m", "aehrl_core", "generate", "setting_a", "--seed", "0", "--count", "1", "--out", "ctx",
                    "--quiet")
    assert generated.returncode == 0, generated.stderr
    assert [p.name for p in (work / "ctx").iterdir()] == ["000.context.json"]

    validated = run("-m", "aehrl_core", "validate", str(hierarchies / "aehrl4.yaml"), "ctx/000.context.json")
    assert validated.returncode == 0, validated.stderr

    overrides = [a for k, v in TINY.items() for a in ("--set", f"{k}={v}")]
    trained = run("-m", "aehrl_core", "train", "aehrl4", "--iterations", "1", "--no-tracking", "--quiet",
                  "--out", "run", *overrides)
    assert trained.returncode == 0, trained.stderr
    assert (work / "run" / "model.pt").is_file() and (work / "run" / "model.yaml").is_file()


#: the scenario plugin's wheel, its shipped planner's weights included, stays under this many bytes
PLUGIN_WHEEL_LIMIT = 4_000_000


@pytest.mark.slow(seconds=12)  # build + install + a planning process
def test_the_scenario_plugins_wheel_carries_the_shipped_planner_and_plans_with_it(tmp_path):
    plugin = ROOT / "plugins" / "surveillance"
    src = tmp_path / "src"
    shutil.copytree(plugin, src, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build"))
    out = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
                    "--wheel-dir", str(out), str(src)], check=True, capture_output=True, timeout=300)
    (wheel,) = out.glob("aehrl_surveillance-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = plugin / "aehrl_surveillance" / "planners"
    for path in shipped.rglob("*"):
        if path.is_file() and "__pycache__" not in path.parts:
            assert f"aehrl_surveillance/planners/{path.relative_to(shipped).as_posix()}" in names
    assert {"model.pt", "model.yaml", "provenance.yaml"} <= {Path(n).name for n in names if "/planners/wp1/" in n}
    assert wheel.stat().st_size < PLUGIN_WHEEL_LIMIT, wheel.stat().st_size

    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target),
                    str(wheel)], check=True, capture_output=True, timeout=300)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}
    code = ("import json, aehrl_core as ae, aehrl_surveillance; s = ae.load_scenario('setting_a'); "
            "p = ae.load_policy('wp1'); p.assign(s.context('evaluation', 0, 0)); "
            "print(json.dumps([aehrl_surveillance.__file__, p.source]))")
    done = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    module, source = (Path(p) for p in json.loads(done.stdout))
    assert module.is_relative_to(target) and source == target / "aehrl_surveillance" / "planners" / "wp1"

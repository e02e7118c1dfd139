"""What the command writes and says: files with the user's umask, generate streaming with a bar, the help."""

from __future__ import annotations

import os
import re
import signal
import stat
import subprocess
import sys
import time

import pytest

import aehrl_core as ae
from aehrl_core.cli import build_parser
from aehrl_core.files import atomic_write
from aehrl_core.train import checkpoint as ck
from helpers import AEHRL, EXAMPLES, run_cli

CTX = EXAMPLES / "02-queue-for-one-operator.context.json"


@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    yield 0o640
    os.umask(old)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_api_writes_keep_the_umask(tmp_path, umask_027):
    ae.dump_data({"a": 1}, tmp_path / "x.json")
    ck.save_meta({"format": ck.FORMAT}, tmp_path / "model.yaml")
    ck.save_tensors({}, tmp_path / "model.pt")
    atomic_write(tmp_path / "raw.txt", lambda tmp: open(tmp, "w").close())
    for name in ("x.json", "model.yaml", "model.pt", "raw.txt"):
        assert _mode(tmp_path / name) == umask_027, name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.pt", "model.yaml", "raw.txt", "x.json"]


def test_cli_files_keep_the_umask(tmp_path):
    proc = subprocess.run(["sh", "-c", "umask 022 && exec \"$@\"", "sh", *AEHRL, "generate", "setting_a",
                           "--seed", "0", "--count", "2", "--out", str(tmp_path / "c"), "--quiet"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    proc = subprocess.run(["sh", "-c", "umask 022 && exec \"$@\"", "sh", *AEHRL, "baseline", "greedy", str(CTX),
                           "--out", str(tmp_path / "plan.json")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    for path in [*(tmp_path / "c").iterdir(), tmp_path / "plan.json"]:
        assert _mode(path) == 0o644, path


def test_generate_streams_and_shows_progress(tmp_path):
    """A hundred million contexts: the first files appear at once (nothing is built first); Ctrl-C stops it."""
    out = tmp_path / "many"
    # Ctrl-C as a terminal sends it, even when this suite runs in the background (where the shell has
    # set SIGINT to be ignored, and the child would inherit that)
    proc = subprocess.Popen([*AEHRL, "generate", "setting_a", "--seed", "0", "--count", "100000000", "--out",
                             str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (out.is_dir() and len(os.listdir(out)) >= 5):
        time.sleep(0.1)  # waiting for a state (files written), not racing a sleep
    written = len(os.listdir(out)) if out.is_dir() else 0
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert written >= 5, err
    assert proc.returncode == 130 and "interrupted" in err
    assert "/100000000" in err  # the bar: done/total
    assert all(name.endswith(".context.json") for name in os.listdir(out))  # no half-written temporary file
    assert (out / "00000000.context.json").is_file()  # 8 digits: the last index is 99999999


def test_generate_refuses_only_the_files_it_would_overwrite(tmp_path):
    out = tmp_path / "c"
    assert run_cli("generate", "setting_a", "--seed", "0", "--count", "2", "--out", out, "--quiet").returncode == 0
    (out / "notes.txt").write_text("mine")
    assert run_cli("generate", "setting_a", "--seed", "0", "--count", "2", "--start", "2", "--out", out,
                   "--quiet").returncode == 0
    proc = run_cli("generate", "setting_a", "--seed", "0", "--count", "3", "--start", "1", "--out", out)
    assert proc.returncode == 2 and "3 file(s) exist already" in proc.stderr


def _subparsers(parser):
    for action in parser._actions:
        if action.__class__.__name__ == "_SubParsersAction":
            for name, child in action.choices.items():
                yield name, child
                yield from ((f"{name} {n}", c) for n, c in _subparsers(child))


def test_every_subcommand_has_a_description_and_every_argument_help():
    for name, parser in _subparsers(build_parser()):
        assert parser.description, name
        for action in parser._actions:
            if action.dest not in ("help", "figure"):
                assert action.help, (name, action.dest)


def test_help_shows_defaults_and_names():
    text = run_cli("evaluate", "--help").stdout
    assert "(default: 500)" in text and "(default: None)" not in text and "(default: False)" not in text
    text = run_cli("baseline", "--help").stdout
    assert "random, greedy, local_search" in text and "example" in text
    assert run_cli("generate", "--help").stdout.count("(default: 0)") == 1  # --start


def test_the_example_run_folders_in_the_help_are_the_ones_train_writes():
    from aehrl_core.config.hierarchy import load_hierarchy
    from aehrl_core.train.run import _default_out

    examples = [m for command in ("train", "assign")
                for m in re.finditer(r"runs/(\S+)-(setting_\w)-s(\d+)", run_cli(command, "--help").stdout)]
    assert len(examples) == 4
    for m in examples:
        default = _default_out(load_hierarchy(m[1]), ae.load_scenario(m[2]), int(m[3]))
        assert m[0] == default.as_posix()


def test_python_dash_m_aehrl_core():
    proc = subprocess.run([sys.executable, "-m", "aehrl_core", "--version"], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("aehrl ")

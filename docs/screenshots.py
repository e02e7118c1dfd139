"""Screenshots of the MLflow UI for docs/mlflow.md: the runs table and the chart view, with headless Chromium.

    .venv/bin/python docs/screenshots.py                      # ./mlflow.db (after `make demo`)
    .venv/bin/python docs/screenshots.py --tracking-uri sqlite:///runs/grid.db --out docs/results

Starts ``mlflow server`` for the store on 127.0.0.1 (a free port, one worker; stopped by pid at the
end), opens experiment ``aehrl`` in ``chromium --headless`` (Debian's ``chromium`` package) and writes
``mlflow-runs-table.png`` and ``mlflow-runs-chart.png``. Not part of ``make test``: it needs Chromium
and a store with runs in it.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from aehrl_core.cli.experiment import charts_url, runs_url
from aehrl_core.errors import AehrlError
from aehrl_core.tracking import EXPERIMENT, resolve_uri, start_server, stop_server

#: (file, page, window size): the two pages ``aehrl ui`` prints, the runs table and the chart view of the
#: evaluation runs (its first chart eval/aps, a bar per contender), chosen by the UI's own URL parameters
SHOTS = (("mlflow-runs-table.png", runs_url, (1600, 900)),
         ("mlflow-runs-chart.png", charts_url, (1600, 1000)))
BROWSERS = ("chromium", "chromium-browser", "google-chrome")


def browser() -> str:
    for name in BROWSERS:
        if path := shutil.which(name):
            return path
    raise AehrlError("no Chromium found: apt-get install -y chromium (Debian) or put chromium on PATH")


def screenshot(chromium: str, address: str, out: Path, size: tuple[int, int], wait_ms: int) -> None:
    """One page as PNG; a fresh profile each time (the UI keeps its view settings in local storage)."""
    with tempfile.TemporaryDirectory() as profile:
        # every compositor stage before each frame: without it the chart view was often shot with its charts
        # still loading
        cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               "--run-all-compositor-stages-before-draw",
               f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
               f"--virtual-time-budget={wait_ms}", f"--screenshot={out}", address]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120 + wait_ms / 1000)
    if done.returncode != 0 or not out.is_file():
        raise AehrlError(f"chromium failed on {address} (status {done.returncode}): {done.stderr.strip()[-400:]}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--tracking-uri", default=None, help="MLflow store (default: sqlite:///mlflow.db here)")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results",
                        help="folder for the PNGs (default: docs/results)")
    parser.add_argument("--wait-ms", type=int, default=20000, help="time the page gets to render (default: 20000)")
    args = parser.parse_args(argv)
    from mlflow.tracking import MlflowClient

    try:
        chromium = browser()
        uri = resolve_uri(args.tracking_uri)
        experiment = MlflowClient(tracking_uri=uri).get_experiment_by_name(EXPERIMENT)
        if experiment is None:
            raise AehrlError(f"no experiment '{EXPERIMENT}' in {uri}: run `make demo` (or aehrl train) first")
        args.out.mkdir(parents=True, exist_ok=True)
        proc, url = start_server(uri)
        try:
            for name, page, size in SHOTS:
                screenshot(chromium, page(url, experiment.experiment_id), args.out / name, size,
                           args.wait_ms)
                print(args.out / name)
        finally:
            stop_server(proc)
    except AehrlError as exc:
        print(f"screenshots: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

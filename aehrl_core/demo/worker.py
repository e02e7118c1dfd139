"""What one of ``make demo``'s worker processes runs: a model's training then its evaluation, or the baselines'
evaluation, on one core, its output in a log file of its own.

The workers live for the whole demo (torch, MLflow and the store take 10-15 s to import and open on the 2-core
machine: paid once per worker, not once per job). Ctrl-C: the terminal sends SIGINT to every process of the
demo, and the demo forwards it to its workers (``kill -INT`` reaches only the demo); a job takes the first,
saves its last finished iteration or context, and ignores the rest, so a second signal never interrupts
that save (one that Python dropped in a finaliser is raised at the job's next iteration or context:
:func:`~aehrl_core.signals.raise_dropped_interrupt`). An idle worker ignores SIGINT: the demo shuts the pool
down.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aehrl_core.signals import interrupted, keyboard_interrupts

#: what a job may do: ("train", keyword arguments of ``train_model``), ("evaluate", those of ``evaluate``)
Step = tuple[str, dict[str, Any]]


@dataclass
class Outcome:
    """A job's end: each step's wall time, and whether Ctrl-C stopped it."""

    times: dict[str, float] = field(default_factory=dict)
    interrupted: bool = False


_stopping = None  #: the demo's stop event (a multiprocessing Event), set once Ctrl-C came


def start_worker(stopping=None) -> None:
    """The pool's initializer: one core (torch on one thread, set before torch loads), SIGINT ignored while idle;
    ``stopping``: the demo's stop event."""
    global _stopping
    _stopping = stopping
    os.environ["OMP_NUM_THREADS"] = os.environ["MKL_NUM_THREADS"] = "1"
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def _logged(log: Path) -> Iterator[None]:
    """This process's stdout and stderr (MLflow's progress bars included) into ``log`` for the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "ab") as fh:
        os.dup2(fh.fileno(), 1)
        os.dup2(fh.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def run(steps: list[Step], log: str) -> Outcome:
    """Run a job's steps in order in this worker; Ctrl-C ends it with ``interrupted`` (its work saved), not an error.
    A job the pool hands over after the demo was stopped (it had been queued) ends at once, interrupted."""
    if _stopping is not None and _stopping.is_set():
        return Outcome(interrupted=True)
    import torch  # defers torch: imported in the worker, after start_worker has set its threads

    import aehrl_core as ae  # defers torch: aehrl_core imports it, after the threads are set
    from aehrl_core.evaluate.runner import evaluate  # defers torch: as above

    torch.set_num_threads(1)
    outcome = Outcome()
    with _logged(Path(log)), keyboard_interrupts(once=True):
        try:
            for what, kwargs in steps:
                t0 = time.perf_counter()
                if what == "train":
                    ae.train_model(**kwargs)
                else:
                    evaluate(**kwargs)
                outcome.times[what] = time.perf_counter() - t0
        except KeyboardInterrupt:
            outcome.interrupted = True
        # a KeyboardInterrupt Python dropped (raised in a finaliser) after the job's last step: it still stops the demo
        outcome.interrupted = outcome.interrupted or interrupted()
    return outcome

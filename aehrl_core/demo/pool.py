"""The demo's worker processes: its jobs run ``slots`` at a time, one core each, and Ctrl-C passed on to them once.

The workers live as long as :func:`run_jobs` (what each runs: :mod:`aehrl_core.demo.worker`); their output goes to
a log per job.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path

from aehrl_core.demo import worker
from aehrl_core.demo.jobs import Job
from aehrl_core.errors import AehrlError

STOP_WAIT_S = 60  #: how long an interrupted job may take to save its last iteration
POLL_S = 0.25  #: the longest the demo waits for a job before it looks whether Ctrl-C was pressed


def _log(logs: Path, job: Job) -> Path:
    return logs / f"{job.label.split(' ')[0]}.log"


def run_jobs(jobs: list[Job], slots: int, logs: Path, quiet: bool, stop: threading.Event) -> None:
    """Run the jobs, ``slots`` at a time, in worker processes that live as long as this call (demo.worker).

    Ctrl-C or SIGTERM sets ``stop`` (:func:`~aehrl_core.signals.stop_requests`), which this loop looks at between
    waits of at most :data:`POLL_S`: it passes the stop on to the workers once, lets each running job save its
    last iteration or context, and raises :class:`KeyboardInterrupt`. ``quiet``: no line as each job ends (the
    times are printed at the end all the same)."""
    for job in jobs:
        if not job.steps:
            print(f"  {job.label}: {job.note}")
    todo = [job for job in jobs if job.steps]
    if not todo:
        return
    spawn = multiprocessing.get_context("spawn")
    stopping = spawn.Event()  # set once Ctrl-C came: a job the pool had queued already does not start
    pool = ProcessPoolExecutor(min(slots, len(todo)), mp_context=spawn, initializer=worker.start_worker,
                               initargs=(stopping,))
    running: dict[Future, Job] = {}
    try:
        for job in todo:
            running[pool.submit(worker.run, job.steps, str(_log(logs, job)))] = job
        pending = set(running)
        while pending and not stop.is_set():
            done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
            for future in sorted(done, key=list(running).index):
                _finished(running[future], future, logs, quiet)
        stopped(stop)
    except BaseException:
        stopping.set()
        _stop(pool, running)
        raise
    pool.shutdown()


def _finished(job: Job, future: Future, logs: Path, quiet: bool) -> None:
    """A job's end: its times, or its error as one line and its log's tail; a job stopped by Ctrl-C stops the demo."""
    try:
        outcome = future.result()
    except Exception as exc:  # noqa: BLE001 -- reported with the job's log, as one line and its tail
        log = _log(logs, job)
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-15:]) if log.is_file() else ""
        raise AehrlError(f"{job.label}: {type(exc).__name__}: {exc}; the end of {log}:\n{tail}") from None
    if outcome.interrupted:
        raise KeyboardInterrupt
    job.times = outcome.times
    if not quiet:
        print(f"  {job.label}: {job.note + '; ' if job.note else ''}"
              + ", ".join(f"{w} {s:.0f} s" for w, s in job.times.items()), flush=True)


def _stop(pool: ProcessPoolExecutor, running: dict[Future, Job]) -> None:
    """Stop each worker once (SIGINT: its job saves its work; a job the pool had queued sees the stop event set
    and does not start), wait for the running jobs, then end the pool: the workers exit on their own, or are
    killed where a job still runs after :data:`STOP_WAIT_S` (a killed worker leaves its semaphores for Python's
    resource tracker to warn about)."""
    for future in running:
        future.cancel()
    for child in multiprocessing.active_children():
        try:
            os.kill(child.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
    _, late = wait([f for f in running if not f.cancelled()], timeout=STOP_WAIT_S)
    if late:
        for child in multiprocessing.active_children():
            child.kill()
    pool.shutdown(wait=True, cancel_futures=True)


def stopped(stop: threading.Event) -> None:
    """Raise :class:`KeyboardInterrupt` where Ctrl-C or SIGTERM set ``stop``."""
    if stop.is_set():
        raise KeyboardInterrupt

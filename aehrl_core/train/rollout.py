"""Scoring plans for training: the scenario's fast simulator, in worker processes when asked.

Workers rebuild the scenario from its config and regenerate contexts from ``(split, seed, index)``,
so only small index arrays cross process borders. With ``workers=0`` everything runs here.

Each worker is a process with a pipe of its own: work is written to it by the calling thread the moment it is
handed over (a pool with a feeder thread would wait for the interpreter lock that the training loop holds while
it learns), and a worker's results are read in the order it was given its work.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import pickle
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from aehrl_core.config.scenario import rebuild_scenario
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import IndexedPlan
from aehrl_core.domain.scenario import CompiledContext, Scenario
from aehrl_core.models.reference import Reference, reference_for
from aehrl_core.plugins import default_plugins

#: ``(split, seed, index)`` names a context of a stream
ContextKey = tuple[str, int, int]


@dataclass(frozen=True)
class Job:
    key: ContextKey
    choices: list[dict[str, np.ndarray]]
    sample_seeds: list[int] | None = None  #: with ``reward: sampled``


@dataclass(frozen=True, slots=True)
class Scored:
    """One plan's result from the simulator pool."""
    score: float  #: the expected score, or a sampled one with seeds
    makespan: float
    total: float  #: the context's sum of points (the score's upper limit)


_WORKER: dict = {}
#: the workers' niceness: where they and the training process want the same core, the training process (which the
#: next iteration waits for) goes first, and the workers take what it leaves
WORKER_NICE = 10


def _exit_with_parent(parent: int) -> None:
    """End this worker when the training process dies, even by SIGKILL: Linux's ``PR_SET_PDEATHSIG``
    (elsewhere a no-op), then a check that the parent did not die before that took effect."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1: PR_SET_PDEATHSIG
        except (AttributeError, OSError):
            pass
    if os.getppid() != parent:
        os._exit(1)


def _init(config: dict, parent: int, nice: int) -> None:
    _exit_with_parent(parent)
    os.nice(nice)
    _WORKER["scenario"] = rebuild_scenario(config, default_plugins())
    _WORKER["cache"] = {}


def _compiled(scenario: Scenario, cache: dict, key: ContextKey) -> tuple[Context, CompiledContext]:
    hit = cache.get(key)
    if hit is None:
        if len(cache) > 4096:
            cache.clear()
        context = scenario.context(*key)
        hit = cache[key] = (context, scenario.compile(context))
    return hit


def score_jobs(scenario: Scenario, cache: dict, jobs: Sequence[Job]) -> list[list[Scored]]:
    """Per job, one :class:`Scored` per plan: the expected score, or a sampled one with seeds."""
    out = []
    for job in jobs:
        context, compiled = _compiled(scenario, cache, job.key)
        if job.sample_seeds is None:
            out.append([Scored(*scenario.expected(compiled, c), compiled.total_points) for c in job.choices])
        else:
            routes = (None,) * len(context.robots)
            results = [scenario.simulate(context, IndexedPlan(c, routes), seed=s, compiled=compiled)
                       for c, s in zip(job.choices, job.sample_seeds)]
            out.append([Scored(r.sampled, r.makespan, r.total_points) for r in results])
    return out


def _packed(job: Job) -> tuple:
    """A job as it crosses to a worker: its plans stacked per field, ``(plans, j)`` of the smallest integer type that
    holds them (one array a field instead of one a plan and field: pickling many small arrays costs the learner)."""
    stacked = {f: np.stack([c[f] for c in job.choices]) for f in job.choices[0]} if job.choices else {}
    return job.key, {f: a.astype(np.int16 if a.max(initial=0) < 2**15 else np.int64) for f, a in stacked.items()}, \
        job.sample_seeds


def _work(packed: Sequence[tuple]) -> list[np.ndarray]:
    """Per packed job, its plans' (score, makespan, total) rows: what :class:`Scored` holds, as one array."""
    jobs = [Job(key, [{f: a[n] for f, a in arrays.items()} for n in range(len(next(iter(arrays.values()), ())))],
                seeds) for key, arrays, seeds in packed]
    return [np.array([(r.score, r.makespan, r.total) for r in job], dtype=np.float64).reshape(-1, 3)
            for job in score_jobs(_WORKER["scenario"], _WORKER["cache"], jobs)]


def _references(scenario: Scenario, cache: dict, items: Sequence[tuple[ContextKey, str]]) -> list[Reference]:
    out = []
    for key, name in items:
        context, compiled = _compiled(scenario, cache, key)
        out.append(reference_for(scenario, context, name, compiled))
    return out


def _reference_work(items: Sequence[tuple[ContextKey, str]]) -> list[Reference]:
    return _references(_WORKER["scenario"], _WORKER["cache"], items)


def worker_scenario() -> Scenario:
    """The scenario of this simulator worker (for work other than scoring, e.g. a teacher's plans)."""
    return _WORKER["scenario"]


def _serve(conn, config: dict, parent: int, nice: int) -> None:
    """A worker's life: ``(function, items)`` in, ``(True, result)`` or ``(False, error)`` out, until ``None`` or
    the parent's end of the pipe closes. Ctrl-C is the parent's to handle: it ends the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _init(config, parent, nice)
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        work, items = message
        try:
            reply = (True, work(items))
        except Exception as exc:  # noqa: BLE001 -- handed to the parent, which raises it
            reply = (False, _portable(exc))
        conn.send(reply)


def _portable(exc: Exception) -> Exception:
    """``exc`` if it survives pickling, else a RuntimeError with its traceback's text."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:  # noqa: BLE001 -- any failure to pickle
        return RuntimeError("".join(traceback.format_exception(exc)))


class _Worker:
    """One simulator process, its pipe, and a thread here that reads its results as they come (so that neither
    side ever waits on a full pipe); ``sent`` counts the work written, results are kept by ticket until taken."""

    def __init__(self, ctx, initargs: tuple) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child, *initargs), daemon=True)
        self.process.start()
        child.close()
        self.sent = 0
        self.results: dict[int, tuple] = {}
        self.ready = threading.Condition()
        self.dead = False
        self.reader = threading.Thread(target=self._read, daemon=True, name="aehrl-scorer-reader")
        self.reader.start()

    def _read(self) -> None:
        read = 0
        while True:
            try:
                reply = self.conn.recv()
            except (EOFError, OSError):
                with self.ready:
                    self.dead = True
                    self.ready.notify_all()
                return
            with self.ready:
                self.results[read] = reply
                self.ready.notify_all()
            read += 1

    def send(self, work: Callable[[list], list], items: list) -> int:
        self.conn.send((work, items))
        self.sent += 1
        return self.sent - 1

    def result(self, ticket: int) -> list:
        with self.ready:
            while ticket not in self.results:
                if self.dead:
                    raise RuntimeError(f"a simulator worker died (exit code {self.process.exitcode}); "
                                       "see its error above")
                self.ready.wait(0.5)
            ok, value = self.results.pop(ticket)
        if not ok:
            raise value
        return value

    def close(self) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join()
        self.reader.join(timeout=5)
        self.conn.close()


class Pending:
    """Work handed to the workers (:meth:`Scorer.submit`) and not yet waited for: :meth:`result` waits for it and
    gives one result per item, in the items' order, however the workers shared them."""

    def __init__(self, size: int, tickets: list[tuple[_Worker, int]] | None, local: Callable[[], list] | None,
                 convert: Callable[[Any], Any] | None = None) -> None:
        self.size, self._tickets, self._local, self._convert = size, tickets, local, convert
        self._out: list | None = None

    def result(self) -> list:
        if self._out is None:
            if self._tickets is None:
                self._out = self._local()
            else:
                self._out = [None] * self.size
                for n, (worker, ticket) in enumerate(self._tickets):
                    got = worker.result(ticket)
                    self._out[n::len(self._tickets)] = got if self._convert is None else [self._convert(g) for g in got]
        return self._out


class Scorer:
    """Scores batches of plans, in ``workers`` spawned processes (0: in this process)."""

    def __init__(self, scenario: Scenario, workers: int) -> None:
        self.scenario, self.workers = scenario, workers
        self.cache: dict = {}
        self.pool: list[_Worker] | None = None
        if workers > 0:
            ctx = multiprocessing.get_context("spawn")
            initargs = (scenario.config.model_dump(mode="json"), os.getpid(), WORKER_NICE)
            self.pool = [_Worker(ctx, initargs) for _ in range(workers)]

    def score(self, jobs: Sequence[Job]) -> list[list[Scored]]:
        return self.score_later(jobs).result()

    def references(self, keys: Sequence[ContextKey], name: str) -> list[Reference]:
        """The baseline ``name``'s plan and its outcome for each context (docs/model.md §6.7), in the workers."""
        return self.references_later(keys, name).result()

    def map(self, work: Callable[[list], list], items: Sequence, *, local: Callable[[list], list]) -> list:
        """``work`` over ``items`` split among the workers (one result per item, in order); ``local``
        does the same in this process, without workers or for a single item."""
        return self.submit(work, items, local=local).result()

    def submit(self, work: Callable[[list], list], items: Sequence, *, local: Callable[[list], list],
               pack: Callable[[Any], Any] | None = None, convert: Callable[[Any], Any] | None = None) -> Pending:
        """:meth:`map` started in the workers and not waited for: this process goes on while they work, and
        :meth:`Pending.result` waits. Without workers (or for a single item) ``local`` does the work at
        ``result()``. For the workers each item is ``pack``-ed on its way and each result ``convert``-ed back."""
        items = list(items)
        if self.pool is None or len(items) < 2:
            return Pending(len(items), None, lambda: local(items))
        sent = items if pack is None else [pack(item) for item in items]
        return Pending(len(items), [(w, w.send(work, sent[n::len(self.pool)])) for n, w in enumerate(self.pool)],
                       None, convert)

    def score_later(self, jobs: Sequence[Job]) -> Pending:
        """:meth:`score` started in the workers, not waited for (:meth:`submit`)."""
        return self.submit(_work, jobs, local=lambda chunk: score_jobs(self.scenario, self.cache, chunk),
                           pack=_packed, convert=lambda rows: [Scored(*map(float, row)) for row in rows])

    def references_later(self, keys: Sequence[ContextKey], name: str) -> Pending:
        """:meth:`references` started in the workers, not waited for (:meth:`submit`)."""
        items = [(k, name) for k in keys]
        return self.submit(_reference_work, items,
                           local=lambda chunk: _references(self.scenario, self.cache, chunk))

    def close(self) -> None:
        if self.pool is not None:
            for worker in self.pool:
                worker.close()
            self.pool = None

    def __enter__(self) -> Scorer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

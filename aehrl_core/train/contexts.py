"""Which contexts a training run trains and validates on (docs/model.md §6.5).

Training contexts are ``("train", seed, n)`` of the stream: a fresh batch each iteration, or with a
``context_pool`` of N the stream's first N, kept. A batch holds contexts of one team size. A scenario
that draws its sizes per context (docs/model.md §2.2) trains from a pool: each iteration draws one of the
pool's contexts uniformly, and its batch is ``batch_contexts`` contexts of that one's size, taken in turn
from the pool's contexts of that size (so a pool of one size is cycled in order). The
validation set is fixed; where its contexts differ in size it is chosen to cover the sizes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import Scenario
from aehrl_core.errors import ArgumentError
from aehrl_core.models.batch import by_size
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.rollout import ContextKey

CACHE = 20_000  #: what a trainer keeps per context key (contexts, reference plans, rows of a pool)
COVER = 4  #: validation contexts of several team sizes are chosen among this many times as many of the stream


def cached(cache: dict, keys, make: Callable[[list], list]) -> list:
    """``cache[k]`` for each key, ``make(missing keys)`` filling the keys it lacks (emptied when it would outgrow
    :data:`CACHE`)."""
    missing = [k for k in dict.fromkeys(keys) if k not in cache]
    if missing:
        if len(cache) + len(missing) > CACHE:
            cache.clear()
        cache.update(zip(missing, make(missing)))
    return [cache[k] for k in keys]


def covering(contexts: Sequence[Context], count: int) -> list[int]:
    """The positions of ``count`` of ``contexts`` taken in turn from each team size, in stream order within a size:
    the first ``count`` where all have one size."""
    rank = {n: r for group in by_size(contexts) for r, n in enumerate(group)}
    return sorted(sorted(rank, key=lambda n: (rank[n], n))[:count])


class RunContexts:
    """A run's training and validation contexts; ``draws`` picks each iteration's team size, in iteration order
    from the start (also after a resume, so nothing of it is saved)."""

    def __init__(self, scenario: Scenario, config: PPOConfig, seed: int, draws: np.random.Generator) -> None:
        self.scenario, self.config, self.seed, self.draws = scenario, config, seed, draws
        self._pool: dict = {}  #: per context key of a pool, the context
        self._groups: list[list[int]] = []  #: the pool's indices by team size (by_size)
        self._group_of: dict[int, int] = {}  #: per pool index, its group
        self._drawn: list[int] = []  #: per iteration so far, the group of its batch
        self._validation: tuple[list[ContextKey], list[Context]] | None = None
        if not config.context_pool:  # refused before the run starts, not at its first iteration
            self._one_size([self.scenario.context(*k) for k in self._streamed(0)])

    def training(self, it: int) -> tuple[list[ContextKey], list[Context]]:
        """Iteration ``it``'s keys and contexts, all of one team size."""
        if not self.config.context_pool:
            keys = self._streamed(it)
            contexts = [self.scenario.context(*k) for k in keys]
            self._one_size(contexts)
            return keys, contexts
        keys = [("train", self.seed, n) for n in self._pool_indices(it)]
        return keys, self._pooled(keys)

    def _streamed(self, it: int) -> list[ContextKey]:
        """Iteration ``it``'s keys without a pool: the stream's next ``batch_contexts``."""
        b = self.config.batch_contexts
        return [("train", self.seed, it * b + n) for n in range(b)]

    def _one_size(self, contexts: Sequence[Context]) -> None:
        """Refuse a batch of several team sizes: a scenario that draws its sizes per context trains from a pool."""
        if len(by_size(contexts)) > 1:
            raise ArgumentError(f"{self.scenario.name} draws its team sizes per context and a batch holds one "
                                "size: train it from a pool (the trainer's context_pool)")

    def _pooled(self, keys: list[ContextKey]) -> list[Context]:
        return cached(self._pool, keys, lambda todo: [self.scenario.context(*k) for k in todo])

    def _pool_indices(self, it: int) -> list[int]:
        b, pool = self.config.batch_contexts, self.config.context_pool
        if not self._groups:
            self._groups = by_size(self._pooled([("train", self.seed, n) for n in range(pool)]))
            self._group_of = {n: g for g, members in enumerate(self._groups) for n in members}
        if len(self._groups) == 1:
            members, turn = self._groups[0], it
        else:
            while len(self._drawn) <= it:
                self._drawn.append(self._group_of[int(self.draws.integers(0, pool))])
            members, turn = self._groups[self._drawn[it]], self._drawn[:it].count(self._drawn[it])
        return [members[(turn * b + n) % len(members)] for n in range(b)]

    def validation(self) -> tuple[list[ContextKey], list[Context]]:
        """The fixed validation keys and contexts: ``("validation", seed, 0..V-1)``; where those differ in team size,
        V of the first ``COVER * V`` taken in turn from each size (:func:`covering`), so that they cover the sizes."""
        if self._validation is None:
            v = self.config.validation_contexts
            keys = [("validation", self.seed, n) for n in range(v)]
            contexts = [self.scenario.context(*k) for k in keys]
            if len(by_size(contexts)) > 1:
                keys = [("validation", self.seed, n) for n in range(COVER * v)]
                contexts = [self.scenario.context(*k) for k in keys]
                chosen = covering(contexts, v)
                keys, contexts = [keys[n] for n in chosen], [contexts[n] for n in chosen]
            self._validation = keys, contexts
        return self._validation

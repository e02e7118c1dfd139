"""The surveillance scenario's local search: simulated annealing over small changes of a plan, from the best of its
starts (a caller's plans, then the structured ones of :func:`~aehrl_surveillance.greedy.starts`), counted in
simulations. The baseline ``local_search`` starts from the structured plans; the scenario's ``improve`` from the
engine's (:func:`improved`)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_surveillance.fields import CAPTURE, DETECT, NAV
from aehrl_surveillance.greedy import starts
from aehrl_surveillance.simulator import CompiledContext
from aehrl_surveillance.team import FIELDS, Choice, Team

DEFAULT_BUDGET = 8000


class Budget:
    """Counted simulations of one compiled context; every simulation the search makes goes through here."""

    def __init__(self, scenario, compiled: CompiledContext, calls: int) -> None:
        self.scenario, self.compiled, self.left = scenario, compiled, calls

    def __call__(self, choice: Choice) -> float:
        assert self.left > 0, "simulation budget spent"
        self.left -= 1
        return self.scenario.expected(self.compiled, choice).score


#: move mix of the annealing: (one value, a value copied from another task, a swap of two tasks'
#: values, one field of all of a robot's tasks, one field of a few random tasks)
MOVES = (0.3, 0.3, 0.2, 0.1, 0.1)


def _propose(cur: list[np.ndarray], team: Team, rng: np.random.Generator,
             moves: tuple[float, ...]) -> tuple[int, np.ndarray, np.ndarray]:
    """A random small change: ``(field, task indices, their new values)``."""
    j = team.j
    size = (team.i, team.k + NAV.offset, team.k + CAPTURE.offset, team.k + DETECT.offset)
    f = int(rng.integers(4))
    move = int(np.searchsorted(np.cumsum(moves), rng.random() * sum(moves), side="right"))
    if move == 0:
        idx = rng.integers(j, size=1)
        return f, idx, rng.integers(size[f], size=1)
    if move == 1:
        return f, rng.integers(j, size=1), cur[f][rng.integers(j, size=1)]
    if move == 2:
        idx = rng.integers(j, size=2)
        return f, idx, cur[f][idx[::-1]]
    if move == 3:
        f = 1 + int(rng.integers(3))
        idx = np.flatnonzero(cur[0] == rng.integers(team.i))
    else:
        idx = rng.choice(j, size=min(j, int(rng.integers(2, 6))), replace=False)
    return f, idx, np.full(len(idx), rng.integers(size[f]))


def anneal(evaluate: Budget, team: Team, start: Choice, score: float, rng: np.random.Generator, *,
           t_start: float = 1.0, t_end: float = 0.05, moves: tuple[float, ...] = MOVES) -> tuple[float, Choice]:
    """Simulated annealing from ``start`` (scored ``score``) until the budget is spent; the best plan seen.

    The temperature falls geometrically from ``t_start`` to ``t_end`` points over the budget.
    """
    cur = [start[f].copy() for f in FIELDS]
    best, best_arrays = score, [a.copy() for a in cur]
    total = max(1, evaluate.left)
    idle = 0
    while evaluate.left > 0 and idle < 10_000:  # a plan with nothing to change ends the search
        temp = t_start * (t_end / t_start) ** (1.0 - evaluate.left / total)
        f, idx, new = _propose(cur, team, rng, moves)
        old = cur[f][idx].copy()
        if np.array_equal(old, new):
            idle += 1
            continue
        idle = 0
        cur[f][idx] = new
        s = evaluate(dict(zip(FIELDS, cur)))
        if s >= score or rng.random() < math.exp((s - score) / temp):
            score = s
            if s > best:
                best, best_arrays = s, [a.copy() for a in cur]
        else:
            cur[f][idx] = old
    return best, dict(zip(FIELDS, best_arrays))


def improved(scenario, context: Context, plans: Sequence[Choice] = (), *, seed: int = 0,
             budget: int | None = DEFAULT_BUDGET, own_starts: bool = False) -> Choice:
    """Simulated annealing from the best start; ``budget`` simulations in all (default 8000): the scenario's
    ``improve`` (:class:`~aehrl_core.domain.scenario.ImproverHook`).

    At most an eighth of the budget (at least one call) scores the starts: ``plans`` (index arrays, e.g. a learned
    policy's plans) first, then, with ``own_starts``, the structured ones (:func:`starts`); the rest anneals from
    the best of them. The result (index arrays) is never worse than the first start scored.
    """
    budget = DEFAULT_BUDGET if budget is None else int(budget)
    if budget < 1:
        raise ValueError(f"local_search needs a budget of at least 1 simulation, got {budget}")
    if not own_starts and not plans:
        raise ValueError("local search without its structured starts needs a plan to start from")
    rng = np.random.default_rng(seed)
    compiled = scenario.compile(context)
    team = Team(compiled, scenario)
    evaluate = Budget(scenario, compiled, budget)
    seen: set[bytes] = set()
    best, best_choice = -math.inf, None
    given = ({f: np.asarray(c[f], dtype=np.int64) for f in FIELDS} for c in plans)
    for choice in itertools.chain(given, starts(team) if own_starts else ()):
        key = b"".join(choice[f].tobytes() for f in FIELDS)
        if key in seen:
            continue
        if len(seen) >= max(1, budget // 8):
            break
        seen.add(key)
        s = evaluate(choice)
        if s > best:
            best, best_choice = s, choice
    assert best_choice is not None
    return anneal(evaluate, team, best_choice, best, rng)[1]


def local_search(scenario, context: Context, *, seed: int = 0, budget: int | None = DEFAULT_BUDGET) -> Plan:
    """The baseline: :func:`improved` from the structured starts alone, ``budget`` simulations (default 8000)."""
    return scenario.plan_from_indices(context, improved(scenario, context, seed=seed, budget=budget, own_starts=True))

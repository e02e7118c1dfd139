"""Search that the policy guides (``RUN+search@CALLS``): the policy proposes single changes, the simulator keeps
the ones that score more.

A whole-plan policy reads a plan as its reference and scores, per POI and field, every candidate against the
plan's own choice there (its *proposal*: logit margins, ``(j, n)`` per field). The search starts from the better
of the reference's plan and the policy's own (one pass), asks the policy for its proposal on the plan it has,
and walks the single changes in the order the policy ranks them, each one simulated and kept when it scores
more, until ``calls`` simulations are spent. When a proposal's changes are all tried (or after ``refresh`` kept
changes, where ``refresh`` is set) the improved plan is read again as the reference and the walk goes on from its
new proposal; a proposal whose every change has been tried without gain ends the walk, and what is left of the
budget goes to the finishing improver (the scenario's, :class:`~aehrl_core.domain.scenario.ImproverHook`) from the
best plan, so the result is never worse than the plan the walk began from.

The walk's order is *layered*: first each (POI, field)'s best change by margin, ranked over all of them, then each
one's second best, and so on; the policy's top changes would otherwise crowd onto a few POIs.

The pieces are the benchmark's too: :func:`search` walks any :data:`MoveOrder` from any start, so
``benchmarks/front.py`` measures what the policy adds (its controls: a random order, the reference's plan as the
start). The engine knows only decision fields and index arrays; the scenario scores a plan (``expected``) and owns
the improver. docs/training.md, "Search that the policy guides", has what it measured.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch

from aehrl_core.domain.context import Context
from aehrl_core.domain.scenario import CompiledContext, ImproverHook, Scenario
from aehrl_core.models.hierarchy import HierarchicalPolicy
from aehrl_core.models.reference import Reference, describe, reference_for

Choice = dict[str, np.ndarray]
#: a plan's proposal: per field a (j, n) array, the policy's preference for each candidate over the plan's choice
Proposal = dict[str, np.ndarray]
#: one single change of a plan: ``(field, POI, candidate)``
Move = tuple[str, int, int]
#: the single changes of a plan, in the order the walk tries them
MoveOrder = Callable[[Choice], list[Move]]


@dataclass
class SearchTrace:
    """How one search went: the start's score, the best after each proposal, and where the calls went."""

    start: float
    after_proposal: list[float] = field(default_factory=list)
    walked: int = 0  #: simulations spent walking proposals
    annealed: int = 0  #: simulations left to the finishing improver
    kept: int = 0  #: changes kept


def ranked_moves(proposal: Proposal, choice: Choice, fields: list[str]) -> list[Move]:
    """The single changes a proposal ranks, best first (the plan's own choices left out), layer by layer: each
    (POI, field)'s best change first, then each one's second best, ..."""
    keys, margins, which, pois, cands = [], [], [], [], []
    for f_index, name in enumerate(fields):
        margin = np.array(proposal[name], dtype=np.float64, copy=True)
        j, n = margin.shape
        margin[np.arange(j), np.asarray(choice[name])] = -np.inf  # not a change
        order = np.argsort(-margin, axis=1, kind="stable")[:, :n - 1]  # per POI, its changes best first
        value = np.take_along_axis(margin, order, axis=1)
        rank = np.broadcast_to(np.arange(n - 1), order.shape)
        ok = np.isfinite(value)
        keys.append(rank[ok])
        margins.append(value[ok])
        which.append(np.full(int(ok.sum()), f_index))
        pois.append(np.broadcast_to(np.arange(j)[:, None], order.shape)[ok])
        cands.append(order[ok])
    key, margin, f, t, v = (np.concatenate(a) for a in (keys, margins, which, pois, cands))
    order = np.lexsort((v, t, f, -margin, key))  # layer, then margin, then a fixed order among ties
    return [(fields[f[i]], int(t[i]), int(v[i])) for i in order]


def walk(score: Callable[[Choice], float], order: MoveOrder, start: Choice, start_score: float, calls: int, *,
         first: list[Move] | None = None, refresh: int = 0) -> tuple[Choice, float, SearchTrace]:
    """The walk of the module's docstring, at most ``calls`` simulations; the best plan, its score, and the trace.
    ``score`` is one simulation; ``order`` ranks a plan's changes (a reading of it by the policy); ``first`` the
    changes of the first round, ranked already (where another plan's reading ranked them)."""
    cur = {name: np.asarray(a).copy() for name, a in start.items()}
    best = start_score
    trace = SearchTrace(start_score)
    left = calls
    moves = first
    while left > 0:
        kept = 0
        for name, t, v in moves if moves is not None else order(cur):
            if left == 0:
                break
            old = cur[name][t]  # never v: a ranking's moves are distinct and leave out the plan's own choices
            cur[name][t] = v
            s = score(cur)
            left -= 1
            if s > best:
                best, kept = s, kept + 1
                if refresh and kept >= refresh:
                    break
            else:
                cur[name][t] = old
        moves = None
        trace.kept += kept
        trace.after_proposal.append(best)
        if kept == 0:  # every change of this ranking tried without gain
            break
    trace.walked = calls - left
    return cur, best, trace


class PolicyOrder:
    """The policy's move order on one context: a plan read as the reference (its outcome simulated), the
    proposal's changes ranked (:func:`ranked_moves`)."""

    def __init__(self, policy: HierarchicalPolicy, scenario: Scenario, context: Context,
                 compiled: CompiledContext) -> None:
        self.policy, self.scenario, self.context, self.compiled = policy, scenario, context, compiled
        self.fields = [f.name for f in scenario.decision_fields]

    def proposal(self, reference: Reference) -> Proposal:
        """The policy's proposal on ``reference`` (one forward pass)."""
        with torch.no_grad():
            out = self.policy.proposals(self.policy.batch([self.context], [reference]))
        return {name: out[name][0].numpy() for name in self.fields}

    def __call__(self, choice: Choice) -> list[Move]:
        return ranked_moves(self.proposal(describe(self.scenario, self.context, choice, self.compiled)), choice,
                            self.fields)

    def start(self, reference: Reference) -> Start:
        """Where the guided search starts from ``reference``: its plan or the one-pass plan (the argmax of the
        policy's reading of it, one simulation to score it), whichever scores more (ties: the reference's)."""
        read = self.proposal(reference)
        one_pass = {name: read[name].argmax(-1) for name in self.fields}
        if (score := self.scenario.expected(self.compiled, one_pass).score) > reference.score:
            return Start(one_pass, score, read)
        return Start(reference.choice, reference.score, read)


@dataclass(frozen=True)
class Start:
    """The plan a guided search walks from, its score, and the policy's reading of the reference (its first
    proposal)."""

    choice: Choice
    score: float
    read: Proposal


def search(scenario: Scenario, context: Context, compiled: CompiledContext, start: Choice, start_score: float,
           calls: int, order: MoveOrder, finish: ImproverHook | None, *, seed: int, first: list[Move] | None = None,
           refresh: int = 0) -> tuple[Choice, SearchTrace]:
    """From ``start`` (scored ``start_score``), :func:`walk` in ``order``, then what it leaves of ``calls`` to
    ``finish`` from its best plan (None: the walk's plan as it ended). The best plan (index arrays) and the trace."""
    choice, _, trace = walk(lambda c: scenario.expected(compiled, c).score, order, start, start_score, calls,
                            first=first, refresh=refresh)
    left = calls - trace.walked
    if finish is not None and left > 0:
        choice = finish.improve(context, [choice], seed=seed, budget=left)
        trace.annealed = left
    return choice, trace


def guided(policy: HierarchicalPolicy, scenario: Scenario, context: Context, calls: int, *,
           finish: ImproverHook | None, seed: int = 0, refresh: int = 0) -> tuple[Choice, SearchTrace]:
    """A whole-plan ``policy`` (one that ``proposes``) guiding ``calls`` simulations on ``context``: the module's
    search, finished by ``finish`` (the scenario's improver). Returns the best plan (index arrays) and its trace.

    The first proposal reads the hierarchy's reference plan; its argmax is the one-pass plan (one simulation to
    score it), and the walk starts from it where it scores more than the reference's (ties: the reference's)."""
    compiled = scenario.compile(context)
    order = PolicyOrder(policy, scenario, context, compiled)
    begin = order.start(reference_for(scenario, context, policy.config.reference, compiled))
    return search(scenario, context, compiled, begin.choice, begin.score, calls - 1, order, finish, seed=seed,
                  first=ranked_moves(begin.read, begin.choice, order.fields), refresh=refresh)

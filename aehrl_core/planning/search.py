"""Search that the policy guides (``RUN+search@CALLS``): the policy proposes single changes, the simulator keeps
the ones that score more.

A whole-plan policy reads a plan as its reference and scores, per POI and field, every candidate against the
plan's own choice there (its *proposal*: logit margins, ``(j, n)`` per field). The search starts from the better
of the reference's plan and the policy's own (one pass), asks the policy for its proposal on the plan it has,
and walks the single changes in the order the policy ranks them, each one simulated and kept when it scores
more, until ``calls`` simulations are spent. When a proposal's changes are all tried (or after ``refresh`` kept
changes, where ``refresh`` is set) the improved plan is read again as the reference and the walk goes on from its
new proposal; a proposal whose every change has been tried without gain ends the walk, and what is left of the
budget goes to the scenario's improver (:class:`~aehrl_core.domain.scenario.ImproverHook`) from the best plan, so
the result is never worse than the plan the walk began from.

The walk's order is *layered*: first each (POI, field)'s best change by margin, ranked over all of them, then each
one's second best, and so on; the policy's top changes would otherwise crowd onto a few POIs.

The engine knows only decision fields and index arrays; the scenario scores a plan (``expected``) and owns the
improver. docs/training.md, "Search that the policy guides", has what it measured.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch

from aehrl_core.domain.scenario import improver
from aehrl_core.models.reference import describe, reference_for

Choice = dict[str, np.ndarray]
#: a plan's proposal: per field a (j, n) array, the policy's preference for each candidate over the plan's choice
Proposal = dict[str, np.ndarray]


@dataclass
class SearchTrace:
    """How one search went: the start's score, the best after each proposal, and where the calls went."""

    start: float
    after_proposal: list[float] = field(default_factory=list)
    walked: int = 0  #: simulations spent walking proposals
    annealed: int = 0  #: simulations left to the scenario's local search
    kept: int = 0  #: changes kept


def ranked_moves(proposal: Proposal, choice: Choice, fields: list[str], *, layered: bool = True
                 ) -> list[tuple[str, int, int]]:
    """The single changes ``(field, poi, candidate)`` a proposal ranks, best first (the plan's own choices left out).

    ``layered``: each (POI, field)'s best change first, then each one's second best, ... ; else by margin alone."""
    keys, margins, which, pois, cands = [], [], [], [], []
    for f_index, name in enumerate(fields):
        margin = np.array(proposal[name], dtype=np.float64, copy=True)
        j, n = margin.shape
        margin[np.arange(j), np.asarray(choice[name])] = -np.inf  # not a change
        order = np.argsort(-margin, axis=1, kind="stable")[:, :n - 1]  # per POI, its changes best first
        value = np.take_along_axis(margin, order, axis=1)
        rank = np.broadcast_to(np.arange(n - 1), order.shape)
        ok = np.isfinite(value)
        keys.append(rank[ok] if layered else np.zeros(int(ok.sum()), dtype=np.int64))
        margins.append(value[ok])
        which.append(np.full(int(ok.sum()), f_index))
        pois.append(np.broadcast_to(np.arange(j)[:, None], order.shape)[ok])
        cands.append(order[ok])
    key, margin, f, t, v = (np.concatenate(a) for a in (keys, margins, which, pois, cands))
    order = np.lexsort((v, t, f, -margin, key))  # layer, then margin, then a fixed order among ties
    return [(fields[f[i]], int(t[i]), int(v[i])) for i in order]


def walk(score: Callable[[Choice], float], propose: Callable[[Choice], Proposal], start: Choice, start_score: float,
         fields: list[str], calls: int, *, first: Proposal | None = None, refresh: int = 0, layered: bool = True
         ) -> tuple[Choice, float, SearchTrace]:
    """The policy-ordered walk of the module's docstring, at most ``calls`` simulations; the best plan, its score,
    and the trace. ``score`` is one simulation; ``propose`` one reading of the plan by the policy; ``first`` a
    proposal already made (of another plan: the walk's first round walks it from ``start``)."""
    cur = {name: np.asarray(a).copy() for name, a in start.items()}
    best = start_score
    trace = SearchTrace(start_score)
    left = calls
    proposal = first
    while left > 0:
        moves = ranked_moves(proposal if proposal is not None else propose(cur), cur, fields, layered=layered)
        proposal = None
        kept = 0
        for name, t, v in moves:
            if left == 0:
                break
            old = cur[name][t]  # never v: a proposal's moves are distinct and leave out the plan's own choices
            cur[name][t] = v
            s = score(cur)
            left -= 1
            if s > best:
                best, kept = s, kept + 1
                if refresh and kept >= refresh:
                    break
            else:
                cur[name][t] = old
        trace.kept += kept
        trace.after_proposal.append(best)
        if kept == 0:  # every change of this proposal tried without gain
            break
    trace.walked = calls - left
    return cur, best, trace


def guided(policy, scenario, context, calls: int, *, seed: int = 0, refresh: int = 0, layered: bool = True,
           anneal: bool = True, order: str = "policy", start: str = "best") -> tuple[Choice, SearchTrace]:
    """A whole-plan ``policy`` (:class:`~aehrl_core.models.hierarchy.HierarchicalPolicy` that ``proposes``) guiding
    ``calls`` simulations on ``context``: the module's search. Returns the best plan (index arrays) and its trace.

    The first proposal reads the hierarchy's reference plan; its argmax is the one-pass plan (one simulation to
    score it). ``anneal``: what the walk leaves of the budget goes to the scenario's ``local_search`` from the
    best plan (without: the walk's plan as it ended). The controls that say what the policy adds: ``order="random"``
    walks every single change in an order drawn from ``seed`` instead of the policy's; ``start="reference"``
    starts from the reference's plan instead of the better of it and the one-pass plan."""
    if order not in ("policy", "random") or start not in ("best", "reference"):
        raise ValueError(f"order must be 'policy' or 'random', start 'best' or 'reference'; got {order!r}, {start!r}")
    compiled = scenario.compile(context)
    fields = [f.name for f in scenario.decision_fields]
    left = calls

    def score(choice: Choice) -> float:
        return scenario.expected(compiled, choice)[0]

    rng = np.random.default_rng([seed, 17])

    def margins(described) -> Proposal:
        with torch.no_grad():
            out = policy.proposals(policy.batch([context], [described]))
        return {name: out[name][0].numpy() for name in fields}

    def propose(choice: Choice) -> Proposal:
        if order == "random":  # every change equally likely to come first
            return {name: rng.random(np.shape(first[name])) for name in fields}
        return margins(describe(scenario, context, choice, compiled))

    reference = reference_for(scenario, context, policy.config.reference, compiled)
    read = margins(reference)  # the policy's reading of the reference: its one-pass plan and first proposal
    first = read if order == "policy" else {name: rng.random(read[name].shape) for name in fields}
    begin, begin_score = reference.choice, reference.score
    if start == "best":  # the one-pass plan where it scores more (ties: the reference's)
        one_pass = {name: read[name].argmax(-1) for name in fields}
        left -= 1
        if (one_pass_score := score(one_pass)) > begin_score:
            begin, begin_score = one_pass, one_pass_score
    choice, best, trace = walk(score, propose, begin, begin_score, fields, left, first=first, refresh=refresh,
                               layered=layered)
    left -= trace.walked
    if anneal and left > 0:
        choice = improver(scenario, "search@CALLS").improve(context, [choice], seed=seed, budget=left)
        trace.annealed = left
    return choice, trace

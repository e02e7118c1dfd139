"""Using a trained policy: ``load_policy(path).assign(context)`` gives a plan in milliseconds.

Beyond greedy decoding (the default), :meth:`TrainedPolicy.assign` plans with the simulator in the
loop, as its :class:`~aehrl_core.planning.decoding.Decoding` says: ``augment=K`` decodes K transformed copies of
the context (the 8 symmetries of a square area about a base at its centre first, then entity-order permutations
drawn from the seed), ``samples=N`` keeps the best of N plans per copy (the greedy one and N - 1 sampled), every
plan is mapped back to the original context and the best by the scenario's expected score is kept; then
``polish=CALLS`` runs the scenario's improver (:class:`~aehrl_core.domain.scenario.ImproverHook`) from it, and from
the scenario's own starts, for CALLS simulations. Each
step only ever replaces a plan by a better one, so the result is never worse than the greedy plan.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Sequence
from pathlib import Path
from dataclasses import dataclass
from typing import Any, NamedTuple, Union

import numpy as np
import torch

from aehrl_core.config.hierarchy import load_hierarchy
from aehrl_core.config.inputs import load_context
from aehrl_core.config.scenario import load_scenario, rebuild_scenario
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import Plan
from aehrl_core.domain.scenario import CompiledContext, Expected, Scenario, ScenarioLike, improver
from aehrl_core.errors import ArgumentError
from aehrl_core.models.batch import ContextBatch
from aehrl_core.models.hierarchy import HierarchicalPolicy
from aehrl_core.models.reference import Choice, describe, reference_for
from aehrl_core.planning.decoding import Decoding, at_least
from aehrl_core.planning.planners import planner_folder
from aehrl_core.plugins import default_plugins
from aehrl_core.planning.search import SearchTrace, guided
from aehrl_core.train import checkpoint as ck

#: elements of the dihedral group of the square: rotations by 0, 90, 180, 270 degrees, then the same
#: followed by a reflection across the horizontal axis through the base
SYMMETRIES = 8


class Transform(NamedTuple):
    """One copy of a context: a symmetry (0-7, 0 the identity) and entity orders (None: as listed).

    ``order[kind][n]`` is the original index of the copy's ``n``-th entity of ``kind``.
    """

    symmetry: int
    order: dict[str, np.ndarray] | None


def symmetry_problem(context: Context) -> str | None:
    """Why the square's symmetries about the base would change ``context``'s mission, or None."""
    w, h = context.area
    bx, by = context.base
    if not math.isclose(w, h, rel_tol=1e-12):
        return f"its area {w:g} x {h:g} m is not square"
    if not (math.isclose(bx, w / 2, rel_tol=1e-12) and math.isclose(by, h / 2, rel_tol=1e-12)):
        return f"its base ({bx:g}, {by:g}) is not at the area's centre ({w / 2:g}, {h / 2:g})"
    return None


def transforms(context: Context, augment: int, seed: int, *, symmetries: bool = True) -> list[Transform]:
    """The ``augment`` copies of :meth:`TrainedPolicy.assign`, the identity first.

    With ``symmetries`` copy ``c`` applies symmetry ``c % 8``, and copies from the 9th on also a
    permutation of humans, robots and tasks; without, every copy but the first is a permutation.
    Permutations come from ``seed`` alone (the same for every context of one team size).
    Raises :class:`ArgumentError` where a symmetry would change the mission (:func:`symmetry_problem`).
    """
    if symmetries and augment > 1 and (problem := symmetry_problem(context)):
        raise ArgumentError(f"augment={augment} uses the square's symmetries about the base, which would change "
                            f"this mission: {problem}; augment with entity-order permutations only "
                            "(symmetries=False, --no-symmetries) instead")
    rng = np.random.default_rng([seed, 13])
    sizes = dict(zip(("humans", "robots", "tasks"), context.sizes()))
    out = []
    for c in range(augment):
        permuted = c >= (SYMMETRIES if symmetries else 1)
        order = {kind: rng.permutation(n) for kind, n in sizes.items()} if permuted else None
        out.append(Transform(c % SYMMETRIES if symmetries else 0, order))
    return out


def _turn(dx: float, dy: float, symmetry: int) -> tuple[float, float]:
    for _ in range(symmetry % 4):
        dx, dy = -dy, dx
    return (dx, -dy) if symmetry >= 4 else (dx, dy)


def transform_context(context: Context, transform: Transform) -> Context:
    """The copy of ``context`` that ``transform`` describes: tasks moved about the base, entities reordered."""
    w, h = context.area
    bx, by = context.base
    tasks = context.tasks
    if transform.symmetry:
        moved = []
        for t in tasks:
            dx, dy = _turn(t.x - bx, t.y - by, transform.symmetry)
            moved.append(t.model_copy(update={"x": min(max(bx + dx, 0.0), w), "y": min(max(by + dy, 0.0), h)}))
        tasks = moved
    humans, robots = context.humans, context.robots
    if transform.order is not None:
        humans = [humans[n] for n in transform.order["humans"]]
        robots = [robots[n] for n in transform.order["robots"]]
        tasks = [tasks[n] for n in transform.order["tasks"]]
    return context.model_copy(update={"humans": list(humans), "robots": list(robots), "tasks": list(tasks)})


def map_back(scenario: Scenario, choice: dict[str, np.ndarray], transform: Transform) -> dict[str, np.ndarray]:
    """A plan (index arrays) for the transformed copy, as the same plan on the original context.

    Symmetries leave indices alone; permutations map task positions and entity values back.
    """
    if transform.order is None:
        return {f: np.asarray(a).copy() for f, a in choice.items()}
    order = transform.order
    out = {}
    for field in scenario.decision_fields:
        values = np.asarray(choice[field.name])
        shift = field.offset
        entity = order[field.candidates]
        mapped = np.where(values < shift, values, entity[np.maximum(values - shift, 0)] + shift)
        back = np.empty_like(mapped)
        back[order["tasks"]] = mapped
        out[field.name] = back
    return out


def map_forward(scenario: Scenario, choice: dict[str, np.ndarray], transform: Transform) -> dict[str, np.ndarray]:
    """A plan (index arrays) for the original context, as the same plan on the copy ``transform`` makes: the
    inverse of :func:`map_back`."""
    if transform.order is None:
        return {f: np.asarray(a).copy() for f, a in choice.items()}
    order = transform.order
    out = {}
    for field in scenario.decision_fields:
        values = np.asarray(choice[field.name])[order["tasks"]]
        shift = field.offset
        position = np.argsort(order[field.candidates])  # original entity -> its place in the copy
        out[field.name] = np.where(values < shift, values, position[np.maximum(values - shift, 0)] + shift)
    return out


@dataclass(frozen=True)
class PassTrace:
    """How a reference model's passes planned one context (docs/model.md §6.7), and whether its reference won.

    The model's own plan is its best over the passes (:attr:`decoded`); where the reference's plan scores more it
    is returned instead (:attr:`fallback`), so the one pass is never worse than the plan it reads. ``decoded`` is
    the one pass before that fallback, which benchmarks and evaluations report beside it.
    """

    reference: float  #: the reference plan's expected score
    passes: tuple[float, ...]  #: after each pass, the best expected score of the model's own plans so far
    decoded: Expected  #: the model's own best plan, before the fallback: its expected score and makespan
    fallback: bool  #: the reference's plan was returned: it scores more than the model's own

    @property
    def score(self) -> float:
        """The expected score of the plan returned (before any polish)."""
        return self.reference if self.fallback else self.decoded.score


#: per context, how its plan was reached: a reference model's passes, or the search the policy guides
Trace = Union[list[PassTrace], list[SearchTrace]]


class Decoded(NamedTuple):
    """Index arrays per context and, for a reference model or a search, its trace (see :class:`Assignment`)."""

    choices: list[Choice]
    trace: Trace | None


class Assignment(NamedTuple):
    """What :meth:`TrainedPolicy.assign_with_trace` planned: a plan per context, and how it got there."""

    plans: list[Plan]
    #: per context a :class:`PassTrace` (a reference model) or a :class:`~aehrl_core.planning.search.SearchTrace`
    #: (``search=CALLS``); None for a model without a reference
    trace: Trace | None


class TrainedPolicy:
    """A checkpoint's policy with its scenario. Decoding is greedy unless asked for more (see the module)."""

    def __init__(self, policy: HierarchicalPolicy, scenario: Scenario, meta: dict[str, Any], source: str) -> None:
        #: where it was loaded from: the checkpoint folder, or the MLflow URI (its download is gone once loaded)
        self.policy, self.scenario, self.meta, self.source = policy.eval(), scenario, meta, source

    @property
    def name(self) -> str:
        return self.meta["model"]

    def _copies(self, contexts: Sequence[Context], augment: int, seed: int, symmetries: bool
                ) -> tuple[list[list[Transform]], list[Context]]:
        """Per context its ``augment`` transforms, and every copy they make, context by context."""
        plans = [transforms(c, augment, seed, symmetries=symmetries) for c in contexts]
        copies = [transform_context(c, t) if t != (0, None) else c for c, ts in zip(contexts, plans) for t in ts]
        return plans, copies

    def _candidates(self, batch: ContextBatch, samples: int, generator: torch.Generator) -> list[list[Choice]]:
        """Per row of ``batch``, its greedy plan then ``samples - 1`` sampled ones (index arrays).

        One forward pass, ``greedy`` a row mask, where every option's policy declares ``mixed_greedy``; else a greedy
        pass and a sampled one. The samples are the same either way: the sampled rows draw what they alone would.
        """
        with torch.no_grad():
            if samples <= 1:
                return [[ch] for ch in self.policy.choices(self.policy(batch, greedy=True).actions)]
            if all(o.capabilities.mixed_greedy for o in self.policy.options):
                rows = torch.arange(batch.size * samples) % samples == 0
                out = self.policy.choices(self.policy(batch, repeat=samples, greedy=rows, generator=generator).actions)
                return [out[r * samples:(r + 1) * samples] for r in range(batch.size)]
            greedy = self.policy.choices(self.policy(batch, greedy=True).actions)
            drawn = self.policy.choices(self.policy(batch, repeat=samples - 1, generator=generator).actions)
        return [[g] + drawn[r * (samples - 1):(r + 1) * (samples - 1)] for r, g in enumerate(greedy)]

    def _best(self, compiled: CompiledContext, candidates: list[list[Choice]], plans: list[Transform]
              ) -> tuple[Choice, Expected]:
        """The best of one context's copies' ``candidates``, mapped back, and its expected score and makespan (ties:
        the first)."""
        best, found = None, Expected(-math.inf, math.nan)
        for copy, t in zip(candidates, plans):
            for ch in copy:
                back = map_back(self.scenario, ch, t)
                expected = self.scenario.expected(compiled, back)
                if expected.score > found.score:
                    best, found = back, expected
        return best, found

    def _choices(self, contexts: Sequence[Context], samples: int, seed: int, augment: int = 1,
                 symmetries: bool = True) -> list[Choice]:
        """Per context, the best candidate (index arrays) of ``augment`` copies x ``samples`` plans.

        One batch of every copy of every context: the greedy plan of each copy, then ``samples - 1`` sampled ones
        per copy (:meth:`_candidates`). Ties go to the earliest candidate: the identity's greedy plan.
        """
        plans, copies = self._copies(contexts, augment, seed, symmetries)
        rows = self._candidates(ContextBatch.from_contexts(self.scenario, copies), samples,
                                torch.Generator().manual_seed(seed))
        if samples <= 1 and augment <= 1:
            return [r[0] for r in rows]
        return [self._best(self.scenario.compile(c), rows[n * augment:(n + 1) * augment], ts)[0]
                for n, (c, ts) in enumerate(zip(contexts, plans))]

    def _passes(self, contexts: Sequence[Context], *, samples: int, seed: int, augment: int, symmetries: bool,
                passes: int) -> Decoded:
        """A reference model's plans (docs/model.md §6.7): ``passes`` decodings, each against the best plan so far.

        Pass 1 decodes against the hierarchy's reference (its baseline's plan); each pass decodes every copy as
        :meth:`_choices` does and keeps its best plan if it beats the best so far, which becomes the next pass's
        reference. The result is the best decoded plan, or the reference's where that scores more (ties: the
        decoded one), so it is never worse than the reference; the trace says which (:class:`PassTrace`).
        """
        compiled = [self.scenario.compile(c) for c in contexts]
        refs = [reference_for(self.scenario, c, self.policy.config.reference, k) for c, k in zip(contexts, compiled)]
        plans, copies = self._copies(contexts, augment, seed, symmetries)
        flat = [t for ts in plans for t in ts]
        # each copy compiled once for every pass (the identity copy is the context itself)
        copied = [compiled[n // augment] if t == (0, None) else self.scenario.compile(c)
                  for n, (c, t) in enumerate(zip(copies, flat))]
        kept: list[Choice] = [r.choice for r in refs]
        found = [Expected(-math.inf, math.nan)] * len(contexts)
        after: list[list[float]] = [[] for _ in contexts]
        gen = torch.Generator().manual_seed(seed)
        for step in range(passes):
            # the first pass reads the reference as reference_for described it: one simulation less a context
            references = [refs[n // augment] if step == 0 and t == (0, None) else
                          describe(self.scenario, copy, map_forward(self.scenario, kept[n // augment], t), k)
                          for n, (copy, t, k) in enumerate(zip(copies, flat, copied))]
            rows = self._candidates(self.policy.batch(copies, references), samples, gen)
            for n, ts in enumerate(plans):
                choice, expected = self._best(compiled[n], rows[n * augment:(n + 1) * augment], ts)
                if expected.score > found[n].score:
                    kept[n], found[n] = choice, expected
                after[n].append(found[n].score)
        trace = [PassTrace(r.score, tuple(a), f, r.score > f.score) for r, a, f in zip(refs, after, found)]
        return Decoded([r.choice if t.fallback else ch for r, t, ch in zip(refs, trace, kept)], trace)

    def _search(self, contexts: Sequence[Context], calls: int, seed: int) -> Decoded:
        """Per context the search this policy guides (aehrl_core/planning/search.py), ``calls`` simulations, and its
        trace."""
        if not self.policy.proposes:
            raise ArgumentError(f"{self.name} does not propose changes to a plan: search@CALLS needs a whole-plan "
                                "model whose policy declares `proposes` (docs/hooks.md)")
        finish = improver(self.scenario, "search@CALLS")  # what the walk leaves of the budget goes to it
        out = [guided(self.policy, self.scenario, c, calls, finish=finish, seed=seed) for c in contexts]
        return Decoded([choice for choice, _ in out], [t for _, t in out])

    def assign_with_trace(self, contexts: Sequence[Context], decoding: Decoding = Decoding(), *,
                          seed: int = 0) -> Assignment:
        """:meth:`assign_many`'s plans, and for a reference model how its passes (or its search) reached them."""
        seed = at_least("seed", seed, 0)
        contexts = list(contexts)
        d = decoding
        polish = improver(self.scenario, "polish") if d.polish else None  # refused before any decoding
        if d.search:
            choices, trace = self._search(contexts, d.search, seed)
        elif self.policy.has_reference:
            passes = at_least("passes", self.policy.config.passes if d.passes is None else d.passes, 1)
            choices, trace = self._passes(contexts, samples=d.samples, seed=seed, augment=d.augment,
                                          symmetries=d.symmetries, passes=passes)
        elif d.passes not in (None, 1):
            raise ArgumentError(f"{self.name} has no reference plan: passes need a hierarchy with `reference:` "
                                "(docs/model.md §6.7)")
        else:
            choices, trace = self._choices(contexts, d.samples, seed, d.augment, d.symmetries), None
        if polish is not None:
            choices = [polish.improve(c, [ch], seed=seed, budget=d.polish, own_starts=True)
                       for c, ch in zip(contexts, choices)]
        return Assignment([self.scenario.plan_from_indices(c, ch) for c, ch in zip(contexts, choices)], trace)

    def assign_many(self, contexts: Sequence[Context], decoding: Decoding = Decoding(), *,
                    seed: int = 0) -> list[Plan]:
        """Plans for several contexts of one team size, decoded as one batch (see :meth:`assign`).

        Raises :class:`ArgumentError` (a ``ValueError``) for a negative ``seed``, symmetries a context does not
        allow, or passes for a model without a reference.
        """
        return self.assign_with_trace(contexts, decoding, seed=seed).plans

    def assign(self, context: Any, decoding: Decoding = Decoding(), *, seed: int = 0) -> Plan:
        """The plan for one context (path, dict or model); greedy decoding unless ``decoding`` asks for more.

        ``augment``: copies decoded (symmetries, then entity-order permutations; ``symmetries=False``
        permutations only); ``samples``: plans per copy, the greedy one included; ``polish``: simulations
        of the scenario's improver from the best of them. Deterministic given ``seed``; never worse than greedy.
        A model with a reference plan (docs/model.md §6.7) decodes ``passes`` times (default: its hierarchy's), each
        pass against the best plan so far, and keeps its reference's plan where that scores more: never worse than
        the reference (:meth:`assign_with_trace` says where). ``search``: instead, that many simulations of the search
        the policy guides (aehrl_core/planning/search.py), never worse than the reference.
        """
        return self.assign_many([load_context(context, scenario=self.scenario)], decoding, seed=seed)[0]

    def attention(self, context: Context) -> dict[str, dict[str, torch.Tensor]]:
        """Greedy decoding's attention weights: ``{option: {attribute: (H, n_a, F)}}``."""
        batch = self.policy.batch([context])
        with torch.no_grad():
            out = self.policy(batch, greedy=True, return_attention=True)
        return {o: {a: w[0] for a, w in att.items()} for o, att in (out.attention or {}).items()}


def load_policy(path: str | Path, *, scenario: ScenarioLike = None, tracking_uri: str | None = None) -> TrainedPolicy:
    """Load ``OUT/`` (or ``OUT/model.pt``) written by ``aehrl train``, a planner a plugin ships (``"wp1"``; a
    checkpoint on disk of that name wins, :func:`aehrl_core.planning.planners.planner_folder`), or an MLflow model
    ``runs:/<id>/model`` (``models:/...``) from ``tracking_uri`` (default ``$MLFLOW_TRACKING_URI``, else
    ``sqlite:///mlflow.db``); weights load with ``weights_only=True``."""
    if str(path).startswith(("runs:/", "models:/")):
        from aehrl_core.train.download import download  # defers mlflow: imported only for a model in MLflow

        with tempfile.TemporaryDirectory() as tmp:
            loaded = load_policy(download(str(path), Path(tmp), tracking_uri), scenario=scenario)
        loaded.source = str(path)
        return loaded
    plugins = default_plugins()
    path = planner_folder(path, plugins.planners) or Path(path)
    directory = path.parent if path.suffix == ".pt" else path
    meta = ck.load_meta(directory)
    hierarchy = load_hierarchy(meta["hierarchy"], plugins=plugins)
    if scenario is None:
        scenario = rebuild_scenario(meta["scenario"], plugins)
    else:
        scenario = load_scenario(scenario, plugins=plugins)
    policy = HierarchicalPolicy(hierarchy, scenario, plugins)
    ck.load_weights(policy, directory, meta["model"])
    return TrainedPolicy(policy, scenario, meta, str(directory))

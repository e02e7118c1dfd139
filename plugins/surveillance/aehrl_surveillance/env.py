"""Gymnasium environments of the surveillance scenario: one episode builds one plan (docs/model.md §6).

``HierarchicalSurveillanceEnv`` runs the options of a hierarchy in order: each step fills the
decision fields of the current option for every task; the step of the last option simulates the
completed plan and returns its reward with ``terminated=True``. Every earlier step rewards 0.
``SurveillanceEnv`` is the flat, one-step variant (one option holding every field).

Encodings (``F`` decision fields in ``scenario.decision_fields`` order -- robot, nav, capture,
detect --, ``j`` tasks, ``C`` the largest candidate count of any field). Field values follow
:class:`aehrl_core.domain.plan.IndexedPlan`: the token (auto/onboard) is 0 when the field has one,
then the entities in context order.

- observation, a ``Dict``:
  ``humans (k, h)``, ``robots (i, r)``, ``tasks (j, w)`` float32 features (``scenario.features``);
  ``option`` the index of the option to act now (the last one once the episode has ended);
  ``decisions (F, j)`` the choices so far as ``value + 1``, ``0`` meaning not decided yet.
- action, a ``MultiDiscrete`` of shape ``(F, j)``: row ``f`` holds field ``f``'s value for every
  task, with ``nvec[f] =`` its candidate count, so every sample of the space is a valid action.
  Only the rows of the current option's fields are read; the others are ignored (0 by convention).
  One row per field rather than one per option slot keeps the space fixed *and* exact per field,
  whatever the grouping. An action outside the space (shape, dtype, range) raises ``ValueError``.
- ``info["action_mask"]``, bool ``(F, j, C)``: ``mask[f, t, c]`` is True where value ``c`` may be
  chosen for field ``f`` at task ``t`` now. Rows of fields outside the current option (and every
  row once the episode has ended) allow only the placeholder 0. ``info["active_fields"]`` (bool
  ``(F,)``) says which rows the next step reads; :func:`sample_masked` draws a uniform masked action.
- the last step's ``info`` carries ``plan`` (a :class:`~aehrl_core.domain.plan.Plan`), ``choice``
  (index arrays), ``expected``, ``normalised``, ``makespan`` and, with ``reward="sampled"``,
  ``sampled`` and ``sample_seed``.

Rewards: ``"normalised"`` (default, what training uses) the expected score over the sum of points,
``"expected"`` the raw expected score, ``"sampled"`` one sampled score (docs/model.md §4.5) whose seed
comes from ``self.np_random``. Contexts come from the ``split`` stream under ``seed_stream``; each
``reset`` draws the context index from ``self.np_random`` (uniform over ``[0, n_contexts)``) and
nothing else, so a seeded reset gives the same context on every machine. ``reset(options=...)``
accepts ``{"index": n}`` (context ``n`` of the stream, e.g. to evaluate) or ``{"context": ctx}``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from aehrl_core.config.inputs import load_context
from aehrl_core.config.scenario import load_scenario
from aehrl_core.domain.context import Context
from aehrl_core.domain.plan import IndexedPlan
from aehrl_core.domain.streams import SPLITS
from aehrl_core.plugins import nearest
from aehrl_surveillance.features import SPEED_SCALE

REWARDS = ("normalised", "expected", "sampled")
FIDELITIES = ("kinematic", "physics")
#: default stream size: context indices are drawn from [0, 2**31)
MAX_CONTEXTS = 2**31


def sample_masked(mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A uniform choice among the True values of every ``(field, task)`` row of an action mask.

    Shapes: mask (F, j, C) bool -> action (F, j) int64. A row with no True value gives 0.
    """
    mask = np.asarray(mask, dtype=bool)
    assert mask.ndim == 3, f"mask must be (F, j, C), got shape {mask.shape}"
    scores = np.where(mask, rng.random(mask.shape), -1.0)
    return scores.argmax(axis=-1).astype(np.int64)


def _check_options(options: Sequence[Sequence[str]], fields: Sequence[str]) -> tuple[tuple[str, ...], ...]:
    """The options as tuples; every field must be covered exactly once, by known names."""
    if isinstance(options, (str, bytes)) or not isinstance(options, Sequence) or not options:
        raise ValueError(f"options must be a non-empty list of lists of field names, got {options!r}")
    where: dict[str, int] = {}
    out = []
    for n, option in enumerate(options):
        if isinstance(option, (str, bytes)) or not isinstance(option, Sequence):
            raise ValueError(f"options[{n}] must be a list of field names, got {option!r}")
        if not option:
            raise ValueError(f"options[{n}] is empty")
        for name in option:
            if name not in fields:
                raise ValueError(f"options[{n}] names unknown field {name!r}{nearest(str(name), list(fields))} "
                                 f"(known: {', '.join(fields)})")
            if name in where:
                first = "the same option" if where[name] == n else f"options[{where[name]}]"
                raise ValueError(f"field {name!r} appears twice: in options[{n}] and in {first}")
            where[name] = n
        out.append(tuple(option))
    missing = [f for f in fields if f not in where]
    if missing:
        raise ValueError(f"field(s) covered by no option: {', '.join(missing)} (every field needs exactly one)")
    return tuple(out)


class HierarchicalSurveillanceEnv(gymnasium.Env):
    """One plan per episode, decided option by option (see the module docstring for the encodings)."""

    metadata = {"render_modes": []}

    def __init__(self, scenario: Any = "setting_a", options: Sequence[Sequence[str]] | None = None,
                 split: str = "train", seed_stream: int = 0, fidelity: str | None = None,
                 reward: str = "normalised", n_contexts: int | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (this env does not render)")
        if split not in SPLITS:
            raise ValueError(f"unknown split {split!r}{nearest(split, list(SPLITS))} (known: {', '.join(SPLITS)})")
        if isinstance(seed_stream, bool) or not isinstance(seed_stream, (int, np.integer)) or seed_stream < 0:
            raise ValueError(f"seed_stream must be a non-negative integer, got {seed_stream!r}")
        if fidelity is not None and fidelity not in FIDELITIES:
            raise ValueError(f"unknown fidelity {fidelity!r} (known: {', '.join(FIDELITIES)}, or None for the scenario's)")
        if reward not in REWARDS:
            raise ValueError(f"unknown reward {reward!r}{nearest(str(reward), list(REWARDS))} (known: {', '.join(REWARDS)})")
        if n_contexts is not None and not (isinstance(n_contexts, (int, np.integer)) and 1 <= n_contexts <= MAX_CONTEXTS):
            raise ValueError(f"n_contexts must be an integer in [1, {MAX_CONTEXTS}] or None, got {n_contexts!r}")
        self.render_mode = render_mode
        self.scenario = load_scenario(scenario)
        self.split = split
        self.seed_stream = int(seed_stream)
        self.fidelity = fidelity
        self.reward_kind = reward
        self.n_contexts = int(n_contexts) if n_contexts is not None else MAX_CONTEXTS

        self.decision_fields = tuple(self.scenario.decision_fields)
        self.fields = tuple(f.name for f in self.decision_fields)
        if options is None:
            options = [[name] for name in self.fields]
        self.options = _check_options(options, self.fields)
        self.n_options = len(self.options)
        self._rows = [np.array([self.fields.index(name) for name in option]) for option in self.options]

        config = self.scenario.config
        self.sizes = {kind: getattr(config, kind) for kind in ("humans", "robots", "tasks")}
        if not all(isinstance(n, int) for n in self.sizes.values()):
            raise ValueError(f"{self.scenario.name} draws its team sizes per context, and the env's spaces need one: "
                             "use a setting of fixed sizes")
        j = self.sizes["tasks"]
        self.n_candidates = np.array([self.sizes[f.candidates] + f.offset for f in self.decision_fields],
                                     dtype=np.int64)
        self.max_candidates = int(self.n_candidates.max())
        n_fields = len(self.fields)

        dims = self.scenario.feature_dims()
        self.observation_space = spaces.Dict({
            **{kind: spaces.Box(0.0, self._feature_high(kind), shape=(self.sizes[kind], dims[kind]), dtype=np.float32)
               for kind in ("humans", "robots", "tasks")},
            "option": spaces.Discrete(self.n_options),
            "decisions": spaces.MultiDiscrete(np.repeat(self.n_candidates[:, None] + 1, j, axis=1)),
        })
        self.action_space = spaces.MultiDiscrete(np.repeat(self.n_candidates[:, None], j, axis=1))
        self._valid = np.arange(self.max_candidates)[None, None, :] < self.n_candidates[:, None, None]
        self._valid = np.broadcast_to(self._valid, (n_fields, j, self.max_candidates))

        self.context: Context | None = None
        self.context_index: int | None = None
        self._compiled = None
        self._features: dict[str, np.ndarray] = {}
        self._decisions = np.zeros((n_fields, j), dtype=np.int64)
        self._option = 0
        self._done = True

    def _feature_high(self, kind: str) -> float:
        """Upper bound of a feature block (``features.py``): unit ranges, except a task's distance to
        the base (up to the area's diagonal over its longer side) and robot speeds over 22 m/s."""
        if kind == "tasks":
            return math.sqrt(2.0)
        if kind == "robots":
            types = self.scenario.robot_types
            top = max(max(types[t].speed_low, types[t].speed_auto, types[t].speed_high)
                      for t in self.scenario.config.robot_types)
            return max(1.0, top / SPEED_SCALE)
        return 1.0

    # -- gymnasium API --------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"index", "context"})
        if unknown or len(options) > 1:
            raise ValueError(f"reset options take at most one of 'index', 'context'; got {sorted(options)}")
        if "context" in options:
            context = load_context(options["context"], scenario=self.scenario)
            sizes = dict(zip(("humans", "robots", "tasks"), context.sizes()))
            if sizes != self.sizes:
                raise ValueError(f"context has team sizes {sizes}, the env's spaces are fixed to {self.sizes}")
            self.context, self.context_index = context, None
        else:
            if "index" in options:
                index = options["index"]
                if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or index < 0:
                    raise ValueError(f"reset option 'index' must be a non-negative integer, got {index!r}")
                index = int(index)
            else:
                index = int(self.np_random.integers(0, self.n_contexts))
            self.context = self.scenario.context(self.split, self.seed_stream, index)
            self.context_index = index
        self._compiled = self.scenario.compile(self.context)
        self._features = self.scenario.features(self.context)
        self._decisions = np.zeros_like(self._decisions)
        self._option = 0
        self._done = False
        return self._observation(), self._info()

    def step(self, action):
        if self._done:
            raise RuntimeError("the episode has ended (or never started): call reset() first")
        act = self._check_action(action)
        rows = self._rows[self._option]
        self._decisions[rows] = act[rows] + 1
        if self._option < self.n_options - 1:
            self._option += 1
            return self._observation(), 0.0, False, False, self._info()
        self._done = True
        reward, extra = self._score()
        info = self._info()
        info.update(extra)
        return self._observation(), reward, True, False, info

    # -- helpers --------------------------------------------------------------------------
    def _check_action(self, action) -> np.ndarray:
        act = np.asarray(action)
        shape = self.action_space.shape
        if act.shape != shape:
            raise ValueError(f"action must have shape {shape} (one row per field: {', '.join(self.fields)}), "
                             f"got {act.shape}")
        if not np.issubdtype(act.dtype, np.integer):
            raise ValueError(f"action must hold integers, got dtype {act.dtype}")
        bad = (act < 0) | (act >= self.n_candidates[:, None])
        if bad.any():
            f, t = (int(v) for v in np.argwhere(bad)[0])
            raise ValueError(f"action[{f}, {t}] = {int(act[f, t])}: field '{self.fields[f]}' at task "
                             f"{self.context.tasks[t].id} takes 0..{int(self.n_candidates[f]) - 1}")
        return act.astype(np.int64)

    def _choice(self) -> dict[str, np.ndarray]:
        return {name: self._decisions[f] - 1 for f, name in enumerate(self.fields)}

    def _score(self) -> tuple[float, dict[str, Any]]:
        choice = self._choice()
        extra: dict[str, Any] = {"plan": self.scenario.plan_from_indices(self.context, choice),
                                 "choice": {k: v.copy() for k, v in choice.items()}}
        total = self._compiled.total_points
        if self.reward_kind == "sampled":
            seed = int(self.np_random.integers(0, 2**63 - 1))
            indexed = IndexedPlan(choice=choice, routes=(None,) * len(self.context.robots))
            result = self.scenario.simulate(self.context, indexed, fidelity=self.fidelity, seed=seed,
                                            compiled=self._compiled)
            expected, makespan = result.expected, result.makespan
            extra.update(sampled=float(result.sampled), sample_seed=seed)
            reward = float(result.sampled)
        else:
            expected, makespan = self.scenario.expected(self._compiled, choice, fidelity=self.fidelity)
            reward = float(expected if self.reward_kind == "expected" else expected / total)
        extra.update(expected=float(expected), normalised=float(expected / total), makespan=float(makespan))
        return reward, extra

    def action_mask(self) -> np.ndarray:
        """bool (F, j, C): valid values now (see the module docstring); a new array every call."""
        mask = np.zeros(self._valid.shape, dtype=bool)
        mask[:, :, 0] = True
        if not self._done:
            rows = self._rows[self._option]
            mask[rows] = self._valid[rows]
        return mask

    def _observation(self) -> dict[str, Any]:
        return {"humans": self._features["humans"].copy(), "robots": self._features["robots"].copy(),
                "tasks": self._features["tasks"].copy(), "option": np.int64(self._option),
                "decisions": self._decisions.copy()}

    def _info(self) -> dict[str, Any]:
        active = np.zeros(len(self.fields), dtype=bool)
        if not self._done:
            active[self._rows[self._option]] = True
        return {"action_mask": self.action_mask(), "active_fields": active,
                "option_fields": self.options[self._option], "context_index": self.context_index}


class SurveillanceEnv(HierarchicalSurveillanceEnv):
    """The flat variant: one step decides every field of every task (one option with all fields)."""

    def __init__(self, scenario: Any = "setting_a", split: str = "train", seed_stream: int = 0,
                 fidelity: str | None = None, reward: str = "normalised", n_contexts: int | None = None,
                 render_mode: str | None = None) -> None:
        scenario = load_scenario(scenario)
        super().__init__(scenario, options=[[f.name for f in scenario.decision_fields]], split=split,
                         seed_stream=seed_stream, fidelity=fidelity, reward=reward, n_contexts=n_contexts,
                         render_mode=render_mode)

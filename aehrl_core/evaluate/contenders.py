"""An evaluation's contenders: trained checkpoints and shipped planners (with their decoding settings), and
registered baselines (``NAME`` or ``NAME@BUDGET``), each with its label and its key.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aehrl_core.errors import AehrlError
from aehrl_core.planning.decoding import ContenderName, Decoding
from aehrl_core.planning.planners import is_bare_name, planner_folder
from aehrl_core.plugins import nearest

LABELS = {"random": "RA"}


@dataclass
class Contender:
    """One row of an evaluation: a trained model decoded as ``decoding`` says, or a baseline on its ``budget``."""

    label: str
    kind: str  #: "learned" or "baseline"
    source: str  #: checkpoint directory or baseline name
    budget: int | None = None
    train_run_id: str | None = None
    setting: str | None = None  #: what a learned model was trained on
    decoding: Decoding = Decoding()  #: how a learned contender plans (a baseline's is the default)

    def key(self, scenario_name: str, seed: int) -> str:
        """What names its parts file: the contender, its decoding and the contexts it plans."""
        text = json.dumps([self.label, self.kind, str(Path(self.source).resolve()) if self.kind == "learned"
                           else self.source, self.budget, self.decoding.key, scenario_name, seed])
        return hashlib.sha1(text.encode()).hexdigest()[:16]

    def row(self) -> dict[str, Any]:
        """The contender as a report's row holds it: its fields, the decoding's settings among them."""
        return {"label": self.label, "kind": self.kind, "source": self.source, "budget": self.budget,
                "train_run_id": self.train_run_id, "setting": self.setting, **self.decoding.fields()}


def resolve_contenders(specs: Sequence[str], plugins, *, samples: int = 1) -> list[Contender]:
    """Checkpoint directories, shipped planners' names (``wp1``; a checkpoint on disk of that name wins) and
    baseline names (``NAME`` or ``NAME@BUDGET``) as contenders.

    A checkpoint directory may carry test-time settings (:class:`~aehrl_core.planning.decoding.Decoding`,
    docs/results.md): ``RUN+aug8+samples4+polish1000`` decodes 8 copies of each context, 4 plans each, and polishes
    the best with 1000 simulations. ``samples`` > 1 adds a best-of-N row beside each plain checkpoint.
    """
    # the baseline pool's spawned workers import this module: they never load torch
    from aehrl_core.train import checkpoint as ck  # defers torch

    out: list[Contender] = []
    given: dict[str, int] = {}
    for n, entry in enumerate(specs, 1):
        if (first := given.setdefault(os.path.normpath(entry), n)) != n:
            raise AehrlError(f"'{entry}' is listed twice (contenders {first} and {n}): each contender is evaluated once")
        named = ContenderName.parse(entry) if "+" in Path(entry).name else None
        run = named.name if named else entry
        # a shipped planner's name, unless a checkpoint on disk has it
        shipped = planner_folder(run, plugins.planners) if run in plugins.planners else None
        path = shipped or Path(run)
        if (path / ck.META).is_file():
            meta = ck.load_meta(path)
            # a shipped planner's training run is in the store it was trained with, not this one
            run_id = None if shipped else (meta.get("tracking") or {}).get("run_id")
            model = meta["model"] + ("-shipped" if shipped else "")  # beside a model trained here of that name
            decoding = named.decoding if named else Decoding()
            out.append(Contender(model + str(decoding), "learned", str(path), train_run_id=run_id,
                                 setting=meta.get("setting"), decoding=decoding))
            if named is None and samples > 1:
                out.append(Contender(f"{model} best-of-{samples}", "learned", str(path), train_run_id=run_id,
                                     setting=meta.get("setting"), decoding=Decoding(samples=samples)))
            continue
        if named is not None and is_bare_name(named.name):  # settings follow a checkpoint or a planner, no baseline
            raise AehrlError(f"'{entry}' is neither a checkpoint directory nor a shipped planner: "
                             f"{plugins.planners.problem(named.name)}")
        name = entry.partition("@")[0]
        if problem := plugins.baselines.problem(name):
            hint = "" if path.suffix or "/" not in entry else f" ({entry} is not a checkpoint directory)"
            if is_bare_name(name) and (planners := plugins.planners.names()):
                baselines = plugins.baselines.names()
                problem = (f"unknown planner or baseline '{name}'{nearest(name, planners + baselines)} "
                           f"(planners: {', '.join(sorted(planners))}; baselines: {', '.join(sorted(baselines))})")
            raise AehrlError(f"'{entry}' is neither a checkpoint directory nor a baseline nor a shipped planner: "
                             f"{problem}{hint}")
        budget = ContenderName.parse(entry).budget
        label = LABELS.get(name, name) + (f"@{budget}" if budget else "")
        out.append(Contender(label, "baseline", name, budget=budget))
    seen: dict[str, int] = {}
    for c in out:  # two checkpoints of one model (seeds): keep both, tell them apart
        seen[c.label] = seen.get(c.label, 0) + 1
        if seen[c.label] > 1:
            c.label = f"{c.label} ({Path(c.source).name})"
    return out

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

from aehrl_core.errors import AehrlError
from aehrl_core.planning.planners import is_bare_name, planner_folder
from aehrl_core.plugins import nearest

LABELS = {"random": "RA"}


@dataclass
class Contender:
    label: str
    kind: str  #: "learned" or "baseline"
    source: str  #: checkpoint directory or baseline name
    budget: int | None = None
    samples: int = 1
    train_run_id: str | None = None
    setting: str | None = None  #: what a learned model was trained on
    augment: int = 1  #: copies of each context decoded (learned contenders, ``+augK``)
    polish: int = 0  #: local-search simulations from the best learned plan (``+polishCALLS``)
    passes: int | None = None  #: a reference model's decodings (``+passesK``; None: its hierarchy's)
    best: bool = False  #: a reference model keeps its reference where that scores more (``+best``)
    search: int = 0  #: simulations of the search the policy guides (``+search@CALLS``; 0: none)

    def key(self, scenario_name: str, seed: int) -> str:
        extra = [self.augment, self.polish] if (self.augment, self.polish) != (1, 0) else []
        if (self.passes, self.best) != (None, False):  # (earlier contenders keep their keys)
            extra = [self.augment, self.polish, self.passes, self.best]
        if self.search:
            extra = [self.augment, self.polish, self.passes, self.best, self.search]
        text = json.dumps([self.label, self.kind, str(Path(self.source).resolve()) if self.kind == "learned"
                           else self.source, self.budget, self.samples, scenario_name, seed, *extra])
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def resolve_contenders(specs: Sequence[str], plugins, *, samples: int = 1) -> list[Contender]:
    """Checkpoint directories, shipped planners' names (``wp1``; a checkpoint on disk of that name wins) and
    baseline names (``NAME`` or ``NAME@BUDGET``) as contenders.

    A checkpoint directory may carry test-time settings (docs/results.md): ``RUN+aug8+samples4+polish1000``
    decodes 8 copies of each context, 4 plans each, and polishes the best with 1000 simulations.
    """
    # the baseline pool's spawned workers import this module: they never load torch
    from aehrl_core.planning.assign import parse_contender  # defers torch
    from aehrl_core.train import checkpoint as ck  # defers torch

    out: list[Contender] = []
    given: dict[str, int] = {}
    for n, entry in enumerate(specs, 1):
        if (first := given.setdefault(os.path.normpath(entry), n)) != n:
            raise AehrlError(f"'{entry}' is listed twice (contenders {first} and {n}): each contender is evaluated once")
        named = parse_contender(entry) if "+" in Path(entry).name else None
        run = named.run if named else entry
        # a shipped planner's name, unless a checkpoint on disk has it
        shipped = planner_folder(run, plugins.planners) if run in plugins.planners else None
        path = shipped or Path(run)
        if (path / ck.META).is_file():
            meta = ck.load_meta(path)
            # a shipped planner's training run is in the store it was trained with, not this one
            run_id = None if shipped else (meta.get("tracking") or {}).get("run_id")
            model = meta["model"] + ("-shipped" if shipped else "")  # beside a model trained here of that name
            if named is not None:
                suffix = entry[len(named.run):]
                out.append(Contender(model + suffix, "learned", str(path), samples=named.samples,
                                     train_run_id=run_id, setting=meta.get("setting"), augment=named.augment,
                                     polish=named.polish, passes=named.passes, best=named.best,
                                     search=named.search))
                continue
            base = Contender(model, "learned", str(path), train_run_id=run_id, setting=meta.get("setting"))
            out.append(base)
            if samples > 1:
                out.append(Contender(f"{model} best-of-{samples}", "learned", str(path), samples=samples,
                                     train_run_id=run_id, setting=meta.get("setting")))
            continue
        if named is not None and is_bare_name(named.run):  # settings follow a checkpoint or a planner, no baseline
            raise AehrlError(f"'{entry}' is neither a checkpoint directory nor a shipped planner: "
                             f"{plugins.planners.problem(named.run)}")
        name, _, budget = entry.partition("@")
        if problem := plugins.baselines.problem(name):
            hint = "" if path.suffix or "/" not in entry else f" ({entry} is not a checkpoint directory)"
            if is_bare_name(name) and (planners := plugins.planners.names()):
                baselines = plugins.baselines.names()
                problem = (f"unknown planner or baseline '{name}'{nearest(name, planners + baselines)} "
                           f"(planners: {', '.join(sorted(planners))}; baselines: {', '.join(sorted(baselines))})")
            raise AehrlError(f"'{entry}' is neither a checkpoint directory nor a baseline nor a shipped planner: "
                             f"{problem}{hint}")
        if budget and (not budget.isdigit() or int(budget) < 1):
            raise AehrlError(f"'{entry}': the budget after @ must be a whole number of simulator calls, at least 1")
        label = LABELS.get(name, name) + (f"@{budget}" if budget else "")
        out.append(Contender(label, "baseline", name, budget=int(budget) if budget else None))
    seen: dict[str, int] = {}
    for c in out:  # two checkpoints of one model (seeds): keep both, tell them apart
        seen[c.label] = seen.get(c.label, 0) + 1
        if seen[c.label] > 1:
            c.label = f"{c.label} ({Path(c.source).name})"
    return out

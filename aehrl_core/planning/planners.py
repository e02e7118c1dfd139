"""Shipped planners: trained models a plugin offers by name, so a user plans without training first.

A plugin's ``aehrl_register_planners`` hook adds a name and a folder of its package data,
``registry.add("wp1", importlib.resources.files(__package__) / "planners" / "wp1")``. The folder holds what
``aehrl train`` writes for a model (``model.pt``, ``model.yaml``) and ``provenance.yaml``: how it was trained
(:class:`Provenance`) and how it scores against greedy on the evaluation contexts (:class:`Score`).

Names resolve in :func:`planner_folder`, used by ``load_policy``, ``aehrl assign`` and ``aehrl evaluate``: a
checkpoint on disk wins (a run folder called ``wp1`` in the working directory still loads as itself), then a
registered planner; a bare name that is neither is an unknown planner, with the nearest one suggested.
Torch-free: ``aehrl plugins`` and the evaluation's baseline workers read it without loading torch.
"""

from __future__ import annotations

import os
import platform
import shutil
from importlib.metadata import version
from pathlib import Path
from typing import Annotated, Any, Literal, NamedTuple

import yaml
from pydantic import Field, StringConstraints

from aehrl_core.config.loader import load
from aehrl_core.domain.base import StrictModel
from aehrl_core.durations import duration
from aehrl_core.errors import CheckpointError
from aehrl_core.planning.decoding import Decoding
from aehrl_core.registry import Registry
from aehrl_core.train.run_folder import META, WEIGHTS, load_meta

PROVENANCE = "provenance.yaml"
FORMAT = "aehrl-planner/1"
#: what a planner's folder holds
FILES = (WEIGHTS, META, PROVENANCE)


class Training(StrictModel):
    """When, how long and where the planner was trained."""

    started: str = Field(min_length=1, description="ISO 8601 time the training began")
    seconds: float = Field(gt=0, description="its wall-clock time, start to finish")
    iterations: int = Field(ge=1, description="PPO iterations done")
    machine: str = Field(min_length=1, description="processor, cores, torch build")
    #: the processor's model name and torch's version where it trained (:func:`this_machine`): on a machine with both
    #: the same, ``command`` at ``commit`` trains the same weights, its first iterations digit for digit
    cpu: str | None = None
    torch: str | None = None
    #: the first iterations' rows of its ``metrics.jsonl`` (the timed ``time/*`` and ``throughput/*`` left out)
    first_iterations: list[dict[str, float]] | None = None


def this_machine() -> tuple[str, str]:
    """This processor's model name (Linux's ``/proc/cpuinfo``, else ``platform.processor()``) and torch's version,
    as :class:`Training` records them. Reads no torch: its version comes from the installed distribution."""
    name = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            name = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), name)
    except OSError:
        pass
    return name, version("torch")


class Score(StrictModel):
    """The planner's mean expected score (APS) and makespan on one setting's evaluation contexts, greedy's beside
    them: the summaries of ``aehrl evaluate PLANNER greedy --scenario SETTING --episodes N --seed S``."""

    episodes: int = Field(ge=2)
    seed: int = Field(ge=0)
    aps: float
    greedy_aps: float = Field(gt=0)
    makespan: float | None = Field(default=None, gt=0)
    greedy_makespan: float | None = Field(default=None, gt=0)

    @property
    def ratio(self) -> float:
        """The planner's APS over greedy's."""
        return self.aps / self.greedy_aps


class Provenance(StrictModel):
    """A shipped planner's ``provenance.yaml``: the command that trained it and what it scores."""

    format: Literal["aehrl-planner/1"]
    command: str = Field(min_length=1, description="the command that trained it, as typed")
    seed: int = Field(ge=0)
    commit: Annotated[str, StringConstraints(pattern=r"^[0-9a-f]{40}$")]
    trained: Training
    #: setting -> its scores; None until they are measured
    scores: dict[str, Score] | None = None


class Planner(NamedTuple):
    """A registered planner: its name, the plugin that ships it and its folder."""

    name: str
    plugin: str
    folder: Path


def planner(registry: Registry[Any], name: str) -> Planner:
    """The planner called ``name``: an unknown name raises the registry's error (the nearest name, the known ones);
    a part that is not a folder holding :data:`FILES` raises :class:`CheckpointError` naming its plugin."""
    part = registry.get(name)
    plugin = registry.owner(name)
    if not isinstance(part, (str, os.PathLike)):
        raise CheckpointError(f"planner '{name}' of plugin '{plugin}': a planner is a folder path, "
                              f"got {type(part).__name__}")
    folder = Path(part)
    missing = [f for f in FILES if not (folder / f).is_file()]
    if missing:
        raise CheckpointError(f"planner '{name}' of plugin '{plugin}': {folder} has no {', '.join(missing)} "
                              f"(a planner's folder holds {', '.join(FILES)})")
    return Planner(name, plugin, folder)


def is_bare_name(given: str) -> bool:
    """Whether ``given`` could name a planner: no folder separator and no ``.pt`` suffix."""
    return not any(sep and sep in given for sep in ("/", os.sep, os.altsep)) and not given.endswith(".pt")


def planner_folder(given: str | os.PathLike, registry: Registry[Any]) -> Path | None:
    """The folder of the planner ``given`` names, or None where ``given`` is to be loaded as a path.

    A checkpoint on disk wins (``given/model.yaml``, or a path with a separator or ``.pt``); then a registered
    planner. A bare name that is neither, and no file or folder either, raises :class:`CheckpointError` with the
    nearest planner; an existing path that is no checkpoint is left to the checkpoint's own error.
    """
    text = os.fspath(given)
    path = Path(text)
    if not text or (path / META).is_file() or not is_bare_name(text):
        return None
    if text in registry:
        return planner(registry, text).folder
    if path.exists():
        return None
    raise CheckpointError(f"'{text}' is neither a checkpoint directory nor a shipped planner: "
                          f"{registry.problem(text)}")


def load_provenance(folder: Path) -> Provenance:
    """A planner folder's ``provenance.yaml``, validated; a bad one raises ``FILE:LINE:COL KEY: ...``."""
    return load(Path(folder) / PROVENANCE, Provenance)


def describe(item: Planner) -> str:
    """One line: name, model, what it was trained on, command, seed, commit, time, machine, APS over greedy's."""
    meta = load_meta(item.folder)
    prov = load_provenance(item.folder)
    if prov.scores:
        scores = ", ".join(f"{s} {v.ratio:.3f}" for s, v in prov.scores.items())
        episodes = sorted({v.episodes for v in prov.scores.values()})
        versus = f"{scores} ({'/'.join(map(str, episodes))} evaluation contexts)"
    else:
        versus = "not measured yet"
    return (f"{item.name}: {meta['model']} trained on {meta.get('setting') or meta['scenario'].get('name')} by "
            f"`{prov.command}` (seed {prov.seed}, commit {prov.commit[:10]}, "
            f"{prov.trained.iterations} iterations in {duration(prov.trained.seconds)} on {prov.trained.machine}); "
            f"APS / greedy's: {versus}")


def score_from_report(report: dict[str, Any], source: str | os.PathLike) -> Score:
    """The :class:`Score` of the learned contender loaded from ``source`` in an ``aehrl evaluate`` report that
    also has greedy; raises :class:`CheckpointError` where either is missing."""
    rows = report.get("contenders", [])
    folder = Path(source).resolve()
    mine = [r for r in rows if r.get("kind") == "learned" and Path(r["source"]).resolve() == folder
            and _one_pass(Decoding.from_fields(r))]
    greedy = [r for r in rows if r.get("kind") == "baseline" and r.get("source") == "greedy" and not r.get("budget")]
    if not mine or not greedy:
        raise CheckpointError(f"the report has {'no greedy' if mine else f'no one-pass contender of {folder}'}")
    a, g = mine[0]["summary"], greedy[0]["summary"]
    return Score(episodes=report["episodes"], seed=report["seed"], aps=a["aps"], greedy_aps=g["aps"],
                 makespan=a.get("makespan_mean"), greedy_makespan=g.get("makespan_mean"))


def _one_pass(decoding: Decoding) -> bool:
    """Whether a contender decodes one greedy pass: no copies, no samples, no search."""
    return decoding.samples == 1 and decoding.augment == 1 and not decoding.search


_HEADER = """\
# How this planner was trained and how it scores (aehrl_core.planning.planners.Provenance; docs/training.md).
# scores: per setting, the summaries of `aehrl evaluate PLANNER greedy --scenario SETTING --episodes N --seed S`
# (aps, makespan: its one-pass greedy decoding; greedy_aps, greedy_makespan: the greedy baseline's),
# for example  setting_a: {episodes: 500, seed: 0, aps: 650.1, greedy_aps: 628.9, makespan: 4310.0,
# greedy_makespan: 4260.0}; null until they are measured (aehrl_core.planning.planners.score_from_report reads a report).
"""


def ship(run: str | os.PathLike, folder: str | os.PathLike, provenance: Provenance) -> Path:
    """Copy a training run's ``model.pt`` and ``model.yaml`` into ``folder`` and write ``provenance`` beside them:
    a planner's folder, ready to register. Returns the folder."""
    run, folder = Path(run), Path(folder)
    load_meta(run)  # a checkpoint folder, or its one-line error
    folder.mkdir(parents=True, exist_ok=True)
    for name in (WEIGHTS, META):
        shutil.copyfile(run / name, folder / name)
    body = yaml.safe_dump(provenance.model_dump(mode="json"), sort_keys=False, width=120)
    (folder / PROVENANCE).write_text(_HEADER + body, encoding="utf-8")
    load_provenance(folder)
    return folder

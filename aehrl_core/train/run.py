"""``aehrl train``: a training run with validation, best checkpoint, MLflow tracking and resume.

The loop checkpoints at every validation. Metrics reach MLflow when a checkpoint is written, so an
interrupted run (Ctrl-C, SIGTERM, even SIGKILL) never logs an iteration its resume will redo: each
iteration is logged exactly once. Ctrl-C and SIGTERM also save the last finished iteration first and
end the MLflow run as KILLED.

A run's MLflow run and its folder begin together: the run is started, its id written to the folder's
first checkpoint (iteration 0) and its parameters logged as one step that Ctrl-C does not cut, so every
MLflow run this starts has a folder that resumes it. A run is *finished* when everything a finished run
has is there: its last iteration, its ``model/`` artifact, curve and ``best/*`` metrics in MLflow, and
the run ended FINISHED; only then does its checkpoint say ``finished``. A run stopped short of that
(during the artifacts, or while MLflow ends it) is KILLED, and its resume does what is missing.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import torch
import yaml
from tqdm import tqdm

from aehrl_core.config.hierarchy import HierarchyConfig, hierarchy_path, load_hierarchy
from aehrl_core.config.loader import Document, validate
from aehrl_core.config.scenario import load_scenario, rebuild_scenario
from aehrl_core.domain.scenario import Scenario, ScenarioLike
from aehrl_core.errors import AehrlError, ConfigError
from aehrl_core.pictures.training import training_curve
from aehrl_core.models.hierarchy import build_policy
from aehrl_core.plugins import default_plugins
from aehrl_core.signals import Interrupted, deferred_interrupts, interrupt_on_sigterm, raise_dropped_interrupt
from aehrl_core.tracking import TAG_KIND, TAG_MODEL, TAG_OUT, TAG_SEED, TAG_SETTING, Tracker, flatten
from aehrl_core.train import checkpoint as ck
from aehrl_core.train.config import PPOConfig
from aehrl_core.train.rollout import Scorer
from aehrl_core.train.run_folder import RunMeta, RunState
from aehrl_core.train.trainer import PPOTrainer


@dataclass
class TrainResult:
    out: Path
    iterations: int
    best: dict[str, float]
    last: dict[str, float]
    run_id: str | None


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """``["lr=1e-3", "baseline=value"]`` -> ``{"lr": 0.001, "baseline": "value"}`` (JSON, else YAML, else text)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"expected KEY=VALUE, got '{item}'", source="--set")
        try:
            value = json.loads(raw)
        except json.JSONDecodeError:
            value = yaml.safe_load(raw) if raw.strip() else raw
        out[key.strip().removeprefix("trainer.")] = value
    return out


def resolve_trainer(kind: str, params: Mapping[str, Any], overrides: Mapping[str, Any], plugins) -> tuple[Any, Any]:
    """The trainer class and its config: a hierarchy's ``trainer:`` parameters with command-line overrides.

    A dotted key sets one entry of a block and keeps the rest: ``imitation.cache=DIR``; so does a block given
    as a mapping (``imitation: {cache: DIR}`` in a sweep file): its entries replace the hierarchy's, the others
    stay.
    """
    cls = plugins.trainers.get(kind)
    merged = copy.deepcopy(dict(params))
    for key, value in overrides.items():
        *blocks, last = key.split(".")
        node = merged
        for block in blocks:
            node = node.setdefault(block, {})
            if not isinstance(node, dict):
                raise ConfigError(f"'{block}' is not a block of settings, so '{key}' cannot set inside it",
                                  source="--set")
        node[last] = _merged(node.get(last), value)
    return cls, validate(cls.Config, Document(merged, "command line (--set/--iterations)", None))


def _merged(old: Any, new: Any) -> Any:
    """``new`` over ``old``: mappings entry by entry (recursively), anything else replaced."""
    if isinstance(old, dict) and isinstance(new, dict):
        return {**old, **{k: _merged(old.get(k), v) for k, v in new.items()}}
    return copy.deepcopy(new)


@dataclass
class Setup:
    """What a run trains: the hierarchy, the scenario, the seed, the trainer's class and config, and the run its
    weights start from (``init``: a fine-tune; recorded on a resume, not loaded again)."""

    hierarchy: HierarchyConfig
    scenario: Scenario
    seed: int
    trainer_cls: Any
    config: Any
    init: str | None = None

    def meta(self) -> RunMeta:
        """The run's description, as its ``model.yaml`` has it."""
        h = self.hierarchy
        return RunMeta(h.name, self.scenario.name, self.seed, h.model_dump(mode="json"),
                       {"type": h.trainer.type, **self.config.model_dump(mode="json")},
                       self.scenario.config.model_dump(mode="json"), ck.versions(), self.init)


def _default_out(hierarchy: HierarchyConfig, scenario: Scenario, seed: int) -> Path:
    return Path("runs") / f"{hierarchy.name.lower()}-{scenario.name}-s{seed}"


def train(hierarchy: str | Path | HierarchyConfig | None = None, scenario: ScenarioLike = "setting_a", *,
          iterations: int | None = None, seed: int = 0, out: str | Path | None = None,
          tracking_uri: str | None = None, tracking: bool = True, device: str = "cpu",
          overrides: Mapping[str, Any] | None = None, resume: str | Path | None = None,
          init: str | Path | None = None, progress: bool = True) -> TrainResult:
    """Train a hierarchy on a scenario; see ``aehrl train --help``. Returns where the model is.

    ``init``: a new run whose policy starts from the best weights of the run in that folder (a fine-tune);
    the optimiser, the streams and the schedules start afresh."""
    plugins = default_plugins()
    overrides = dict(overrides or {})
    if iterations is not None:
        overrides["iterations"] = iterations
    if resume is not None and init is not None:
        raise AehrlError("resume continues a run, init starts one: not both")
    if resume is not None:
        out = Path(resume)
        setup = _resumed(out, overrides, plugins)
    else:
        setup = _fresh(hierarchy, scenario, seed, overrides, plugins, init)
        out = Path(out) if out is not None else _default_out(setup.hierarchy, setup.scenario, seed)
        if (out / ck.STATE).exists() or (out / ck.META).exists():
            raise AehrlError(f"{out}: holds a run already; continue it with --resume {out} or choose another --out")
    _check_runnable(setup.hierarchy, setup.scenario, device)
    config = setup.config
    torch.set_num_threads(config.threads)
    policy = build_policy(setup.hierarchy, setup.scenario, plugins, seed=setup.seed).to(device)
    if init is not None and resume is None:
        ck.load_meta(Path(init))  # a run's folder, or a one-line error
        ck.load_weights(policy, Path(init), setup.hierarchy.name, map_location=device)
    with Scorer(setup.scenario, config.workers) as scorer:
        trainer = setup.trainer_cls(policy, setup.scenario, config, seed=setup.seed, scorer=scorer, device=device)
        state = RunState()
        if resume is not None:
            saved = ck.load_state(out / ck.STATE, map_location=device)
            trainer.load_state_dict(saved.trainer)
            state = saved.run
            if state.finished and trainer.iterations_done >= config.iterations:
                return _result(out, trainer, state)  # nothing left to do: MLflow is not touched
        meta = setup.meta()
        start = (lambda: _start_tracking(tracking_uri, state, meta, out)) if tracking else (lambda: None)
        return _loop(trainer, config, out, meta, state, start, progress)


def _resumed(out: Path, overrides: dict[str, Any], plugins) -> Setup:
    """What the run saved in ``out`` trains, and the run its weights started from (``init``; recorded, not loaded
    again: the checkpoint has the weights)."""
    meta = ck.load_meta(out)
    hierarchy_cfg = load_hierarchy(meta["hierarchy"], plugins=plugins)
    scenario = rebuild_scenario(meta["scenario"], plugins)
    saved = {k: v for k, v in meta["trainer"].items() if k != "type"}
    trainer_cls, config = resolve_trainer(meta["trainer"]["type"], saved, overrides, plugins)
    if not (out / ck.STATE).is_file():
        raise AehrlError(f"{out}: no {ck.STATE} to resume from (the run was stopped before its first checkpoint)")
    return Setup(hierarchy_cfg, scenario, int(meta["seed"]), trainer_cls, config, meta.get("init"))


def _fresh(hierarchy: str | Path | HierarchyConfig | None, scenario: ScenarioLike, seed: int,
           overrides: dict[str, Any], plugins, init: str | Path | None) -> Setup:
    """What a new run trains."""
    if hierarchy is None:
        raise AehrlError("a hierarchy is needed (a file or a name like aehrl4)")
    hierarchy_cfg = hierarchy if isinstance(hierarchy, HierarchyConfig) else load_hierarchy(hierarchy_path(hierarchy),
                                                                                             plugins=plugins)
    scenario = load_scenario(scenario)
    trainer_cls, config = resolve_trainer(hierarchy_cfg.trainer.type, hierarchy_cfg.trainer.params, overrides,
                                          plugins)
    return Setup(hierarchy_cfg, scenario, seed, trainer_cls, config, str(init) if init is not None else None)


def _check_runnable(hierarchy_cfg: HierarchyConfig, scenario: Scenario, device: str) -> None:
    if hierarchy_cfg.scenario != scenario.config.type:
        raise AehrlError(f"hierarchy {hierarchy_cfg.name} is for scenario type '{hierarchy_cfg.scenario}', "
                         f"not '{scenario.config.type}'")
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise AehrlError(f"--device {device}: CUDA is not available on this machine")


def _start_tracking(tracking_uri: str | None, state: RunState, meta: RunMeta, out: Path) -> Tracker:
    """The run's MLflow run: the saved one resumed, or a new one tagged and given every parameter.
    Records the run in ``state`` and ``meta``."""
    tracker = Tracker(tracking_uri)
    if state.run_id:
        tracker.resume(state.run_id)
    else:
        model, setting, seed = meta.model, meta.setting, meta.seed
        state.run_id = tracker.start(f"{model}-{setting}-s{seed}", {
            TAG_KIND: "train", TAG_MODEL: model, TAG_SETTING: setting, TAG_SEED: str(seed),
            TAG_OUT: str(out.resolve())})
        tracker.log_params(flatten({"seed": seed, "hierarchy": meta.hierarchy, "trainer": meta.trainer,
                                    "scenario": meta.scenario, "versions": meta.versions}))
    meta.tracking = {"uri": tracker.uri, "run_id": state.run_id, "experiment_id": tracker.experiment_id}
    return tracker


def _loop(trainer: PPOTrainer, config: PPOConfig, out: Path, meta: RunMeta, state: RunState,
          start_tracking: Callable[[], Tracker | None], progress: bool) -> TrainResult:
    pending: list[tuple[int, dict[str, float]]] = []
    snapshot = None  # (trainer state, run state, pending) after the last finished iteration
    tracker: Tracker | None = None
    logged: set[int] = set()
    status = "FAILED"
    bar = tqdm(total=config.iterations, initial=trainer.iterations_done, disable=not progress, unit="it",
               desc=f"{meta.model} {meta.setting}", dynamic_ncols=True)
    with interrupt_on_sigterm():  # SIGTERM saves the last finished iteration too, as Ctrl-C does
        try:
            with deferred_interrupts():  # an MLflow run started is one this folder resumes
                tracker = start_tracking()
                if state.best is None:  # a run's first moments: the random baseline and the untrained policy
                    ck.save_meta(meta.document(0, None, _now()), out / ck.META)
                if not (out / ck.STATE).is_file():
                    _write_checkpoint(out, None, logged, trainer.state_dict(), state, pending)
            # steps MLflow has already: a stop between logging and checkpointing makes a resume redo them
            logged = tracker.logged_steps("train/score_mean") if tracker is not None else set()
            while trainer.iterations_done < config.iterations:
                raise_dropped_interrupt()
                it = trainer.iterations_done
                last = _iterate(trainer, config, out, meta, state)
                state.history.append({"iteration": it, **last})
                pending.append((it, last))
                if "val/score_mean" in last:
                    _write_checkpoint(out, tracker, logged, trainer.state_dict(), state, pending)
                    snapshot = None
                else:
                    snapshot = (_copied(trainer.state_dict()), replace(state, history=list(state.history)),
                                list(pending))
                bar.update(1)
                bar.set_postfix(score=f"{last['train/score_mean']:.1f}",
                                val=f"{state.best['val/score_mean']:.1f}" if state.best else "-")
            _finish(out, meta, state, tracker)
            status = "FINISHED"
        except KeyboardInterrupt:
            status = "KILLED"
            if snapshot is not None:  # keep every finished iteration
                with deferred_interrupts():  # a second Ctrl-C does not cut the save the first one began
                    _write_checkpoint(out, tracker, logged, *snapshot)
            raise Interrupted(f"aehrl train --resume {out}") from None
        finally:
            bar.close()
            with deferred_interrupts():  # ended in MLflow and marked finished here, or neither
                if tracker is not None:
                    tracker.end(status)
                if status == "FINISHED":
                    state.finished = True
                    _write_checkpoint(out, None, logged, trainer.state_dict(), state, pending)
    return _result(out, trainer, state)


def _copied(state: Any) -> Any:
    """A trainer state that the next iteration leaves as it is: every tensor cloned, every container copied
    (``copy.deepcopy`` of the same took a fifth of a WP1 iteration)."""
    if isinstance(state, torch.Tensor):
        return state.clone()
    if isinstance(state, dict):
        out = type(state)((k, _copied(v)) for k, v in state.items())
        if hasattr(state, "_metadata"):  # a module's state dict: the versions its load reads
            out._metadata = copy.deepcopy(state._metadata)
        return out
    if isinstance(state, (list, tuple)):
        return type(state)(_copied(v) for v in state)
    return copy.copy(state)


def _result(out: Path, trainer: PPOTrainer, state: RunState) -> TrainResult:
    last = state.history[-1] if state.history else {}
    return TrainResult(out, trainer.iterations_done, state.best or {},
                       {k: v for k, v in last.items() if k != "iteration"}, state.run_id)


def _write_checkpoint(out: Path, tracker: Tracker | None, logged: set[int], trainer_state: dict, run_state: RunState,
                      rows: list[tuple[int, dict[str, float]]]) -> None:
    """The pending metrics to MLflow (those not ``logged`` already), then the state and ``metrics.jsonl``."""
    if tracker is not None and rows:  # metrics first: a checkpoint never runs ahead of MLflow
        tracker.log_metrics([row for row in rows if row[0] not in logged])
    out.mkdir(parents=True, exist_ok=True)
    ck.save_state(ck.Saved(trainer_state, run_state), out / ck.STATE)
    with open(out / ck.HISTORY, "w", encoding="utf-8") as fh:
        for row in run_state.history:
            fh.write(json.dumps(row) + "\n")
    rows.clear()


def _iterate(trainer: PPOTrainer, config: PPOConfig, out: Path, meta: RunMeta, state: RunState) -> dict[str, float]:
    """One training iteration's metrics; on the validation schedule validated too, a new best saved."""
    last = trainer.iteration()
    done = trainer.iterations_done
    if done % config.validate_every == 0 or done == config.iterations:
        last.update(trainer.validate())
        if state.best is None or last["val/score_mean"] > state.best["val/score_mean"]:
            _save_best(trainer, out, meta, state, last)
    return last


def _save_best(trainer: PPOTrainer, out: Path, meta: RunMeta, state: RunState, last: dict[str, float]) -> None:
    done = trainer.iterations_done
    state.best = {"iteration": done, **{k: v for k, v in last.items() if k.startswith("val/")}}
    ck.save_tensors(trainer.policy.state_dict(), out / ck.WEIGHTS)
    ck.save_meta(meta.document(done, state.best, _now()), out / ck.META)


def _finish(out: Path, meta: RunMeta, state: RunState, tracker) -> None:
    curve = training_curve(state.history, out / "curve.png", title=f"{meta.model} on {meta.setting}")
    if tracker is not None:
        from aehrl_core.train import pyfunc  # mlflow, imported only when tracking

        if (out / ck.WEIGHTS).exists():
            pyfunc.log_model(tracker, out)  # model/: an MLflow pyfunc model
        if (out / ck.HISTORY).exists():
            tracker.log_artifact(out / ck.HISTORY)
        tracker.log_artifact(curve)
        try:
            hierarchy_file = hierarchy_path(meta.model)
            if hierarchy_file.exists():
                tracker.log_artifact(hierarchy_file, "config")
        except OSError:
            pass
        best = state.best
        if best and best["iteration"] not in tracker.logged_steps("best/score_mean"):  # a resumed finish: once
            tracker.log_metrics([(best["iteration"], {f"best/{k.split('/', 1)[1]}": v
                                                      for k, v in best.items() if "/" in k})])


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")



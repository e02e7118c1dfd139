"""Option hierarchies as data (docs/model.md §6): which fields each option fills, which encoder it
uses, and which predecessors' action embeddings enter its attention Value.

Structure is validated by pydantic; the cross-checks (scenario fields covered exactly once,
predecessors strictly above, encoders and policies known, only HCA consumes predecessors) run in
``model_validator(mode="after")`` with the plugins passed as validation context, so every error
points at ``file:line:col options[2].fields`` with the nearest valid name suggested.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationInfo, model_validator

from aehrl_core.config.bundled import search_folders
from aehrl_core.config.loader import Document, document_from, read_document, validate
from aehrl_core.config.parts import PartSpec, resolve
from aehrl_core.domain.base import StrictModel
from aehrl_core.errors import LocatedValueError
from aehrl_core.models.policies.protocol import Capabilities
from aehrl_core.plugins import Plugins, default_plugins, nearest

Name = str


class EmbeddingConfig(StrictModel):
    """The per-option recurrent embedding: per-attribute Linear + LeakyReLU, then an LSTM of ``d`` units."""

    #: ``recurrent`` (the paper's: Linear + LeakyReLU, then an LSTM over the entities in context order) or
    #: ``linear`` (Linear + LeakyReLU + Linear per entity, no order: what a whole-plan model reads, docs/model.md §6.7)
    type: Literal["recurrent", "linear"] = "recurrent"
    d: int = Field(32, ge=2, le=1024,
                   description="feature width of every token (the paper's Fig. 5 uses 10)")


class OptionConfig(StrictModel):
    """One option: the decision fields it fills, its encoder, its predecessors and its policy."""

    name: Name = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$",
                       description="unique within the hierarchy; predecessors name options by it")
    fields: list[str] = Field(min_length=1,
                              description="decision fields this option fills, decoded in this order per POI")
    encoder: PartSpec = Field(description="{type: hca | cross_attention | none, ...params}; hca needs "
                                          "predecessors, the others take none")
    predecessors: list[Name] = Field(default_factory=list,
                                     description="earlier options whose decisions form the HCA's action "
                                                 "embedding A_pre")
    policy: PartSpec = Field(PartSpec(type="gru"),
                             description="the intra-option policy: {type: gru, logit_clip, load_features}")


class HierarchyConfig(StrictModel):
    """One model of the zoo: AeHRL4, HRL3, AtRL, ... (``hierarchies/*.yaml``)."""

    name: str = Field(min_length=1, description="the model's name in logs and reports (AeHRL4, ...)")
    description: str = ""
    scenario: str = Field("surveillance",
                          description="scenario type whose decision fields the options cover, each exactly once")
    embedding: EmbeddingConfig = EmbeddingConfig()
    options: list[OptionConfig] = Field(min_length=1, description="executed in this order")
    trainer: PartSpec = Field(PartSpec(type="ppo"),
                              description="{type: ppo, ...params}; see docs/hierarchies.md for the parameters")
    paper: bool = Field(False, description="the paper's network exactly: no pre-LN tokens, no A_pre in the Keys, "
                                           "no plan-state, no scaled sum in entity rows, no time-aware loads, "
                                           "context order (docs/model.md §8)")
    reference: str | None = Field(None, description="a registered baseline whose plan (computed once per context) "
                                                    "acts as an option above the first: its decisions and exact "
                                                    "outcome enter every option's A_pre, and the decoders mark its "
                                                    "choice (docs/model.md §6.7); none: no reference")
    passes: int = Field(1, ge=1, le=64, description="with a reference: decodings per plan, each against the best "
                                                    "plan so far as its reference")
    plan_state: bool = Field(True, description="false: options with predecessors get no plan-state (docs/model.md §6.6): none in "
                                               "A_pre, and their loads and order use the context-only estimates a "
                                               "blind option gets (an ablation)")

    @model_validator(mode="after")
    def _cross_checks(self, info: ValidationInfo) -> HierarchyConfig:
        names: dict[str, int] = {}
        for n, option in enumerate(self.options):
            if option.name in names:
                raise LocatedValueError(("options", n, "name"),
                                        f"option name '{option.name}' is used twice (first at options[{names[option.name]}])")
            for m, pred in enumerate(option.predecessors):
                if pred == option.name:
                    raise LocatedValueError(("options", n, "predecessors", m), "an option cannot be its own predecessor")
                if pred not in names:
                    later = [o.name for o in self.options[n + 1:]]
                    why = "comes later; predecessors must come earlier" if pred in later else \
                        f"is not an option above this one{nearest(pred, list(names))}"
                    raise LocatedValueError(("options", n, "predecessors", m), f"'{pred}' {why}")
            if len(set(option.predecessors)) != len(option.predecessors):
                raise LocatedValueError(("options", n, "predecessors"), "lists an option twice")
            names[option.name] = n
        if self.passes > 1 and self.reference is None:
            raise LocatedValueError(("passes",), "passes need a reference: each pass decodes against the best "
                                                 "plan so far (add e.g. `reference: greedy`)")
        plugins: Plugins | None = (info.context or {}).get("plugins")
        if plugins is None:
            return self
        if self.reference is not None and (problem := plugins.baselines.problem(self.reference)):
            raise LocatedValueError(("reference",), problem)
        if problem := plugins.scenarios.problem(self.scenario):
            raise LocatedValueError(("scenario",), problem)
        fields = [f.name for f in plugins.scenarios.get(self.scenario).decision_fields]
        where: dict[str, tuple[int, int]] = {}
        for n, option in enumerate(self.options):
            for m, field in enumerate(option.fields):
                if field not in fields:
                    raise LocatedValueError(("options", n, "fields", m),
                                            f"unknown decision field '{field}'{nearest(field, fields)} "
                                            f"(fields of {self.scenario}: {', '.join(fields)})")
                if field in where:
                    a, b = where[field]
                    raise LocatedValueError(("options", n, "fields", m),
                                            f"field '{field}' is already filled by options[{a}] ({self.options[a].name})")
                where[field] = (n, m)
            encoder, params = resolve(option.encoder, plugins.encoders, ("options", n, "encoder"))
            heads = getattr(params, "heads", None)
            if heads and getattr(params, "head_dim", None) is None and self.embedding.d % heads:
                raise LocatedValueError(("options", n, "encoder", "heads"),
                                        f"{heads} heads do not divide the embedding width d={self.embedding.d}: "
                                        f"use a divisor of {self.embedding.d} or set head_dim")
            policy_cls, _ = resolve(option.policy, plugins.policies, ("options", n, "policy"))
            reads_reference = Capabilities.of(policy_cls).reads_reference
            uses = getattr(encoder, "uses_predecessors", False)
            if self.reference is None and reads_reference:
                raise LocatedValueError(("options", n, "policy", "type"),
                                        f"policy '{option.policy.type}' decodes against a reference plan and this "
                                        "hierarchy has none (add e.g. `reference: greedy`)")
            if self.reference is not None:
                if not uses:
                    raise LocatedValueError(("options", n, "encoder", "type"),
                                            f"'{option.encoder.type}' cannot read the reference plan: with a "
                                            "reference every option's encoder takes A_pre (hca)")
                if not reads_reference:
                    readers = [name for name in plugins.policies.names()
                               if Capabilities.of(plugins.policies.get(name)).reads_reference]
                    raise LocatedValueError(("options", n, "policy", "type"),
                                            f"policy '{option.policy.type}' does not mark the reference's choice; "
                                            f"with a reference use {' or '.join(readers) or 'a policy that does'}")
            elif uses and not option.predecessors:
                raise LocatedValueError(("options", n, "encoder", "type"),
                                        f"'{option.encoder.type}' needs predecessors (their action embedding is its "
                                        "Value); the first option uses cross_attention")
            if option.predecessors and not uses:
                raise LocatedValueError(("options", n, "predecessors"),
                                        f"encoder '{option.encoder.type}' ignores predecessors: upper decisions reach "
                                        "an option only through the HCA's action embedding")
        missing = [f for f in fields if f not in where]
        if missing:
            raise LocatedValueError(("options",), f"decision field(s) not filled by any option: {', '.join(missing)}")
        resolve(self.trainer, plugins.trainers, ("trainer",))
        return self

    def option_fields(self) -> list[list[str]]:
        return [list(o.fields) for o in self.options]


def load_hierarchy(source: Document | str | Path | dict[str, Any], *, plugins: Plugins | None = None) -> HierarchyConfig:
    """A validated hierarchy from a file, a Document or plain data."""
    if isinstance(source, dict):
        doc = document_from(source, "<hierarchy>")
    elif isinstance(source, Document):
        doc = source
    else:
        doc = read_document(hierarchy_path(source))
    return validate(HierarchyConfig, doc, context={"plugins": plugins or default_plugins()})


def hierarchy_path(name: str | Path) -> Path:
    """A hierarchy file from a path or a model name (``aehrl4``) under ``./hierarchies`` or the project's."""
    path = Path(name)
    if path.suffix in (".yaml", ".yml", ".json") or path.exists():
        return path
    for folder in search_folders("hierarchies"):
        candidate = folder / f"{str(name).lower()}.yaml"
        if candidate.exists():
            return candidate
    return path  # read_document reports "no such file"

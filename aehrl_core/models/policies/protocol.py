"""The intra-option policy contract: how the policy over options calls a policy, and what a policy may declare.

A policy is a torch module class registered with ``aehrl_register_policies`` (``registry.add("nar", NARPolicy)``).
:class:`~aehrl_core.models.hierarchy.HierarchicalPolicy` builds it as ``cls(d, fields, config)`` and calls it as
:class:`IntraOptionPolicy` says. What a policy offers beyond that it declares as class attributes named after the
fields of :class:`Capabilities` (``reads_reference = True``); an attribute it does not set keeps its default, so a
policy written before a capability existed goes on working. The engine reads them only through
:meth:`Capabilities.of`; docs/hooks.md ("Intra-option policies") lists them.

A new capability is one more field of :class:`Capabilities`, off by default, whose comment says what a policy that
declares it promises: a keyword argument of ``forward``, or a method of its own, declared by a Protocol of its own
beside :class:`IntraOptionPolicy`. ``proposes``, for example, promises :class:`ProposingPolicy`'s ``proposal``, which
scores, per POI and field, each candidate relative to the reference's choice (``(B, j, n)`` per field), for a search
that the policy guides; the hierarchy refuses a policy that declares it without the method when it is built.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

from pydantic import BaseModel

from aehrl_core.domain.fields import DecisionField

if TYPE_CHECKING:  # torch-free at run time: config/hierarchy.py reads Capabilities while validating a file
    import torch

    from aehrl_core.models.plan_state import PlanState  # types only: it imports torch


@dataclass
class DecodeOut:
    """Shapes: actions[field] (B, j) long; logp, entropy (B, j, n_fields) in the option's field order."""

    actions: dict[str, torch.Tensor]
    logp: torch.Tensor
    entropy: torch.Tensor


@dataclass(frozen=True)
class Capabilities:
    """What a policy declares beyond :class:`IntraOptionPolicy`, each as a class attribute of the same name."""

    #: ``forward`` takes ``reference=``: the reference plan's decisions ``{field: (B, j) long}``, which it marks;
    #: every option of a hierarchy with ``reference:`` needs such a policy
    reads_reference: bool = False
    #: ``forward`` reads ``plan=``; for a policy that does not, an option that sees no earlier decision computes
    #: no plan-state and passes None
    reads_plan: bool = True
    #: ``forward`` takes ``repeat=``: ``c``, ``c_w``, ``task_xy`` and ``reference`` are per context and each context
    #: is decoded ``repeat`` times in a row (``b0 b0 b1 b1 ...``) from one distribution; ``actions``, ``greedy`` (a
    #: mask) and the outputs are per plan. Given only to an option that sees no earlier decision
    shares_repeats: bool = False
    #: ``greedy`` may be a (B,) bool tensor: those rows decode greedily, the others sample what a batch of them
    #: alone would draw (``assign`` decodes its greedy and sampled plans in one pass)
    mixed_greedy: bool = False
    #: the policy is a :class:`ProposingPolicy`: ``proposal(c, c_w, reference) -> {field: (B, j, n)}``, per POI how
    #: much it prefers each candidate over the reference's choice there (its logit margins; the reference's own
    #: choice 0), what a search that the policy guides walks (aehrl_core/planning/search.py). Needs ``reads_reference``
    proposes: bool = False

    @classmethod
    def of(cls, policy: object) -> Capabilities:
        """What ``policy`` (a class or an instance) declares."""
        return cls(**{f.name: bool(getattr(policy, f.name))
                      for f in dataclasses.fields(cls) if hasattr(policy, f.name)})


class IntraOptionPolicy(Protocol):
    """Shapes: c[a] (B, n_a, d), c_w (B, d), task_xy (B, j, 2), actions[field] (B, j) -> DecodeOut.

    Built as ``cls(d, fields, config)`` (``config`` an instance of ``Config``, or None for its defaults). Called
    without ``actions`` it decodes, greedily or sampling from ``generator``; with them it scores those decisions
    (PPO's update), from the same distribution. ``plan`` is the plan-state the option sees, or None. The keyword
    arguments of :class:`Capabilities` (``reference=``, ``repeat=``) are passed only to a policy that declares them.
    """

    Config: ClassVar[type[BaseModel]]
    fields: list[DecisionField]

    def __call__(self, c: dict[str, torch.Tensor], c_w: torch.Tensor, task_xy: torch.Tensor,
                 actions: dict[str, torch.Tensor] | None = None, *, plan: PlanState | None = None,
                 greedy: bool | torch.Tensor = False, generator: torch.Generator | None = None,
                 **declared: Any) -> DecodeOut: ...


@runtime_checkable
class ProposingPolicy(Protocol):
    """What a policy that declares ``proposes`` has besides :class:`IntraOptionPolicy`.

    Shapes: c[a] (B, n_a, d), c_w (B, d), reference[field] (B, j) -> {field: (B, j, n)}.
    """

    def proposal(self, c: dict[str, torch.Tensor], c_w: torch.Tensor, reference: dict[str, torch.Tensor]
                 ) -> dict[str, torch.Tensor]:
        """Per POI and field of the policy, how much it prefers each candidate over ``reference``'s choice there (0 on
        that choice)."""
        ...

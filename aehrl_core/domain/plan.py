"""A plan: the joint initial task assignment Omega (docs/model.md §3), and its check against a context.

A plan that names an unknown task, robot or human, misses a task, repeats one, or has a route
that disagrees with its assignments is rejected with an error naming the entry; nothing is
simulated. ``check_plan`` returns the plan as index arrays, the form simulators consume.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from aehrl_core.config.loader import Document
from aehrl_core.domain.base import Id, StrictModel
from aehrl_core.domain.context import Context
from aehrl_core.domain.fields import DecisionField
from aehrl_core.errors import PlanError


class Assignment(StrictModel):
    task: Id
    robot: Id
    nav: Id  #: "auto" or the human co-controlling the leg to this task
    capture: Id  #: "auto" or the human co-controlling the capture
    detect: Id  #: "onboard" or the human classifying the image


class Plan(StrictModel):
    assignments: list[Assignment]
    routes: dict[Id, list[Id]] | None = None  #: per robot, the order it visits its tasks

    def to_data(self) -> dict:
        """Plain data in the plan format of docs/model.md §3 (``routes`` omitted when absent)."""
        return self.model_dump(mode="json", exclude_none=True)


@dataclass(frozen=True)
class IndexedPlan:
    """A checked plan as arrays in context order.

    ``choice[field]`` is ``(j,)`` int: ``0`` is the field's token (auto/onboard) when it has one,
    otherwise entity indices (robots for ``robot``); with a token, entity ``e`` is ``e + 1``.
    ``routes[r]`` lists task indices in visiting order, or is ``None`` for the default route.
    """

    choice: dict[str, np.ndarray]
    routes: tuple[tuple[int, ...] | None, ...]


def check_plan(plan: Plan, context: Context, fields: Sequence[DecisionField],
               doc: Document | None = None) -> IndexedPlan:
    """Validate ``plan`` against ``context``; raises :class:`PlanError` naming the entry."""
    doc = doc or Document(None, "<plan>", None)
    tasks = {t.id: i for i, t in enumerate(context.tasks)}
    lookup = {"robots": {r.id: i for i, r in enumerate(context.robots)},
              "humans": {h.id: i for i, h in enumerate(context.humans)}}
    j = len(context.tasks)
    choice = {f.name: np.full(j, -1, dtype=np.int64) for f in fields}
    where: dict[int, int] = {}
    for n, entry in enumerate(plan.assignments):
        t = tasks.get(entry.task)
        if t is None:
            raise doc.error(("assignments", n, "task"), f"unknown task '{entry.task}'", PlanError)
        if t in where:
            raise doc.error(("assignments", n, "task"),
                            f"task '{entry.task}' is assigned twice (first at assignments[{where[t]}])", PlanError)
        where[t] = n
        for f in fields:
            value = getattr(entry, f.name)
            if f.token and value == f.token:
                choice[f.name][t] = 0
            elif value in lookup[f.candidates]:
                choice[f.name][t] = lookup[f.candidates][value] + f.offset
            else:
                allowed = f"'{f.token}' or " if f.token else ""
                raise doc.error(("assignments", n, f.name),
                                f"unknown {f.candidates[:-1]} '{value}' (expected {allowed}one of the context's {f.candidates})",
                                PlanError)
    missing = [context.tasks[t].id for t in range(j) if t not in where]
    if missing:
        shown = ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise doc.error(("assignments",), f"{len(missing)} task(s) have no entry: {shown}", PlanError)
    routes: list[tuple[int, ...] | None] = [None] * len(context.robots)
    robot_of = choice["robot"]
    for rid, order in (plan.routes or {}).items():
        r = lookup["robots"].get(rid)
        if r is None:
            raise doc.error(("routes", rid), f"unknown robot '{rid}'", PlanError)
        idx: list[int] = []
        for m, tid in enumerate(order):
            t = tasks.get(tid)
            if t is None:
                raise doc.error(("routes", rid, m), f"unknown task '{tid}'", PlanError)
            if robot_of[t] != r:
                raise doc.error(("routes", rid, m), f"task '{tid}' is not assigned to robot '{rid}'", PlanError)
            if t in idx:
                raise doc.error(("routes", rid, m), f"task '{tid}' is listed twice", PlanError)
            idx.append(t)
        assigned = int((robot_of == r).sum())
        if len(idx) != assigned:
            absent = [context.tasks[t].id for t in np.flatnonzero(robot_of == r) if t not in idx]
            raise doc.error(("routes", rid), f"route misses task(s) assigned to '{rid}': {', '.join(absent)}", PlanError)
        routes[r] = tuple(idx)
    return IndexedPlan(choice=choice, routes=tuple(routes))


def plan_from_indices(context: Context, fields: Sequence[DecisionField], choice: dict[str, Sequence[int]],
                      routes: Sequence[Sequence[int] | None] | None = None) -> Plan:
    """The inverse of :func:`check_plan`: index arrays (same convention) to a :class:`Plan`."""
    ids = {"robots": [r.id for r in context.robots], "humans": [h.id for h in context.humans]}
    names = {f.name: f.choices(ids[f.candidates]) for f in fields}
    assignments = [
        Assignment(task=task.id, **{f.name: names[f.name][int(choice[f.name][t])] for f in fields})
        for t, task in enumerate(context.tasks)
    ]
    route_map = None
    if routes is not None and any(r is not None for r in routes):
        route_map = {context.robots[r].id: [context.tasks[t].id for t in order]
                     for r, order in enumerate(routes) if order is not None}
    return Plan(assignments=assignments, routes=route_map)

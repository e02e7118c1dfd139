"""The surveillance plugin: registers its parts through the aehrl hooks, and nothing else."""

from __future__ import annotations

from importlib.resources import files

from aehrl_core import hookimpl
from aehrl_surveillance.greedy import greedy
from aehrl_surveillance.human import PaperHumanModel
from aehrl_surveillance.local_search import local_search
from aehrl_surveillance.robots import UAV, UGV
from aehrl_surveillance.routes import nearest_neighbour
from aehrl_surveillance.scenario import SurveillanceScenario


@hookimpl
def aehrl_register_scenarios(registry) -> None:
    registry.add("surveillance", SurveillanceScenario)


@hookimpl
def aehrl_register_robot_types(registry) -> None:
    registry.add("uav", UAV)
    registry.add("ugv", UGV)


@hookimpl
def aehrl_register_human_models(registry) -> None:
    registry.add("paper", PaperHumanModel)


@hookimpl
def aehrl_register_route_planners(registry) -> None:
    registry.add("nearest_neighbour", nearest_neighbour)


@hookimpl
def aehrl_register_envs(registry) -> None:
    registry.add("aehrl/Surveillance-v0", "aehrl_surveillance.env:SurveillanceEnv")
    registry.add("aehrl/SurveillanceHierarchical-v0", "aehrl_surveillance.env:HierarchicalSurveillanceEnv")


@hookimpl
def aehrl_register_baselines(registry) -> None:
    registry.add("greedy", greedy)
    registry.add("local_search", local_search)


@hookimpl
def aehrl_register_planners(registry) -> None:
    # package data: model.pt, model.yaml, provenance.yaml (docs/training.md, "The shipped planner")
    registry.add("wp1", files("aehrl_surveillance") / "planners" / "wp1")

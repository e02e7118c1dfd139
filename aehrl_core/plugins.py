"""Building the plugin manager and the typed facade over its registries.

There is no plugin manager at module level: :func:`build_plugin_manager` makes one in a fixed
order (specs, block list, entry points, built-ins, ``check_pending``) and :class:`Plugins`
wraps it. Callers use the facade (``plugins.scenarios.get("surveillance")``), never ``pm.hook``.
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata
import os
from dataclasses import dataclass
from typing import Any

import gymnasium
import pluggy

from aehrl_core import hookspecs
from aehrl_core.errors import RegistryError
from aehrl_core.registry import Registry, nearest  # noqa: F401 -- nearest re-exported: callers import it from here
from aehrl_core.version import __version__

PROJECT = "aehrl"
DISABLE_ENV = "AEHRL_DISABLED_PLUGINS"

#: Built-in plugin modules, registered after the installed plugins (so they prove the contract).
BUILTIN_MODULES = (
    "aehrl_core.builtin.baselines",
    "aehrl_core.builtin.models",
    "aehrl_core.builtin.trainers",
)

#: registry kind -> hook that fills it
KINDS = {
    "scenarios": "aehrl_register_scenarios",
    "robot_types": "aehrl_register_robot_types",
    "human_models": "aehrl_register_human_models",
    "route_planners": "aehrl_register_route_planners",
    "encoders": "aehrl_register_encoders",
    "policies": "aehrl_register_policies",
    "trainers": "aehrl_register_trainers",
    "baselines": "aehrl_register_baselines",
    "envs": "aehrl_register_envs",
    "planners": "aehrl_register_planners",
}


@dataclass
class _Bound:
    """The registry as one plugin sees it: ``add`` records that plugin as the owner."""

    registry: Registry[Any]
    plugin: str

    def add(self, name: str, item: Any) -> None:
        self.registry.add(name, item, plugin=self.plugin)


def _load_entry_points(pm: pluggy.PluginManager) -> None:
    """pluggy's ``load_setuptools_entrypoints``, one entry point at a time so an import failure names its plugin."""
    for dist in importlib.metadata.distributions():
        for ep in dist.entry_points:
            if ep.group != PROJECT or pm.has_plugin(ep.name) or pm.is_blocked(ep.name):
                continue
            try:
                pm.load_setuptools_entrypoints(PROJECT, name=ep.name)
            except Exception as exc:
                cause = " ".join(f"{type(exc).__name__}: {exc}".split())
                raise RegistryError(
                    f"plugin '{ep.name}' ({dist.metadata['Name']} {dist.version}, entry point '{ep.value}') failed "
                    f"to import: {cause}; fix or uninstall it, or skip it with {DISABLE_ENV}={ep.name}") from exc


def build_plugin_manager(*, load_entry_points: bool = True, extra: tuple[object, ...] = ()) -> pluggy.PluginManager:
    """A new plugin manager: specs, block list, ``aehrl`` entry points, built-ins, check."""
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(hookspecs)
    for name in filter(None, (n.strip() for n in os.environ.get(DISABLE_ENV, "").split(","))):
        pm.set_blocked(name)
    if load_entry_points:
        _load_entry_points(pm)

    for module_name in BUILTIN_MODULES:
        if not pm.is_blocked(module_name):
            pm.register(importlib.import_module(module_name), name=module_name)
    for plugin in extra:
        pm.register(plugin)
    pm.check_pending()
    return pm


class Plugins:
    """Typed facade over a plugin manager: one lazily filled :class:`Registry` per kind."""

    def __init__(self, pm: pluggy.PluginManager) -> None:
        self.pm = pm
        self._registries: dict[str, Registry[Any]] = {}

    def registry(self, kind: str) -> Registry[Any]:
        """The filled registry of ``kind`` (one of :data:`KINDS`)."""
        if kind not in self._registries:
            registry: Registry[Any] = Registry(kind)
            caller = getattr(self.pm.hook, KINDS[kind])
            for impl in caller.get_hookimpls():  # registration order
                impl.function(registry=_Bound(registry, impl.plugin_name))
            self._registries[kind] = registry
        return self._registries[kind]

    scenarios = property(lambda self: self.registry("scenarios"))
    robot_types = property(lambda self: self.registry("robot_types"))
    human_models = property(lambda self: self.registry("human_models"))
    route_planners = property(lambda self: self.registry("route_planners"))
    encoders = property(lambda self: self.registry("encoders"))
    policies = property(lambda self: self.registry("policies"))
    trainers = property(lambda self: self.registry("trainers"))
    baselines = property(lambda self: self.registry("baselines"))
    envs = property(lambda self: self.registry("envs"))
    planners = property(lambda self: self.registry("planners"))

    def register_envs(self) -> list[str]:
        """Register every plugin's gymnasium environments; returns their ids."""
        ids = []
        for env_id, entry_point in self.envs.items():
            if env_id not in gymnasium.registry:
                gymnasium.register(env_id, entry_point=entry_point)
            ids.append(env_id)
        return ids

    def distributions(self) -> list[tuple[str, str, str]]:
        """``(plugin name, distribution, version)`` for every registered plugin."""
        dists = {id(plugin): dist for plugin, dist in self.pm.list_plugin_distinfo()}
        rows = []
        for name, plugin in self.pm.list_name_plugin():
            if plugin is None:
                continue
            dist = dists.get(id(plugin))
            if dist is not None:
                rows.append((name, dist.project_name, dist.version))
            else:
                rows.append((name, "aehrl (built-in)", __version__))
        return rows

    def parts_of(self, plugin_name: str) -> dict[str, list[str]]:
        """What ``plugin_name`` registered, per kind."""
        out: dict[str, list[str]] = {}
        for kind in KINDS:
            reg = self.registry(kind)
            names = [n for n in reg.names() if reg.owner(n) == plugin_name]
            if names:
                out[kind] = names
        return out


@functools.lru_cache(maxsize=1)
def default_plugins() -> Plugins:
    """The facade over the installed plugins, built once per process on first use."""
    return Plugins(build_plugin_manager())

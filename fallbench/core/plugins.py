"""Plugin discovery and the registries of named parts.

Plugins are found through the ``fallbench`` entry-point group. The built-in plugins
are listed there too (see ``pyproject.toml``); when fallbench runs from a source tree
without being installed, the same modules are registered by name as a fallback, so
they still go through the very same hooks.

``FALLBENCH_PLUGINS`` restricts what loads: a comma-separated list of plugin
(entry-point) names; an empty value loads none.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata
import importlib.util
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import pluggy

from fallbench import PROJECT_NAME
from fallbench.core import hookspecs
from fallbench.errors import MissingDependencyError, PluginError

ENV_VAR = "FALLBENCH_PLUGINS"
KINDS = ("simulator", "robot", "controller", "learner", "executor")
BUILTIN_PLUGINS = {
    "mujoco": "fallbench_mujoco",
    "pybullet": "fallbench_pybullet",
    "dart": "fallbench_dart",
    "controllers": "fallbench_controllers",
    "learners": "fallbench_learners",
    "executors": "fallbench_executors",
    "robots": "fallbench_robots",
}


@dataclass
class Entry:
    """One registered part: a name, a (lazy) factory and what it needs to run."""

    kind: str
    name: str
    factory: Any
    provider: str
    requires: tuple[str, ...] = ()
    install_hint: str | None = None
    description: str = ""

    @property
    def missing(self) -> list[str]:
        return [mod for mod in self.requires if importlib.util.find_spec(mod) is None]

    @property
    def available(self) -> bool:
        return not self.missing

    def load(self) -> Any:
        """Import and return the factory; raise ``MissingDependencyError`` if unavailable."""
        missing = self.missing
        if missing:
            hint = self.install_hint or f"pip install {' '.join(missing)}"
            raise MissingDependencyError(
                f"{self.kind} '{self.name}' needs the missing package(s) "
                f"{', '.join(missing)}; install with: {hint}"
            )
        if isinstance(self.factory, str):
            module_name, _, attr = self.factory.partition(":")
            obj = importlib.import_module(module_name)
            for part in attr.split(".") if attr else ():
                obj = getattr(obj, part)
            self.factory = obj
        return self.factory


@dataclass
class Registry:
    """Named parts of one kind. Calling it registers a part (the hooks' ``register``)."""

    kind: str
    entries: dict[str, Entry] = field(default_factory=dict)
    _provider: str = "?"

    def __call__(
        self,
        name: str,
        factory: Any,
        *,
        requires: Iterable[str] = (),
        install_hint: str | None = None,
        description: str = "",
    ) -> None:
        if not isinstance(name, str) or not name.isidentifier():
            raise PluginError(
                f"plugin {self._provider}: {self.kind} name {name!r} must be an identifier"
            )
        if not (callable(factory) or (isinstance(factory, str) and ":" in factory)):
            raise PluginError(
                f"plugin {self._provider}: {self.kind} '{name}': factory must be callable "
                f"or a 'module:attribute' string, got {factory!r}"
            )
        if name in self.entries:
            other = self.entries[name].provider
            raise PluginError(
                f"plugin {self._provider}: {self.kind} '{name}' is already registered by "
                f"plugin {other}; rename one of them"
            )
        self.entries[name] = Entry(
            self.kind, name, factory, self._provider, tuple(requires), install_hint, description
        )

    def names(self) -> list[str]:
        return sorted(self.entries)

    def get(self, name: str) -> Entry:
        try:
            return self.entries[name]
        except KeyError:
            raise PluginError(self.unknown_message(name)) from None

    def unknown_message(self, name: str) -> str:
        close = difflib.get_close_matches(str(name), self.names(), n=1, cutoff=0.5)
        hint = f"did you mean '{close[0]}'?" if close else f"known: {', '.join(self.names())}"
        return f"unknown {self.kind} '{name}'; {hint} (see `fallbench plugins`)"

    def load(self, name: str) -> Any:
        return self.get(name).load()


class PluginManager:
    """Loads plugins and fills one registry per kind."""

    def __init__(self, *, load_entry_points: bool = True, plugins: Iterable[object] = ()):
        self.pm = pluggy.PluginManager(PROJECT_NAME)
        self.pm.add_hookspecs(hookspecs)
        if load_entry_points:
            self._load_entry_points()
        for plugin in plugins:
            self.pm.register(plugin)
        self.pm.check_pending()
        self.registries = {kind: Registry(kind) for kind in KINDS}
        self._collect()

    def _allowed(self) -> set[str] | None:
        value = os.environ.get(ENV_VAR)
        if value is None:
            return None
        return {name.strip() for name in value.split(",") if name.strip()}

    def _load_entry_points(self) -> None:
        allowed = self._allowed()
        for ep in importlib.metadata.entry_points(group=PROJECT_NAME):
            if allowed is not None and ep.name not in allowed:
                continue
            if self.pm.get_plugin(ep.name) is not None:
                continue
            self.pm.register(ep.load(), name=ep.name)
        # Running from a source checkout that is not installed: same modules, same hooks.
        for name, module in BUILTIN_PLUGINS.items():
            if allowed is not None and name not in allowed:
                continue
            if self.pm.get_plugin(name) is None and importlib.util.find_spec(module):
                self.pm.register(importlib.import_module(module), name=name)

    def _collect(self) -> None:
        hooks = {
            "simulator": "register_simulators",
            "robot": "register_robots",
            "controller": "register_controllers",
            "learner": "register_learners",
            "executor": "register_executors",
        }
        for kind, hook_name in hooks.items():
            registry = self.registries[kind]
            hook = getattr(self.pm.hook, hook_name)
            for impl in hook.get_hookimpls():
                registry._provider = impl.plugin_name
                impl.function(register=registry)
            registry._provider = "?"

    def registry(self, kind: str) -> Registry:
        return self.registries[kind]

    def entries(self) -> list[Entry]:
        return [e for kind in KINDS for e in self.registries[kind].entries.values()]

    # Convenience accessors -------------------------------------------------------
    def simulator(self, name: str) -> Callable[..., Any]:
        return self.registries["simulator"].load(name)

    def robot(self, name: str) -> Any:
        return self.registries["robot"].load(name)

    def controller(self, name: str) -> Callable[..., Any]:
        return self.registries["controller"].load(name)

    def learner(self, name: str) -> Callable[..., Any]:
        return self.registries["learner"].load(name)

    def executor(self, name: str) -> Callable[..., Any]:
        return self.registries["executor"].load(name)


_default: PluginManager | None = None


def get_plugin_manager() -> PluginManager:
    """The process-wide plugin manager, created on first use (never at import time)."""
    global _default
    if _default is None:
        _default = PluginManager()
    return _default


def reset_plugin_manager(manager: PluginManager | None = None) -> None:
    """Replace the process-wide manager (tests use this to load only their own plugins)."""
    global _default
    _default = manager

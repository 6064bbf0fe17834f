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
import functools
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
KINDS = ("simulator", "robot", "controller", "learner", "executor", "metric", "report")
HOOKS = {kind: f"register_{kind}s" for kind in KINDS}
BUILTIN_PLUGINS = {
    "mujoco": "fallbench_mujoco",
    "pybullet": "fallbench_pybullet",
    "dart": "fallbench_dart",
    "controllers": "fallbench_controllers",
    "learners": "fallbench_learners",
    "executors": "fallbench_executors",
    "robots": "fallbench_robots",
    "metrics": "fallbench.metrics.builtin",
    "reports": "fallbench.report.builtin",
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
    #: metric providers: the columns they fill (:class:`fallbench.core.metric.Metric`)
    columns: tuple = ()

    @property
    def missing(self) -> list[str]:
        """What ``requires`` names that is not installed: importable modules, or
        ``dist:NAME`` for a distribution that ships only data (a robot's URDF)."""
        return [req for req in self.requires if not _installed(req)]

    @property
    def factory_problem(self) -> str | None:
        """Why a lazy ``"module:attribute"`` factory cannot load (its module is not
        found), without importing it; None when it can or is already loaded."""
        if not isinstance(self.factory, str):
            return None
        module = self.factory.partition(":")[0]
        return None if _findable(module) else f"its module '{module}' is not found"

    @property
    def available(self) -> bool:
        return not self.missing and self.factory_problem is None

    def load(self) -> Any:
        """Import and return the factory; raise ``MissingDependencyError`` if unavailable,
        ``PluginError`` (one line, naming the plugin) if its factory does not import."""
        missing = self.missing
        if missing:
            hint = self.install_hint or f"pip install {' '.join(missing)}"
            raise MissingDependencyError(
                f"{self.kind} '{self.name}' needs the missing package(s) "
                f"{', '.join(missing)}; install with: {hint}"
            )
        if isinstance(self.factory, str):
            module_name, _, attr = self.factory.partition(":")
            try:
                obj = importlib.import_module(module_name)
                for part in attr.split(".") if attr else ():
                    obj = getattr(obj, part)
            except Exception as exc:  # a third party's module: any error, one line
                raise PluginError(
                    f"{self.kind} '{self.name}' of plugin {self.provider}: its factory "
                    f"'{self.factory}' does not load ({_one_line(exc)}); fix or uninstall "
                    "the plugin") from None
            self.factory = obj
        return self.factory


@dataclass
class Registry:
    """Named parts of one kind. Calling it registers a part (the hooks' ``register``)."""

    kind: str
    entries: dict[str, Entry] = field(default_factory=dict)
    _provider: str = "?"
    #: plugins that failed to load (name -> why), named when a name is unknown
    broken: dict[str, str] = field(default_factory=dict)

    def __call__(
        self,
        name: str,
        factory: Any,
        *,
        requires: Iterable[str] = (),
        install_hint: str | None = None,
        description: str = "",
        columns: Iterable[Any] = (),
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
        columns = tuple(columns)
        if self.kind == "metric":
            self._check_columns(name, columns)
        elif columns:
            raise PluginError(f"plugin {self._provider}: {self.kind} '{name}': only metrics "
                              "declare columns")
        self.entries[name] = Entry(
            self.kind, name, factory, self._provider, tuple(requires), install_hint, description,
            columns,
        )

    def _check_columns(self, name: str, columns: tuple) -> None:
        from fallbench.core.metric import Metric

        where = f"plugin {self._provider}: metric '{name}'"
        if not columns or not all(isinstance(c, Metric) for c in columns):
            raise PluginError(f"{where}: give the columns it fills as a list of "
                              "fallbench.core.metric.Metric")
        taken = {c.column: e for e in self.entries.values() for c in e.columns}
        for c in columns:
            if c.column in taken:
                raise PluginError(f"{where}: column '{c.column}' is already filled by metric "
                                  f"'{taken[c.column].name}' of plugin {taken[c.column].provider}")

    def names(self) -> list[str]:
        return sorted(self.entries)

    def get(self, name: str) -> Entry:
        try:
            return self.entries[name]
        except KeyError:
            raise PluginError(self.unknown_message(name)) from None

    def unknown_message(self, name: str) -> str:
        close = difflib.get_close_matches(str(name), self.names(), n=1, cutoff=0.6)
        hint = (f"did you mean '{close[0]}'?" if close
                else f"known: {', '.join(self.names()) or 'none'}")
        broken = "".join(f"; plugin '{plugin}' did not load ({why})"
                         for plugin, why in self.broken.items())
        return f"unknown {self.kind} '{name}'; {hint} (see `fallbench plugins`){broken}"

    def load(self, name: str) -> Any:
        return self.get(name).load()


class PluginManager:
    """Loads plugins and fills one registry per kind."""

    def __init__(self, *, load_entry_points: bool = True, plugins: Iterable[object] = ()):
        self.pm = pluggy.PluginManager(PROJECT_NAME)
        self.pm.add_hookspecs(hookspecs)
        #: plugin name -> "distribution==version" (or "module <name>" when not packaged)
        self.versions: dict[str, str] = {}
        #: installed plugins whose module raised on import or whose hooks are invalid
        #: (name -> the error, one line): left out, and reported (``fallbench plugins``)
        self.broken: dict[str, str] = {}
        if load_entry_points:
            self._load_entry_points()
        #: plugins given to the constructor (a developer trying one): their errors raise
        self._explicit: set[str] = set()
        for plugin in plugins:
            if not self.pm.is_registered(plugin):  # (an installed one is loaded already)
                self.pm.register(plugin)
            name = self.pm.get_name(plugin)
            self._explicit.add(name)
            self.versions.setdefault(name, _module_version(plugin))
        self.pm.check_pending()
        self.registries = {kind: Registry(kind, broken=self.broken) for kind in KINDS}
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
            dist = getattr(ep, "dist", None)
            try:
                module = ep.load()
                self.pm.register(module, name=ep.name)
            except Exception as exc:  # a third party's module: left out, reported
                where = f"{dist.name} {dist.version}, " if dist is not None else ""
                self.broken[ep.name] = f"{where}{ep.value}: {_one_line(exc)}"
                continue
            self.versions[ep.name] = (f"{dist.name}=={dist.version}" if dist is not None
                                      else _module_version(self.pm.get_plugin(ep.name)))
        # Running from a source checkout that is not installed: same modules, same hooks.
        for name, module in BUILTIN_PLUGINS.items():
            if allowed is not None and name not in allowed:
                continue
            if self.pm.get_plugin(name) is None and _findable(module):
                self.pm.register(importlib.import_module(module), name=name)
                self.versions[name] = f"fallbench=={_fallbench_version()} (source tree)"

    def _collect(self) -> None:
        for kind, hook_name in HOOKS.items():
            registry = self.registries[kind]
            hook = getattr(self.pm.hook, hook_name)
            for impl in hook.get_hookimpls():
                if impl.plugin_name in self.broken:
                    continue
                registry._provider = impl.plugin_name
                try:
                    impl.function(register=registry)
                except PluginError as exc:  # an invalid or duplicate name, bad columns
                    if impl.plugin_name in self._explicit:
                        raise
                    self._leave_out(impl.plugin_name, f"{hook_name}: {exc}")
                except Exception as exc:  # a third party's hook: its parts left out
                    self._leave_out(impl.plugin_name, f"{hook_name}: {_one_line(exc)}")
            registry._provider = "?"

    def _leave_out(self, plugin: str, why: str) -> None:
        """An installed plugin whose hook failed: every part it registered is removed,
        and it is reported (``fallbench plugins``, a warning line on every command)."""
        self.broken[plugin] = why
        for reg in self.registries.values():
            for name in [n for n, e in reg.entries.items() if e.provider == plugin]:
                del reg.entries[name]

    def registry(self, kind: str) -> Registry:
        return self.registries[kind]

    def entries(self) -> list[Entry]:
        return [e for kind in KINDS for e in self.registries[kind].entries.values()]

    # Convenience accessors -------------------------------------------------------
    def simulator(self, name: str) -> Callable[..., Any]:
        return self.registries["simulator"].load(name)

    def robot(self, name: str) -> Callable[[], Any]:
        """A registered robot's factory; a path to a ``robot.yaml`` (a robot not packaged
        as a plugin: ``robot: my_robot/robot.yaml`` in a scenario) reads that file."""
        if is_robot_file(name):
            from fallbench.core.robot import Robot

            return functools.partial(Robot.from_yaml, name)
        return self.registries["robot"].load(name)

    def controller(self, name: str) -> Callable[..., Any]:
        return self.registries["controller"].load(name)

    def learner(self, name: str) -> Callable[..., Any]:
        return self.registries["learner"].load(name)

    def executor(self, name: str) -> Callable[..., Any]:
        return self.registries["executor"].load(name)

    def metrics(self) -> list[Any]:
        """Every registered summary column (:class:`~fallbench.core.metric.Metric`), in
        registration order."""
        return [c for e in self.registries["metric"].entries.values() for c in e.columns]

    def providers(self) -> list[tuple[Entry, Callable[..., Any]]]:
        """The usable metric providers and their compute functions."""
        return [(e, e.load()) for e in self.registries["metric"].entries.values()
                if e.available]

    def reports(self, kind: str) -> list[Any]:
        """Instances of the usable reports of ``kind`` ("run" or "learn")."""
        out = []
        for entry in self.registries["report"].entries.values():
            if entry.available:
                report = entry.load()()
                if report.kind == kind:
                    out.append(report)
        return out


def is_robot_file(name: str) -> bool:
    """Whether a scenario's ``robot`` names a robot.yaml file rather than a plugin."""
    return name.endswith((".yaml", ".yml"))


def _installed(requirement: str) -> bool:
    if requirement.startswith("dist:"):
        try:
            importlib.metadata.distribution(requirement[len("dist:"):])
        except importlib.metadata.PackageNotFoundError:
            return False
        return True
    return importlib.util.find_spec(requirement) is not None


def _findable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ModuleNotFoundError, ValueError):
        return False


def _one_line(exc: BaseException) -> str:
    """An exception as ``Type: first line of its message``."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _fallbench_version() -> str:
    from fallbench import __version__

    return __version__


def _module_version(plugin: object) -> str:
    name = getattr(plugin, "__name__", type(plugin).__name__)
    return f"module {name} {getattr(plugin, '__version__', '(no version)')}"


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

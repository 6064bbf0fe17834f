"""Plugin discovery, registries, FALLBENCH_PLUGINS and the `fallbench plugins` command."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import numpy as np
import pluggy
import pytest

import fallbench
from fallbench.cli import main
from fallbench.core import hookspecs
from fallbench.core.controller import Controller, ControllerParams
from fallbench.core.executor import Executor
from fallbench.core.learner import Learner
from fallbench.core.metric import Metric
from fallbench.core.plugins import ENV_VAR, PluginManager, reset_plugin_manager
from fallbench.core.report import Report
from fallbench.core.robot import Robot
from fallbench.core.simulator import JointCommand
from fallbench.errors import MissingDependencyError, PluginError

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def clean(monkeypatch):
    """No FALLBENCH_PLUGINS from the caller's shell; the default manager before and after."""
    monkeypatch.delenv(ENV_VAR, raising=False)
    reset_plugin_manager()
    yield
    reset_plugin_manager()


# Third-party plugins defined here -------------------------------------------------
class CrouchParams(ControllerParams):
    knee_rad: float = 1.0


class Crouch(Controller):
    name = "test_crouch"
    Params = CrouchParams

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        q = self.q_stand.copy()
        q[self.robot.joint_names.index("l_knee")] = self.params.knee_rad
        return JointCommand(q, self.kp, self.kd)

    def command(self, t_s, sim):
        return None


class RandomSearch(Learner):
    name = "test_random"

    def ask(self):
        return self.x0 + self.rng.normal(size=self.x0.shape)

    def tell(self, x, cost):
        if cost < getattr(self, "_best", (None, np.inf))[1]:
            self._best = (x, cost)

    def best(self):
        return self._best


class Inline(Executor):
    """Runs every task at once, in this process."""

    name = "test_inline"

    def __init__(self, workers=None, **options):
        super().__init__(workers, **options)
        self.done = []

    def submit(self, fn, arg):
        self.done.append((len(self.done), True, fn(arg)))
        return self.done[-1][0]

    def wait(self):
        return self.done.pop(0)

    def pending(self):
        return len(self.done)


def final_tilt(episode) -> dict:
    return {"final_tilt_deg": float(episode.record["imu_tilt_deg"][-1])}


class Notes(Report):
    name = "test_notes"

    def applies(self, view):
        return True

    def write(self, view):
        return [view.write_text("notes.md", "notes\n")]


class ThirdParty:
    """A plugin object with one hook implementation per hook."""

    @fallbench.hookimpl
    def register_metrics(self, register):
        register("test_final_tilt", final_tilt, columns=[
            Metric("final_tilt_deg", "deg", "the IMU's tilt at the end", show="tilt deg")])

    @fallbench.hookimpl
    def register_reports(self, register):
        register("test_notes", Notes, description="a note")

    @fallbench.hookimpl
    def register_executors(self, register):
        register("test_inline", Inline)

    @fallbench.hookimpl
    def register_controllers(self, register):
        register("test_crouch", Crouch, description="bends a knee")

    @fallbench.hookimpl
    def register_learners(self, register):
        register("test_random", RandomSearch)

    @fallbench.hookimpl
    def register_robots(self, register):
        register("test_robot", "fallbench_robots:fullsize")

    @fallbench.hookimpl
    def register_simulators(self, register):
        register("test_ghost", "fallbench_no_such_engine:Sim",
                 requires=("fallbench_no_such_engine",), install_hint="pip install ghost-engine")


# Built-ins ---------------------------------------------------------------------------
def test_builtins_come_from_entry_points():
    pm = PluginManager()
    providers = {(e.kind, e.name): e.provider for e in pm.entries()}
    assert providers[("simulator", "mujoco")] == "mujoco"
    assert providers[("robot", "fullsize")] == "robots"
    assert providers[("controller", "none")] == "controllers"
    assert providers[("controller", "limp")] == "controllers"
    names = {name for name, _ in pm.pm.list_name_plugin()}
    assert {"mujoco", "controllers", "robots"} <= names


def test_builtin_mujoco_is_lazy_and_declares_its_engine():
    entry = PluginManager().registry("simulator").get("mujoco")
    assert isinstance(entry.factory, str)
    assert entry.requires == ("mujoco",)
    assert "fallbench[mujoco]" in entry.install_hint


def test_builtin_robot_loads():
    robot = PluginManager().robot("fullsize")()
    assert isinstance(robot, Robot)
    assert robot.name == "fullsize"


# Third-party plugins -------------------------------------------------------------------
def test_third_party_plugin_registers_every_kind():
    pm = PluginManager(plugins=[ThirdParty()])
    ctrl = pm.registry("controller").get("test_crouch")
    assert ctrl.provider not in ("controllers", "mujoco", "robots")
    assert ctrl.description == "bends a knee"
    assert pm.registry("controller").names() == ["directional", "knee", "limp", "momentum",
                                                 "none", "policy", "test_crouch", "tripod"]

    robot = pm.robot("fullsize")()
    controller = pm.controller("test_crouch")(robot, {"knee_rad": 1.3})
    assert isinstance(controller, Crouch)
    assert controller.params.knee_rad == 1.3
    cmd = controller.trigger(0.5, sim=None)
    assert cmd.q_des_rad[robot.joint_names.index("l_knee")] == 1.3
    assert controller.triggered_at_s == 0.5

    learner = pm.learner("test_random")(np.zeros(3), seed=1)
    x = learner.ask()
    learner.tell(x, 2.0)
    assert learner.best()[1] == 2.0

    assert pm.robot("test_robot")().name == "fullsize"
    assert not pm.registry("simulator").get("test_ghost").available

    from fallbench.core.executor import map_tasks

    with pm.executor("test_inline")() as executor:
        out = sorted(map_tasks(executor, abs, [("a", -2), ("b", 3)]))
    assert out == [("a", True, 2), ("b", True, 3)]

    assert "final_tilt_deg" in [m.column for m in pm.metrics()]
    assert [r.name for r in pm.reports("run") if r.name == "test_notes"] == ["test_notes"]


def test_metric_columns_are_checked_when_registered():
    def metric_plugin(*columns):
        class Plugin:
            @fallbench.hookimpl
            def register_metrics(self, register):
                register("m", final_tilt, columns=list(columns))
        return Plugin()

    with pytest.raises(PluginError, match="already filled by metric 'impacts'"):
        PluginManager(plugins=[metric_plugin(Metric("peak_force_N", "N", "again"))])
    with pytest.raises(PluginError, match="list of fallbench.core.metric.Metric"):
        PluginManager(plugins=[metric_plugin("final_tilt_deg")])
    with pytest.raises(ValueError, match="ends with its unit"):
        Metric("final_tilt", "deg", "no unit in the name")


class _BadName:
    """An installed plugin that registers a name no scenario could use."""

    @fallbench.hookimpl
    def register_controllers(self, register):
        register("crouch_ok", Crouch)
        register("bad name", Crouch)


class _EntryPoint:
    """What importlib.metadata lists for an installed plugin."""

    def __init__(self, name, module):
        self.name, self.value, self.module, self.dist = name, f"{name}_module", module, None

    def load(self):
        return self.module


def test_an_installed_plugin_with_an_invalid_name_is_left_out_not_fatal(monkeypatch, capsys):
    """Every command still works: the plugin is left out whole and named, as a plugin
    whose module fails to import is; given to PluginManager directly, it raises."""
    import importlib.metadata

    real = importlib.metadata.entry_points
    bad = _BadName()

    def entry_points(group=None, **kw):
        found = list(real(group=group, **kw)) if group else real(**kw)
        return [*found, _EntryPoint("badname", bad)] if group == "fallbench" else found

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    pm = PluginManager()
    assert "badname" in pm.broken and "must be an identifier" in pm.broken["badname"]
    assert "crouch_ok" not in pm.registry("controller").names()  # its parts left out
    assert "none" in pm.registry("controller").names()
    reset_plugin_manager(pm)
    assert main(["plugins"]) == 0
    assert "badname" in capsys.readouterr().out
    # Tried directly, and also installed: registered once, its error raised.
    with pytest.raises(PluginError, match="must be an identifier"):
        PluginManager(plugins=[bad])


def test_plugin_controller_params_are_validated():
    pm = PluginManager(plugins=[ThirdParty()])
    robot = pm.robot("fullsize")()
    with pytest.raises(ValueError):
        pm.controller("test_crouch")(robot, {"knee_deg": 60})


def test_duplicate_name_names_both_providers():
    class Clash:
        __name__ = "clash_plugin"

        @fallbench.hookimpl
        def register_controllers(self, register):
            register("limp", Crouch)

    with pytest.raises(PluginError) as info:
        PluginManager(plugins=[Clash()])
    message = str(info.value)
    assert "'limp'" in message
    assert "clash_plugin" in message
    assert "controllers" in message


def test_unknown_name_suggests_the_close_one():
    pm = PluginManager()
    with pytest.raises(PluginError, match="did you mean 'limp'"):
        pm.controller("limb")
    with pytest.raises(PluginError, match="did you mean 'mujoco'"):
        pm.registry("simulator").get("mujocoo")
    with pytest.raises(PluginError, match="known: "):
        pm.robot("zzzzzzzz")


def test_misspelled_hook_implementation_is_rejected():
    class Typo:
        @fallbench.hookimpl
        def register_controller(self, register):  # singular: no such hook
            register("typo", Crouch)

    with pytest.raises(pluggy.PluginValidationError, match="register_controller"):
        PluginManager(plugins=[Typo()])


@pytest.mark.parametrize("factory", [42, "no_colon_here", None])
def test_bad_factory_is_rejected(factory):
    class BadFactory:
        @fallbench.hookimpl
        def register_controllers(self, register):
            register("bad", factory)

    with pytest.raises(PluginError, match="factory"):
        PluginManager(plugins=[BadFactory()])


def test_bad_name_is_rejected():
    class BadName:
        @fallbench.hookimpl
        def register_controllers(self, register):
            register("not a name", Crouch)

    with pytest.raises(PluginError, match="identifier"):
        PluginManager(plugins=[BadName()])


def test_missing_requirement_is_listed_unavailable_and_load_gives_the_hint():
    pm = PluginManager(plugins=[ThirdParty()])
    entry = pm.registry("simulator").get("test_ghost")
    assert entry in pm.entries()
    assert entry.available is False
    assert entry.missing == ["fallbench_no_such_engine"]
    with pytest.raises(MissingDependencyError, match="pip install ghost-engine"):
        entry.load()
    with pytest.raises(MissingDependencyError, match="pip install ghost-engine"):
        pm.simulator("test_ghost")


# FALLBENCH_PLUGINS -----------------------------------------------------------------------
def test_empty_env_var_loads_no_plugins(monkeypatch):
    monkeypatch.setenv(ENV_VAR, "")
    pm = PluginManager()
    assert pm.entries() == []
    assert pm.pm.get_plugins() == set()


def test_env_var_selects_plugins(monkeypatch):
    monkeypatch.setenv(ENV_VAR, "controllers")
    pm = PluginManager()
    assert {e.provider for e in pm.entries()} == {"controllers"}
    assert pm.registry("controller").names() == ["directional", "knee", "limp", "momentum",
                                                 "none", "policy", "tripod"]
    assert pm.registry("simulator").names() == []
    assert pm.registry("robot").names() == []


def test_env_var_list_with_spaces(monkeypatch):
    monkeypatch.setenv(ENV_VAR, " robots , mujoco ")
    pm = PluginManager()
    assert {e.provider for e in pm.entries()} == {"robots", "mujoco"}


def test_explicit_plugins_load_despite_env_var(monkeypatch):
    monkeypatch.setenv(ENV_VAR, "")
    pm = PluginManager(plugins=[ThirdParty()])
    assert pm.registry("controller").names() == ["test_crouch"]


# The CLI -------------------------------------------------------------------------------
def test_plugins_command_lists_the_builtins(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    for name in ("mujoco", "fullsize", "none", "limp"):
        assert name in out


def test_plugins_command_shows_the_install_hint_of_unavailable_parts(capsys):
    reset_plugin_manager(PluginManager(plugins=[ThirdParty()]))
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "test_ghost" in out
    assert "ghost-engine" in out


# Every hook is tested here and documented ------------------------------------------------
def hook_names() -> list[str]:
    marker = f"{fallbench.PROJECT_NAME}_spec"
    return [name for name, obj in inspect.getmembers(hookspecs, inspect.isfunction)
            if hasattr(obj, marker)]


def test_every_hook_is_tested_and_documented():
    names = hook_names()
    assert set(names) == {"register_simulators", "register_robots", "register_controllers",
                          "register_learners", "register_executors", "register_metrics",
                          "register_reports"}
    docs = (ROOT / "docs" / "plugins.md").read_text()
    source = Path(__file__).read_text()
    for name in names:
        assert re.search(rf"^#+ `{name}`", docs, re.M), f"docs/plugins.md: no section {name}"
        assert f"def {name}(" in source, f"tests/test_plugins.py never implements {name}"

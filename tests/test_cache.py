"""An episode's key covers what can change it: resolved settings, plugin versions and the
robot's files. And gravity flows from the engine settings into every derived number."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

from fallbench.cli import main
from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.core.robot import Robot
from fallbench.run.cache import episode_key

MANAGER = PluginManager()
BASE = {"name": "cache", "robot": "fullsize", "simulators": ["mujoco"],
        "controllers": ["none", "knee"], "timestep_s": 0.002, "settle_s": 0.2,
        "duration_s": 0.4, "mcap": False,
        "push": {"duration_s": 0.1, "magnitudes_N": [100], "angles_deg": [0]}}


def keys(scenario: dict, manager=MANAGER, robot=None) -> dict[str, str]:
    sc = Scenario.model_validate(scenario)
    robot = robot or manager.robot(sc.robot)()
    return {s.controller.display: episode_key(sc, s, manager, robot) for s in sc.episodes()}


def test_resolved_engine_settings_count_not_their_spelling():
    plain = keys(BASE)
    assert keys({**BASE, "engine": {"mujoco": {"friction": 1.0}}}) == plain  # the default
    changed = keys({**BASE, "engine": {"mujoco": {"friction": 0.8}}})
    assert changed["none"] != plain["none"] and changed["knee"] != plain["knee"]


def squat_plugin(default_knee_rad: float):
    """A third-party controller whose parameter default is ``default_knee_rad``."""
    import fallbench
    from fallbench.core.controller import Controller, ControllerParams

    class Params(ControllerParams):
        knee_rad: float = default_knee_rad

    class Squat(Controller):
        name = "squat"

        def command(self, t_s, sim):
            return None

    Squat.Params = Params

    class Plugin:
        @fallbench.hookimpl
        def register_controllers(self, register):
            register("squat", Squat)

    return PluginManager(plugins=[Plugin()])


def test_a_changed_controller_default_changes_only_its_episodes():
    scenario = {**BASE, "controllers": ["none", "squat"]}
    before, after = keys(scenario, squat_plugin(1.0)), keys(scenario, squat_plugin(1.2))
    assert after["squat"] != before["squat"]
    assert after["none"] == before["none"]
    assert keys({**scenario, "controllers": ["none", {"name": "squat", "params": {
        "knee_rad": 1.0}}]}, squat_plugin(1.2))["squat"] == before["squat"]  # resolved


def test_the_robots_files_count(tmp_path):
    src = MANAGER.robot("fullsize")()
    shutil.copytree(src.root, tmp_path / "r", ignore=shutil.ignore_patterns("*.py"))
    meta = yaml.safe_load((tmp_path / "r" / "robot.yaml").read_text())
    before = keys(BASE, robot=Robot.from_yaml(tmp_path / "r" / "robot.yaml"))
    meta["controllers"] = {"knee": {"knee_rad": 1.5}}  # a new default for this robot
    (tmp_path / "r" / "robot.yaml").write_text(yaml.safe_dump(meta))
    after = keys(BASE, robot=Robot.from_yaml(tmp_path / "r" / "robot.yaml"))
    assert after["knee"] != before["knee"] and after["none"] != before["none"]


def test_an_edited_plugin_module_changes_its_controllers_key(tmp_path, monkeypatch):
    """A plugin installed with ``pip install -e`` keeps its version while its code
    changes: the file that defines the controller is part of the key."""
    import importlib
    import sys

    module = tmp_path / "crouch_plugin.py"
    source = (
        "import fallbench\n"
        "from fallbench.core.controller import Controller\n\n"
        "class Crouch(Controller):\n"
        "    name = 'crouch'\n\n"
        "    def command(self, t_s, sim):\n"
        "        return None  # {}\n\n"
        "@fallbench.hookimpl\n"
        "def register_controllers(register):\n"
        "    register('crouch', Crouch)\n")
    module.write_text(source.format("first"))
    monkeypatch.syspath_prepend(str(tmp_path))
    mod = importlib.import_module("crouch_plugin")
    scenario = {**BASE, "controllers": ["none", "crouch"]}
    pm = PluginManager(plugins=[mod])
    pm.versions = {**pm.versions, "crouch_plugin": "crouch-plugin==1.0"}
    before = keys(scenario, pm)
    module.write_text(source.format("edited: the knees further"))
    after = keys(scenario, pm)
    assert after["crouch"] != before["crouch"] and after["none"] == before["none"]
    sys.modules.pop("crouch_plugin", None)


def test_a_new_plugin_version_changes_the_key():
    other = PluginManager()
    other.versions = {**other.versions, "controllers": "fallbench-controllers==9.9"}
    assert keys(BASE, other)["knee"] != keys(BASE)["knee"]


def test_a_rerun_reruns_what_a_changed_default_affects(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    from fallbench.core.plugins import reset_plugin_manager

    src = MANAGER.robot("fullsize")()
    shutil.copytree(src.root, tmp_path / "r", ignore=shutil.ignore_patterns("*.py"))

    class CopyRobot:
        import fallbench

        @fallbench.hookimpl
        def register_robots(self, register):
            register("fullsize_copy", lambda: Robot.from_yaml(tmp_path / "r" / "robot.yaml"))

    reset_plugin_manager(PluginManager(plugins=[CopyRobot()]))
    try:
        path = tmp_path / "s.yaml"
        path.write_text(yaml.safe_dump({**BASE, "robot": "fullsize_copy"}))
        out = tmp_path / "out"
        assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
        stamps = {p.name: p.stat().st_mtime_ns for p in (out / "episodes").glob("*.json")}
        meta = yaml.safe_load((tmp_path / "r" / "robot.yaml").read_text())
        meta["controllers"] = {"knee": {"knee_rad": 1.5}}
        (tmp_path / "r" / "robot.yaml").write_text(yaml.safe_dump(meta))
        assert main(["run", str(path), "--out", str(out), "--workers", "1"]) == 0
        again = {p.name: p.stat().st_mtime_ns for p in (out / "episodes").glob("*.json")}
    finally:
        reset_plugin_manager()
    # robot.yaml is one of the robot's files: both episodes rerun
    assert all(again[name] != stamps[name] for name in stamps)


def test_gravity_flows_into_the_energies_the_imu_and_the_gfpe():
    pytest.importorskip("mujoco")
    from fallbench.physics.gfpe import fpe_distance
    from fallbench.run.runner import EpisodeRunner

    moon = 1.62  # m/s^2
    sc = Scenario.model_validate({**BASE, "controllers": ["none"],
                                  "engine": {"mujoco": {"gravity_mps2": moon}}})
    runner = EpisodeRunner(sc)
    result = runner.run(sc.episodes()[0])
    rec = result.record
    assert result.status == "ok"
    assert rec.meta["gravity_mps2"] == moon
    assert rec["pe_J"][0] == pytest.approx(rec.mass_kg * moon * rec["com_pos_W"][0, 2])
    at_rest = rec["imu_specific_force_B"][: int(0.15 / sc.timesteps_s[0])]
    assert np.median(at_rest[:, 2]) == pytest.approx(moon, abs=0.05)
    # The FPE of the same motion lies further out under weaker gravity.
    assert fpe_distance(55, 0.7, 5.0, 0.5, gravity_mps2=moon) > fpe_distance(55, 0.7, 5.0, 0.5)

"""What a new user hit, tried as one would (an audit of 2026-12-17): each case is bad
input that must give one ``FILE: FIELD: problem`` line and exit code 2 before any
episode runs, or a fault that must be named for what it is."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

import fallbench
from fallbench.cli import main
from fallbench.core.controller import Controller
from fallbench.core.plugins import ENV_VAR, PluginManager, reset_plugin_manager
from fallbench.core.simulator import JointCommand
from fallbench.errors import PluginError

ROOT = Path(__file__).resolve().parents[1]
BASE = {
    "name": "user_faults", "description": "a valid scenario that each test breaks",
    "robot": "fullsize", "simulators": ["mujoco"], "controllers": ["none"],
    "timestep_s": 0.001, "settle_s": 0.2, "duration_s": 0.6, "seed": 0,
    "push": {"body": "trunk", "duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]},
}


@pytest.fixture(autouse=True)
def default_plugins(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    reset_plugin_manager()
    yield
    reset_plugin_manager()


def write(tmp_path: Path, **changes) -> Path:
    data = yaml.safe_load(yaml.safe_dump(BASE))
    for key, value in changes.items():
        target = data
        *parents, leaf = key.split(".")
        for part in parents:
            target = target[part]
        target[leaf] = value
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def one_line(capsys, argv: list[str], starts: str) -> str:
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 2, captured.err
    lines = [x for x in captured.err.strip().splitlines() if not x.startswith("warning:")]
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    assert lines[0].startswith(starts), lines[0]
    return lines[0]


def robot_copy(tmp_path: Path, **changes) -> Path:
    """The full-size robot's folder copied, its robot.yaml changed (``a.b`` keys)."""
    folder = tmp_path / "my_robot"
    folder.mkdir()
    shutil.copy(ROOT / "robots" / "fullsize" / "fullsize.urdf", folder)
    data = yaml.safe_load((ROOT / "robots" / "fullsize" / "robot.yaml").read_text())
    for key, value in changes.items():
        target = data
        *parents, leaf = key.split(".")
        for part in parents:
            target = target.setdefault(part, {})
        target[leaf] = value
    path = folder / "robot.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# Plugins ---------------------------------------------------------------------------------
def test_an_installed_plugin_that_does_not_import_is_left_out_and_named(tmp_path, monkeypatch,
                                                                         capsys):
    site = tmp_path / "site"
    (site / "broken_plug-0.1.dist-info").mkdir(parents=True)
    (site / "broken_plug.py").write_text("import fallbench_no_such_module_at_all\n")
    (site / "broken_plug-0.1.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: broken-plug\nVersion: 0.1\n")
    (site / "broken_plug-0.1.dist-info" / "entry_points.txt").write_text(
        "[fallbench]\nbroken = broken_plug\n")
    monkeypatch.syspath_prepend(str(site))
    pm = PluginManager()
    assert "broken" in pm.broken and "ModuleNotFoundError" in pm.broken["broken"]
    assert pm.controller("limp") is not None  # the others still load
    with pytest.raises(PluginError, match="plugin 'broken' did not load"):
        pm.controller("no_such_controller")
    reset_plugin_manager(pm)
    assert main(["plugins"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: plugin 'broken' did not load"), err


class LazyMissing:
    __name__ = "lazy_missing_plugin"

    @fallbench.hookimpl
    def register_controllers(self, register):
        register("lazy_missing", "fallbench_no_such_module_at_all:Thing")


def test_a_lazy_factory_whose_module_is_missing_is_unavailable_and_one_line(tmp_path, capsys):
    pm = PluginManager(plugins=[LazyMissing()])
    entry = pm.registry("controller").get("lazy_missing")
    assert entry.available is False and "not found" in entry.factory_problem
    reset_plugin_manager(pm)
    path = write(tmp_path, controllers=["lazy_missing"])
    line = one_line(capsys, ["validate", str(path)], f"{path}: controllers[0]: ")
    assert "does not load" in line and "lazy_missing_plugin" in line


class Refuses(Controller):
    name = "refuses"

    def __init__(self, robot, params=None):
        super().__init__(robot, params)
        raise ValueError(f"refuses: robot {robot.name} has no joint 'l_kneee'")

    def command(self, t_s, sim):
        return None


class NotFinite(Controller):
    """Sends NaN targets from the trigger on: its own fault, not the physics'."""

    name = "not_finite"

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        q = sim.state().joint_pos_rad.copy()
        q[0] = np.nan
        return JointCommand(q, self.kp, self.kd)

    def command(self, t_s, sim):
        return None


class BadIntent(Controller):
    """Declares its landing as a string, not a LandingIntent."""

    name = "bad_intent"

    def intent(self):
        return "knees please"

    def command(self, t_s, sim):
        return None


class BadCommand(Controller):
    """Sends, at the trigger, what its ``kind`` param names instead of a JointCommand."""

    name = "bad_command"
    kind = "list"

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        q = sim.state().joint_pos_rad.copy()
        if self.kind == "list":
            return list(q)
        if self.kind == "short":
            return JointCommand(q[:-1], self.kp[:-1], self.kd[:-1])
        return JointCommand(q, -self.kp, self.kd)

    def command(self, t_s, sim):
        return None


def _bad(kind):
    return type(f"Bad_{kind}", (BadCommand,), {"name": f"bad_{kind}", "kind": kind})


class Faulty:
    __name__ = "faulty_plugin"

    @fallbench.hookimpl
    def register_controllers(self, register):
        register("refuses", Refuses)
        register("not_finite", NotFinite)
        register("bad_intent", BadIntent)
        for kind in ("list", "short", "negative"):
            register(f"bad_{kind}", _bad(kind))


def test_a_controller_that_cannot_be_built_fails_validate_not_every_episode(tmp_path, capsys):
    reset_plugin_manager(PluginManager(plugins=[Faulty()]))
    path = write(tmp_path, controllers=["none", "refuses"])
    line = one_line(capsys, ["validate", str(path)], f"{path}: controllers[1]: ")
    assert "cannot be built for robot 'fullsize'" in line and "l_kneee" in line
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()


def faulty_rows(tmp_path, controllers: list[str]) -> dict[str, dict]:
    """Run one push with the faulty plugin's ``controllers`` (some episode errs: exit 1);
    the summary's rows by controller."""
    reset_plugin_manager(PluginManager(plugins=[Faulty()]))
    path = write(tmp_path, controllers=controllers)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 1
    return {r["controller"]: r for r in csv.DictReader(open(tmp_path / "out" / "summary.csv"))}


def test_a_non_finite_command_is_the_controllers_error_not_a_divergence(tmp_path):
    pytest.importorskip("mujoco")
    rows = faulty_rows(tmp_path, ["none", "not_finite"])
    assert rows["none"]["status"] == "ok"
    assert rows["not_finite"]["status"] == "error"
    assert "controller 'not_finite' sent a non-finite joint command" in rows["not_finite"]["error"]


def test_a_controller_whose_intent_is_not_a_landing_intent_gets_an_error_row(tmp_path):
    """The row is kept (status error, the controller named), never lost."""
    pytest.importorskip("mujoco")
    rows = faulty_rows(tmp_path, ["none", "bad_intent"])
    assert rows["none"]["status"] == "ok"
    bad = rows["bad_intent"]
    assert bad["status"] == "error" and bad["peak_force_N"] == ""
    assert "controller 'bad_intent': intent() returned str, not a LandingIntent" in bad["error"]


def test_a_malformed_command_is_the_named_controllers_error(tmp_path):
    pytest.importorskip("mujoco")
    rows = faulty_rows(tmp_path, ["bad_list", "bad_short", "bad_negative"])
    for kind, words in (("list", "a list, not a JointCommand"),
                        ("short", "JointCommand.q_des_rad has shape (19,), expected (20,)"),
                        ("negative", "JointCommand.kp_Nm_per_rad is negative for 20 joint(s)")):
        row = rows[f"bad_{kind}"]
        assert row["status"] == "error", row
        assert row["error"].startswith(f"controller 'bad_{kind}' sent a bad joint command: ")
        assert words in row["error"], row["error"]


# Scenarios -------------------------------------------------------------------------------
def test_a_misspelt_required_key_is_one_line_with_the_fix(tmp_path, capsys):
    data = dict(BASE)
    data["durations_s"] = data.pop("duration_s")
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    line = one_line(capsys, ["validate", str(path)], f"{path}: durations_s: ")
    assert "did you mean 'duration_s'" in line


def test_a_push_that_outlasts_the_episode(tmp_path, capsys):
    path = write(tmp_path, duration_s=0.05)
    line = one_line(capsys, ["validate", str(path)], f"{path}: push: ")
    assert "outlasts the episode" in line


@pytest.mark.parametrize("report, field, words", [
    ({"write": ["nosuch"]}, "report.write[0]", "unknown report 'nosuch'"),
    ({"skip": ["table11"]}, "report.skip[0]", "did you mean 'table1'"),
    ({"baseline": "nnone"}, "report.baseline", "not a controller of this scenario"),
])
def test_the_report_section_names_real_reports_and_controllers(tmp_path, capsys, report, field,
                                                               words):
    path = write(tmp_path, report=report)
    assert words in one_line(capsys, ["validate", str(path)], f"{path}: {field}: ")


# robot.yaml ------------------------------------------------------------------------------
@pytest.mark.parametrize("changes, field, words", [
    ({"controllers.tripodd": {"swing_s": 0.3}}, "controllers.tripodd", "did you mean 'tripod'"),
    ({"controllers.tripod": {"nosuch": 1}}, "controllers.tripod.nosuch",
     "`fallbench schema tripod` lists its parameters"),
    ({"standing_posture_rad.l_knee": 10.0}, "standing_posture_rad.l_knee",
     "outside the joint's limits"),
])
def test_robot_yaml_controllers_and_posture_are_checked(tmp_path, capsys, changes, field, words):
    robot = robot_copy(tmp_path, **changes)
    line = one_line(capsys, ["check-robot", str(robot), "--simulators", "mujoco"],
                    f"{robot}: {field}: ")
    assert words in line
    path = write(tmp_path, robot=str(robot))  # a scenario that runs only `none`
    assert one_line(capsys, ["validate", str(path)], f"{robot}: {field}: ") == line


def test_an_unknown_robot_yaml_key_points_at_the_robot_schema(tmp_path, capsys):
    robot = robot_copy(tmp_path, colour="red")
    line = one_line(capsys, ["check-robot", str(robot)], f"{robot}: colour: ")
    assert "`fallbench schema robot` lists the keys" in line
    assert main(["schema", "robot"]) == 0
    assert '"standing_posture_rad"' in capsys.readouterr().out


def test_the_icub_worked_example_passes_the_torque_command_check():
    """docs/robots.md's iCub: its URDF damping (1 N m s/rad on every joint) is integrated
    backward by MuJoCo and DART, explicitly by pybullet; the check predicts both."""
    pytest.importorskip("mujoco")
    pytest.importorskip("trimesh")
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.core.robot import Robot
    from fallbench.errors import InputError
    from fallbench.testing import check_torque_command

    try:
        robot = Robot.from_yaml(ROOT / "docs" / "examples" / "icub" / "robot.yaml")
        assert robot.urdf_path.exists()  # resolving the package raises InputError
    except InputError as exc:  # example-robot-data not installed
        pytest.skip(str(exc))
    sim = get_plugin_manager().simulator("mujoco")(robot, 0.001)
    check = check_torque_command(sim, robot)
    assert check.passed and check.value < 1e-6, check


def test_a_store_path_is_found_beside_the_scenario_from_any_working_directory(
        tmp_path, monkeypatch, capsys):
    """A relative file a controller parameter names: beside the scenario file first, then
    in the working directory (results land there)."""
    pytest.importorskip("placo")
    store = ROOT / "robots" / "fullsize" / "stores" / "tripod-fullsize-mujoco.json"
    (tmp_path / "stores").mkdir()
    shutil.copy(store, tmp_path / "stores" / "mine.json")
    path = write(tmp_path, controllers=[{"name": "tripod",
                                         "params": {"store": "stores/mine.json"}}])
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err
    from fallbench.config.loading import load_scenario

    spec = load_scenario(path).controller_specs()[0]
    assert spec.params["store"] == str((tmp_path / "stores" / "mine.json").resolve())
    (tmp_path / "stores" / "mine.json").unlink()
    line = one_line(capsys, ["validate", str(path)], f"{path}: controllers[0].params.store: ")
    assert "no store file" in line

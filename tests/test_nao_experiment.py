"""The paper's NAO experiment: steady pushes, the lean trigger, the trunk IMU metric,
robot-specific controller defaults and the NAO tripod.

Episodes here are short NAO episodes at a 2 ms step (the NAO stands and falls the same at
1 and 2 ms); a 20 N push held from the start tips it past 15 deg in about 0.2 s.
"""

from __future__ import annotations

import json
from pathlib import Path

import folders
import numpy as np
import pytest
import yaml

from fallbench.cli import main
from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.push import PushProfile
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
ENGINES = [n for n in ("mujoco", "pybullet", "dart")
           if n in MANAGER.registry("simulator").entries
           and MANAGER.registry("simulator").get(n).available]
needs_mujoco = pytest.mark.skipif("mujoco" not in ENGINES, reason="needs MuJoCo")

SLOW = {
    "name": "nao_slow", "robot": "nao", "simulators": ["mujoco"], "controllers": ["none"],
    "timestep_s": 0.002, "settle_s": 0.3, "duration_s": 0.6, "mcap": False,
    "push": {"kind": "steady", "magnitudes_N": [20.0], "angles_deg": [0.0]},
    "trigger": {"kind": "lean", "lean_deg": 15.0},
}


def scenario(**changes) -> Scenario:
    data = json.loads(json.dumps(SLOW))
    data.update(changes)
    return Scenario.model_validate(data)


def run_one(sc: Scenario):
    (spec,) = sc.episodes()
    result = EpisodeRunner(sc).run(spec)
    assert result.status == "ok", result.row["error"]
    return result


# Scenario validation -------------------------------------------------------------------
@pytest.mark.parametrize("push, trigger, field, words", [
    ({"kind": "slow"}, None, "push.kind", "'impulse' or 'steady'"),
    ({"rate_Nps": -2.0}, None, "push.rate_Nps", "greater than 0"),
    ({"kind": "impulse", "duration_s": 0.1, "rate_Nps": 5.0}, None, "push.rate_Nps",
     "steady"),
    ({"kind": "impulse"}, None, "push.duration_s", "needs a duration"),
    ({}, {"kind": "lean"}, "trigger.lean_deg", "threshold"),
    ({}, {"kind": "lean", "lean_deg": 120}, "trigger.lean_deg", "less than 90"),
    ({}, {"kind": "lean", "lean_deg": 0}, "trigger.lean_deg", "greater than 0"),
    ({}, {"kind": "lean", "lean_deg": ".inf"}, "trigger.lean_deg", "finite"),
    ({}, {"kind": "push_end", "lean_deg": 15}, "trigger.lean_deg", "only a lean trigger"),
    ({}, {"kind": "tilt"}, "trigger.kind", "'push_end' or 'lean'"),
    ({}, {"kind": "lean", "lean_degrees": 15}, "trigger.lean_degrees", "unknown key"),
    ({}, {"kind": "push_end"}, "trigger", "push that ends"),
])
def test_bad_push_and_trigger_fields_give_one_line_naming_the_field(
        tmp_path, capsys, push, trigger, field, words):
    data = json.loads(json.dumps(SLOW))
    data["push"].update(push)
    if trigger is not None:
        data["trigger"] = trigger
    path = tmp_path / "scenario.yaml"
    text = yaml.safe_dump(data, sort_keys=False).replace("'.inf'", ".inf")
    path.write_text(text)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f"{path}: {field}: "), err
    assert words in err, err


def test_trigger_shorthand_and_defaults():
    sc = scenario(trigger="push_end", push={"kind": "steady", "duration_s": 0.5,
                                            "magnitudes_N": [5], "angles_deg": [0]})
    assert sc.trigger.kind == "push_end"
    data = {k: v for k, v in SLOW.items() if k != "trigger"}
    data["push"] = {"duration_s": 0.1, "magnitudes_N": [5], "angles_deg": [0]}
    sc = Scenario.model_validate(data)
    assert (sc.push.kind, sc.trigger.kind) == ("impulse", "push_end")


def test_bad_robot_controller_defaults_name_robot_yaml(tmp_path, capsys):
    from fallbench.core.robot import Robot

    src = MANAGER.robot("nao")()
    meta = yaml.safe_load((src.root / "robot.yaml").read_text())
    meta["urdf"] = str(src.urdf_path)
    meta["controllers"]["tripod"]["max_step"] = 0.2
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(meta))
    robot = Robot.from_yaml(tmp_path / "robot.yaml")
    from fallbench.config.validate import check_scenario_plugins
    from fallbench.errors import InputError

    class Pm:  # the real registries, with this robot in place of nao
        def robot(self, name):
            return lambda: robot

        def registry(self, kind):
            reg = MANAGER.registry(kind)
            if kind != "robot":
                return reg

            class R:
                def load(self, name):
                    return lambda: robot
            return R()

    sc = scenario(controllers=["tripod"])
    with pytest.raises(InputError) as exc:
        check_scenario_plugins(sc, "s.yaml", Pm())
    (line,) = exc.value.lines
    assert line.startswith(f"{tmp_path / 'robot.yaml'}: controllers.tripod.max_step: "), line


def test_equal_joints_must_be_joints_of_the_groups(tmp_path):
    import shutil

    from fallbench.core.robot import Robot
    from fallbench.errors import InputError

    root = MANAGER.robot("nao")().root
    shutil.copy(root / "nao.urdf", tmp_path / "nao.urdf")
    meta = yaml.safe_load((root / "robot.yaml").read_text())
    meta["equal_joints"] = [["LHipYawPitch", "RHipYawPitsch"]]
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(meta))
    with pytest.raises(InputError, match="equal_joints.0.*RHipYawPitsch"):
        Robot.from_yaml(tmp_path / "robot.yaml")


# Pushes and triggers ---------------------------------------------------------------------
def test_push_profiles():
    ramp = PushProfile("steady", 10.0, 0.0, 0.001, rate_Nps=5.0)
    assert ramp.magnitude_at(0) == pytest.approx(0.0025)
    assert ramp.magnitude_at(999) == pytest.approx(4.9975)
    assert ramp.magnitude_at(10_000) == 10.0  # held at the magnitude
    assert sum(ramp.magnitude_at(j) for j in range(1000)) * 0.001 == pytest.approx(2.5)
    assert ramp.n_steps is None and ramp.stops_at_trigger
    impulse = PushProfile("impulse", 30.0, 30.0, 0.001, duration_s=0.1)
    assert [impulse.magnitude_at(j) for j in (-1, 0, 99, 100)] == [0.0, 30.0, 30.0, 0.0]
    assert impulse.force_W(0) == pytest.approx([30 * np.cos(np.pi / 6), -15.0, 0.0])
    assert not impulse.stops_at_trigger


@needs_mujoco
def test_lean_trigger_fires_at_the_threshold_and_the_steady_push_stops_there():
    rec = run_one(scenario()).record
    meta, dt = rec.meta, rec.timestep_s
    assert meta["trigger_s"] is not None
    tilt = rec["imu_tilt_deg"]
    k = int(np.argmin(np.abs(rec.time_s - meta["trigger_s"])))  # the state at the trigger
    assert rec.time_s[k] == pytest.approx(meta["trigger_s"])
    assert tilt[k] == pytest.approx(meta["trigger_lean_deg"])
    assert tilt[k] > 15.0 > tilt[k - 1]
    assert tilt[k] - 15.0 <= tilt[k] - tilt[k - 1]  # within one step of the threshold
    push = np.linalg.norm(rec["push_force_W"], axis=1)
    start = int(round(meta["push_start_s"] / dt))
    stop = int(round(meta["trigger_s"] / dt))  # the first step after the trigger
    assert np.all(push[start:stop] == pytest.approx(20.0))
    assert np.all(push[stop:] == 0.0) and np.all(push[:start] == 0.0)
    assert meta["push_end_s"] == pytest.approx(meta["trigger_s"])


@needs_mujoco
def test_a_ramp_rises_at_its_rate_until_the_trigger():
    sc = scenario(push={"kind": "steady", "rate_Nps": 40.0, "magnitudes_N": [30.0],
                        "angles_deg": [0.0]}, duration_s=1.2)
    result = run_one(sc)
    rec, row = result.record, result.row
    push = np.linalg.norm(rec["push_force_W"], axis=1)
    t_trig = row["trigger_s"]
    assert 0.0 < t_trig < 1.0
    assert row["push_duration_s"] == pytest.approx(t_trig)
    assert row["push_peak_N"] == pytest.approx(min(30.0, 40.0 * t_trig), abs=0.1)
    assert row["push_impulse_Ns"] == pytest.approx(
        sum(PushProfile.of(sc.push, 30.0, 0.0, 0.002).magnitude_at(j)
            for j in range(int(round(t_trig / 0.002)))) * 0.002)
    assert push[-1] == 0.0


# The IMU metric ------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ENGINES)
def test_imu_of_a_standing_robot_reads_g_up_and_no_acceleration(engine):
    sc = scenario(simulators=[engine], settle_s=0.5, duration_s=0.2, trigger="push_end",
                  push={"duration_s": 0.002, "magnitudes_N": [1e-6], "angles_deg": [0]})
    result = run_one(sc)
    rec = result.record
    late = rec.time_s > 0.4
    assert np.abs(rec["imu_acc_W"][late]).max() < 0.2  # m/s^2
    f = rec["imu_specific_force_B"][late]
    assert f == pytest.approx(np.tile([0.0, 0.0, 9.81], (len(f), 1)), abs=0.2)
    assert rec["imu_tilt_deg"][late].max() < 1.0
    assert result.row["peak_imu_accel_mps2"] == pytest.approx(9.81, abs=0.2)
    assert result.row["peak_trunk_accel_mps2"] < 0.2
    assert np.isnan(result.row["trigger_lean_deg"])


# The NAO tripod --------------------------------------------------------------------------
@needs_mujoco
def test_nao_tripod_lands_feet_then_hands_with_equal_hip_yaw_pitch(monkeypatch):
    from fallbench_controllers.tripod import Tripod

    commands = []
    real_command = Tripod.command

    def command(self, t_s, sim):
        cmd = real_command(self, t_s, sim)
        if cmd is not None:
            commands.append(cmd.q_des_rad.copy())
        return cmd

    monkeypatch.setattr(Tripod, "command", command)
    sc = scenario(controllers=["none", "tripod"], timestep_s=0.001, settle_s=0.5,
                  duration_s=1.4, push={"kind": "steady", "rate_Nps": 20.0,
                                        "magnitudes_N": [30.0], "angles_deg": [0.0]})
    runner = EpisodeRunner(sc)
    rows, records = {}, {}
    for spec in sc.episodes():
        result = runner.run(spec)
        assert result.status == "ok", result.row["error"]
        rows[spec.controller.display], records[spec.controller.display] = (
            result.row, result.record)
    tripod = rows["tripod"]
    assert tripod["landing_as_intended"] == "yes", (tripod["landing_detail"],
                                                    tripod["contact_order"])
    assert tripod["trigger_s"] == rows["none"]["trigger_s"]
    info = json.loads(tripod["controller_info"])
    assert info["params"]  # the robot.yaml defaults reached the controller
    # One motor on NAO: the IK (a hard equality) and the leg lock command equal angles.
    names = records["tripod"].joint_names
    q_des = np.array(commands)
    assert len(q_des) > 50
    left, right = names.index("LHipYawPitch"), names.index("RHipYawPitch")
    assert np.abs(q_des[:, left] - q_des[:, right]).max() < 1e-6
    assert np.abs(q_des[:, left]).max() > 1e-3  # and the IK does use the joint
    assert tripod["final_com_height_m"] > rows["none"]["final_com_height_m"]


def test_robot_defaults_reach_the_controller_and_scenario_params_win():
    pytest.importorskip("placo")
    nao = MANAGER.robot("nao")()
    cls = MANAGER.registry("controller").load("tripod")
    assert cls(nao).params.max_step_m == nao.meta.controllers["tripod"]["max_step_m"]
    assert cls(nao, {"max_step_m": 0.2}).params.max_step_m == 0.2
    full = MANAGER.robot("fullsize")()
    assert cls(full).params.max_step_m == 0.55  # the full-size robot keeps the defaults


def test_scenarios_validate():
    for name in ("nao_slow_push", "nao_push_sweep"):
        path = Path(__file__).resolve().parents[1] / "scenarios" / f"{name}.yaml"
        assert main(["validate", str(path)]) == 0


# Reports ---------------------------------------------------------------------------------
def _row(ctrl, imu, peak, push=30.0, order="r_foot;l_hand;r_hand", com=0.16, **extra):
    return folders.row(ctrl, push, peak, robot="nao", peak_imu_accel_mps2=imu,
                       contact_order=order, final_com_height_m=com,
                       initial_com_height_m=0.266, max_kinetic_energy_J=3.0, **extra)


def test_trunk_report_gives_the_ratios_and_the_verdict(tmp_path):
    learned = "store:tripod-nao-mujoco.json#30N_0deg@mujoco/nao"
    rows = [_row("none", 150.0, 500.0, order="head;torso", com=0.07),
            _row("knee", 140.0, 250.0), _row("tripod", 60.0, 200.0, params_source=learned)]
    sc = scenario(controllers=["none", "knee", "tripod"]).model_dump(mode="json")
    folder = folders.write_folder(tmp_path, rows, {**sc, "report": {"write": ["trunk"]}})
    assert main(["compare", str(folder)]) == 0
    md = (tmp_path / "nao.md").read_text()
    assert "tripod/none, peak IMU acceleration 0.40, 10 ms peak impact force 0.40" in md
    assert "both lower on 1 of 1 push(es) - **yes**" in md
    folders.write_folder(tmp_path / "off", rows, sc)  # off by default
    assert main(["compare", str(tmp_path / "off")]) == 0
    assert not (tmp_path / "off" / "nao.md").exists()


def test_table1_without_paper_numbers_shows_the_imu_and_a_robot_sized_tripod(tmp_path):
    learned = "store:tripod-nao-mujoco.json#x@mujoco/nao"
    rows = []
    for push in (22.67, 24.56):
        rows += [_row("tripod_initial", 100.0, 300.0, push=push),
                 _row("tripod", 50.0, 200.0, push=push, params_source=learned)]
    rows += [_row("none", 150.0, 500.0, push=22.67, order="head", com=0.07,
                  landing_as_intended="unchecked"),
             _row("none", 17.0, 0.0, push=24.56, order="", com=0.266,
                  landing_as_intended="unchecked")]
    sc = scenario(controllers=["none", "tripod"]).model_dump(mode="json")
    sc["push"] = {"duration_s": 0.1, "magnitudes_N": [22.67, 24.56], "angles_deg": [0]}
    folders.write_folder(tmp_path, rows, sc)
    assert main(["compare", str(tmp_path)]) == 0
    md = (tmp_path / "table1_mujoco.md").read_text()
    assert "paper none" not in md and "IMU learned/none" in md
    assert "| 22.67 | 0 | 500 | 300 | 200 | 0.60 | 0.40 |" in md
    assert "real tripods: 2 of 2" in md  # final CoM 0.16 m >= half of 0.266 m
    assert "does not fall from 1 push(es): 24.56 N 0 deg" in md


@needs_mujoco
def test_the_imu_series_are_saved_and_in_the_mcap(tmp_path):
    from fallbench.core.recording import EpisodeRecord
    from fallbench.run.mcap_io import read_mcap, write_episode_mcap

    result = run_one(scenario(duration_s=0.3))
    rec = result.record
    rec.save(tmp_path / "e.npz")
    back = EpisodeRecord.load(tmp_path / "e.npz")
    for key in ("imu_acc_W", "imu_specific_force_B", "imu_tilt_deg"):
        assert back[key].shape[0] == rec.n
    write_episode_mcap(tmp_path / "e.mcap", rec, MANAGER.robot("nao")().urdf_path)
    content = read_mcap(tmp_path / "e.mcap")
    assert content["schemas"]["/imu"] == "fallbench.IMU"
    first = content["first"]["/imu"]
    assert 0.0 < first["specific_force_norm"] < 20.0 and len(first["specific_force_B"]) == 3
    assert content["topics"]["/imu"] == content["topics"]["/com"]
    assert json.loads(content["metadata"]["episode"]["trigger_lean_deg"]) > 15.0

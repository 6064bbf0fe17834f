"""The tripod fall and the knee fall on every available engine, against no control."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.intent import check_landing
from fallbench.core.plugins import PluginManager
from fallbench.run.runner import EpisodeRunner

pytest.importorskip("placo")

MANAGER = PluginManager()
ENGINES = [n for n in ("mujoco", "pybullet", "dart")
           if n in MANAGER.registry("simulator").entries
           and MANAGER.registry("simulator").get(n).available]


def run(engine: str, controllers: list, push_N: float = 280.0, angle_deg: float = 0.0):
    sc = Scenario.model_validate(dict(
        name="t", robot="fullsize", simulators=[engine], controllers=controllers,
        timestep_s=0.001, settle_s=0.5, duration_s=2.5,
        push=dict(duration_s=0.1, magnitudes_N=[push_N], angles_deg=[angle_deg])))
    runner = EpisodeRunner(sc)
    return {spec.controller.display: runner.run(spec).row for spec in sc.episodes()}


@pytest.mark.parametrize("engine", ENGINES)
def test_tripod_lands_on_foot_then_hands_and_halves_the_impact(engine):
    rows = run(engine, ["none", "tripod"])
    none, tripod = rows["none"], rows["tripod"]
    assert tripod["status"] == "ok"
    assert tripod["landing_as_intended"] == "yes", (tripod["landing_detail"],
                                                    tripod["contact_order"])
    assert tripod["swing_foot"] == "r_foot"
    assert tripod["peak_force_10ms_N"] <= 0.75 * none["peak_force_10ms_N"]
    assert tripod["max_kinetic_energy_J"] <= 0.7 * none["max_kinetic_energy_J"]
    assert tripod["final_com_height_m"] > none["final_com_height_m"]


@pytest.mark.parametrize("engine", ENGINES)
def test_knee_fall_lands_on_the_knees_first(engine, robot):
    row = run(engine, ["knee"])["knee"]
    assert row["first_contact_body"] in (robot.link("left_knee"), robot.link("right_knee"))
    assert row["landing_as_intended"] == "yes", row["landing_detail"]
    assert row["swing_foot"] == ""  # the knee fall does not step


def test_intent_check_rejects_a_torso_landing():
    intent = PluginManager().controller("tripod")(PluginManager().robot("fullsize")()).intent()
    times = [1.0, 1.1, 1.2, 1.3]

    def order(text):
        return check_landing(intent, dict(zip(text.split(";"), times)))[0]

    assert order("l_foot;r_foot;l_hand;r_hand") == "yes"  # the stance foot may land
    assert order("r_foot;torso;l_hand;r_hand") == "no"
    assert order("l_hand;r_foot;r_hand") == "no"
    assert order("l_foot;l_hand;r_hand") == "no"  # the swing foot never landed


def test_tripod_records_gfpe_step_and_clips_an_unreachable_step():
    import json

    rows = run("mujoco", [{"name": "tripod", "label": "far",
                           "params": {"step_x_m": 2.0, "step_y_m": -0.1}}])
    info = json.loads(rows["far"]["controller_info"])
    assert info["step_clipped"] is True
    reach = np.hypot(info["step_x_m"] - 0.0, info["step_y_m"] - 0.085)
    assert reach == pytest.approx(0.55, abs=1e-6)  # clipped to the leg's reach
    assert info["gfpe_x_m"] > 0.05  # a forward push puts the GFPE ahead


def test_initial_step_is_the_midpoint_of_right_foot_and_gfpe():
    import json

    initial = {"name": "tripod", "params": {"parameters": "initial"}}
    row = run("mujoco", [initial])["tripod"]
    info = json.loads(row["controller_info"])
    assert row["params_source"] == "initial"
    assert info["step_clipped"] is False
    assert info["step_x_m"] == pytest.approx(0.5 * (0.0 + info["gfpe_x_m"]), abs=1e-9)
    assert info["step_y_m"] == pytest.approx(0.5 * (-0.085 + info["gfpe_y_m"]), abs=1e-9)


def test_contact_checks_use_the_robots_own_link_names(tmp_path):
    """A third-party robot names its links as it likes; its roles say which is which."""
    import shutil

    import yaml

    from fallbench.core.robot import Robot

    names = {"torso": "Chest", "pelvis": "Hips", "head": "Skull", "l_foot": "LFoot",
             "r_foot": "RFoot", "l_hand": "LHand", "r_hand": "RHand", "l_shank": "LShin",
             "r_shank": "RShin", "l_forearm": "LForearm"}
    src = PluginManager().robot("fullsize")()
    urdf = src.urdf_path.read_text()
    for old, new in names.items():
        urdf = urdf.replace(f'"{old}"', f'"{new}"')
    (tmp_path / "renamed.urdf").write_text(urdf)
    meta = yaml.safe_load(src.source.read_text())
    meta.update(name="renamed", urdf="renamed.urdf",
                roles={role: names.get(link, link) for role, link in meta["roles"].items()})
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(meta))
    shutil.copy(src.source, tmp_path / "original.yaml")
    robot = Robot.from_yaml(tmp_path / "robot.yaml")
    intent = PluginManager().controller("tripod")(robot).intent()
    assert check_landing(intent, {"LFoot": 1.0, "RFoot": 1.0, "LHand": 1.2, "RHand": 1.3}
                         )[0] == "yes"
    assert check_landing(intent, {"RFoot": 1.0, "LHand": 1.2, "Skull": 1.25, "RHand": 1.3}
                         )[0] == "no"
    assert check_landing(intent, {"RFoot": 1.0, "LForearm": 1.1, "LHand": 1.2, "RHand": 1.3}
                         )[0] == "no"


SHOULDER_ANGLES = [(0.0, 0.0), (37.5, 20.0), (60.0, 45.0), (-10.0, 5.0)]


def _hands_and_directions(robot, targets):
    """Where the hands are and where each straight arm points, the robot standing."""
    from fallbench.physics.kinematics import kinematics_for

    kin = kinematics_for(robot)
    posture = {**robot.standing_posture(),
               **{j: robot.straight_arm(j) for side in ("left", "right")
                  for j in robot.group(f"{side}_arm")}, **targets}
    q = kin.neutral_q(posture)
    q[:7] = kin.standing_q()[:7]
    pos, _ = kin.link_poses(q)
    names = robot.link_names
    out = {}
    for side in ("left", "right"):
        hand = pos[names.index(robot.link(f"{side}_hand"))]
        joint = robot.urdf.joint(robot.joint(f"{side}_arm", "shoulder_pitch"))
        d = hand - pos[names.index(joint.child)]
        out[side] = (hand, d / np.linalg.norm(d))
    return out


def test_the_paper_arm_direction():
    from fallbench_controllers.arms import arm_direction

    assert np.allclose(arm_direction(0, 0, "left"), [1, 0, 0])  # forward
    assert np.allclose(arm_direction(90, 0, "right"), [0, 0, 1])  # raised to the head
    assert np.allclose(arm_direction(0, 90, "left"), [0, 1, 0])  # out to the left
    assert np.allclose(arm_direction(0, 90, "right"), [0, -1, 0])


@pytest.mark.parametrize("pitch, roll", SHOULDER_ANGLES)
def test_pointed_shoulders_are_the_joint_offsets_on_the_full_size_robot(pitch, roll):
    """Its shoulder axes are the trunk's: the arms point along the paper's direction at
    the joint offsets, and pointing them changes nothing (its stores keep their meaning)."""
    from fallbench_controllers.arms import arm_direction, pointed_shoulders, shoulder_targets

    robot = MANAGER.robot("fullsize")()
    six = {f"{s}_shoulder_{k}_deg": v for s in ("left", "right")
           for k, v in (("pitch", pitch), ("roll", roll))}
    assert pointed_shoulders(robot, six) == shoulder_targets(robot, six)
    for side, (_, d) in _hands_and_directions(robot, shoulder_targets(robot, six)).items():
        assert np.allclose(d, arm_direction(pitch, roll, side), atol=1e-9)


@pytest.mark.parametrize("pitch, roll", SHOULDER_ANGLES[1:])
def test_pointed_shoulders_point_the_g1s_tilted_arms(pitch, roll):
    """The G1's shoulder pitch axis is tilted: at the joint offsets its arms point 10-26
    deg inward; pointed, along the paper's direction, the hands wider apart."""
    from fallbench_controllers.arms import arm_direction, pointed_shoulders, shoulder_targets

    if not MANAGER.registry("robot").get("g1").available:
        pytest.skip("the G1 comes from example-robot-data")
    robot = MANAGER.robot("g1")()
    six = {f"{s}_shoulder_{k}_deg": v for s in ("left", "right")
           for k, v in (("pitch", pitch), ("roll", roll))}
    offsets = _hands_and_directions(robot, shoulder_targets(robot, six))
    pointed = _hands_and_directions(robot, pointed_shoulders(robot, six))
    for side in ("left", "right"):
        want = arm_direction(pitch, roll, side)
        assert np.degrees(np.arccos(offsets[side][1] @ want)) > 5.0
        assert np.allclose(pointed[side][1], want, atol=1e-5)
    gap = {k: v["left"][0][1] - v["right"][0][1] for k, v in (("offsets", offsets),
                                                               ("pointed", pointed))}
    assert gap["pointed"] > gap["offsets"] + 0.05


def test_robots_whose_stores_predate_pointed_arms_keep_the_joint_offsets():
    from fallbench_controllers.tripod import Tripod

    for name in ("nao", "talos"):
        if not MANAGER.registry("robot").get(name).available:
            continue
        assert Tripod.resolved_params(MANAGER.robot(name)()).shoulder_angles == "joints"
    assert Tripod.resolved_params(MANAGER.robot("fullsize")()).shoulder_angles == "trunk"


def test_the_g1_lands_its_learned_tripod_on_a_diagonal_push():
    """A push that the G1 fell over sideways from with its arms as joint offsets (both
    hands right of its midline): with them pointed and compliant, and the shipped
    MuJoCo store, it stops on its feet and both hands with the CoM high."""
    if not MANAGER.registry("robot").get("g1").available or "mujoco" not in ENGINES:
        pytest.skip("needs the G1 (example-robot-data) and MuJoCo")
    sc = Scenario.model_validate(dict(
        name="t", robot="g1", simulators=["mujoco"], controllers=["none", "tripod"],
        timestep_s=0.001, settle_s=0.5, duration_s=3.0,
        push=dict(duration_s=0.1, magnitudes_N=[169.74], angles_deg=[30.0])))
    runner = EpisodeRunner(sc)
    rows = {spec.controller.display: runner.run(spec).row for spec in sc.episodes()}
    none, tripod = rows["none"], rows["tripod"]
    assert tripod["params_source"].startswith("store:tripod_compliant-g1-mujoco.json")
    assert tripod["landing_as_intended"] == "yes", tripod["landing_detail"]
    assert tripod["final_com_height_m"] >= 0.5 * tripod["initial_com_height_m"]
    assert tripod["peak_force_10ms_N"] <= 0.6 * none["peak_force_10ms_N"]


def test_a_slower_trunk_bend_keeps_the_g1_from_hopping_onto_its_stepping_foot():
    """The sized bend (55 deg over the swing's 0.28 s) throws the G1 up off its stance
    foot and its stepping foot lands from a hop; bent over 0.45 s (``trunk_bend_s``) it
    lands at a walking pace. The same push, parameters and engine (the G1's tripod as
    it was when this was measured: the sized weight shift, the waist bending)."""
    if not MANAGER.registry("robot").get("g1").available or "mujoco" not in ENGINES:
        pytest.skip("needs the G1 (example-robot-data) and MuJoCo")
    landing = {}
    for bend_s in (0.28, 0.45):
        sc = Scenario.model_validate(dict(
            name="t", robot="g1", simulators=["mujoco"], timestep_s=0.001, settle_s=0.5,
            duration_s=1.2, controllers=[{"name": "tripod", "params": {
                "parameters": "initial", "trunk_bend_s": bend_s, "weight_shift_m": None,
                "waist": "bends"}}],
            push=dict(duration_s=0.1, magnitudes_N=[169.74], angles_deg=[0.0])))
        (spec,) = sc.episodes()
        result = EpisodeRunner(sc).run(spec)
        assert result.status == "ok", result.row["error"]
        touchdown_s = json.loads(result.row["controller_info"])["touchdown_s"]
        rec = result.record
        k = int(np.searchsorted(rec["time_s"], touchdown_s))
        landing[bend_s] = float(rec["com_vel_W"][k, 2])  # m/s, + up
    assert landing[0.28] < -0.5, landing  # landing from a hop
    assert landing[0.45] > 0.5 * landing[0.28], landing


def test_a_held_waist_is_commanded_at_its_trigger_angles_and_the_hips_bend_the_trunk(
        monkeypatch):
    """``waist: held``: until the legs lock, every command holds the waist joints at
    their angles at the trigger, and the trunk still bends (the hips do it); with
    ``bends`` the IK moves the waist pitch."""
    if not MANAGER.registry("robot").get("g1").available or "mujoco" not in ENGINES:
        pytest.skip("needs the G1 (example-robot-data) and MuJoCo")
    from fallbench_controllers.tripod import Tripod

    commands = []
    real_command = Tripod.command

    def command(self, t_s, sim):
        cmd = real_command(self, t_s, sim)
        if cmd is not None and not self.legs_locked:
            commands[-1].append(cmd.q_des_rad.copy())
        return cmd

    monkeypatch.setattr(Tripod, "command", command)
    waist_moves, hip_moves = {}, {}
    for waist in ("bends", "held"):
        commands.append([])
        sc = Scenario.model_validate(dict(
            name="t", robot="g1", simulators=["mujoco"], timestep_s=0.001, settle_s=0.5,
            duration_s=1.0, controllers=[{"name": "tripod", "params": {
                "parameters": "initial", "waist": waist}}],
            push=dict(duration_s=0.1, magnitudes_N=[169.74], angles_deg=[0.0])))
        (spec,) = sc.episodes()
        runner = EpisodeRunner(sc)
        result = runner.run(spec)
        assert result.status == "ok", result.row["error"]
        names = result.record.joint_names
        q_des = np.array(commands[-1])
        assert len(q_des) > 50
        waist_idx = [names.index(j) for j in
                     ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")]
        hip = names.index("right_hip_pitch_joint")
        waist_moves[waist] = float(np.ptp(q_des[:, waist_idx], axis=0).max())
        hip_moves[waist] = float(np.ptp(q_des[:, hip]))
    assert waist_moves["held"] < 1e-9, waist_moves
    assert waist_moves["bends"] > 0.1, waist_moves  # rad
    assert hip_moves["held"] > hip_moves["bends"], hip_moves

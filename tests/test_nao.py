"""The NAO H25 model: generated URDF, published facts, fullsize joint conventions, the
hip yaw-pitch pair, standing torques within NAO's weak motors, and engine agreement.

The conformance suite runs on NAO through ``tests/test_conformance.py`` (every
registered robot on every simulator).
"""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest

from fallbench.core.plugins import PluginManager
from fallbench.core.urdf import parse_urdf
from fallbench.physics.kinematics import Kinematics

MANAGER = PluginManager()
ENGINES = [n for n in ("mujoco", "pybullet", "dart")
           if n in MANAGER.registry("simulator").entries
           and MANAGER.registry("simulator").get(n).available]
ROBOTS = ("fullsize", "nao")


@pytest.fixture(scope="module")
def nao():
    return MANAGER.robot("nao")()


@pytest.fixture(scope="module")
def nao_kin(nao):
    return Kinematics(nao)


def test_nao_is_registered_beside_fullsize():
    assert {"fullsize", "nao"} <= set(MANAGER.registry("robot").names())


def test_urdf_is_the_generators_output(nao):
    path = nao.root / "build_urdf.py"
    spec = importlib.util.spec_from_file_location("nao_build_urdf", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look themselves up there
    try:
        spec.loader.exec_module(module)
    finally:
        del sys.modules[spec.name]
    assert nao.urdf_path.read_text() == module.build(), "run python robots/nao/build_urdf.py"


def test_published_facts(nao, nao_kin):
    urdf = parse_urdf(nao.urdf_path)
    assert nao_kin.mass_kg == pytest.approx(5.19535, abs=1e-6)
    assert nao.total_mass_kg == pytest.approx(nao_kin.mass_kg, rel=1e-4)
    # Straight legs, arms hanging: the sole at z = 0.
    q = nao_kin.neutral_q({})
    q[2] = -nao_kin.lowest_collision_z(q)
    assert q[2] == pytest.approx(0.085 + 0.100 + 0.1029 + 0.04519)  # torso frame above sole
    pos, _ = nao_kin.link_poses(q)
    shoulder = pos[nao.link_names.index("l_shoulder_link")]
    assert shoulder[1:] == pytest.approx([0.098, 0.433], abs=1e-3)
    head = urdf.links[nao.link_names.index("head")].collisions[0]
    top = pos[nao.link_names.index("head")][2] + head.xyz[2] + head.size[0]
    assert top == pytest.approx(0.573, abs=0.005)
    # NAO's own zero posture has the arms forward: its CoM is about 0.298 m up.
    forward = {j: 0.0 for j in nao.joint_names}
    forward.update(LShoulderPitch=-math.pi / 2, RShoulderPitch=-math.pi / 2)
    q_fwd = nao_kin.neutral_q(forward)
    q_fwd[2] = q[2]
    assert nao_kin.com(q_fwd)[2] == pytest.approx(0.298, abs=0.01)
    limits = {j.name: j for j in urdf.joints}
    assert limits["LKneePitch"].effort_Nm == pytest.approx(3.023)
    assert limits["LWristYaw"].effort_Nm == pytest.approx(0.41)
    assert math.degrees(limits["RShoulderRoll"].upper_rad) == pytest.approx(18.0)


def test_collision_shapes_are_primitives_and_contact_links_have_them(nao):
    urdf = parse_urdf(nao.urdf_path)
    kinds = {c.kind for link in urdf.links for c in link.collisions}
    assert kinds <= {"box", "cylinder", "sphere"}
    by_name = {link.name: link for link in urdf.links}
    for role in ("trunk", "pelvis", "head", "left_foot", "right_foot", "left_hand",
                 "right_hand", "left_knee", "right_knee"):
        assert by_name[nao.link(role)].has_collision, role
    for foot in ("left_foot", "right_foot"):
        (sole,) = by_name[nao.link(foot)].collisions
        assert sole.kind == "box" and sole.size[:2] == pytest.approx((0.16, 0.09))


@pytest.mark.parametrize("robot_name", ROBOTS)
def test_joint_conventions_are_the_same_on_both_robots(robot_name):
    """What the controllers assume of the joint groups, checked by forward kinematics."""
    robot = MANAGER.robot(robot_name)()
    kin = Kinematics(robot)
    links = robot.link_names
    stand = robot.standing_posture()

    def where(link, **angles):
        posture = dict(stand, **angles)
        return kin.link_poses(kin.neutral_q(posture))[0][links.index(robot.link(link))]

    for side, s in (("left", 1.0), ("right", -1.0)):
        arm, leg = robot.group(f"{side}_arm"), robot.group(f"{side}_leg")
        hand, foot = f"{side}_hand", f"{side}_foot"
        # Tripod: pitch -(90 deg + p) points the straight arm forward (p = 0: horizontal).
        straight = {arm[1]: 0.0, arm[2]: 0.0}
        hang = where(hand, **{arm[0]: 0.0}, **straight)
        ahead = where(hand, **{arm[0]: -math.pi / 2}, **straight)
        assert ahead[0] - hang[0] > 0.1 * robot.meta.height_m
        assert ahead[2] > hang[2] + 0.1 * robot.meta.height_m
        # Roll: +roll moves the left arm outward, -roll the right arm.
        out = where(hand, **{arm[1]: s * 0.5})
        assert s * (out[1] - where(hand, **{arm[1]: 0.0})[1]) > 0
        # Knee fall: arm[2] is the elbow's flexion, negative brings the hand forward.
        assert where(hand, **{arm[2]: -1.0})[0] > where(hand, **{arm[2]: 0.0})[0] + 0.01
        # Legs: leg[2] hip pitch (negative: foot forward), leg[3] knee (positive bends:
        # foot back), leg[4] ankle pitch, leg[1] hip roll (positive: left leg outward).
        assert where(foot, **{leg[2]: -0.5})[0] > where(foot, **{leg[2]: 0.0})[0] + 0.05
        assert where(foot, **{leg[3]: 1.0})[0] < where(foot, **{leg[3]: 0.0})[0] - 0.05
        assert s * (where(foot, **{leg[1]: s * 0.3})[1] - where(foot)[1]) > 0.02


def test_equal_hip_yaw_pitch_angles_move_the_legs_mirror_symmetrically(nao, nao_kin):
    links = nao.link_names
    for angle in (-0.5, 0.3):
        q = nao_kin.neutral_q({"LHipYawPitch": angle, "RHipYawPitch": angle})
        pos, quat = nao_kin.link_poses(q)
        left, right = pos[links.index("l_foot")], pos[links.index("r_foot")]
        assert left == pytest.approx(right * [1.0, -1.0, 1.0], abs=1e-12)
        assert left[0] != pytest.approx(0.0, abs=1e-3)  # it pitches the leg too
        ql, qr = quat[links.index("l_foot")], quat[links.index("r_foot")]
        # A mirror in y maps quaternion (x, y, z, w) to (-x, y, -z, w).
        assert abs(np.dot(ql, qr * [-1.0, 1.0, -1.0, 1.0])) == pytest.approx(1.0)


@pytest.mark.parametrize("engine", ENGINES)
def test_standing_torques_stay_well_inside_naos_effort_limits(engine, nao, nao_kin):
    from fallbench.testing import _stand

    urdf = parse_urdf(nao.urdf_path)
    effort = np.array([urdf.joint(j).effort_Nm for j in nao.joint_names])
    kp = np.array([nao.gains(j).kp_Nm_per_rad for j in nao.joint_names])
    kd = np.array([nao.gains(j).kd_Nms_per_rad for j in nao.joint_names])
    q_stand = np.array([nao.standing_posture()[j] for j in nao.joint_names])
    sim = MANAGER.registry("simulator").get(engine).load()(nao, 0.001)
    _stand(sim, nao, nao_kin.standing_base_height())
    peak = np.zeros(len(q_stand))
    for _ in range(2000):
        sim.step()
        st = sim.state()
        tau = kp * (q_stand - st.joint_pos_rad) - kd * st.joint_vel_radps
        peak = np.maximum(peak, np.abs(tau))
    worst = int(np.argmax(peak / effort))
    assert peak[worst] < 0.25 * effort[worst], (nao.joint_names[worst], peak[worst])
    q = sim.state().joint_pos_rad
    hyp = [nao.joint_names.index(j) for j in ("LHipYawPitch", "RHipYawPitch")]
    assert abs(q[hyp[0]] - q[hyp[1]]) < 1e-3
    sim.close()


@pytest.mark.skipif(len(ENGINES) < 2, reason="needs two engines")
def test_engines_agree_on_a_no_control_fall():
    """A 30 N x 0.1 s push (NAO's ankles saturate): the same fall on every engine.

    Before the DART backend kept the damping correction outside the effort clip, DART's
    saturated ankles gave way and its head landed 0.25 s early.
    """
    from fallbench.config.scenario import Scenario
    from fallbench.run.runner import EpisodeRunner

    rows = {}
    for engine in ENGINES:
        sc = Scenario.model_validate(dict(
            name="t", robot="nao", simulators=[engine], controllers=["none"],
            timestep_s=0.001, settle_s=0.5, duration_s=1.5, mcap=False,
            push=dict(duration_s=0.1, magnitudes_N=[30.0], angles_deg=[0.0])))
        (spec,) = sc.episodes()
        rows[engine] = EpisodeRunner(sc).run(spec).row
    ref = rows[ENGINES[0]]
    for engine, row in rows.items():
        assert row["status"] == "ok", (engine, row["error"])
        assert row["first_contact_body"] == ref["first_contact_body"], engine
        assert row["first_contact_time_s"] == pytest.approx(ref["first_contact_time_s"],
                                                            abs=0.02), engine
        assert row["max_kinetic_energy_J"] == pytest.approx(ref["max_kinetic_energy_J"],
                                                            rel=0.05), engine

"""DART backend: model vs URDF and pinocchio, state convention, standing, pushes,
determinism, and a no-control fall compared with MuJoCo."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("dartpy")

from fallbench.config.scenario import Scenario  # noqa: E402
from fallbench.errors import DivergenceError  # noqa: E402
from fallbench.physics.kinematics import GRAVITY_MPS2  # noqa: E402
from fallbench.run.runner import EpisodeRunner  # noqa: E402
from fallbench_controllers.baselines import NoControl  # noqa: E402
from fallbench_dart.simulator import DartSimulator, rotvec_to_quat_xyzw  # noqa: E402

DT = 0.001


def scenario(simulators=("dart",), **overrides) -> Scenario:
    data = dict(name="t", robot="fullsize", simulators=list(simulators), controllers=["none"],
                timestep_s=DT, settle_s=0.5, duration_s=3.0,
                push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0]))
    data.update(overrides)
    return Scenario.model_validate(data)


@pytest.fixture(scope="module")
def standing_sim(robot, kin):
    sim = DartSimulator(robot, DT)
    sim.reset(kin.standing_base_height())
    return sim


def test_model_matches_urdf_and_pinocchio(robot, kin, standing_sim):
    sim = standing_sim
    sim.reset(kin.standing_base_height())
    assert sim.total_mass_kg() == pytest.approx(robot.total_mass_kg, rel=1e-3)
    assert sim.total_mass_kg() == pytest.approx(kin.mass_kg, rel=1e-3)
    q = kin.standing_q()
    np.testing.assert_allclose(sim.com_pos_W(), kin.com(q), atol=2e-3)
    pos, quat = kin.link_poses(q)
    for role in ("left_foot", "right_foot", "left_hand", "right_hand", "head"):
        link = robot.link(role)
        i = robot.link_names.index(link)
        p, qxyzw = sim.link_pose(link)
        np.testing.assert_allclose(p, pos[i], atol=1e-3)
        assert abs(np.dot(qxyzw, quat[i])) == pytest.approx(1.0, abs=1e-9)
    st = sim.state()
    assert st.time_s == 0.0
    np.testing.assert_allclose(st.base_pos_W, [0.0, 0.0, kin.standing_base_height()])
    np.testing.assert_allclose(st.base_quat_xyzw, [0.0, 0.0, 0.0, 1.0])


def test_report_lists_the_settings(robot):
    sim = DartSimulator(robot, 0.002, {"collision_detector": "ode", "friction": 0.8})
    rep = sim.report()
    assert rep["timestep_s"] == 0.002
    assert rep["gravity_W"] == [0.0, 0.0, -9.81]
    assert rep["friction"] == 0.8 and "min" in rep["friction_combination"]
    assert rep["restitution"] == 0.0
    assert rep["collision_detector"] == "ode"
    assert rep["lcp_solver"] == "DantzigBoxedLcpSolver"
    assert rep["deactivation"] is False and rep["self_collision"] is False
    assert rep["version"]
    shapes = [sim.skeleton.getShapeNode(i) for i in range(sim.skeleton.getNumShapeNodes())]
    colliding = [s for s in shapes if s.hasCollisionAspect()]
    assert colliding and all(s.getDynamicsAspect().getFrictionCoeff() == 0.8 for s in colliding)
    floor = sim.floor.getRootBodyNode().getShapeNode(0)
    assert floor.getDynamicsAspect().getFrictionCoeff() == 0.8
    for joint in robot.joint_names:
        j = sim.skeleton.getJoint(joint)
        assert j.areLimitsEnforced()
        assert j.getVelocityUpperLimit(0) == np.inf


def test_state_convention_matches_pinocchio(robot, kin, standing_sim):
    """Base pose and world-frame base velocities: every link's pose and velocity agree."""
    sim = standing_sim
    skel = sim.skeleton
    rng = np.random.default_rng(1)
    q = rng.normal(scale=0.4, size=skel.getNumDofs())
    q[3:6] += (0.3, -0.2, 1.5)
    v = rng.normal(size=skel.getNumDofs())
    skel.setPositions(q)
    skel.setVelocities(v)
    st = sim.state()
    np.testing.assert_allclose(np.linalg.norm(st.base_quat_xyzw), 1.0)
    q_pin = kin.q(st.base_pos_W, st.base_quat_xyzw, st.joint_pos_rad)
    v_pin = kin.v(st.base_quat_xyzw, st.base_linvel_W, st.base_angvel_W, st.joint_vel_radps)
    pin.forwardKinematics(kin.model, kin.data, q_pin, v_pin)
    pin.updateFramePlacements(kin.model, kin.data)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for link, fid in zip(robot.link_names, kin.frame_ids, strict=True):
        body = skel.getBodyNode(link)
        p, qxyzw = sim.link_pose(link)
        np.testing.assert_allclose(p, kin.data.oMf[fid].translation, atol=1e-9)
        twist = pin.getFrameVelocity(kin.model, kin.data, fid, frame)
        np.testing.assert_allclose(body.getLinearVelocity(), twist.linear, atol=1e-9)
        np.testing.assert_allclose(body.getAngularVelocity(), twist.angular, atol=1e-9)
    np.testing.assert_allclose(rotvec_to_quat_xyzw(np.zeros(3)), [0, 0, 0, 1])


def test_recording_matches_state_and_forces(robot, kin, standing_sim):
    sim = standing_sim
    sim.reset(kin.standing_base_height())
    sim.apply(NoControl(robot).reset(sim))
    sim.start_recording(30)
    for _ in range(20):
        sim.step()
    rec = sim.stop_recording()
    assert len(rec["time_s"]) == 20
    st = sim.state()
    assert rec["time_s"][-1] == pytest.approx(st.time_s) == pytest.approx(20 * DT)
    for key in ("base_pos_W", "base_quat_xyzw", "base_linvel_W", "base_angvel_W",
                "joint_pos_rad", "joint_vel_radps"):
        np.testing.assert_allclose(rec[key][-1], getattr(st, key), atol=1e-12)
    np.testing.assert_allclose(rec["contact_force_N"][-1], sim.contact_normal_forces())
    sim.step()  # not recorded once stopped
    assert sim.contact_normal_forces().sum() > 0


def test_standing_5s_weight_on_feet_and_no_drift(robot, kin):
    sim = DartSimulator(robot, DT)
    sim.reset(kin.standing_base_height())
    sim.apply(NoControl(robot).reset(sim))
    com0 = sim.com_pos_W()
    feet = [sim.link_names.index(robot.link(r)) for r in ("left_foot", "right_foot")]
    support = []
    for k in range(5000):
        sim.step()
        if k >= 4500:
            forces = sim.contact_normal_forces()
            support.append(forces[feet].sum())
            assert forces.sum() == pytest.approx(forces[feet].sum())
        if k % 500 == 0:
            assert sim.diverged() is None
    weight_N = robot.total_mass_kg * GRAVITY_MPS2
    assert np.mean(support) == pytest.approx(weight_N, rel=0.01)
    drift_m = np.linalg.norm((sim.com_pos_W() - com0)[:2])
    assert drift_m < 0.01
    st = sim.state()
    assert st.is_finite()
    # Left/right symmetric, and joints hold the posture (no chatter of the light links).
    assert forces[feet[0]] == pytest.approx(forces[feet[1]], rel=1e-6)
    assert np.abs(st.joint_vel_radps).max() < 0.05


def test_push_is_applied_at_the_com_every_step_until_removed(robot, kin):
    sim = DartSimulator(robot, DT)
    sim.reset(3.0)  # in the air: only gravity and the push act on the robot
    sim.apply(NoControl(robot).reset(sim))
    force = np.array([50.0, -20.0, 0.0])
    sim.set_external_force(robot.link("trunk"), force)
    for _ in range(100):
        sim.step()
    v = sim.skeleton.getCOMLinearVelocity()
    mass = sim.total_mass_kg()
    # (DART's integration conserves momentum to ~1e-5 here; one step's push would be 1e-2)
    np.testing.assert_allclose(v[:2], force[:2] * 100 * DT / mass, rtol=1e-4)
    assert v[2] == pytest.approx(-GRAVITY_MPS2 * 100 * DT, rel=1e-4)
    assert np.abs(sim.state().joint_vel_radps).max() < 0.1  # the PD holds, no chatter
    sim.set_external_force(robot.link("trunk"), None)
    for _ in range(50):
        sim.step()
    np.testing.assert_allclose(sim.skeleton.getCOMLinearVelocity()[:2], v[:2], rtol=1e-6)
    assert not sim.contact_normal_forces().any()


def test_same_inputs_give_identical_outputs(robot):
    sc = scenario(duration_s=1.2,
                  push=dict(duration_s=0.1, magnitudes_N=[280, 200], angles_deg=[0, 30]))
    first, *others = sc.episodes()
    runner = EpisodeRunner(sc)
    a = runner.run(first)
    runner.run(others[-1])  # another fall in the same simulator instance
    b = runner.run(first)
    c = EpisodeRunner(sc).run(first)
    assert a.status == b.status == c.status == "ok"
    for rec in (a.record, b.record, c.record):
        rec.materialise()  # the lazy link poses too
    for key, value in a.record.arrays.items():
        np.testing.assert_array_equal(value, b.record.arrays[key], err_msg=key)
        np.testing.assert_array_equal(value, c.record.arrays[key], err_msg=key)


def test_none_falls_at_280N_like_mujoco(robot):
    pytest.importorskip("mujoco")
    sc = scenario(simulators=("dart", "mujoco"))
    runner = EpisodeRunner(sc)
    rows = {spec.simulator: runner.run(spec).row for spec in sc.episodes()}
    dart, mj = rows["dart"], rows["mujoco"]
    print({k: (dart[k], mj[k]) for k in (
        "max_kinetic_energy_J", "first_contact_body", "first_contact_time_s", "impulse_Ns",
        "peak_force_N", "peak_force_10ms_N")})
    assert dart["status"] == "ok"
    assert dart["final_com_height_m"] < 0.35  # it fell (standing CoM is 0.70 m)
    assert dart["first_contact_body"] not in ("", robot.link("left_foot"),
                                              robot.link("right_foot"))
    assert 0 < dart["peak_force_10ms_N"] <= dart["peak_force_N"]
    assert dart["max_kinetic_energy_J"] == pytest.approx(mj["max_kinetic_energy_J"], rel=0.05)
    assert dart["first_contact_body"] == mj["first_contact_body"]
    assert abs(dart["first_contact_time_s"] - mj["first_contact_time_s"]) < 0.020
    assert dart["impulse_Ns"] == pytest.approx(mj["impulse_Ns"], rel=0.10)


def test_divergence_is_raised(robot, kin):
    sim = DartSimulator(robot, DT)
    sim.reset(kin.standing_base_height())
    sim.apply(NoControl(robot).reset(sim))
    sim.set_external_force(robot.link("trunk"), np.array([1e9, 0.0, 0.0]))
    with pytest.raises(DivergenceError, match="dart"):
        for _ in range(200):
            sim.step()
            sim.check()

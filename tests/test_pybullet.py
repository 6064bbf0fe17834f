"""PyBullet backend: model, conventions, standing, determinism, a fall, and MuJoCo parity."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from fallbench.config.scenario import ControllerSpec, EpisodeSpec, Scenario  # noqa: E402
from fallbench.core.plugins import get_plugin_manager  # noqa: E402
from fallbench.core.robot import Robot  # noqa: E402
from fallbench.errors import DivergenceError  # noqa: E402
from fallbench.physics.kinematics import GRAVITY_MPS2, Kinematics  # noqa: E402
from fallbench.run.runner import EpisodeRunner  # noqa: E402
from fallbench_controllers.baselines import NoControl  # noqa: E402
from fallbench_pybullet.simulator import PybulletSimulator, _holding_links  # noqa: E402

DT = 0.001
RAW = ("time_s", "base_pos_W", "base_quat_xyzw", "base_linvel_W", "base_angvel_W",
       "joint_pos_rad", "joint_vel_radps", "contact_force_N")


def scenario(**overrides) -> Scenario:
    data = dict(name="t", robot="fullsize", simulators=["pybullet"], controllers=["none"],
                timestep_s=DT, settle_s=0.5, duration_s=3.0, mcap=False,
                push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0]))
    data.update(overrides)
    return Scenario.model_validate(data)


@pytest.fixture
def sim(robot, kin):
    s = PybulletSimulator(robot, DT)
    s.reset(kin.standing_base_height())
    yield s
    s.close()


def _same_quat(a, b, atol):
    return np.allclose(a, b, atol=atol) or np.allclose(a, -np.asarray(b), atol=atol)


def test_mass_and_report(robot, sim):
    assert sim.total_mass_kg() == pytest.approx(robot.total_mass_kg, rel=1e-3)
    report = sim.report()
    assert report["timestep_s"] == DT
    assert report["engine_timestep_s"] == pytest.approx(DT / report["substeps"])
    # the implicit PD (the default): the explicit PD's 4 substeps (the wrists need them
    # at 1 ms) become 2, where the wrists' implicit damping ratio is 3.1
    assert report["pd_integration"] == "implicit"
    assert report["substeps"] == 2
    assert report["substeps_auto"]["sized_for"] == "implicit damping"
    explicit = PybulletSimulator(robot, DT, {"pd_integration": "explicit"})
    assert explicit.report()["substeps"] == 4
    assert explicit.report()["substeps_auto"]["sized_for"] == "explicit PD"
    explicit.close()
    assert report["gravity_mps2"] == pytest.approx(GRAVITY_MPS2)
    assert report["num_sub_steps"] == 0
    assert report["solver_iterations"] == sim.settings.solver_iterations
    assert report["contact_model"] == "rigid LCP (sequential impulse)"
    assert "product" in report["friction_combination"]


def test_the_implicit_pd_changes_nothing_where_the_explicit_pd_needs_at_most_2_substeps():
    """NAO's explicit PD needs 2 substeps: with the implicit PD it runs the same 2, no
    joint is over the limit there, so a push is the explicit PD's bit for bit."""
    nao = get_plugin_manager().robot("nao")()
    runs = []
    for settings in ({}, {"pd_integration": "explicit"}):
        sim = PybulletSimulator(nao, DT, settings)
        assert sim.report()["substeps"] == 2 and not sim._implicit_joints.any()
        sim.reset(Kinematics(nao).standing_base_height())
        sim.apply(NoControl(nao).reset(sim))
        sim.set_external_force(nao.link("trunk"), np.array([30.0, 0.0, 0.0]))
        for _ in range(300):
            sim.step()
        runs.append(sim.state())
        sim.close()
    for key in ("base_pos_W", "joint_pos_rad", "joint_vel_radps"):
        np.testing.assert_array_equal(getattr(runs[0], key), getattr(runs[1], key))


def test_standing_com_and_link_poses_match_pinocchio(robot, kin, sim):
    q = kin.standing_q()
    np.testing.assert_allclose(sim.com_pos_W(), kin.com(q), atol=2e-3)
    st = sim.state()
    np.testing.assert_allclose(st.base_pos_W, [0.0, 0.0, kin.standing_base_height()],
                               atol=1e-9)  # the link origin, not the pelvis CoM
    np.testing.assert_allclose(st.base_quat_xyzw, [0.0, 0.0, 0.0, 1.0], atol=1e-9)
    pos, quat = kin.link_poses(q)
    for role in ("left_foot", "right_foot", "left_hand", "right_hand", "head", "pelvis"):
        i = robot.link_names.index(robot.link(role))
        p, r = sim.link_pose(robot.link(role))
        np.testing.assert_allclose(p, pos[i], atol=1e-3)
        assert _same_quat(r, quat[i], 1e-6)


def test_state_conventions_in_flight_match_pinocchio(robot, kin):
    """Mid-air with a push: link poses, CoM and CoM velocity from the state agree with the
    engine, and the re-applied push gives exactly the momentum F t (no contacts)."""
    import pinocchio as pin

    sim = PybulletSimulator(robot, DT)
    sim.reset(3.0)
    sim.apply(NoControl(robot).reset(sim))
    force = np.array([200.0, 50.0, 0.0])
    sim.set_external_force(robot.link("trunk"), force)
    n = 200
    for _ in range(n):
        sim.step()
    st = sim.state()
    q = kin.q(st.base_pos_W, st.base_quat_xyzw, st.joint_pos_rad)
    v = kin.v(st.base_quat_xyzw, st.base_linvel_W, st.base_angvel_W, st.joint_vel_radps)
    np.testing.assert_allclose(sim.com_pos_W(), kin.com(q), atol=1e-6)
    pos, quat = kin.link_poses(q)
    for i, link in enumerate(robot.link_names):
        p, r = sim.link_pose(link)
        np.testing.assert_allclose(p, pos[i], atol=1e-5)
        assert _same_quat(r, quat[i], 1e-5)
    pin.centerOfMass(kin.model, kin.data, q, v)
    momentum = sim.total_mass_kg() * kin.data.vcom[0][:2]
    np.testing.assert_allclose(momentum, force[:2] * n * DT, rtol=1e-3)
    sim.close()


def test_standing_5s_weight_on_feet_no_drift_no_chatter(robot, kin, sim):
    sim.apply(NoControl(robot).reset(sim))
    com0 = sim.com_pos_W()
    feet = [sim.link_names.index(robot.link(r)) for r in ("left_foot", "right_foot")]
    support, speed = [], 0.0
    for k in range(5000):
        sim.step()
        if k >= 4500:
            support.append(sim.contact_normal_forces()[feet].sum())
            speed = max(speed, np.abs(sim.state().joint_vel_radps).max())
    weight_N = sim.total_mass_kg() * GRAVITY_MPS2
    assert np.mean(support) == pytest.approx(weight_N, rel=0.01)
    drift_m = np.linalg.norm((sim.com_pos_W() - com0)[:2])
    assert drift_m < 0.01
    assert speed < 0.1  # no PD limit cycle (the explicit PD at one substep: below)
    assert sim.diverged() is None


@pytest.mark.parametrize("integration, chatters", [("explicit", True), ("implicit", False)])
def test_the_explicit_pd_at_one_substep_chatters(robot, kin, integration, chatters):
    """Why 'auto' takes 4 substeps for the explicit PD: at 1 ms the wrists (kd 3, I_eff
    5e-4 kg m^2: kd h / I = 6 > 2) sit in a limit cycle while standing; with their
    damping integrated implicitly they do not."""
    sim = PybulletSimulator(robot, DT, {"pd_integration": integration, "substeps": 1})
    sim.reset(kin.standing_base_height())
    sim.apply(NoControl(robot).reset(sim))
    speed = 0.0
    for k in range(1000):
        sim.step()
        if k >= 500:
            speed = max(speed, np.abs(sim.state().joint_vel_radps).max())
    assert (speed > 5.0) == chatters, speed
    sim.close()


def test_fast_recording_matches_state_and_forces(robot, sim):
    sim.apply(NoControl(robot).reset(sim))
    sim.start_recording(60)
    for _ in range(50):
        sim.step()
    rec = sim.stop_recording()
    assert len(rec["time_s"]) == 50
    st = sim.state()
    assert rec["time_s"][-1] == pytest.approx(st.time_s)
    for key in ("base_pos_W", "base_quat_xyzw", "base_linvel_W", "base_angvel_W",
                "joint_pos_rad", "joint_vel_radps"):
        np.testing.assert_allclose(rec[key][-1], getattr(st, key), atol=1e-12)
    np.testing.assert_allclose(rec["contact_force_N"][-1], sim.contact_normal_forces(),
                               atol=1e-9)


def test_simulators_are_independent(robot, kin):
    heavy = PybulletSimulator(robot, DT, {"gravity_mps2": 20.0})
    light = PybulletSimulator(robot, DT)
    for s in (heavy, light):
        s.reset(2.0)
    for _ in range(100):
        heavy.step()
    assert light.time_s == 0.0
    assert light.state().base_pos_W[2] == pytest.approx(2.0, abs=1e-12)
    for _ in range(100):
        light.step()
    drop = [2.0 - s.state().base_pos_W[2] for s in (heavy, light)]
    assert drop[0] == pytest.approx(0.5 * 20.0 * 0.1**2, rel=0.05)
    assert drop[1] == pytest.approx(0.5 * GRAVITY_MPS2 * 0.1**2, rel=0.05)
    heavy.close()
    light.close()


@pytest.mark.parametrize("controller", ["none", "limp"])
def test_reset_after_a_fall_reproduces_a_fresh_simulator(controller):
    """The limp robot collapses onto its feet near the start: old contacts must not leak."""
    sc = scenario(controllers=[controller], settle_s=0.3, duration_s=1.2)
    spec = sc.episodes()[0]
    runner = EpisodeRunner(sc)
    first, again = runner.run(spec).record, runner.run(spec).record
    fresh = EpisodeRunner(sc).run(spec).record
    assert first.n == again.n == fresh.n > 0
    for key in RAW:
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)
        np.testing.assert_array_equal(first[key], fresh[key], err_msg=key)


def test_divergence_is_raised(robot, sim):
    sim.apply(NoControl(robot).reset(sim))
    sim.set_external_force(robot.link("trunk"), np.array([1e9, 0.0, 0.0]))
    with pytest.raises(DivergenceError):
        for _ in range(200):
            sim.step()
            sim.check()


@pytest.fixture(scope="module")
def push_rows():
    """The `none` controller, 280 N forward for 0.1 s, on pybullet (and MuJoCo if present)."""
    try:
        import mujoco  # noqa: F401

        sims = ["pybullet", "mujoco"]
    except ImportError:
        sims = ["pybullet"]
    sc = scenario(simulators=sims)
    runner = EpisodeRunner(sc)
    return {spec.simulator: runner.run(spec).row for spec in sc.episodes()}


def test_none_falls_at_280N_and_first_contact_is_not_a_foot(robot, push_rows):
    row = push_rows["pybullet"]
    assert row["status"] == "ok", row["error"]
    assert row["final_com_height_m"] < 0.35  # it fell (standing CoM is 0.70 m)
    assert row["first_contact_body"] not in ("", robot.link("left_foot"),
                                             robot.link("right_foot"))
    assert row["impulse_Ns"] > 100
    assert 0 < row["peak_force_10ms_N"] <= row["peak_force_N"]


def test_fall_matches_mujoco(push_rows):
    if "mujoco" not in push_rows:
        pytest.skip("mujoco not installed")
    pb, mj = push_rows["pybullet"], push_rows["mujoco"]
    assert mj["status"] == "ok"
    assert pb["max_kinetic_energy_J"] == pytest.approx(mj["max_kinetic_energy_J"], rel=0.05)
    assert pb["first_contact_body"] == mj["first_contact_body"]
    assert abs(pb["first_contact_time_s"] - mj["first_contact_time_s"]) < 0.020
    assert pb["impulse_Ns"] == pytest.approx(mj["impulse_Ns"], rel=0.10)


def test_custom_robot_with_rotated_base_inertia(tmp_path, robot):
    """The base CoM frame may be offset *and* rotated: the state still is the link origin."""
    urdf = robot.urdf_path.read_text()
    old = '<inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="8"/>'
    assert old in urdf
    new = '<inertial><origin xyz="0.01 -0.02 0.03" rpy="0.3 -0.2 0.1"/><mass value="8"/>'
    (tmp_path / "r.urdf").write_text(urdf.replace(old, new, 1))
    rotated = Robot(robot.meta.model_copy(update={"urdf": "r.urdf"}), tmp_path)
    kin = Kinematics(rotated)
    sim = PybulletSimulator(rotated, DT, {"substeps": 1})
    sim.reset(kin.standing_base_height())
    st = sim.state()
    np.testing.assert_allclose(st.base_pos_W, [0.0, 0.0, kin.standing_base_height()],
                               atol=1e-9)
    assert _same_quat(st.base_quat_xyzw, [0.0, 0.0, 0.0, 1.0], 1e-9)
    np.testing.assert_allclose(sim.com_pos_W(), kin.com(kin.standing_q()), atol=1e-9)
    sim.start_recording(10)
    for _ in range(10):
        sim.step()
    rec = sim.stop_recording()
    st = sim.state()
    np.testing.assert_allclose(rec["base_pos_W"][-1], st.base_pos_W, atol=1e-12)
    np.testing.assert_allclose(rec["base_linvel_W"][-1], st.base_linvel_W, atol=1e-12)
    sim.close()


def test_conformance_suite(robot):
    testing = pytest.importorskip("fallbench.testing")
    testing.assert_conformant(PybulletSimulator, robot)


def test_the_implicit_pd_keeps_a_landed_hand_s_wrist_implicit():
    """A sphere hand on the floor touches at one point and can still turn about it, so
    its wrist's damping stays implicit: at 2 substeps (wrist ratio 3.1) the explicit one
    sat in a limit cycle at about 20 rad/s once the tripod's hands had landed."""
    runner = EpisodeRunner(scenario(controllers=["tripod"],
                                    engine={"pybullet": {"pd_integration": "implicit"}},
                                    push=dict(duration_s=0.1, magnitudes_N=[240],
                                              angles_deg=[0])))
    spec = EpisodeSpec("pybullet", ControllerSpec(name="tripod",
                                                  params={"parameters": "initial"}),
                       240.0, 0.0, DT)
    result = runner.run(spec, link_poses=False)
    assert result.row["landing_as_intended"] == "yes"
    names = runner.simulator("pybullet").joint_names
    qd = result.record.arrays["joint_vel_radps"][-500:]  # the last 0.5 s, hands down
    wrists = [names.index(w) for w in ("l_wrist", "r_wrist")]
    assert np.abs(qd[:, wrists]).max() < 5.0


def test_a_link_holds_only_at_two_loaded_points():
    """A foot on its toe edge whose other end has lifted keeps one loaded point and a
    point the solver left without force: it can still roll about the loaded one, so its
    ankle stays implicit (counted as holding, the landed tripod's foot rocked at 6 rad/s
    and never came to rest at 2 substeps)."""
    foot, hand = 7, 12
    assert _holding_links([foot, foot, hand], [239.3, 0.0, 141.8]) == frozenset()
    assert _holding_links([foot, foot, hand], [189.0, 60.9, 108.4]) == {foot}
    assert _holding_links([hand, hand], [0.0, 0.0]) == frozenset()

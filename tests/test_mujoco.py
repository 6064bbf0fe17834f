"""MuJoCo backend: standing, a no-control fall, divergence handling."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from fallbench.config.scenario import Scenario  # noqa: E402
from fallbench.errors import DivergenceError  # noqa: E402
from fallbench.physics.kinematics import GRAVITY_MPS2  # noqa: E402
from fallbench.run.runner import EpisodeRunner  # noqa: E402
from fallbench_controllers.baselines import NoControl  # noqa: E402
from fallbench_mujoco.simulator import MujocoSimulator  # noqa: E402


def scenario(**overrides) -> Scenario:
    data = dict(name="t", robot="fullsize", simulators=["mujoco"], controllers=["none"],
                timestep_s=0.001, settle_s=0.5, duration_s=3.0,
                push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0]))
    data.update(overrides)
    return Scenario.model_validate(data)


def test_model_matches_urdf_and_pinocchio(robot, kin):
    sim = MujocoSimulator(robot, 0.001)
    assert sim.total_mass_kg() == pytest.approx(robot.total_mass_kg, rel=1e-3)
    sim.reset(kin.standing_base_height())
    np.testing.assert_allclose(sim.com_pos_W(), kin.com(kin.standing_q()), atol=1e-6)
    assert sim.report()["timestep_s"] == 0.001


def test_standing_5s_weight_on_feet_and_no_drift(robot, kin):
    sim = MujocoSimulator(robot, 0.001)
    sim.reset(kin.standing_base_height())
    sim.apply(NoControl(robot).reset(sim))
    com0 = sim.com_pos_W()
    feet = [sim.link_names.index(robot.link(r)) for r in ("left_foot", "right_foot")]
    support = []
    for k in range(5000):
        sim.step()
        if k >= 4500:
            support.append(sim.contact_normal_forces()[feet].sum())
    weight_N = robot.total_mass_kg * GRAVITY_MPS2
    assert np.mean(support) == pytest.approx(weight_N, rel=0.01)
    drift_m = np.linalg.norm((sim.com_pos_W() - com0)[:2])
    assert drift_m < 0.01
    assert sim.state().is_finite()


def test_none_falls_at_280N_and_first_contact_is_not_a_foot(robot):
    sc = scenario()
    result = EpisodeRunner(sc).run(sc.episodes()[0])
    row = result.row
    assert row["status"] == "ok"
    assert row["final_com_height_m"] < 0.35  # it fell (standing CoM is 0.70 m)
    assert row["first_contact_body"] not in ("", robot.link("left_foot"),
                                             robot.link("right_foot"))
    assert row["impulse_Ns"] > 100
    assert 0 < row["peak_force_10ms_N"] <= row["peak_force_N"]


def test_divergence_is_recorded_and_raised(robot, kin):
    sim = MujocoSimulator(robot, 0.001)
    sim.reset(kin.standing_base_height())
    sim.apply(NoControl(robot).reset(sim))
    sim.set_external_force(robot.link("trunk"), np.array([1e9, 0.0, 0.0]))
    with pytest.raises(DivergenceError):
        for _ in range(200):
            sim.step()
            sim.check()


def test_diverging_episode_is_marked_and_the_sweep_goes_on():
    sc = scenario(push=dict(duration_s=0.1, magnitudes_N=[1e9, 280], angles_deg=[0]),
                  duration_s=0.5)
    runner = EpisodeRunner(sc)
    first, second = (runner.run(spec) for spec in sc.episodes())
    assert first.status == "diverged"
    assert "mujoco" in first.row["error"]
    assert second.status == "ok"

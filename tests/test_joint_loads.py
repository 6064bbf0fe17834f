"""Joint loads: every engine records the actuator torque of every step (the PD output
clipped to the effort limit), and the metrics report the worst joint against its limit."""

from __future__ import annotations

import numpy as np
import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if MANAGER.registry("simulator").get(e).available]


def _episode(engine: str, controller: str = "none", push_N: float = 280.0):
    scenario = Scenario.model_validate(dict(
        name="loads", robot="fullsize", simulators=[engine], controllers=[controller],
        timestep_s=0.001, settle_s=0.3, duration_s=1.5, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[push_N], angles_deg=[0])))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    return runner, runner.run(scenario.episodes()[0])


@pytest.mark.parametrize("engine", ENGINES)
def test_torques_are_the_clipped_pd_law(engine):
    runner, result = _episode(engine)
    rec, robot = result.record, runner.robot
    tau = rec["joint_torque_Nm"]
    effort = np.array([robot.urdf.joint(j).effort_Nm for j in robot.joint_names])
    assert tau.shape == (rec.n, len(robot.joint_names)) and np.isfinite(tau).all()
    assert np.all(np.abs(tau) <= effort * (1 + 1e-9))
    # Standing still before the push: the law at the recorded state, kp (q* - q) - kd qd,
    # up to the step's own motion (the engines evaluate it at the step's start).
    q_stand = np.array([robot.standing_posture()[j] for j in robot.joint_names])
    kp = np.array([robot.gains(j).kp_Nm_per_rad for j in robot.joint_names])
    kd = np.array([robot.gains(j).kd_Nms_per_rad for j in robot.joint_names])
    k = int(0.25 / rec.timestep_s)
    law = np.clip(kp * (q_stand - rec["joint_pos_rad"][k - 1])
                  - kd * rec["joint_vel_radps"][k - 1], -effort, effort)
    assert np.allclose(tau[k], law, atol=0.02 * effort.max())
    assert result.row["peak_joint_torque_joint"] in robot.joint_names
    assert 0.0 < result.row["peak_joint_torque_fraction"] <= 1.0 + 1e-9


@pytest.mark.parametrize("engine", ENGINES)
def test_a_limp_robot_applies_no_torque(engine):
    _, result = _episode(engine, "limp")
    rec = result.record
    start = int(round(rec.meta["trigger_s"] / rec.timestep_s)) + 1
    assert np.abs(rec["joint_torque_Nm"][start:]).max() == 0.0


def test_the_worst_joint_and_its_time_at_the_limit():
    from fallbench.metrics.builtin import joints

    runner, result = _episode(ENGINES[0])

    class Episode:
        record, robot, start, dt = result.record, runner.robot, 0, result.record.timestep_s

    rec = Episode.record
    effort = np.array([runner.robot.urdf.joint(j).effort_Nm for j in rec.joint_names])
    tau = np.zeros((rec.n, len(effort)))
    tau[100:130, 3] = -effort[3]  # 30 steps at the limit, negative
    tau[200, 5] = 0.5 * effort[5]
    rec.arrays["joint_torque_Nm"] = tau
    out = joints(Episode)
    assert out["peak_joint_torque_joint"] == rec.joint_names[3]
    assert out["peak_joint_torque_fraction"] == pytest.approx(1.0)
    assert out["peak_joint_torque_Nm"] == pytest.approx(effort[3])
    assert out["time_at_effort_limit_s"] == pytest.approx(30 * rec.timestep_s)


def test_the_recording_has_a_torque_topic(tmp_path):
    from fallbench.run.mcap_io import read_mcap, write_episode_mcap

    runner, result = _episode(ENGINES[0])
    path = tmp_path / "e.mcap"
    write_episode_mcap(path, result.record, runner.robot.urdf_path)
    topics = read_mcap(path)["topics"]
    assert "/joint_torques" in topics

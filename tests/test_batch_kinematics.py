"""The batched kinematics (fallbench.physics.batch) against pinocchio step by step: the
same CoM, CoM velocity, kinetic energy, IMU motion and link poses on recorded falls of
every robot, and the same metrics."""

from __future__ import annotations

import numpy as np
import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.physics.batch import batch_model
from fallbench.run.runner import EpisodeRunner

pytest.importorskip("mujoco")
MANAGER = PluginManager()
ROBOTS = [r for r in ("fullsize", "nao", "g1", "talos")
          if MANAGER.registry("robot").get(r).available]


def _fall(robot: str, controller: str = "none", angle_deg: float = 20.0):
    mass = MANAGER.robot(robot)().total_mass_kg
    scenario = Scenario.model_validate(dict(
        name="batch", robot=robot, simulators=["mujoco"], controllers=[controller],
        timestep_s=0.001, settle_s=0.3, duration_s=2.0, mcap=False,
        push=dict(duration_s=0.1, magnitudes_N=[round(300 * mass / 55, 2)],
                  angles_deg=[angle_deg])))
    runner = EpisodeRunner(scenario, manager=MANAGER)
    return runner, runner.run(scenario.episodes()[0])


@pytest.mark.parametrize("robot", ROBOTS)
def test_batched_series_equal_pinocchio(robot):
    runner, result = _fall(robot)
    kin, rec = runner.kin, result.record
    assert kin._batch is not None  # every built-in robot's joints are supported
    fid = kin.frame_ids[rec.link_index(runner.robot.link("imu"))]
    for batched, reference in zip(kin.series(rec, fid), kin.series(rec, fid, batched=False),
                                  strict=True):
        scale = max(1.0, float(np.max(np.abs(reference))))
        assert np.max(np.abs(batched - reference)) <= 1e-12 * scale
    rows = np.arange(0, rec.n, 50)
    for batched, reference in zip(kin.frame_poses(rec, rows),
                                  kin.frame_poses(rec, rows, batched=False), strict=True):
        assert np.max(np.abs(batched - reference)) <= 1e-12


def test_quaternions_are_scipys():
    from scipy.spatial.transform import Rotation

    from fallbench.physics.batch import quaternions_xyzw

    R = Rotation.random(2000, random_state=3).as_matrix()
    assert np.allclose(quaternions_xyzw(R), Rotation.from_matrix(R).as_quat(), atol=1e-14)


@pytest.mark.parametrize("controller", ["none", "tripod"])
def test_metrics_are_the_same_either_way(controller, monkeypatch):
    """Every metric of a fall with the batch equals the step-by-step one within 0.1 %."""
    _, fast = _fall("fullsize", controller)
    import fallbench.physics.kinematics as kinematics

    monkeypatch.setattr(kinematics.Kinematics, "_batch", None)
    _, slow = _fall("fullsize", controller)
    for key, value in slow.row.items():
        if key == "wall_s":
            continue
        if isinstance(value, float) and np.isfinite(value):
            assert fast.row[key] == pytest.approx(value, rel=1e-3, abs=1e-9), key
        elif isinstance(value, float):
            assert not np.isfinite(fast.row[key]), key
        else:
            assert fast.row[key] == value, key


def test_an_unsupported_joint_falls_back_to_pinocchio():
    import pinocchio as pin

    model = pin.Model()
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    model.addJoint(root, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    assert batch_model(model) is None

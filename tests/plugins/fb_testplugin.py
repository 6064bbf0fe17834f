"""A third-party plugin that lives only in the tests: a learnable controller without a
landing intent, a metric and a report (each through its hook, as a package would)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import Field

import fallbench
from fallbench.core.controller import Controller
from fallbench.core.learnable import Learnable, LearnableContract, LearnableParams
from fallbench.core.metric import Metric
from fallbench.core.report import Report
from fallbench.core.simulator import JointCommand


class SquatParams(LearnableParams):
    knee_rad: float | None = Field(None, description="knee flexion after the trigger")
    hip_pitch_rad: float | None = Field(None, description="hip pitch after the trigger")
    gain_scale: float = Field(1.0, gt=0, description="scale on the robot's PD gains")


class Squat(Controller):
    """Bend both knees and hips when the fall is detected; learnable per push, looked up
    by the trunk's horizontal velocity at the trigger. Declares no landing intent."""

    name = "test_squat"
    Params = SquatParams
    open_loop = True
    learnable = LearnableContract(
        params=(Learnable("knee_rad", "rad", 0.2, "knee flexion", lower=0.0, upper=2.4),
                Learnable("hip_pitch_rad", "rad", 0.2, "hip pitch", lower=-2.0, upper=0.6)),
        key=("trunk_vx_mps", "trunk_vy_mps"), key_unit="m/s",
        key_description="the base's horizontal velocity when the fall is detected")

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        v = sim.state().base_linvel_W
        values = self.resolve_learnable(v[:2], {"knee_rad": 1.0, "hip_pitch_rad": -0.6},
                                        sim.name)
        q = self.q_stand.copy()
        for side in ("l", "r"):
            q[self.robot.joint_names.index(f"{side}_knee")] = values["knee_rad"]
            q[self.robot.joint_names.index(f"{side}_hip_pitch")] = values["hip_pitch_rad"]
        s = self.params.gain_scale
        return JointCommand(q, self.kp * s, self.kd * s)

    def command(self, t_s, sim):
        return None


def max_tilt(episode) -> dict:
    tilt = episode.record["imu_tilt_deg"][episode.start:]
    return {"max_trunk_tilt_deg": float(np.max(tilt)) if len(tilt) else float("nan")}


TILT = Metric("max_trunk_tilt_deg", "deg", "the IMU link's largest tilt from vertical",
              engine_agnostic="yes", show="max tilt deg", compare=True,
              label="max trunk tilt (deg)")


class EpisodeCount(Report):
    name = "test_episode_count"

    def applies(self, view) -> bool:
        return bool(view.rows)

    def write(self, view) -> list[Path]:
        lines = [f"{e}: {len(view.of(e))} episodes" for e in view.engines]
        return [view.write_text("test_episode_count.md", "\n".join(lines) + "\n")]


@fallbench.hookimpl
def register_controllers(register):
    register("test_squat", Squat, description="squat, learnable per push")


@fallbench.hookimpl
def register_metrics(register):
    register("test_tilt", max_tilt, columns=[TILT], description="max trunk tilt")


@fallbench.hookimpl
def register_reports(register):
    register("test_episode_count", EpisodeCount, description="episodes per engine")

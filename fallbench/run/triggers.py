"""Fall triggers: when the runner tells the controller that the robot is falling.

A trigger is asked once per step, from the push start on, with the step index counted
from the push start and the simulator (whose state is the one at the start of that
step). The runner knows no robot or engine: a trigger reads what it needs through the
core interfaces and the robot's roles.

- :class:`PushEndTrigger`: fires at the step the push ends (the paper's default);
- :class:`LeanTrigger`: fires at the first step whose IMU tilt exceeds a threshold.
  The tilt is the angle between world z and the IMU axis that is up when the robot
  stands (its z axis, for an IMU mounted z up), computed
  with the engine-independent kinematics from the simulator's joint state (what an
  IMU's attitude estimate gives; :func:`tilt_deg`).
"""

from __future__ import annotations

import math

import pinocchio as pin

from fallbench.physics.kinematics import tilt_deg


class IMUTilt:
    """The IMU link's tilt from vertical, from a simulator's state."""

    def __init__(self, kin, imu_link: str):
        self.kin = kin
        self.fid = kin.frame_ids[kin.robot.link_names.index(imu_link)]
        self.up_B = kin.imu_up_B

    def __call__(self, sim) -> float:
        q, _ = self.kin.q_v_of(sim.state())
        pin.forwardKinematics(self.kin.model, self.kin.data, q)
        placement = pin.updateFramePlacement(self.kin.model, self.kin.data, self.fid)
        return float(tilt_deg(placement.rotation, self.up_B))


class Trigger:
    """Base: ``check(j, sim)`` is True at the step the fall is detected."""

    kind = "?"

    def __init__(self) -> None:
        self.info: dict = {"trigger": self.kind}

    def check(self, j: int, sim) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def next_check(self, j: int) -> int:
        """The first step >= ``j`` at which :meth:`check` can fire (default: ``j``, it
        must be asked every step)."""
        return j


class PushEndTrigger(Trigger):
    kind = "push_end"

    def __init__(self, push_steps: int):
        super().__init__()
        self.push_steps = push_steps

    def check(self, j: int, sim) -> bool:
        return j == self.push_steps

    def next_check(self, j: int) -> int:
        return self.push_steps if j <= self.push_steps else 2**62


class LeanTrigger(Trigger):
    kind = "lean"

    def __init__(self, lean_deg: float, tilt: IMUTilt):
        super().__init__()
        self.lean_deg = float(lean_deg)
        self.tilt = tilt
        self.info["trigger_threshold_deg"] = self.lean_deg

    def check(self, j: int, sim) -> bool:
        lean = self.tilt(sim)
        if lean > self.lean_deg and math.isfinite(lean):
            self.info["trigger_lean_deg"] = lean
            return True
        return False


def make_trigger(spec, push_steps: int | None, kin, imu_link: str) -> Trigger:
    """The trigger of a scenario's :class:`~fallbench.config.scenario.TriggerSpec`."""
    if spec.kind == "lean":
        return LeanTrigger(spec.lean_deg, IMUTilt(kin, imu_link))
    if push_steps is None:
        raise ValueError("a push_end trigger needs a push with a duration")
    return PushEndTrigger(push_steps)

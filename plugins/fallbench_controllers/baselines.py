"""Baselines: no fall control, a limp robot, and the knee fall."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from fallbench.core.controller import Controller, ControllerParams
from fallbench.core.intent import LandingIntent, Stage
from fallbench.core.simulator import JointCommand


class NoControl(Controller):
    """The paper's "without fall control": hold the standing posture throughout."""

    name = "none"
    open_loop = True

    def command(self, t_s, sim):
        return None


class Limp(Controller):
    """Stand with the robot's PD gains, then apply zero joint torque from the trigger on."""

    name = "limp"
    open_loop = True

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        zeros = np.zeros(len(self.q_stand))
        return JointCommand(self.q_stand.copy(), zeros, zeros.copy())

    def command(self, t_s, sim):
        return None


class KneeParams(ControllerParams):
    knee_rad: float = Field(1.9, description="knee flexion target (positive bends)")
    hip_pitch_rad: float = Field(-0.5, description="hip pitch target (negative flexes)")
    ankle_pitch_rad: float = Field(0.3, description="ankle pitch target")
    shoulder_pitch_rad: float = Field(-1.3, description="arms forward (negative raises forward)")
    elbow_rad: float = Field(-0.4, description="elbows slightly bent to take the load")


class KneeFall(Controller):
    """Fujiwara et al.'s safe knee landing: bend hips and knees so the knees touch first,
    with the arms forward to take what follows. Joint-space targets from the trigger on,
    tracked with the robot's PD gains."""

    name = "knee"
    Params = KneeParams
    open_loop = True

    def intent(self) -> LandingIntent:
        """A knee first: nothing but the feet touches before a knee does."""
        r = self.robot
        return LandingIntent(
            "a knee first (nothing but the feet before it)",
            sequence=(Stage({"left_knee": r.role_links("left_knee"),
                             "right_knee": r.role_links("right_knee")}, require="any"),),
            allowed=frozenset(r.role_links("left_foot") + r.role_links("right_foot")))

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        p, r = self.params, self.robot
        q = self.q_stand.copy()
        idx = {j: i for i, j in enumerate(r.joint_names)}
        for side in ("left", "right"):
            leg, arm = r.group(f"{side}_leg"), r.group(f"{side}_arm")
            q[idx[leg[2]]] = p.hip_pitch_rad
            q[idx[leg[3]]] = p.knee_rad
            q[idx[leg[4]]] = p.ankle_pitch_rad
            q[idx[arm[0]]] = p.shoulder_pitch_rad
            q[idx[arm[2]]] = p.elbow_rad
        self.info["targets_rad"] = {j: float(q[idx[j]]) for j in r.joint_names}
        return JointCommand(q, self.kp.copy(), self.kd.copy())

    def command(self, t_s, sim):
        return None

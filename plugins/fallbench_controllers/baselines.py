"""Baselines: no fall control, a limp robot, and the knee fall."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from fallbench.core.controller import Controller, ControllerParams
from fallbench.core.intent import FORWARD_FALLS_DEG, LandingIntent, Stage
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


def set_by_function(q: np.ndarray, robot, angles) -> None:
    """Set ``q`` (``robot.joint_names`` order) from ``(group, function) -> angle`` by the
    robot's signs: an arm joint's angle from its straight-arm value, a leg's from 0. A
    function the robot has no joint or sign for is left as it is."""
    idx = {j: i for i, j in enumerate(robot.joint_names)}
    for (group, function), angle in angles.items():
        joint = robot.joint(group, function)
        sign = robot.sign(group, function) if joint is not None else None
        if joint is None or sign is None:
            continue
        zero = robot.straight_arm(joint) if group.endswith("_arm") else 0.0
        q[idx[joint]] = zero + sign * angle


#: A joint angle beyond a full turn is a typo (degrees given as radians, say).
TURN_RAD = 2 * np.pi


class KneeParams(ControllerParams):
    """Joint angles by function (the robot's signs map them onto its joints)."""

    knee_rad: float = Field(1.9, ge=-TURN_RAD, le=TURN_RAD,
                           description="knee flexion")
    hip_flexion_rad: float = Field(0.5, ge=-TURN_RAD, le=TURN_RAD,
                                  description="hip flexion (the thighs forward)")
    ankle_pitch_rad: float = Field(0.3, ge=-TURN_RAD, le=TURN_RAD,
                                  description="plantar flexion (the toes down)")
    shoulder_flexion_rad: float = Field(1.3, ge=-TURN_RAD, le=TURN_RAD,
                                       description="the arms raised forward")
    elbow_flexion_rad: float = Field(0.4, ge=-TURN_RAD, le=TURN_RAD,
                                    description="elbows slightly bent to take the load")


KNEE_NEEDS = tuple((f"{side}_{limb}", function) for side in ("left", "right")
                   for limb, function in (("leg", "hip_pitch"), ("leg", "knee"),
                                          ("leg", "ankle_pitch"), ("arm", "shoulder_pitch"),
                                          ("arm", "elbow")))


class KneeFall(Controller):
    """Fujiwara et al.'s safe knee landing: bend hips and knees so the knees touch first,
    with the arms forward to take what follows. Joint-space targets from the trigger on,
    tracked with the robot's PD gains: the functions above by the robot's signs, from the
    straight-arm posture (robot.yaml ``straight_arms_rad``: an arm joint listed there and
    not commanded by function, like the Talos's shoulder yaw, goes to its straight value);
    every other joint holds the standing posture."""

    name = "knee"
    Params = KneeParams
    open_loop = True
    needs = KNEE_NEEDS

    def intent(self) -> LandingIntent:
        """A knee first: nothing but the feet touches before a knee does."""
        r = self.robot
        return LandingIntent(
            "a knee first (nothing but the feet before it)",
            sequence=(Stage({"left_knee": r.role_links("left_knee"),
                             "right_knee": r.role_links("right_knee")}, require="any"),),
            allowed=frozenset(r.role_links("left_foot") + r.role_links("right_foot")),
            push_angles_deg=FORWARD_FALLS_DEG)

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        p, r = self.params, self.robot
        q = self.q_stand.copy()
        idx = {j: i for i, j in enumerate(r.joint_names)}
        for side in ("left", "right"):
            for joint in r.group(f"{side}_arm"):
                if joint in r.meta.straight_arms_rad:
                    q[idx[joint]] = r.straight_arm(joint)
        angles = {("leg", "hip_pitch"): p.hip_flexion_rad, ("leg", "knee"): p.knee_rad,
                  ("leg", "ankle_pitch"): p.ankle_pitch_rad,
                  ("arm", "shoulder_pitch"): p.shoulder_flexion_rad,
                  ("arm", "elbow"): p.elbow_flexion_rad}
        set_by_function(q, r, {(f"{side}_{limb}", function): angle
                               for side in ("left", "right")
                               for (limb, function), angle in angles.items()})
        self.info["targets_rad"] = {j: float(q[idx[j]]) for j in r.joint_names}
        return JointCommand(q, self.kp.copy(), self.kd.copy())

    def command(self, t_s, sim):
        return None

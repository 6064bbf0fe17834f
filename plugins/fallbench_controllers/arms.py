"""The paper's shoulder angles on any robot's arms.

The tripod's four arm parameters are the paper's: the pitch and roll of each straight
arm, pitch 0 pointing it forward, perpendicular to the trunk, a positive pitch raising it
toward the head, roll its abduction (outward). Two ways to put them on a robot's joints
(``shoulder_angles`` of the tripod's parameters):

- ``joints``: offsets of the shoulder pitch and roll joints from the robot's straight
  arms, by its signs (:func:`shoulder_targets`). Exact where the shoulder pitch axis is
  the trunk's lateral axis and the roll axis the arm's forward axis, as on the full-size
  robot; elsewhere the arm points elsewhere: the Unitree G1's shoulder pitch axis is
  tilted, so at pitch 37.5 and roll 20 deg its arms point 19.6 deg inward of the paper's
  direction, its hands 0.21 m apart instead of 0.44 m (at roll 0 they cross); the NAO's
  and the Talos's are 5.3 and 4.4 deg off there.
- ``trunk``: the arm pointed along the paper's direction in the standing robot's frame
  (:func:`arm_direction`), the two shoulder joints solved for it from the offsets
  (:func:`pointed_shoulders`); on the full-size robot the offsets are already exact and
  are kept as they are.
"""

from __future__ import annotations

import math

import numpy as np

#: A pointed arm this close to the paper's direction (rad) is done.
POINT_TOL_RAD = 1e-6
POINT_ITERATIONS = 20
_FD_STEP_RAD = 1e-6


def shoulder_targets(robot, six) -> dict[str, float]:
    """Both arms' shoulder pitch and roll joints (rad) at the six's shoulder angles, as
    offsets from the robot's straight-arm posture by its signs (``shoulder_angles:
    joints``): the pitch joint ``90 deg + pitch`` from hanging, the roll joint ``roll``."""
    r, targets = robot, {}
    for side in ("left", "right"):
        arm = f"{side}_arm"
        pitch, roll = r.joint(arm, "shoulder_pitch"), r.joint(arm, "shoulder_roll")
        targets[pitch] = r.straight_arm(pitch) + r.sign(arm, "shoulder_pitch") * math.radians(
            90.0 + six[f"{side}_shoulder_pitch_deg"])
        targets[roll] = r.straight_arm(roll) + r.sign(arm, "shoulder_roll") * math.radians(
            six[f"{side}_shoulder_roll_deg"])
    return targets


def arm_direction(pitch_deg: float, roll_deg: float, side: str) -> np.ndarray:
    """The paper's straight-arm direction (unit, shoulder to hand) in the standing robot's
    frame (x forward, y left, z up): hanging, abducted by ``roll_deg``, then raised
    forward by 90 deg + ``pitch_deg``."""
    a = math.radians(90.0 + pitch_deg)
    b = math.radians(roll_deg) * (1.0 if side == "left" else -1.0)
    hanging_abducted = np.array([0.0, math.sin(b), -math.cos(b)])
    raise_forward = np.array([[math.cos(a), 0.0, -math.sin(a)], [0.0, 1.0, 0.0],
                              [math.sin(a), 0.0, math.cos(a)]])  # about -y
    return raise_forward @ hanging_abducted


def pointed_shoulders(robot, six) -> dict[str, float]:
    """The shoulder pitch and roll joints (rad) that point each straight arm along
    :func:`arm_direction` (``shoulder_angles: trunk``): Gauss-Newton on the two joints,
    from :func:`shoulder_targets`, within their limits, the rest of the robot standing
    with straight arms. Offsets already within :data:`POINT_TOL_RAD` are returned as
    they are."""
    from fallbench.physics.kinematics import kinematics_for

    r = robot
    targets = shoulder_targets(r, six)
    standing = kinematics_for(r).standing_q()  # turned by base_yaw_deg: it faces world +x
    posture = {**r.standing_posture(),
               **{j: r.straight_arm(j) for side in ("left", "right")
                  for j in r.group(f"{side}_arm")}}
    for side in ("left", "right"):
        arm = f"{side}_arm"
        joints = (r.joint(arm, "shoulder_pitch"), r.joint(arm, "shoulder_roll"))
        want = arm_direction(six[f"{side}_shoulder_pitch_deg"],
                             six[f"{side}_shoulder_roll_deg"], side)
        x = _point_arm(r, posture, standing, joints, r.link(f"{side}_hand"), want,
                       np.array([targets[j] for j in joints]))
        targets.update({j: float(v) for j, v in zip(joints, x, strict=True)})
    return targets


def _point_arm(robot, posture: dict[str, float], standing: np.ndarray,
               joints: tuple[str, str], hand: str, want: np.ndarray, x: np.ndarray
               ) -> np.ndarray:
    """The two shoulder joints' angles, from ``x``, that point the shoulder-to-``hand``
    vector of the robot standing (its base at ``standing``) along ``want``."""
    from fallbench.physics.kinematics import kinematics_for

    kin = kinematics_for(robot)
    names = robot.link_names
    shoulder = names.index(robot.urdf.joint(joints[0]).child)
    tip = names.index(hand)
    lo = np.array([robot.urdf.joint(j).lower_rad for j in joints])
    hi = np.array([robot.urdf.joint(j).upper_rad for j in joints])

    def pointing(angles: np.ndarray) -> np.ndarray:
        q = kin.neutral_q({**posture, **dict(zip(joints, map(float, angles), strict=True))})
        q[:7] = standing[:7]
        pos, _ = kin.link_poses(q)
        d = pos[tip] - pos[shoulder]
        return d / np.linalg.norm(d)

    for _ in range(POINT_ITERATIONS):
        now = pointing(x)
        err = now - want
        if np.linalg.norm(err) < POINT_TOL_RAD:
            break
        jac = np.column_stack([(pointing(x + h) - now) / _FD_STEP_RAD
                               for h in np.eye(2) * _FD_STEP_RAD])
        x = np.clip(x - np.linalg.lstsq(jac, err, rcond=None)[0], lo, hi)
    return x


def arm_shoulders(robot, six, shoulder_angles: str) -> dict[str, float]:
    """The shoulder joints for the six by the ``shoulder_angles`` rule."""
    return pointed_shoulders(robot, six) if shoulder_angles == "trunk" else \
        shoulder_targets(robot, six)

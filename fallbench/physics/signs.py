"""Check robot.yaml's ``signs`` against the robot's kinematics.

A sign says which way a joint turns to make its function's motion
(:data:`fallbench.core.robot.FUNCTIONS`): hip flexion brings the thigh forward, elbow
flexion the forearm forward, and so on. A wrong sign is silent: the controller drives the
joint against its end-stop or the wrong way, and the episode still runs. So each sign is
checked by what it moves: from the standing posture with the arms hanging straight
(``straight_arms_rad``), the joint is turned by ``sign x 0.2 rad`` (the other way, with
the result negated, where its limits stop that), and the foot, hand, head or the joint's
own child link must move or turn the way the function says, in the standing robot's
frame (x forward, y to its left, z up); a link's position is its centre of mass.

Elbow flexion from a straight arm moves the hand forward in a sagittal flexion plane and
toward the body's midline in a frontal one: either counts.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from fallbench.core.robot import SIDES, Robot

STEP_RAD = 0.2
#: A motion must be at least this share of the whole displacement to count (else unclear).
CLEAR_SHARE = 0.3
MIN_MOTION_M = 1e-4
MIN_TURN_RAD = 0.02

# function -> (what moves, position or rotation, world axis, expected sign, in words),
# with "out" for outward (+ on the left side, - on the right).
_X, _Y, _Z = 0, 1, 2
EXPECTED = {
    "hip_pitch": ("foot", "pos", _X, +1, "the foot forward"),
    "hip_roll": ("foot", "pos", _Y, "out", "the foot outward"),
    "hip_yaw": ("foot", "rot", _Z, "out", "the toes outward"),
    "knee": ("foot", "pos", _X, -1, "the foot backward"),
    "ankle_pitch": ("foot", "rot", _Y, +1, "the toes down"),
    "ankle_roll": ("foot", "rot", _X, "out", "the sole's outer edge up"),
    "shoulder_pitch": ("hand", "pos", _X, +1, "the hand forward"),
    "shoulder_roll": ("hand", "pos", _Y, "out", "the hand outward"),
    "shoulder_yaw": ("child", "rot", _Z, "out", "the upper arm turned outward"),
    "elbow": ("hand", "pos", _X, +1, "the hand forward"),
    "waist_pitch": ("head", "pos", _X, +1, "the head forward"),
    "waist_roll": ("head", "pos", _Y, +1, "the head to the left"),
    "waist_yaw": ("child", "rot", _Z, +1, "the trunk turned to the left"),
    "head_pitch": ("head", "rot", _Y, +1, "the chin down"),
}


@dataclasses.dataclass(frozen=True)
class SignCheck:
    key: str              # the ``signs`` entry, e.g. ``elbow``
    side: str | None      # left / right, or None for the waist and the head
    joint: str
    sign: int
    expected: str         # what the function's motion does
    moved: float          # along the expected direction (m or rad; > 0: as expected)
    verdict: str          # ok | wrong | unclear

    @property
    def field(self) -> str:
        return f"signs.{self.key}" + (f" ({self.side})" if self.side else "")

    def __str__(self) -> str:
        unit = "rad" if EXPECTED[self.key][1] == "rot" else "m"
        turned = "turning" if self.verdict != "wrong" else "but turning"
        return (f"{self.field} = {self.sign:+d}: {turned} {self.joint} by {self.sign:+d} x "
                f"{STEP_RAD:g} rad moves {self.expected} by {self.moved:+.3f} {unit}")


def check_signs(robot, kin) -> list[SignCheck]:
    """Every signed joint of ``robot`` checked by what it moves (module docstring)."""
    posture = robot.standing_posture()
    posture.update({j: robot.straight_arm(j) for side in SIDES
                    for j in robot.group(f"{side}_arm")})
    root = kin.standing_q()[:7]  # the standing robot's height and yaw: it faces +x
    out = []
    for group, functions in robot.meta.joints.items():
        side = next((s for s in SIDES if group.startswith(s)), None)
        for function, joint in functions.items():
            key = Robot.sign_key(group, function)
            sign = robot.sign(group, function)
            if key not in EXPECTED or not sign:
                continue
            out.append(_check(robot, kin, root, posture, key, side, joint, int(sign)))
    return out


def _check(robot, kin, root, posture, key, side, joint, sign) -> SignCheck:
    what, kind, axis, expect, words = EXPECTED[key]
    if expect == "out":
        expect = +1 if side == "left" else -1
    limits = robot.urdf.joint(joint)
    at = posture[joint]
    step, flip = sign * STEP_RAD, 1.0
    if not limits.lower_rad <= at + step <= limits.upper_rad:
        step, flip = -step, -1.0  # the limits stop the function's way: turn back instead
    if not limits.lower_rad <= at + step <= limits.upper_rad:
        step = None
    if step is None:
        return SignCheck(key, side, joint, sign, words, 0.0, "unclear")
    link = (kin.model.frames[_child_frame(kin, joint)].name if what == "child"
            else robot.link(f"{side}_{what}" if what in ("foot", "hand") else what))
    fid = kin.model.getFrameId(link)
    q0, q1 = kin.neutral_q(posture), kin.neutral_q({**posture, joint: at + step})
    q0[:7] = q1[:7] = root
    point = np.array(robot.urdf.links[robot.link_names.index(link)].com_xyz)
    p0, R0 = _pose(kin, q0, fid, point)
    p1, R1 = _pose(kin, q1, fid, point)
    delta = p1 - p0 if kind == "pos" else pin.log3(R1 @ R0.T)
    moved = flip * expect * float(delta[axis])
    if key == "elbow" and abs(delta[_X]) < CLEAR_SHARE * np.linalg.norm(delta):
        # a frontal flexion plane: the hand toward the midline
        moved = flip * (-1.0 if side == "left" else 1.0) * float(delta[_Y])
    least = MIN_TURN_RAD if kind == "rot" else MIN_MOTION_M
    clear = abs(moved) >= max(least, CLEAR_SHARE * float(np.linalg.norm(delta)))
    verdict = "unclear" if not clear else "ok" if moved > 0 else "wrong"
    return SignCheck(key, side, joint, sign, words, moved, verdict)


def _pose(kin, q, fid, point) -> tuple[np.ndarray, np.ndarray]:
    """Where ``point`` (the link's centre of mass, in its frame) is, and how the link is
    turned: a link's frame origin can sit anywhere (the G1's head frame is at its neck,
    below the waist joint)."""
    pin.framesForwardKinematics(kin.model, kin.data, q)
    placement = kin.data.oMf[fid]
    return placement.act(point), placement.rotation.copy()


def _child_frame(kin, joint: str) -> int:
    """The body frame of the link that ``joint`` moves."""
    jid = kin.model.getJointId(joint)
    for fid, frame in enumerate(kin.model.frames):
        if frame.parentJoint == jid and frame.type == pin.FrameType.BODY:
            return fid
    raise ValueError(f"no link moved by joint {joint}")

"""A direction-aware fall controller: the tripod, generalised to every push direction.

When the fall is detected, the direction it goes is read from the push's generalized foot
placement estimator (GFPE, as the tripod reads it): the direction from the point between
the feet to the GFPE, in the push convention (0 deg forward, positive toward the
robot's right). It then chooses a landing:

- **forward** (within ``forward_deg`` of straight ahead): the tripod, whole (its step,
  its two hands, its learned parameters);
- **sideways** (up to ``side_deg`` either side): the knees and hips bend to lower the
  CoM, the arm on the falling side reaches out and down with its elbow bent, so that
  its hand and forearm land first and the hip follows; the other arm comes across the
  chest, away from the floor;
- **backward** (beyond that): a sit-down fall caught on both hands behind, a backward
  tripod: deep hip and knee flexion bring the buttocks down close behind the heels (as
  in Fujiwara et al.'s backward ukemi) while both arms reach back and down, so that the
  hands land behind the pelvis and the robot stops sitting on them, its trunk upright,
  the head far from the floor (the neck bent forward where the robot has a head pitch
  joint). Measured on the full-size robot (MuJoCo, 300-450 N from 150 and 180 deg): with
  the arms forward instead, as in a rolling ukemi, the pelvis lands first and the head
  hits the floor as the robot rolls onto its back in 6 of 6 pushes; with the arms behind,
  0 of 6, and the 10 ms peak 0.24x of `none` instead of 0.58x. A robot whose shoulders
  cannot reach behind (the NAO's stop 29.5 deg back) rolls back instead, its arms up
  over the head (``back_arms: overhead``), so that the hands and forearms reach the
  floor before the head: the NAO (MuJoCo, 9 backward pushes, angles learned) hit its
  head in 0 of 9 instead of 9 of 9, at 0.46x of `none`'s 10 ms peak instead of 0.58x.

Every landing is declared (:meth:`intent`, after the trigger: the landing it chose), with
the head forbidden in all three. The parameters of the sideways and backward landings
are joint angles by function, the robot's signs mapping them onto its joints; the
forward one is the tripod's.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from fallbench.core.controller import Controller
from fallbench.core.intent import LandingIntent, Stage
from fallbench.core.learnable import Learnable, LearnableContract
from fallbench.core.simulator import JointCommand
from fallbench.core.store import ParameterStore
from fallbench.physics.gfpe import gfpe
from fallbench_controllers.baselines import set_by_function
from fallbench_controllers.tripod import NEEDS as TRIPOD_NEEDS
from fallbench_controllers.tripod import SIX, SIX_AND_ARMS, Tripod, TripodParams

Landing = Literal["forward", "side", "backward"]


class DirectionalParams(TripodParams):
    """The tripod's parameters (the forward landing), the direction sectors, and the
    joint angles (rad, by function) of the sideways and backward landings."""

    forward_deg: float = Field(50.0, gt=0, lt=180, description="a fall within this of "
                               "straight ahead lands forward, in a tripod (deg)")
    side_deg: float = Field(130.0, gt=0, lt=180, description="beyond forward_deg and up to "
                            "this, sideways; beyond it, backward (deg)")
    forward_step: Literal["swing_foot", "fall_side"] = Field(
        "swing_foot", description="the forward landing's stepping foot: the tripod's "
        "swing_foot whatever the direction, or the foot on the side the fall goes "
        "(fall_side: a fall toward the robot's left steps with the left foot; within "
        "fall_side_min_deg of straight ahead, swing_foot). The learned values are those of "
        "the foot that stepped, so a store learned with one setting does not serve the other")
    fall_side_min_deg: float = Field(10.0, ge=0, lt=90, description="fall_side: a fall "
                                     "this close to straight ahead steps with swing_foot (deg)")
    learn_landing: Landing = Field(
        "forward", description="the landing whose parameters `fallbench learn` learns: "
        "forward, the tripod's six (read from the tripod's stores until the directional "
        "controller has its own); side or backward, their joint angles (LANDINGS), stored "
        "as directional_side-* and directional_backward-*. A run reads each landing's "
        "parameters from that landing's store, whatever this says")
    # Backward: the sit-down fall. Unset (None) learnable angles come from the
    # landing's store (parameters: learned) or their initial values (BACK_INITIAL).
    back_hip_flexion_rad: float | None = Field(None, description="backward: hip flexion")
    back_knee_rad: float | None = Field(None, description="backward: knee flexion")
    back_ankle_pitch_rad: float = Field(-0.3, description="backward: ankle (negative: toes "
                                        "up)")
    back_shoulder_flexion_rad: float | None = Field(
        None, description="backward: shoulder flexion (negative: the arms reach back and "
        "down)")
    back_elbow_flexion_rad: float | None = Field(None, description="backward: elbows")
    back_neck_flexion_rad: float = Field(0.5, description="backward: chin tucked (head "
                                         "pitch), where the robot has the joint")
    back_arms: Literal["behind", "overhead"] = Field(
        "behind", description="backward: the arms reach back and down to catch the "
        "sit-down on the hands (behind), or go up over the head, so that the hands and "
        "forearms reach the floor before the head as the robot rolls onto its back "
        "(overhead: for a robot whose shoulders cannot reach behind, such as the NAO's, "
        "29.5 deg)")
    # Sideways: lower, and land on the falling side's hand and forearm.
    side_hip_flexion_rad: float | None = Field(None, description="sideways: hip flexion")
    side_knee_rad: float | None = Field(None, description="sideways: knee flexion")
    side_ankle_pitch_rad: float = Field(-0.3, description="sideways: ankle")
    side_arm_abduction_rad: float | None = Field(
        None, description="sideways: the falling side's shoulder roll outward")
    side_arm_flexion_rad: float = Field(0.3, description="sideways: its shoulder flexion")
    side_elbow_flexion_rad: float | None = Field(None, description="sideways: its elbow")
    side_other_flexion_rad: float = Field(1.2, description="sideways: the other arm "
                                          "forward, across")
    side_other_elbow_flexion_rad: float = Field(1.6, description="sideways: the other "
                                                "elbow, folded")


def _angles(prefix: str, initial: dict[str, float], bounds: dict[str, tuple[float, float]],
            what: str) -> LearnableContract:
    return LearnableContract(
        params=tuple(Learnable(name, "rad", 0.2, f"{what}: {name[len(prefix):-4]}",
                               lower=bounds[name][0], upper=bounds[name][1])
                     for name in initial),
        key=SIX.key, key_unit=SIX.key_unit, key_description=SIX.key_description)


#: The sideways and backward landings' learnable joint angles (rad, by function), their
#: initial values (measured on the full-size robot: module docstring) and bounds.
SIDE_INITIAL = {"side_hip_flexion_rad": 0.48, "side_knee_rad": 0.8,
                "side_arm_abduction_rad": 1.1, "side_elbow_flexion_rad": 0.5}
BACK_INITIAL = {"back_hip_flexion_rad": 1.4, "back_knee_rad": 2.1,
                "back_shoulder_flexion_rad": -1.4, "back_elbow_flexion_rad": 0.1}
SIDE = _angles("side_", SIDE_INITIAL, {
    "side_hip_flexion_rad": (0.0, 2.0), "side_knee_rad": (0.0, 2.4),
    "side_arm_abduction_rad": (0.0, 1.8), "side_elbow_flexion_rad": (0.0, 1.6)}, "sideways")
BACK_BOUNDS = {"back_hip_flexion_rad": (0.0, 2.2), "back_knee_rad": (0.0, 2.4),
               "back_shoulder_flexion_rad": (-2.5, 0.5), "back_elbow_flexion_rad": (0.0, 1.6)}
BACK = _angles("back_", BACK_INITIAL, BACK_BOUNDS, "backward")
#: The backward roll with the arms overhead (``back_arms: overhead``): initial values
#: measured on the NAO (MuJoCo, 35-50 N from 150-210 deg: head hits in 1 of 9 pushes
#: against 9 of 9 with the arms behind, which its shoulders cannot reach).
BACK_OVERHEAD_INITIAL = {"back_hip_flexion_rad": 0.6, "back_knee_rad": 1.0,
                         "back_shoulder_flexion_rad": 3.6, "back_elbow_flexion_rad": 0.6}
BACK_OVERHEAD = _angles("back_", BACK_OVERHEAD_INITIAL,
                        {**BACK_BOUNDS, "back_shoulder_flexion_rad": (1.5, 3.7)},
                        "backward, arms overhead")
#: What each landing learns, and its initial values (forward: the tripod's, at trigger).
LANDINGS: dict[str, LearnableContract] = {"forward": SIX, "side": SIDE, "backward": BACK}
LANDING_INITIAL = {"side": SIDE_INITIAL, "backward": BACK_INITIAL}


#: The joints (limb, function) that each sideways and backward angle sets, on both sides.
ANGLE_JOINTS = {"back_hip_flexion_rad": ("leg", "hip_pitch"), "back_knee_rad": ("leg", "knee"),
                "back_shoulder_flexion_rad": ("arm", "shoulder_pitch"),
                "back_elbow_flexion_rad": ("arm", "elbow"),
                "side_hip_flexion_rad": ("leg", "hip_pitch"), "side_knee_rad": ("leg", "knee"),
                "side_arm_abduction_rad": ("arm", "shoulder_roll"),
                "side_elbow_flexion_rad": ("arm", "elbow")}


def reach_rad(robot, limb: str, function: str) -> tuple[float, float] | None:
    """The angle by function (the robot's sign, from straight arms for an arm joint) that
    the joint reaches on both sides within its URDF limits; None if it has no such joint."""
    lo, hi, found = -math.inf, math.inf, False
    for side in ("left", "right"):
        group = f"{side}_{limb}"
        joint = robot.joint(group, function)
        sign = robot.sign(group, function) if joint is not None else None
        if joint is None or not sign:
            continue
        limits = robot.urdf.joint(joint)
        zero = robot.straight_arm(joint) if limb == "arm" else 0.0
        a, b = sorted((sign * (limits.lower_rad - zero), sign * (limits.upper_rad - zero)))
        lo, hi, found = max(lo, a), min(hi, b), True
    return (lo, hi) if found and lo < hi else None


def landing_contract(landing: str, params) -> tuple[LearnableContract, dict[str, float]]:
    """What ``landing`` learns with these params, and its initial values."""
    if landing == "backward" and params.back_arms == "overhead":
        return BACK_OVERHEAD, BACK_OVERHEAD_INITIAL
    if landing == "forward" and params.arms == "compliant":  # the tripod's eight
        return SIX_AND_ARMS, {}
    return LANDINGS[landing], LANDING_INITIAL.get(landing, {})


DIRECTIONAL_NEEDS = tuple(dict.fromkeys(TRIPOD_NEEDS + tuple(
    (f"{side}_{limb}", function) for side in ("left", "right")
    for limb, function in (("leg", "hip_pitch"), ("leg", "knee"), ("leg", "ankle_pitch"),
                           ("arm", "shoulder_pitch"), ("arm", "shoulder_roll"),
                           ("arm", "elbow")))))


def fall_direction_deg(point_W: np.ndarray, centre_W: np.ndarray) -> float:
    """The direction from ``centre_W`` to ``point_W`` on the floor, in the push convention
    (0: forward, +x; positive toward the robot's right, -y), in [-180, 180)."""
    d = np.asarray(point_W[:2]) - np.asarray(centre_W[:2])
    return (math.degrees(math.atan2(-d[1], d[0])) + 180.0) % 360.0 - 180.0


class Directional(Tripod):
    """Choose the landing from the fall's direction: a tripod forward, a hand and
    forearm sideways, a sit-down backward (see the module docstring)."""

    name = "directional"
    Params = DirectionalParams
    learnable = SIX
    needs = DIRECTIONAL_NEEDS
    #: Its forward landing is the tripod's: the tripod's stores serve it until it has
    #: its own (``directional-<robot>-<engine>.json``, learned through its own key).
    compatible_stores = frozenset({"tripod"})

    @classmethod
    def learnable_for(cls, params):
        return landing_contract(params.learn_landing, params)[0]

    @classmethod
    def learning_contract(cls, robot, params):
        """The landing's joint angles searched only where the robot's joints reach (the
        Talos's shoulder pitch has no extension at all: a sit-down "shoulder extension"
        of -1.4 rad is the arm hanging at its stop, and a search past it is flat)."""
        contract = cls.learnable_for(params)
        narrowed = []
        for p in contract.params:
            reach = reach_rad(robot, *ANGLE_JOINTS[p.name]) if p.name in ANGLE_JOINTS else None
            if reach is not None and max(p.lower, reach[0]) < min(p.upper, reach[1]):
                p = dataclasses.replace(p, lower=max(p.lower, reach[0]),
                                        upper=min(p.upper, reach[1]))
            narrowed.append(p)
        return dataclasses.replace(contract, params=tuple(narrowed))

    @classmethod
    def store_name(cls, params):
        """``directional`` (the forward landing; with compliant arms, whose eight
        parameters are the compliant tripod's, ``directional_compliant``), else
        ``directional_<landing>``."""
        landing = params.learn_landing
        if landing == "forward":
            return f"{cls.name}_compliant" if params.arms == "compliant" else cls.name
        return f"{cls.name}_{landing}"

    @classmethod
    def store_settings(cls, params):
        """Each landing reads its own store."""
        return [params.model_copy(update={"learn_landing": landing}) for landing in LANDINGS]

    @classmethod
    def store_file(cls, robot, params, engine):
        if params.store and params.parameters == "learned" and Path(params.store).is_file():
            # An explicit store serves the landing whose parameters it holds; the other
            # landings read the robot's own.
            held = set(ParameterStore.load_cached(params.store).params)
            if not held <= set(landing_contract(params.learn_landing, params)[0].names):
                params = params.model_copy(update={"store": None})
        path = super().store_file(robot, params, engine)
        if (path is not None and not path.is_file() and not params.store
                and params.learn_landing == "forward"):
            tripod = Tripod.store_file(robot, params, engine)
            if tripod is not None and tripod.is_file():
                return tripod
        return path

    def __init__(self, robot, params=None):
        super().__init__(robot, params)
        self.landing: Landing | None = None
        self.fall_side: str | None = None

    # The landing ---------------------------------------------------------------------
    def reset(self, sim):
        self.landing, self.fall_side = None, None
        self.use_swing_side(self.params.swing_foot)
        return super().reset(sim)

    def choose(self, direction_deg: float) -> Landing:
        a = abs(direction_deg)
        p = self.params
        return "forward" if a <= p.forward_deg else "side" if a <= p.side_deg else "backward"

    def trigger(self, t_s, sim):
        q, v = self.kin.q_v_of(sim.state())
        est = gfpe(self.kin, q, v, gravity_mps2=sim.gravity_mps2)
        pos, _ = self.kin.link_poses(q)
        names = self.robot.link_names
        feet = [pos[names.index(self.robot.link(f"{s}_foot"))] for s in ("left", "right")]
        direction = fall_direction_deg(est.point_W, 0.5 * (feet[0] + feet[1]))
        self.landing = self.choose(direction)
        self.info.update(landing=self.landing, fall_direction_deg=float(direction))
        # This landing's parameters: from its own store (or explicit, or initial).
        self.params = self.params.model_copy(update={"learn_landing": self.landing})
        if self.landing == "forward":
            p = self.params
            if p.forward_step == "fall_side" and abs(direction) >= p.fall_side_min_deg:
                self.use_swing_side("right" if direction > 0 else "left")
            return super().trigger(t_s, sim, est=est)
        Controller.trigger(self, t_s, sim)  # the bookkeeping, not the tripod's motion
        values = self.resolve_learnable(est.point_W[:2],
                                        landing_contract(self.landing, self.params)[1],
                                        sim.name)
        self.params = self.params.model_copy(update=values)
        self.fall_side = "right" if direction > 0 else "left"
        self.phase = "joint_targets"
        q_des = (self._backward_targets() if self.landing == "backward"
                 else self._side_targets(self.fall_side))
        self.info["targets_rad"] = {j: float(x) for j, x in zip(self.robot.joint_names, q_des)}
        return JointCommand(q_des, self.kp.copy(), self.kd.copy())

    @property
    def holding(self) -> bool:
        return self.phase == "joint_targets" or super().holding

    def command(self, t_s, sim):
        if self.phase == "joint_targets":
            return None
        return super().command(t_s, sim)

    # Joint targets by function -------------------------------------------------------
    def _targets(self, angles: dict[tuple[str, str], float]) -> np.ndarray:
        """The standing posture with the arms straight, then ``(group, function) ->
        angle`` by the robot's signs (from straight arms for arm joints)."""
        r = self.robot
        q = self.q_stand.copy()
        idx = {j: i for i, j in enumerate(r.joint_names)}
        for side in ("left", "right"):
            for joint in r.group(f"{side}_arm"):
                q[idx[joint]] = r.straight_arm(joint)
        set_by_function(q, r, angles)
        return q

    def _backward_targets(self) -> np.ndarray:
        p = self.params
        angles = {}
        for side in ("left", "right"):
            angles.update({(f"{side}_leg", "hip_pitch"): p.back_hip_flexion_rad,
                           (f"{side}_leg", "knee"): p.back_knee_rad,
                           (f"{side}_leg", "ankle_pitch"): p.back_ankle_pitch_rad,
                           (f"{side}_arm", "shoulder_pitch"): p.back_shoulder_flexion_rad,
                           (f"{side}_arm", "elbow"): p.back_elbow_flexion_rad})
        angles[("head", "pitch")] = p.back_neck_flexion_rad
        return self._targets(angles)

    def _side_targets(self, fall_side: str) -> np.ndarray:
        p = self.params
        other = "left" if fall_side == "right" else "right"
        angles = {}
        for side in ("left", "right"):
            angles.update({(f"{side}_leg", "hip_pitch"): p.side_hip_flexion_rad,
                           (f"{side}_leg", "knee"): p.side_knee_rad,
                           (f"{side}_leg", "ankle_pitch"): p.side_ankle_pitch_rad})
        angles.update({(f"{fall_side}_arm", "shoulder_roll"): p.side_arm_abduction_rad,
                       (f"{fall_side}_arm", "shoulder_pitch"): p.side_arm_flexion_rad,
                       (f"{fall_side}_arm", "elbow"): p.side_elbow_flexion_rad,
                       (f"{other}_arm", "shoulder_pitch"): p.side_other_flexion_rad,
                       (f"{other}_arm", "elbow"): p.side_other_elbow_flexion_rad})
        return self._targets(angles)

    # What it aims for ----------------------------------------------------------------
    def intent(self) -> LandingIntent:
        """Forward: the tripod's; sideways: the falling side's hand, forearm or hip first;
        backward: the pelvis first. The head never touches. Before the trigger (no
        landing chosen yet): the head never touches."""
        r = self.robot
        feet = frozenset(r.role_links("left_foot") + r.role_links("right_foot"))
        head = {"head": r.role_links("head")}
        if self.landing == "forward":  # the tripod's, for whatever push it chose it for
            return dataclasses.replace(super().intent(), push_angles_deg=None)
        if self.landing == "backward" and self.params.back_arms == "overhead":
            return LandingIntent(
                "roll back onto the pelvis and the back, the arms overhead; never the head",
                sequence=(Stage({"pelvis": r.role_links("pelvis"),
                                 "trunk": r.role_links("trunk"),
                                 "left_hand": r.role_links("left_hand"),
                                 "right_hand": r.role_links("right_hand")}, require="any"),),
                forbidden=head, allowed=feet)
        if self.landing == "backward":
            return LandingIntent(
                "sit down onto both hands behind; never the head or the trunk",
                sequence=(Stage({"left_hand": r.role_links("left_hand"),
                                 "right_hand": r.role_links("right_hand")}),),
                forbidden={**head, "trunk": r.role_links("trunk")},
                allowed=feet | frozenset(r.role_links("pelvis")))
        if self.landing == "side":
            s = self.fall_side
            return LandingIntent(
                f"sideways: the {s} hand, forearm or hip first; never the head",
                sequence=(Stage({f"{s}_hand": r.role_links(f"{s}_hand"),
                                 f"{s}_arm": r.chain_links("trunk", f"{s}_hand"),
                                 "pelvis": r.role_links("pelvis")}, require="any"),),
                forbidden=head, allowed=feet)
        return LandingIntent("never the head", forbidden=head, allowed=feet)

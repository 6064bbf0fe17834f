"""The tripod fall controller (Yun & Goswami), kinematic version.

From the trigger on, the robot steps with its right foot to a chosen point, brings both
straight arms to chosen shoulder angles, locks its legs when the swing foot lands and
its arms when they reach their targets, and so lands on two hands with its CoM high.

The six parameters are the paper's: the step point (x, y) on the floor, in the world
frame of the initial stance (origin between the feet, x forward), and the shoulder
pitch and roll of each arm. Their defaults are the paper's initial values: the step at
the midpoint between the initial right-foot location and the GFPE, and shoulder angles
of 0 and 20 deg.

Shoulder angles, paper convention: pitch 0 deg puts the straight arm perpendicular to
the trunk, pointing forward, seen from the side; a positive pitch raises it toward the
head; roll is abduction (outward). :mod:`fallbench_controllers.arms` puts them on the
robot's shoulder joints (``shoulder_angles``: the arm pointed in the standing robot's
frame, by default, or offsets of the joints from the straight arms).

The motion around the six parameters (all in :class:`TripodParams`): a short weight
shift onto the stance (left) foot, then a swing of the right foot to the step point
along a smooth arc, with hip and knee flexion and a forward trunk bend so that the
shoulders are lower when the hands arrive. Whole-body inverse kinematics (placo) keeps
the stance foot at its pose at the trigger, moves the swing foot and bends the trunk;
the arms are driven in joint space with straight elbows and wrists. An unreachable step
point is clipped to the leg's reach, and the clipping is recorded.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from fallbench.core.controller import Controller
from fallbench.core.intent import FORWARD_FALLS_DEG, LandingIntent, Stage
from fallbench.core.learnable import Learnable, LearnableContract, LearnableParams
from fallbench.core.simulator import JointCommand
from fallbench.physics.gfpe import gfpe
from fallbench.physics.kinematics import kinematics_for
from fallbench_controllers.arms import arm_shoulders

IK_PERIOD_S = 0.005  # s, inverse kinematics update period
ARM_LOCK_TOL_RAD = math.radians(3.0)  # arm joints this close to target lock


#: The paper's six parameters; the step point is looked up as an offset from the GFPE.
SIX = LearnableContract(
    params=(
        Learnable("step_x_m", "m", 0.05, "step point x, initial stance frame",
                  offset_from="gfpe_x_m"),
        Learnable("step_y_m", "m", 0.05, "step point y, initial stance frame",
                  offset_from="gfpe_y_m"),
        Learnable("left_shoulder_pitch_deg", "deg", 10.0, "paper convention"),
        Learnable("left_shoulder_roll_deg", "deg", 10.0, "paper convention"),
        Learnable("right_shoulder_pitch_deg", "deg", 10.0, "paper convention"),
        Learnable("right_shoulder_roll_deg", "deg", 10.0, "paper convention"),
    ),
    key=("gfpe_x_m", "gfpe_y_m"), key_unit="m",
    key_description="the push's GFPE when the fall is detected: world frame of the initial "
    "stance (origin between the feet, x forward, z up)")


#: The compliant arms' two parameters, learned next to the six (``arms: compliant``).
ARMS = (
    Learnable("arm_stiffness_scale", "", 0.1, "compliant arms: stiffness x the arm kp",
              lower=0.02, upper=2.0),
    Learnable("arm_damping_scale", "", 0.5, "compliant arms: damping x the arm kd",
              lower=0.05, upper=4.0),
)
ARM_INITIAL = {"arm_stiffness_scale": 0.3, "arm_damping_scale": 1.0}
SIX_AND_ARMS = LearnableContract(params=SIX.params + ARMS, key=SIX.key,
                                 key_unit=SIX.key_unit, key_description=SIX.key_description)


class TripodParams(LearnableParams):
    """The six parameters (unset ones come from the store or the paper's initial values)."""

    step_x_m: float | None = Field(
        None, description="step point x (m, initial stance frame); initial: paper's midpoint")
    step_y_m: float | None = Field(
        None, description="step point y (m, initial stance frame); initial: paper's midpoint")
    left_shoulder_pitch_deg: float | None = Field(None, description="paper convention; 0")
    left_shoulder_roll_deg: float | None = Field(None, description="paper convention; 20")
    right_shoulder_pitch_deg: float | None = Field(None, description="paper convention; 0")
    right_shoulder_roll_deg: float | None = Field(None, description="paper convention; 20")
    # The initial values of the six (trial 0 of learning; ``parameters: initial``): the
    # paper's by default; a robot far from the paper's may start elsewhere (robot.yaml).
    initial_step_fraction_x: float = Field(
        0.5, description="initial step x: this fraction of the way from the swing foot's "
        "standing place to the GFPE (the paper's midpoint: 0.5)")
    initial_step_fraction_y: float = Field(
        0.5, description="initial step y: the same fraction, sideways")
    initial_shoulder_pitch_deg: float = Field(
        0.0, description="initial shoulder pitch of both arms, paper convention (paper: 0)")
    initial_shoulder_roll_deg: float = Field(
        20.0, description="initial shoulder roll of both arms, paper convention (paper: 20)")
    # The motion around the six parameters. Lengths, times and forces left unset scale
    # with the robot (SIZED: the full-size robot's values, scaled by leg length and mass).
    swing_foot: Literal["right", "left"] = Field(
        "right", description="the foot that steps (the paper's: right)")
    weight_shift_s: float | None = Field(None, ge=0, description="shift onto the stance "
                                         "foot first (s)")
    weight_shift_m: float | None = Field(None, ge=0, description="lateral CoM shift toward "
                                         "stance (m)")
    swing_s: float | None = Field(None, gt=0, description="swing duration (s)")
    step_height_m: float | None = Field(None, ge=0, description="swing-foot clearance (m)")
    trunk_pitch_deg: float = Field(55.0, ge=-90, le=135,
                                   description="forward trunk bend at the end of the bend "
                                   "(trunk_bend_s)")
    trunk_bend_s: float | None = Field(
        None, gt=0, description="time the trunk takes to bend, from the swing's start (s; "
        "unset: the swing's time; the momentum controller's tripod bends the rest at once "
        "when the swing foot lands). A bend much faster than the robot can follow throws "
        "it up off its stance foot (on the G1 at 0.28 s: a 4 cm hop, the stepping foot "
        "landing at 0.85 m/s; at 0.45 s 0.13 m/s)")
    waist: Literal["bends", "held"] = Field(
        "bends", description="the waist joints during the swing: bends, solved by the IK "
        "with the legs to bend the trunk; held, commanded at their angles at the trigger, "
        "the hips bending the trunk alone (the G1, whose 35 N m waist saturates either "
        "way: its hands land 40 ms sooner with 28 % less kinetic energy; docs/robots.md)")
    arm_s: float | None = Field(None, gt=0, description="time to bring the arms to their "
                                "targets (s)")
    max_step_m: float | None = Field(None, gt=0, description="reach: max stance-to-swing "
                                     "foot distance (m)")
    min_feet_gap_m: float | None = Field(None, ge=0, description="min lateral gap between "
                                         "the feet (m)")
    leg_lock: Literal["touchdown", "hands"] = Field(
        "touchdown", description="when the legs lock: at the swing-foot touchdown (the "
        "paper's), or when a hand touches, the swing and trunk bend going on until then")
    lock_gain_scale: float = Field(1.5, gt=0, description="PD gain scale of locked joints")
    shoulder_angles: Literal["trunk", "joints"] = Field(
        "trunk", description="how the four shoulder angles reach the joints: trunk, the "
        "straight arm pointed at them in the standing robot's frame (the shoulder joints "
        "solved for it); joints, offsets of the shoulder pitch and roll joints from the "
        "straight arms (the same where those axes are the trunk's lateral and the arm's "
        "forward axes, as on the full-size robot; see fallbench_controllers.arms)")
    touchdown_N: float | None = Field(None, gt=0, description="swing-foot force that counts "
                                      "as its touchdown (N)")
    # The arms at contact (the paper's future work): stiff (its PD, the default), or an
    # impedance from the first hand touchdown on (ARMS below).
    arms: Literal["stiff", "compliant"] = Field(
        "stiff", description="the arms at hand contact: stiff (their locked PD), or "
        "compliant (a joint impedance about their targets from the first hand touchdown)")
    compliant_elbow_deg: float = Field(
        20.0, ge=0, le=90, description="compliant arms: the elbows reach out bent by this "
        "much (deg of flexion), so that the load bends them rather than running straight "
        "along the arm into the shoulder (full-size robot: at 30 deg the CoM ended under "
        "half its standing height on 2-4 of 21 pushes per engine; at 10-15 deg the arms "
        "hardly yield)")
    arm_yield_s: float | None = Field(
        0.08, gt=0, description="compliant arms: they yield this long after the first hand "
        "touchdown (s), then hold where they are with the locked gains (None: they yield "
        "to the end)")
    arm_stiffness_scale: float | None = Field(
        None, gt=0, le=2.0, description="compliant arms: their stiffness, times the arm "
        "joints' kp (learnable; initial 0.3)")
    arm_damping_scale: float | None = Field(
        None, gt=0, le=4.0, description="compliant arms: their damping, times the arm "
        "joints' kd (learnable; initial 1.0)")


#: The full-size robot's values of the sized parameters (leg length REF_LEG_M, mass
#: REF_MASS_KG): lengths scale with the leg, times with its square root, forces with mass.
SIZED = {"weight_shift_s": ("time", 0.06), "weight_shift_m": ("length", 0.04),
         "swing_s": ("time", 0.28), "step_height_m": ("length", 0.05),
         "arm_s": ("time", 0.25), "max_step_m": ("length", 0.55),
         "min_feet_gap_m": ("length", 0.12), "touchdown_N": ("force", 20.0)}
REF_MASS_KG = 55.0  # kg, the full-size robot
REF_LEG_M = 0.67  # m, its leg: hip pitch axis to the sole, straight (Kinematics.leg_length_m)
#: The joints the tripod needs by function, and their signs.
NEEDS = tuple((f"{side}_{limb}", function) for side in ("left", "right")
              for limb, function in (("arm", "shoulder_pitch"), ("arm", "shoulder_roll")))


def sized(robot, value_kind: str, value: float) -> float:
    """A full-size value scaled to ``robot`` (exactly itself on the full-size robot)."""
    from fallbench.physics.kinematics import kinematics_for

    if value_kind == "force":
        ratio = robot.total_mass_kg / REF_MASS_KG
    else:
        ratio = kinematics_for(robot).leg_length_m() / REF_LEG_M
        ratio = ratio if value_kind == "length" else math.sqrt(ratio)
    return value if abs(ratio - 1.0) < 1e-9 else value * ratio



_IK_ROBOTS: dict[str, object] = {}


def _ik_robot(urdf_path: str):
    """One placo robot per URDF and process: placo does not free a RobotWrapper (about
    1 MB each), and every trigger sets the wrapper's whole state anyway."""
    import placo

    if urdf_path not in _IK_ROBOTS:
        _IK_ROBOTS[urdf_path] = placo.RobotWrapper(urdf_path, placo.Flags.ignore_collisions)
    return _IK_ROBOTS[urdf_path]


def smoothstep(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10 - 15 * s + 6 * s * s)  # quintic: zero velocity and acceleration


def trunk_bend(params, tau_s: float) -> float:
    """The fraction of the trunk bend done ``tau_s`` after the trigger: from the swing's
    start, over ``trunk_bend_s`` (unset: over the swing)."""
    bend_s = params.trunk_bend_s if params.trunk_bend_s is not None else params.swing_s
    return smoothstep((tau_s - params.weight_shift_s) / bend_s)


class Tripod(Controller):
    """Step, stretch both arms, lock, and land in a tripod."""

    name = "tripod"
    Params = TripodParams
    learnable = SIX
    needs = NEEDS
    store_selectors = frozenset({"arms"})

    @classmethod
    def resolved_params(cls, robot, params=None):
        """The robot's defaults, the scenario's params, then every sized parameter left
        unset scaled to the robot (:data:`SIZED`)."""
        resolved = super().resolved_params(robot, params)
        unset = {k: sized(robot, *spec) for k, spec in SIZED.items()
                 if getattr(resolved, k) is None}
        return resolved.model_copy(update=unset) if unset else resolved

    @classmethod
    def learnable_for(cls, params):
        """The six, and with compliant arms their stiffness and damping (:data:`ARMS`)."""
        return SIX_AND_ARMS if params.arms == "compliant" else SIX

    @classmethod
    def store_name(cls, params):
        """Compliant arms learn eight parameters: their stores are ``tripod_compliant-*``."""
        return "tripod_compliant" if params.arms == "compliant" else cls.name

    @classmethod
    def store_file(cls, robot, params, engine):
        """Compliant arms read their own store; where the robot has none for the engine
        yet, the stiff tripod's (its six learned values, the arms at their initial)."""
        path = super().store_file(robot, params, engine)
        if (path is not None and not path.is_file() and not params.store
                and params.arms == "compliant"):
            stiff = super().store_file(robot, params.model_copy(update={"arms": "stiff"}),
                                       engine)
            return stiff if stiff is not None and stiff.is_file() else path
        return path

    def __init__(self, robot, params=None):
        super().__init__(robot, params)
        self.kin = kinematics_for(robot)
        self.ik_robot = _ik_robot(str(robot.urdf_path))
        self.joints = robot.joint_names
        self.idx = {j: i for i, j in enumerate(self.joints)}
        # The IK moves the legs and the waist (a robot's waist joints bend the trunk).
        self.legs = robot.group("left_leg") + robot.group("right_leg") + robot.group("waist")
        self.arms = robot.group("left_arm") + robot.group("right_arm")
        self.leg_idx = np.array([self.idx[j] for j in self.legs])
        self.arm_idx = np.array([self.idx[j] for j in self.arms])
        pos, _ = self.kin.link_poses(self.kin.standing_q())
        self.stand_pos_W = pos.copy()  # the links' positions, the robot standing
        self.use_swing_side(self.params.swing_foot)  # the paper's: right
        self.hand_links = np.array([robot.link_names.index(link) for side in ("left", "right")
                                    for link in robot.role_links(f"{side}_hand")])
        # Joints that are one motor on the real robot (robot.yaml `equal_joints`) and that
        # the IK solves: it keeps them equal, and the leg lock holds them equal.
        self.equal_legs = [[j for j in group if j in self.legs]
                           for group in robot.meta.equal_joints]
        self.equal_legs = [group for group in self.equal_legs if len(group) > 1]
        self.equal_idx = [np.array([self.idx[j] for j in group]) for group in self.equal_legs]

    def use_swing_side(self, side: str) -> None:
        """Step with the ``side`` foot and stand on the other one."""
        r = self.robot
        self.swing_side = side
        self.stance_side = "left" if side == "right" else "right"
        self.stance_foot = r.link(f"{self.stance_side}_foot")
        self.swing_foot = r.link(f"{side}_foot")
        self.swing_link = r.link_names.index(self.swing_foot)
        self.swing_foot_stand_W = self.stand_pos_W[self.swing_link].copy()

    def intent(self) -> LandingIntent:
        """The swing foot, then both hands; never the trunk, pelvis, head, knees or the
        arm links above the hands (the feet may touch at any time)."""
        r = self.robot
        feet = r.role_links("left_foot") + r.role_links("right_foot")
        forbidden = {role: r.role_links(role) for role in
                     ("trunk", "pelvis", "head", "left_knee", "right_knee")}
        for side in ("left", "right"):
            forbidden[f"{side}_arm"] = r.chain_links("trunk", f"{side}_hand")
        return LandingIntent(
            "swing foot, then both hands; no trunk, pelvis, head, knee or arm contact",
            sequence=(Stage({"swing_foot": r.role_links(f"{self.swing_side}_foot")}),
                      Stage({"left_hand": r.role_links("left_hand"),
                             "right_hand": r.role_links("right_hand")})),
            forbidden=forbidden, allowed=frozenset(feet), push_angles_deg=FORWARD_FALLS_DEG)

    # Episode phases ------------------------------------------------------------------
    def reset(self, sim):
        cmd = super().reset(sim)
        self.phase = "stand"
        self.info = {}
        return cmd

    def trigger(self, t_s, sim, est=None):
        """``est``: the GFPE of the state now, where the caller has it already."""
        super().trigger(t_s, sim)
        import placo

        st = sim.state()
        q, v = self.kin.q_v_of(st)
        if est is None:
            est = gfpe(self.kin, q, v, gravity_mps2=sim.gravity_mps2)
        p = self.params
        fx, fy = p.initial_step_fraction_x, p.initial_step_fraction_y
        start, end = self.swing_foot_stand_W[:2], est.point_W[:2]
        initial = {"step_x_m": float((1 - fx) * start[0] + fx * end[0]),  # 0.5: the midpoint
                   "step_y_m": float((1 - fy) * start[1] + fy * end[1])}
        for side in ("left", "right"):
            initial[f"{side}_shoulder_pitch_deg"] = p.initial_shoulder_pitch_deg
            initial[f"{side}_shoulder_roll_deg"] = p.initial_shoulder_roll_deg
        initial.update(ARM_INITIAL)
        self.six = self.resolve_learnable(est.point_W[:2], initial, sim.name)
        step = self._step_target(est.point_W)
        model = self.ik_robot.model
        q_ik = q.copy()  # the measured state, nudged inside the joint limits for the QP
        q_ik[7:] = np.clip(q[7:], model.lowerPositionLimit[7:] + 1e-4,
                           model.upperPositionLimit[7:] - 1e-4)
        self.ik_robot.state.q = q_ik
        for group in self.equal_legs:  # start the IK from equal angles
            mean = float(np.mean([self.ik_robot.get_joint(j) for j in group]))
            for j in group:
                self.ik_robot.set_joint(j, mean)
        self.ik_robot.update_kinematics()
        T_stance = self.ik_robot.get_T_world_frame(self.stance_foot).copy()
        T_swing0 = self.ik_robot.get_T_world_frame(self.swing_foot).copy()
        self.solver = placo.KinematicsSolver(self.ik_robot)
        self.solver.mask_fbase(False)
        self.solver.enable_joint_limits(True)
        self.solver.enable_velocity_limits(False)
        # The arms are commanded apart from the IK; a held waist stays at the trigger's angles.
        for j in self.arms + (self.robot.group("waist") if p.waist == "held" else []):
            self.solver.mask_dof(j)
        stance = self.solver.add_frame_task(self.stance_foot, T_stance)
        stance.configure("stance", "hard", 1.0)
        self.swing_task = self.solver.add_frame_task(self.swing_foot, T_swing0)
        self.swing_task.configure("swing", "soft", 10.0, 1.0)
        self.com_task = self.solver.add_com_task(self.ik_robot.com_world())
        self.com_task.configure("com", "soft", 1.0)
        self.com_task.mask.set_axises("y")
        trunk = self.robot.link("trunk")
        self.trunk_R0 = self.ik_robot.get_T_world_frame(trunk)[:3, :3].copy()
        self.trunk_task = self.solver.add_orientation_task(trunk, self.trunk_R0)
        self.trunk_task.configure("trunk", "soft", 0.5)
        if self.equal_legs:
            gear = self.solver.add_gear_task()
            for group in self.equal_legs:
                for other in group[1:]:
                    gear.add_gear(other, group[0], 1.0)  # q_other = 1.0 q_first
            gear.configure("equal_joints", "hard", 1.0)
        self.solver.add_regularization_task(1e-3)
        # The swing starts from the foot's pose at the trigger and ends flat at the step.
        self.swing_from = T_swing0[:3, 3].copy()
        self.swing_to = np.array([step[0], step[1], self.swing_foot_stand_W[2]])
        self.com_y0 = float(self.ik_robot.com_world()[1])
        self.stance_y = float(T_stance[1, 3])
        self.arm_from = st.joint_pos_rad[self.arm_idx].copy()
        self.arm_to = self._arm_targets()
        self.t0 = t_s
        self.next_ik_s = t_s
        self.q_des = st.joint_pos_rad.copy()
        self.kp_now, self.kd_now = self.kp.copy(), self.kd.copy()
        self.legs_locked = self.arms_locked = False
        self.arms_yielding = False  # compliant arms: their impedance has taken over
        self.lifted = False
        self.phase = "swing"
        self.info.update(gfpe_x_m=float(est.point_W[0]), gfpe_y_m=float(est.point_W[1]),
                         step_x_m=float(step[0]), step_y_m=float(step[1]))
        return self.command(t_s, sim)

    @property
    def holding(self) -> bool:
        """Standing before the trigger, and once legs and arms are locked (compliant arms:
        and yielding), the command stays as it is and nothing is read: those stretches
        may be stepped in bulk."""
        p = self.params
        return self.phase == "stand" or (
            self.legs_locked and self.arms_locked
            and (p.arms == "stiff" or (self.arms_yielding and (
                p.arm_yield_s is None or "arms_hold_s" in self.info))))

    def command(self, t_s, sim):
        if self.phase == "stand":
            return None
        p = self.params
        changed = False
        st = None
        if not self.legs_locked:
            forces = sim.contact_normal_forces()
            force = forces[self.swing_link]
            s_swing = (t_s - self.t0 - p.weight_shift_s) / p.swing_s
            self.lifted = self.lifted or (s_swing > 0 and force < 1.0)
            if (self.lifted and s_swing > 0.5 and force > p.touchdown_N
                    and "touchdown_s" not in self.info):
                self.info["touchdown_s"] = float(t_s)
            if "touchdown_s" in self.info and (
                    p.leg_lock == "touchdown"
                    or float(forces[self.hand_links].max()) > p.touchdown_N):
                st = sim.state()
                self.q_des[self.leg_idx] = st.joint_pos_rad[self.leg_idx]
                for group in self.equal_idx:  # one motor: lock it at the mean angle
                    self.q_des[group] = self.q_des[group].mean()
                self.kp_now[self.leg_idx] = self.kp[self.leg_idx] * p.lock_gain_scale
                self.kd_now[self.leg_idx] = self.kd[self.leg_idx] * p.lock_gain_scale
                self.legs_locked = True
                self.info["legs_locked_s"] = float(t_s)
                changed = True
            elif t_s >= self.next_ik_s:
                self._solve_ik(t_s)
                self.next_ik_s = t_s + IK_PERIOD_S
                changed = True
        if not self.arms_locked:
            s_arm = smoothstep((t_s - self.t0) / p.arm_s)
            self.q_des[self.arm_idx] = self.arm_from + s_arm * (self.arm_to - self.arm_from)
            changed = True
            if s_arm >= 1.0:
                st = st or sim.state()
                if np.max(np.abs(st.joint_pos_rad[self.arm_idx] - self.arm_to)) < ARM_LOCK_TOL_RAD:
                    self.kp_now[self.arm_idx] = self.kp[self.arm_idx] * p.lock_gain_scale
                    self.kd_now[self.arm_idx] = self.kd[self.arm_idx] * p.lock_gain_scale
                    self.arms_locked = True
                    self.info["arms_locked_s"] = float(t_s)
        if p.arms == "compliant" and not self.arms_yielding:
            changed = self._arms_at_contact(t_s, sim) or changed
        elif (p.arms == "compliant" and p.arm_yield_s is not None
              and "arms_hold_s" not in self.info
              and t_s >= self.info["arms_compliant_s"] + p.arm_yield_s):
            st = st or sim.state()
            self.q_des[self.arm_idx] = st.joint_pos_rad[self.arm_idx]
            self.kp_now[self.arm_idx] = self.kp[self.arm_idx] * p.lock_gain_scale
            self.kd_now[self.arm_idx] = self.kd[self.arm_idx] * p.lock_gain_scale
            self.info["arms_hold_s"] = float(t_s)
            changed = True
        if not changed:
            return None
        return JointCommand(self.q_des.copy(), self.kp_now.copy(), self.kd_now.copy())

    def _arms_at_contact(self, t_s, sim) -> bool:
        """Compliant arms: from the first hand touchdown (a hand's force over
        ``touchdown_N``) on, the arm joints follow a joint impedance about their targets,
        ``tau = s_K kp (q_arm* - q) - s_D kd qd`` with the learnable scales s_K
        (``arm_stiffness_scale``) and s_D (``arm_damping_scale``) of the robot's arm
        gains. The targets stay where the arms were sent: the arm yields under the load
        and springs back, instead of holding its posture against it."""
        forces = sim.contact_normal_forces()
        if float(forces[self.hand_links].max()) <= self.params.touchdown_N:
            return False
        self.q_des[self.arm_idx] = self.arm_to
        self.kp_now[self.arm_idx] = self.kp[self.arm_idx] * self.six["arm_stiffness_scale"]
        self.kd_now[self.arm_idx] = self.kd[self.arm_idx] * self.six["arm_damping_scale"]
        self.arms_locked = self.arms_yielding = True
        self.info["arms_compliant_s"] = float(t_s)
        return True

    # Helpers -------------------------------------------------------------------------
    def _step_target(self, gfpe_W: np.ndarray) -> np.ndarray:
        """The step point from the parameters, clipped to what the leg can reach."""
        p = self.params
        target = np.array([self.six["step_x_m"], self.six["step_y_m"]])
        asked = target.copy()
        stance = self.kin.link_poses(self.kin.standing_q())[0][
            self.robot.link_names.index(self.stance_foot)][:2]
        if self.swing_side == "right":  # the swing foot stays on its side of the stance foot
            target[1] = min(target[1], stance[1] - p.min_feet_gap_m)
        else:
            target[1] = max(target[1], stance[1] + p.min_feet_gap_m)
        offset = target - stance
        if np.linalg.norm(offset) > p.max_step_m:
            target = stance + offset / np.linalg.norm(offset) * p.max_step_m
        self.info["step_clipped"] = bool(np.linalg.norm(target - asked) > 1e-9)
        return target

    def _arm_targets(self) -> np.ndarray:
        """Straight arms (the robot's straight-arm posture) at the shoulder angles
        (:mod:`fallbench_controllers.arms`); with compliant arms, the elbows bent."""
        r = self.robot
        targets = arm_shoulders(r, self.six, self.params.shoulder_angles)
        for side in ("left", "right"):
            arm = f"{side}_arm"
            elbow = r.joint(arm, "elbow")
            if self.params.arms == "compliant" and elbow is not None and r.sign(arm, "elbow"):
                targets[elbow] = r.straight_arm(elbow) + r.sign(arm, "elbow") * math.radians(
                    self.params.compliant_elbow_deg)
        return np.array([targets.get(j, r.straight_arm(j)) for j in self.arms])

    def _solve_ik(self, t_s: float) -> None:
        p = self.params
        tau = t_s - self.t0
        shift = smoothstep(tau / p.weight_shift_s) if p.weight_shift_s > 0 else 1.0
        s = (tau - p.weight_shift_s) / p.swing_s
        a = smoothstep(s)
        pos = self.swing_from + a * (self.swing_to - self.swing_from)
        if 0.0 < s < 1.0:
            pos[2] += p.step_height_m * math.sin(math.pi * s)
        T = np.eye(4)
        T[:3, 3] = pos
        self.swing_task.T_world_frame = T
        toward = math.copysign(1.0, self.stance_y - self.com_y0)
        self.com_task.target_world = np.array([0.0, self.com_y0 + toward * shift
                                               * p.weight_shift_m, 0.0])
        pitch = math.radians(p.trunk_pitch_deg) * trunk_bend(p, tau)
        c, sn = math.cos(pitch), math.sin(pitch)
        R_pitch = np.array([[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]])
        self.trunk_task.R_world_frame = R_pitch @ self.trunk_R0
        for _ in range(2):
            self.solver.solve(True)
        self.ik_robot.update_kinematics()
        for j in self.legs:
            self.q_des[self.idx[j]] = self.ik_robot.get_joint(j)

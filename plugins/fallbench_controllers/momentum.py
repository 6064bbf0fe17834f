"""The momentum-based fall controller (Lee & Goswami 2010; Yun & Goswami 2011, sec. II.A).

Every physics step the controller reads the state, solves the whole-body QP of
:mod:`fallbench_controllers.momentum_qp` and sends its joint torques as a pure torque
command (``JointCommand`` with kp = kd = 0 and ``tau_ff``; the conformance suite's
``torque_command`` check shows that every engine applies it as such, clipped to the
effort). The QP tracks the desired rates of change of the centroidal momentum

    k_dot_d = Gamma11 (k_d - k),                       k_d = 0 (angular, N m)
    l_dot_d / m = Gamma21 (r_dot_G,d - r_dot_G) + Gamma22 (r_G,d - r_G)    (linear, N / kg)

with scalar gains times the identity (``*_gamma11_per_s``, ``*_gamma21_per_s``,
``*_gamma22_per_s2``), a joint posture task and, while a foot swings, a swing-foot task,
with the stance feet held, friction pyramids, the centre of pressure inside each sole
and the joint torques within the URDF effort limits as hard constraints.

Regimes (``mode``; ``auto`` chooses among the three, once, from the trigger on):

- ``balance``: the posture is kept on both feet, no step. Small Gamma11 (respect the
  linear momentum, give up the angular: the trunk pitches, the CoM stays).
- ``step``: at the trigger, a reactive step of the swing foot to the push's GFPE (the
  2011 paper's step placement), clipped to the leg's reach, with large Gamma11 and small
  Gamma21/22 (respect the angular momentum, let the CoM move); after the touchdown,
  balance on both feet over the new support (the legs' reference: their angles at the
  touchdown).
- ``tripod``: the paper's tripod: the step to the point of its six parameters (learnable,
  the kinematic tripod's :data:`~fallbench_controllers.tripod.SIX` with its GFPE key and
  store), a forward trunk bend and both straight arms to their shoulder angles, the
  momentum given up (weights ``tripod_*_weight``); at the touchdown the joints lock as in
  the paper (the robot's PD at the touchdown angles, the arms at their targets, gains x
  ``lock_gain_scale``): the lock is a position command, the rest torque control.
- in balance or step, once a link other than the feet touches the ground
  (:data:`FALLEN_CONTACT_N`), in balance a sole tilts past
  :data:`FOOT_TILT_GIVE_UP_DEG`, or the QP stays unsolved for :data:`MAX_FAILED_STEPS`
  steps (the robot falls past what its feet can hold), the controller gives up and
  holds the standing posture with the robot's PD (``hold``, as ``none`` does; the reason
  in ``gave_up_because``); an unsolved step keeps the last torques.
- ``auto``: balance until the trigger; there the capture point's reach ``r`` (the
  instantaneous capture point's distance from the feet's midpoint: how far the linear
  inverted pendulum says the fall goes) chooses: balance while ``r <= balance_reach_m``
  (the desired ground reaction force and CoP are achievable: the robot can be stopped
  over its feet), a reactive step to the GFPE while ``r <= step_reach_m``, the tripod
  beyond (the step cannot capture the fall). The boundaries (:data:`BALANCE_REACH_M`,
  :data:`STEP_REACH_M`) scale with the leg. While balancing after the trigger, a QP
  whose linear momentum rate misses the desired one by more than ``shortfall_limit``
  m g (not achievable after all) switches again by the reach of that moment.

``info`` records the regime sequence with its switch times (``modes``: list of
``[mode, t_s]``), the rule's inputs at the switch, the largest commanded torque over its
effort limit per joint (``peak_command_torque_fraction``), the QP's statuses, and the
control step's cost; the runner writes ``info`` to ``controller_info`` and the MCAP.

Control rate: every physics step (the state is read, the QP solved, the torque held
for the step). Frames: world, z up; feet by robot.yaml roles, efforts from the URDF.
"""

from __future__ import annotations

import math
import time
from typing import Literal

import numpy as np
import pinocchio as pin
from pydantic import Field

from fallbench.core.controller import Controller
from fallbench.core.intent import LandingIntent, Stage
from fallbench.core.simulator import JointCommand
from fallbench.physics.gfpe import gfpe
from fallbench.physics.kinematics import kinematics_for
from fallbench_controllers.arms import arm_shoulders
from fallbench_controllers.directional import fall_direction_deg
from fallbench_controllers.momentum_qp import Task, WholeBodyQP, proxsuite_build
from fallbench_controllers.tripod import (
    NEEDS,
    SIX,
    SIZED,
    TripodParams,
    sized,
    smoothstep,
    trunk_bend,
)

MODES = ("balance", "step", "tripod")
#: QP failures in a row (infeasible: the robot is falling beyond what its feet can do)
#: after which the controller holds the standing posture with the robot's PD ("hold").
MAX_FAILED_STEPS = 20
#: In balance or a step, a ground force on a link other than the feet above this (N)
#: means the robot has fallen: the controller gives up and holds the standing posture
#: ("hold"). Its QP would otherwise go on balancing a robot that lies on the floor
#: (degenerate problems of up to 23 ms a solve; MuJoCo, balance at 280 N).
FALLEN_CONTACT_N = 1.0
#: In balance, a foot in the contact set whose sole has rotated this far from
#: flat (deg) has left the QP's contact model (the sole flat on the floor, its corner
#: forces inside it: Goswami's foot-rotation indicator outside the sole): the robot is
#: toppling over the foot's edge, and the controller gives up as above (``auto``, after
#: its trigger, goes to the tripod instead). (MuJoCo, balance
#: at 280 N: the soles pass 20 deg 0.45 s after the push, the head lands 0.5 s later;
#: in between, the QPs of a robot tipping over its toes took up to 40 ms a solve.) Not
#: after a step, whose foot may land on its heel, tilted (those recoveries gave up).
FOOT_TILT_GIVE_UP_DEG = 20.0
#: ``auto``'s boundaries for the full-size robot (scaled by the leg for others), on the
#: capture point's reach at the trigger (0.1 s pushes at 0/20/30 deg; MuJoCo, PyBullet
#: and DART within 1.4 mm of each other): at most 0.0736 m up to 220 N (the benchmark's
#: recovered pushes), at least 0.0763 m from 240 N (the paper's falls, Table I); 225 N at
#: 0 deg 0.0751-0.0753 m. The tripod's boundary lies between them. ``balance`` alone
#: holds more (every push up to 225 N, and 250 N at 30 deg: reach 0.080 m), so the
#: step's band is empty on this robot (docs/momentum.md): ``auto`` gives the paper's
#: falls to the tripod, including the few a balancing robot would have survived.
BALANCE_REACH_M = 0.075
STEP_REACH_M = 0.075
SIDEWAYS = math.sin(math.radians(10.0))  # a fall direction this far from forward is sideways
#: ``auto``: after a reactive step, the capture point this far outside the feet's support
#: polygon (full-size robot, scaled by the leg) means the step did not capture the fall
#: (MuJoCo, the 240-260 N pushes that stepped: at most +0.002 m where the step recovered,
#: +0.04 m within 0.2 s of the touchdown and growing where the robot fell).
BRACE_CAPTURE_OUTSIDE_M = 0.03
#: ``auto``: a reactive step only for a fall (the GFPE's direction from the feet's
#: midpoint) at most this far from straight ahead (deg); beyond, a fall balance cannot
#: hold goes to the tripod. The ``step`` regime recovered the 225-250 N pushes at 0 and
#: 20 deg and none at 30 deg (MuJoCo sweep, docs/momentum.md); at the trigger those fall
#: 12-14 deg (20 deg pushes) and 22-24 deg (30 deg) off straight ahead.
STEP_MAX_FALL_DEG = 18.0


class MomentumParams(TripodParams):
    """The regime, the gain matrices of each regime, and the tasks (the six tripod
    parameters and the motion's sizes are the kinematic tripod's)."""

    mode: Literal["auto", "balance", "step", "tripod"] = Field(
        "auto", description="the regime: balance, step, tripod, or auto (chooses)")
    # The kinematic tripod's compliant arms are not implemented here: stiff only.
    arms: Literal["stiff"] = Field("stiff", description="the arms at contact: stiff (the "
                                   "kinematic tripod's `compliant` is not implemented here)")
    waist: Literal["bends"] = Field("bends", description="the waist joints bend the trunk "
                                    "in the QP (the kinematic tripod's `held` is not "
                                    "implemented here)")
    balance_gamma11_per_s: float = Field(1.0, ge=0, description="balance: Gamma11")
    balance_gamma21_per_s: float = Field(20.0, ge=0, description="balance: Gamma21")
    balance_gamma22_per_s2: float = Field(100.0, ge=0, description="balance: Gamma22")
    step_gamma11_per_s: float = Field(50.0, ge=0, description="step: Gamma11")
    step_gamma21_per_s: float = Field(6.0, ge=0, description="step: Gamma21")
    step_gamma22_per_s2: float = Field(10.0, ge=0, description="step: Gamma22")
    linear_weight: float = Field(1.0, ge=0, description="weight of the linear momentum rate "
                                 "task, per (N)^2")
    angular_weight: float = Field(1.0, ge=0, description="weight of the angular momentum "
                                  "rate task, per (N m)^2")
    tripod_linear_weight: float = Field(0.0, ge=0, description="tripod: linear weight")
    tripod_angular_weight: float = Field(0.0, ge=0, description="tripod: angular weight")
    tripod_shift_weight: float = Field(1.0, ge=0, description="tripod: weight of the "
                                       "sideways CoM shift toward the stance foot")
    posture_weight: float = Field(1.0, ge=0, description="joint posture task weight")
    posture_kp_per_s2: float = Field(100.0, ge=0, description="posture task stiffness")
    posture_kd_per_s: float = Field(20.0, ge=0, description="posture task damping")
    swing_weight: float = Field(100.0, ge=0, description="swing-foot task weight")
    swing_kp_per_s2: float = Field(900.0, ge=0, description="swing-foot task stiffness")
    swing_kd_per_s: float = Field(60.0, ge=0, description="swing-foot task damping")
    trunk_weight: float = Field(10.0, ge=0, description="tripod: trunk orientation weight")
    trunk_kp_per_s2: float = Field(200.0, ge=0, description="trunk orientation stiffness")
    trunk_kd_per_s: float = Field(30.0, ge=0, description="trunk orientation damping")
    arm_weight: float = Field(20.0, ge=0, description="tripod: arm joint task weight")
    balance_reach_m: float | None = Field(
        None, gt=0, description="auto: balance while the capture point is at most this far "
        "from the feet's midpoint (m; default: BALANCE_REACH_M scaled by the leg)")
    step_reach_m: float | None = Field(
        None, gt=0, description="auto: a step while the capture point is at most this far "
        "from the feet's midpoint, the tripod beyond (m; default: STEP_REACH_M scaled by "
        "the leg)")
    step_max_fall_deg: float = Field(
        STEP_MAX_FALL_DEG, ge=0, le=180, description="auto: a reactive step only for a "
        "fall (the GFPE's direction from the feet's midpoint) at most this far from "
        "straight ahead (deg); beyond, the tripod")
    brace_capture_outside_m: float | None = Field(
        None, gt=0, description="auto: after a reactive step, once the capture point is "
        "this far outside the feet's support polygon the step has not captured the fall, "
        "and the arms reach out as the tripod's and the joints lock ('brace'; m; default: "
        "BRACE_CAPTURE_OUTSIDE_M scaled by the leg)")
    shortfall_limit: float = Field(2.0, gt=0, description="auto: while balancing, the "
                                   "momentum rate is not achievable once the QP's linear "
                                   "momentum rate misses the desired one by this many m g "
                                   "(measured: at most 0.77 where balance recovered, 7 or "
                                   "more where it did not)")


class Momentum(Controller):
    """Whole-body momentum control: balance, reactive step, tripod (module docstring)."""

    name = "momentum"
    Params = MomentumParams
    learnable = SIX
    needs = NEEDS

    @classmethod
    def resolved_params(cls, robot, params=None):
        resolved = super().resolved_params(robot, params)
        unset = {k: sized(robot, *spec) for k, spec in SIZED.items()
                 if getattr(resolved, k) is None}
        resolved = resolved.model_copy(update=unset) if unset else resolved
        for field, value in (("balance_reach_m", BALANCE_REACH_M),
                             ("step_reach_m", STEP_REACH_M),
                             ("brace_capture_outside_m", BRACE_CAPTURE_OUTSIDE_M)):
            if getattr(resolved, field) is None:
                resolved = resolved.model_copy(update={field: sized(robot, "length", value)})
        return resolved

    def __init__(self, robot, params=None):
        super().__init__(robot, params)
        self.kin = kinematics_for(robot)
        p = self.params
        self.swing_side = p.swing_foot
        self.stance_side = "left" if self.swing_side == "right" else "right"
        self.feet_roles = {side: robot.role_links(f"{side}_foot") for side in ("left", "right")}
        self.foot_link_idx = {side: [robot.link_names.index(x) for x in links]
                              for side, links in self.feet_roles.items()}
        self.hand_idx = [robot.link_names.index(x) for side in ("left", "right")
                         for x in robot.role_links(f"{side}_hand")]
        feet = {i for idx in self.foot_link_idx.values() for i in idx}
        self._not_feet = np.array([i for i in range(len(robot.link_names)) if i not in feet])
        # each sole's up direction in its foot frame: world z, standing flat
        _, quat_stand = self.kin.link_poses(self.kin.standing_q())
        self._sole_up = {side: pin.Quaternion(quat_stand[idx[0]]).toRotationMatrix()[2]
                         for side, idx in self.foot_link_idx.items()}
        self.wbc: WholeBodyQP | None = None
        self.arms = robot.group("left_arm") + robot.group("right_arm")
        self.legs = [j for j in robot.joint_names if j not in self.arms]
        self.idx = {j: i for i, j in enumerate(robot.joint_names)}

    @property
    def info(self) -> dict:
        """What the controller decided and measured (summarised when read)."""
        if getattr(self, "_n", 0):
            self._summarise()
        return self._info

    @info.setter
    def info(self, value: dict) -> None:
        self._info = value

    # Intent ----------------------------------------------------------------------------
    def intent(self) -> LandingIntent:
        """balance / step: only the feet touch; tripod: the kinematic tripod's (swing foot,
        then both hands); auto: the feet, or the feet then the hands (no trunk, pelvis,
        head, knee or arm contact)."""
        r = self.robot
        feet = frozenset(r.role_links("left_foot") + r.role_links("right_foot"))
        hands = {"left_hand": r.role_links("left_hand"), "right_hand": r.role_links("right_hand")}
        forbidden = {role: r.role_links(role) for role in
                     ("trunk", "pelvis", "head", "left_knee", "right_knee")}
        for side in ("left", "right"):
            forbidden[f"{side}_arm"] = r.chain_links("trunk", f"{side}_hand")
        mode = self.params.mode
        if mode in ("balance", "step"):
            return LandingIntent("only the feet touch the ground",
                                 forbidden={**forbidden, **hands}, allowed=feet)
        if mode == "tripod":
            return LandingIntent(
                "swing foot, then both hands; no trunk, pelvis, head, knee or arm contact",
                sequence=(Stage({"swing_foot": r.role_links(f"{self.swing_side}_foot")}),
                          Stage(hands)), forbidden=forbidden, allowed=feet)
        return LandingIntent("the feet (balance or step), or the hands after them (tripod); "
                             "no trunk, pelvis, head, knee or arm contact",
                             forbidden=forbidden, allowed=feet | {x for v in hands.values()
                                                                  for x in v})

    # Episode ---------------------------------------------------------------------------
    def reset(self, sim):
        super().reset(sim)
        self.wbc = _wbc_for(self.kin, self.feet_roles, sim.settings.friction, sim.gravity_mps2)
        self.wbc.reset()  # no warm start from another episode: its result is its own
        w = self.wbc
        self._pin_of = np.array([w.joint_names.index(j) for j in self.robot.joint_names])
        self._v_of = 6 + self._pin_of  # fallbench joint -> pinocchio v index
        #: the posture task's matrix: each joint's own acceleration (constant)
        self._posture_A = np.zeros((len(self._v_of), self.wbc.nv))
        self._posture_A[np.arange(len(self._v_of)), self._v_of] = 1.0
        self.effort = w.effort[self._pin_of]
        q_stand = self.kin.standing_q()
        self.com_ref = self.kin.com(q_stand)
        self.q_ref = self.q_stand.copy()  # fallbench order
        self.regime = "balance"
        self.phase = "double"  # double | shift | swing | landed | locked
        self.contacts = ("left", "right")
        self.t_phase = 0.0
        self._n = 0
        self.info = {"modes": [["balance", 0.0]], "mode": self.params.mode}
        self._peak = np.zeros(len(self.robot.joint_names))
        self._qp_s, self._cpu_s, self._status, self._failed = 0.0, 0.0, {}, 0
        self._ldot_des, self.shortfall = None, 0.0
        return None

    def trigger(self, t_s, sim):
        super().trigger(t_s, sim)
        mode = self.params.mode
        q, v = self.kin.q_v_of(sim.state())
        self.wbc.update(q, v)
        est = gfpe(self.kin, q, v, gravity_mps2=sim.gravity_mps2)
        stance = self.wbc.data.oMf[self.wbc.feet[self.stance_side][0]].translation[:2]
        self.info["trigger_gfpe_from_stance_m"] = round(float(
            np.linalg.norm(est.point_W[:2] - stance)), 4)
        self.info["trigger_gfpe_distance_m"] = round(float(est.distance_m), 4)
        self.info["trigger_capture_reach_m"] = round(self._reach_m(self._capture(sim)[0]), 4)
        if mode in ("step", "tripod"):
            self._start(mode, t_s, sim, reason=f"mode {mode}")
        return None

    @property
    def holding(self) -> bool:
        return self.phase == "locked"

    def command(self, t_s, sim):
        if self.phase == "locked":
            return None
        t0, c0 = time.perf_counter(), time.thread_time()
        st = sim.state()
        q, v = self.kin.q_v_of(st)
        w = self.wbc
        w.update(q, v)
        if (self.params.mode == "auto" and self.regime == "balance"
                and self.triggered_at_s is not None):
            self._auto_rule(t_s, sim, q, v)
        forces = (sim.contact_normal_forces()
                  if self.regime != "tripod" or self.phase in ("shift", "swing") else None)
        if self.regime != "tripod":
            lost = self._lost(t_s, sim, forces)
            if lost is not None:
                return lost
        if self.phase in ("shift", "swing"):
            self._advance_step(t_s, sim, forces, st)
            if self.phase == "locked":
                return self._lock(t_s, st)
        elif self.phase == "landed" and self.params.mode == "auto" and self._uncaptured(sim):
            return self._brace(t_s, sim, st)
        tasks, fz_max = self._tasks(t_s, st)
        sol = w.solve(self.contacts, tasks, fz_max)
        self._status[sol.status] = self._status.get(sol.status, 0) + 1
        self._n += 1
        self._qp_s += time.perf_counter() - t0
        self._cpu_s += time.thread_time() - c0
        if sol.status != "solved":
            self._failed += 1
            if self._failed >= MAX_FAILED_STEPS and self.regime != "tripod":
                # fallen, or the feet have left the floor (the tripod goes on to its lock)
                return self._give_up(t_s, f"the QP unsolved {MAX_FAILED_STEPS} steps in a row")
            return None  # keep the last torques
        self._failed = 0
        if self.regime == "balance" and self._ldot_des is not None:
            # How far the QP's linear momentum rate falls short of the desired one,
            # over m g: the desired ground reaction force and CoP are not achievable.
            self.shortfall = float(np.linalg.norm(sol.hdot[:3] - self._ldot_des)
                                   / (w.mass * 9.81))
            if self.triggered_at_s is not None:
                if self.shortfall > self._info.get("max_shortfall", 0.0):
                    self._info["max_shortfall"] = round(self.shortfall, 4)
        tau = sol.tau[self._pin_of]
        np.maximum(self._peak, np.abs(tau) / self.effort, out=self._peak)
        nj = len(tau)
        return JointCommand(st.joint_pos_rad, np.zeros(nj), np.zeros(nj), tau)

    def _lost(self, t_s, sim, forces) -> JointCommand | None:
        """Balance or a step has lost the robot (module docstring): a link other than
        the feet on the ground, or in balance a tilted sole, gives up (the hold's
        command); after auto's trigger a tilted sole goes to the tripod instead (None,
        as when nothing is lost)."""
        touched = np.flatnonzero(forces[self._not_feet] > FALLEN_CONTACT_N)
        if touched.size:  # fallen: nothing left for balance or a step to hold
            link = self.robot.link_names[int(self._not_feet[touched[0]])]
            return self._give_up(t_s, f"{link} touched the ground")
        tilted = self._tilted_sole() if self.regime == "balance" else None
        if tilted is None:
            return None
        why = f"the {tilted[0]} sole tilted {tilted[1]:.0f} deg"
        if self.params.mode != "auto" or self.triggered_at_s is None:
            return self._give_up(t_s, why)
        # auto: balance cannot hold it any more, and a step from a tilted stance does not
        # start: the tripod
        self.info["switch"] = {"t_s": float(t_s), "chose": "tripod", "why": why}
        self._start("tripod", t_s, sim, reason=why)
        return None

    def _tilted_sole(self) -> tuple[str, float] | None:
        """A foot in contact whose sole has rotated past FOOT_TILT_GIVE_UP_DEG from flat,
        and its tilt (deg), after ``update``; None if every sole is flat enough."""
        w = self.wbc
        limit = math.cos(math.radians(FOOT_TILT_GIVE_UP_DEG))
        for foot in self.contacts:
            cos_tilt = float(w.data.oMf[w.feet[foot][0]].rotation[2] @ self._sole_up[foot])
            if cos_tilt < limit:
                return foot, math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))
        return None

    def _give_up(self, t_s, why: str) -> JointCommand:
        """Balance or a step has lost the robot: hold the standing posture with the
        robot's PD from now on (``hold``, as ``none`` does)."""
        self.info["gave_up_s"] = float(t_s)
        self.info["gave_up_because"] = why
        self.info["modes"].append(["hold", float(t_s)])
        self.phase = "locked"
        return self.standing_command()

    # Regimes ---------------------------------------------------------------------------
    def _auto_rule(self, t_s, sim, q, v) -> None:
        """Balance -> step or tripod by the capture point's reach (module docstring): at
        the trigger, and later while balancing if the momentum rate is not achievable."""
        w, p = self.wbc, self.params
        at_trigger = t_s == self.triggered_at_s
        if not at_trigger and self.shortfall <= p.shortfall_limit:
            return
        est = gfpe(self.kin, q, v, gravity_mps2=sim.gravity_mps2)
        d = float(est.distance_m)
        xi, outside = self._capture(sim)
        reach = self._reach_m(xi)
        if at_trigger and reach <= p.balance_reach_m:
            self.info["rule_at_trigger"] = {"capture_reach_m": reach, "chose": "balance",
                                            "gfpe_distance_m": d,
                                            "capture_outside_m": float(outside)}
            return
        fall_deg = fall_direction_deg(est.point_W, w.soles_mid_W())
        steppable = abs(fall_deg) <= p.step_max_fall_deg
        regime = "step" if reach <= p.step_reach_m and steppable else "tripod"
        why = ("the capture point beyond the step's reach" if reach > p.step_reach_m else
               "a fall too far from straight ahead to step" if not steppable else
               "the capture point beyond balance's reach" if at_trigger else
               "the momentum rate not achievable")
        self.info["switch"] = {"t_s": float(t_s), "capture_reach_m": reach,
                               "gfpe_distance_m": d,
                               "balance_reach_m": p.balance_reach_m,
                               "step_reach_m": p.step_reach_m, "shortfall": self.shortfall,
                               "capture_point_W": xi.tolist(),
                               "capture_outside_m": float(outside),
                               "fall_direction_deg": float(fall_deg), "chose": regime,
                               "why": why}
        self._start(regime, t_s, sim, reason=why)

    def _start(self, regime: str, t_s: float, sim, reason: str) -> None:
        """Begin a step or the tripod at ``t_s``: the step point, the swing's start."""
        p, w = self.params, self.wbc
        st = sim.state()
        q, v = self.kin.q_v_of(st)
        w.update(q, v)
        est = gfpe(self.kin, q, v, gravity_mps2=sim.gravity_mps2)
        self.regime = regime
        self.info["modes"].append([regime, float(t_s)])
        self.info["reason"] = reason
        self.info.update(gfpe_x_m=float(est.point_W[0]), gfpe_y_m=float(est.point_W[1]))
        swing_fid = w.feet[self.swing_side][0]
        T_sw = w.data.oMf[swing_fid]
        if regime == "tripod":
            pos, _ = self.kin.link_poses(self.kin.standing_q())
            start = pos[self.robot.link_names.index(self.feet_roles[self.swing_side][0])][:2]
            fx, fy = p.initial_step_fraction_x, p.initial_step_fraction_y
            self._resolve_six(est, sim, (1 - fx) * start[0] + fx * est.point_W[0],
                              (1 - fy) * start[1] + fy * est.point_W[1])
            target = np.array([self.six["step_x_m"], self.six["step_y_m"]])
            self.arm_from = st.joint_pos_rad[[self.idx[j] for j in self.arms]].copy()
            self.arm_to = self._arm_targets()
            trunk = w.kin.frame_ids[self.robot.link_names.index(self.robot.link("trunk"))]
            self.trunk_fid = trunk
            self.trunk_R0 = w.data.oMf[trunk].rotation.copy()
            stance_y = float(w.data.oMf[w.feet[self.stance_side][0]].translation[1])
            toward = math.copysign(1.0, stance_y - float(w.com[1]))
            self.com_ref = np.array([w.com[0], w.com[1] + toward * p.weight_shift_m,
                                     self.com_ref[2]])
        else:
            target = est.point_W[:2].copy()
        target = self._clip_step(target, float(est.fall_direction_W[1]))
        self.swing_from = T_sw.translation.copy()
        self.swing_R = T_sw.rotation.copy()
        _, R0 = self.kin.link_poses(self.kin.standing_q())
        self.swing_R = pin.Quaternion(R0[self.robot.link_names.index(
            self.feet_roles[self.swing_side][0])]).toRotationMatrix()
        self.swing_to = np.array([target[0], target[1], self.swing_from[2]])
        self.info.update(step_x_m=float(target[0]), step_y_m=float(target[1]))
        self.swing_foot = self.feet_roles[self.swing_side][0]
        self.t_phase = t_s
        self.phase = "shift" if p.weight_shift_s > 0 else "swing"
        self.lifted = False

    def _resolve_six(self, est, sim, step_x_m: float, step_y_m: float) -> None:
        """The six at the GFPE ``est``: the store's, else the initial ones (this step
        point and the initial shoulder angles)."""
        p = self.params
        initial = {"step_x_m": float(step_x_m), "step_y_m": float(step_y_m)}
        for side in ("left", "right"):
            initial[f"{side}_shoulder_pitch_deg"] = p.initial_shoulder_pitch_deg
            initial[f"{side}_shoulder_roll_deg"] = p.initial_shoulder_roll_deg
        self.six = self.resolve_learnable(est.point_W[:2], initial, sim.name)

    def _capture(self, sim) -> tuple[np.ndarray, float]:
        """The instantaneous capture point (world xy, m) and its signed distance outside
        the support polygon of the feet in contact (m; < 0 inside), after ``update``."""
        w = self.wbc
        com, vcom = w.com, w.hg[:3] / w.mass
        xi = com[:2] + vcom[:2] / math.sqrt(sim.gravity_mps2 / max(com[2], 1e-3))
        return xi, _outside_m(np.vstack([w.corners_W(f)[:, :2] for f in self.contacts]), xi)

    def _reach_m(self, xi: np.ndarray) -> float:
        """How far the capture point ``xi`` (world xy) lies from the feet's midpoint (m),
        after ``update``: the linear inverted pendulum's reach of the fall."""
        return float(np.linalg.norm(xi - self.wbc.soles_mid_W()[:2]))

    def _uncaptured(self, sim) -> bool:
        """After a reactive step: is the capture point further outside the feet's support
        polygon than ``brace_capture_outside_m``?"""
        xi, outside = self._capture(sim)
        if outside <= self.params.brace_capture_outside_m:
            return False
        self.info["brace"] = {"capture_point_W": xi.tolist(),
                              "capture_outside_m": float(outside)}
        return True

    def _brace(self, t_s, sim, st) -> JointCommand:
        """The step did not capture the fall: the tripod without its step. The arms go to
        the tripod's targets (the six's shoulder angles: the store's at the GFPE of now,
        else the initial ones), and every joint locks at once (the tripod's lock)."""
        q, v = self.kin.q_v_of(st)
        est = gfpe(self.kin, q, v, gravity_mps2=sim.gravity_mps2)
        self._resolve_six(est, sim, est.point_W[0], est.point_W[1])
        self.arm_to = self._arm_targets()
        self.regime = "tripod"
        self.info["modes"].append(["brace", float(t_s)])
        self.phase = "locked"
        return self._lock(t_s, st)

    def _clip_step(self, target: np.ndarray, fall_y: float = 0.0) -> np.ndarray:
        """The step point inside the reach: the lateral gap and max_step_m from the
        stance foot (as the kinematic tripod clips it); against a fall toward the swing
        side (``fall_y``: the fall direction's y, more than :data:`SIDEWAYS` outward) a
        reactive step keeps at least the feet's lateral distance at its start (MuJoCo:
        150 N at 20 deg fell stepping inward to the gap, recovered keeping it; at 0 deg
        the narrower step recovers 250 N, the wider one does not)."""
        p, w = self.params, self.wbc
        stance = w.data.oMf[w.feet[self.stance_side][0]].translation[:2]
        asked = target.copy()
        gap = p.min_feet_gap_m
        outward = -fall_y if self.swing_side == "right" else fall_y
        if self.regime == "step" and outward > SIDEWAYS:
            # a reactive step against a sideways fall toward the swing side keeps the
            # feet's lateral distance (the GFPE lies inward of the swing foot)
            swing = w.data.oMf[w.feet[self.swing_side][0]].translation[:2]
            gap = max(gap, abs(float(swing[1] - stance[1])))
        if self.swing_side == "right":
            target[1] = min(target[1], stance[1] - gap)
        else:
            target[1] = max(target[1], stance[1] + gap)
        offset = target - stance
        if np.linalg.norm(offset) > p.max_step_m:
            target = stance + offset / np.linalg.norm(offset) * p.max_step_m
        self.info["step_clipped"] = bool(np.linalg.norm(target - asked) > 1e-9)
        return target

    def _advance_step(self, t_s, sim, forces, st) -> None:
        """Weight shift -> swing -> touchdown."""
        p = self.params
        tau = t_s - self.t_phase
        if self.phase == "shift" and tau >= p.weight_shift_s:
            self.phase = "swing"
            self.contacts = (self.stance_side,)
        if self.phase != "swing":
            return
        s = (tau - p.weight_shift_s) / p.swing_s
        force = float(forces[self.foot_link_idx[self.swing_side]].sum())
        self.lifted = self.lifted or force < 1.0
        if self.lifted and s > 0.5 and force > p.touchdown_N:
            self.info["touchdown_s"] = float(t_s)
            if self.regime == "tripod":
                self.phase = "locked"
                return
            self.phase = "landed"
            self.contacts = ("left", "right")
            mid = self.wbc.soles_mid_W()
            self.com_ref = np.array([mid[0], mid[1], self.com_ref[2]])
            legs = [self.idx[j] for j in self.legs]
            self.q_ref[legs] = st.joint_pos_rad[legs]

    def _lock(self, t_s, st) -> JointCommand:
        """The tripod's lock at the touchdown: the robot's PD, legs at their angles, arms
        at their targets, gains x lock_gain_scale."""
        p = self.params
        q_des = st.joint_pos_rad.copy()
        arms = [self.idx[j] for j in self.arms]
        q_des[arms] = self.arm_to
        self.info["legs_locked_s"] = float(t_s)
        self.info["modes"].append(["tripod_lock", float(t_s)])
        return JointCommand(q_des, self.kp * p.lock_gain_scale, self.kd * p.lock_gain_scale)

    # Tasks -----------------------------------------------------------------------------
    def _tasks(self, t_s, st) -> tuple[list[Task], dict | None]:
        p, w = self.params, self.wbc
        tasks = []
        gains = "step" if self.regime == "step" and self.phase in ("shift", "swing") \
            else "balance"
        g11 = getattr(p, f"{gains}_gamma11_per_s")
        g21 = getattr(p, f"{gains}_gamma21_per_s")
        g22 = getattr(p, f"{gains}_gamma22_per_s2")
        com, vcom = w.com, w.hg[:3] / w.mass
        ldot = w.mass * (g21 * (0.0 - vcom) + g22 * (self.com_ref - com))
        self._ldot_des = ldot
        kdot = g11 * (0.0 - w.hg[3:])
        weights = np.array([p.linear_weight] * 3 + [p.angular_weight] * 3)
        if self.regime == "tripod":
            # give both up, but for the kinematic tripod's weight shift: the CoM moves
            # weight_shift_m sideways toward the stance foot (y only)
            weights = np.array([p.tripod_linear_weight] * 3 + [p.tripod_angular_weight] * 3)
            weights[1] = max(weights[1], p.tripod_shift_weight)
        if weights.any():
            tasks.append(Task("momentum", w.Ag, np.concatenate((ldot, kdot)) - w.dAg_v,
                              weights))
        # Posture (fallbench order -> pinocchio v columns).
        q_ref = self.q_ref.copy()
        weight = np.full(len(q_ref), p.posture_weight)
        if self.regime == "tripod":
            arms = [self.idx[j] for j in self.arms]
            s_arm = smoothstep((t_s - self.t_phase) / p.arm_s)
            q_ref[arms] = self.arm_from + s_arm * (self.arm_to - self.arm_from)
            weight[arms] = p.arm_weight
        A = self._posture_A
        b = p.posture_kp_per_s2 * (q_ref - st.joint_pos_rad) - p.posture_kd_per_s * \
            st.joint_vel_radps
        tasks.append(Task("posture", A, b, weight))
        fz_max = None
        if self.phase in ("shift", "swing"):
            tau = t_s - self.t_phase
            if self.phase == "shift":
                frac = 1.0 - smoothstep(tau / p.weight_shift_s)
                fz_max = {self.swing_side: frac * w.mass * 9.81 / 4 + 1e-3}
            s = (tau - p.weight_shift_s) / p.swing_s
            pos, vel, acc = self._swing_ref(s)
            T, J, fv, drift = w.frame(w.feet[self.swing_side][0])
            a_lin = acc + p.swing_kp_per_s2 * (pos - T.translation) + p.swing_kd_per_s * (
                vel - fv[:3])
            err = pin.log3(self.swing_R @ T.rotation.T)
            a_ang = p.swing_kp_per_s2 * err - p.swing_kd_per_s * fv[3:]
            if self.phase == "swing":
                tasks.append(Task("swing", J, np.concatenate((a_lin, a_ang)) - drift,
                                  p.swing_weight))
            if self.regime == "tripod":
                self._trunk_task(tasks, trunk_bend(p, tau))
        elif self.regime == "tripod":
            self._trunk_task(tasks, 1.0)
        return tasks, fz_max

    def _trunk_task(self, tasks, bend: float) -> None:
        """The trunk pitched by ``bend`` (0..1) of ``trunk_pitch_deg``; once the swing
        foot has landed, the whole bend."""
        p, w = self.params, self.wbc
        pitch = math.radians(p.trunk_pitch_deg) * bend
        c, sn = math.cos(pitch), math.sin(pitch)
        R_des = np.array([[c, 0.0, sn], [0.0, 1.0, 0.0], [-sn, 0.0, c]]) @ self.trunk_R0
        T, J, fv, drift = w.frame(self.trunk_fid)
        a = p.trunk_kp_per_s2 * pin.log3(R_des @ T.rotation.T) - p.trunk_kd_per_s * fv[3:]
        tasks.append(Task("trunk", J[3:], a - drift[3:], p.trunk_weight))

    def _swing_ref(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Swing-foot position, velocity, acceleration at swing phase ``s`` (0..1)."""
        p = self.params
        h = 1e-3
        def pos(x):
            x = min(max(x, 0.0), 1.0)
            out = self.swing_from + smoothstep(x) * (self.swing_to - self.swing_from)
            out[2] += p.step_height_m * math.sin(math.pi * x)
            return out
        if s >= 1.0:
            down = pos(1.0)
            down[2] -= 0.02  # press down until the touchdown
            return down, np.array([0.0, 0.0, -0.1]), np.zeros(3)
        ds = 1.0 / p.swing_s
        p0, p1, p2 = pos(s - h), pos(s), pos(s + h)
        return p1, (p2 - p0) / (2 * h) * ds, (p2 - 2 * p1 + p0) / h ** 2 * ds ** 2

    def _arm_targets(self) -> np.ndarray:
        """Straight arms at the shoulder angles of the six (the kinematic tripod's)."""
        r = self.robot
        targets = arm_shoulders(r, self.six, self.params.shoulder_angles)
        return np.array([targets.get(j, r.straight_arm(j)) for j in self.arms])

    def _summarise(self) -> None:
        n = max(self._n, 1)
        info = self._info
        info["peak_command_torque_fraction"] = {
            j: round(float(f), 4) for j, f in zip(self.robot.joint_names, self._peak,
                                                   strict=True)}
        info["max_command_torque_fraction"] = round(float(self._peak.max()), 4)
        info["qp_status"] = dict(self._status)
        info["control_steps"] = self._n
        info["control_step_ms"] = round(1e3 * self._qp_s / n, 4)  # wall time
        info["control_step_cpu_ms"] = round(1e3 * self._cpu_s / n, 4)  # this thread's CPU
        info["regime"] = self.regime
        info["qp_solver_build"] = proxsuite_build()  # the generic one: the same bits anywhere


def _outside_m(points_xy: np.ndarray, p: np.ndarray) -> float:
    """Signed distance (m) of ``p`` outside the convex hull of ``points_xy`` (< 0 inside)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points_xy)
    return float(np.max(hull.equations[:, :2] @ p + hull.equations[:, 2]))


_WBC: dict = {}


def _wbc_for(kin, feet, friction: float, gravity_mps2: float) -> WholeBodyQP:
    """One QP per robot, friction and gravity per process (the sole corners and the
    solvers are built once)."""
    key = (str(kin.robot.urdf_path), float(friction), float(gravity_mps2))
    if key not in _WBC:
        _WBC[key] = WholeBodyQP(kin, feet, friction=friction, gravity_mps2=gravity_mps2)
    return _WBC[key]

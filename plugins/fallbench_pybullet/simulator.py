"""The PyBullet simulator backend.

Setup (mirrors :mod:`fallbench_mujoco.simulator`; the same URDF, the same PD law):

- Each simulator owns its own physics client in DIRECT mode
  (``pybullet_utils.bullet_client.BulletClient``), so several can live in one process.
  Gravity (pybullet's default is 0) and the time step (default 1/240 s) are set
  explicitly, with ``numSubSteps = 0``.
- The robot's URDF is loaded with ``useFixedBase=False`` and
  ``URDF_USE_INERTIA_FROM_FILE`` only: no ``URDF_MERGE_FIXED_LINKS`` (the fixed torso
  and head stay links of their own) and no self-collision (MuJoCo filters robot-robot
  contacts too). Joints and links are mapped by name, never by index: pybullet orders
  its joints differently from the URDF (the arms come before the legs here).
- The floor is a static infinite plane (``GEOM_PLANE``) at z = 0.
- Friction: Bullet combines the friction of a contact pair as the *product* of the two
  coefficients (MuJoCo takes the max, DART the min). The robot's links get
  ``settings.friction`` and the plane 1.0, so the pair has exactly
  ``settings.friction``. Rolling and spinning friction are 0 (MuJoCo's ``condim 3`` has
  none either), restitution 0 by default (also combined as a product).
- Link linear/angular damping is set to 0 (pybullet's default is 0.04, a drag that
  MuJoCo does not have).
- Joint damping: pybullet applies the URDF ``<dynamics damping>`` itself, as an
  explicit torque ``-damping * qd`` added every step (``applyJointDamping`` in
  PhysicsServerCommandProcessor; verified: changing ``jointDamping`` changes a free
  joint's velocity decay). MuJoCo uses the same URDF damping, so nothing is added here.
- Joint PD: the default velocity motors (which brake every joint) are disabled with
  ``VELOCITY_CONTROL`` and force 0, then each step
  ``tau = kp (q_des - q) - kd qd + tau_ff`` is computed with numpy from the state at the
  start of the step, clipped to the URDF effort limits (pybullet does not clamp
  ``TORQUE_CONTROL``; MuJoCo clamps its actuators to the same limits) and applied with
  ``setJointMotorControlArray(TORQUE_CONTROL)``.
- pybullet caps every generalised velocity of a multibody (joint speeds *and* the base's
  linear/angular velocity) at 100 by default; the cap is raised to
  ``settings.max_joint_velocity_radps`` so that it neither clips a fall nor hides a
  blow-up from :meth:`diverged`.

Conventions and pitfalls handled here:

- ``getBasePositionAndOrientation`` / ``getBaseVelocity`` and
  ``resetBasePositionAndOrientation`` use the base's *inertial* (CoM) frame, not the URDF
  link origin (the pelvis CoM sits 3 cm above its origin). They are converted to the
  link-origin convention of :mod:`fallbench.recording`: origin = com - R l, velocity of
  the origin = v_com + w x (origin - com), where l is the inertial offset in the link.
- Link frames come from ``getLinkState`` fields 4/5 (``worldLinkFramePosition`` /
  ``Orientation``); fields 0/1 are the link's CoM frame. Quaternions are xyzw already.
- pybullet clears external forces after every ``stepSimulation``; a push is stored and
  re-applied every step at the link's CoM (world position, ``WORLD_FRAME``).
- Contact normal forces come from ``getContactPoints(robot, plane)`` field 9 (N), which
  describes the step just taken; they are summed per link (link index -1 = base).
- Joint limits are enforced by pybullet as rigid constraints (MuJoCo's are soft).

Engine differences that remain (properties of the contact models, not of the setup):

- Bullet's contact is rigid (an LCP solved by sequential impulses, penetration corrected
  with ``contact_erp``); MuJoCo's is soft (solref time constant). Raw one-step force
  peaks are therefore much larger here (about impulse / dt) and are per-engine numbers:
  compare impulses, windowed peaks or impact velocities across engines.
- Even when the motion agrees, which link touches first in a *symmetric* fall (both
  thighs or both hands at once) can flip between engines with tiny numerical noise; the
  runner's tie-break is the URDF link order.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient
from pydantic import Field

from fallbench.robot import Robot
from fallbench.simulator import (
    MAX_JOINT_SPEED_RADPS,
    MAX_LINEAR_SPEED_MPS,
    JointCommand,
    SimSettings,
    Simulator,
    State,
)

PLANE_FRICTION = 1.0  # the plane's own coefficient; the pair gets robot x plane = friction
#: Explicit PD stability margins used by ``substeps: auto`` (the hard limits are 2 and 2).
AUTO_DAMPING_LIMIT = 1.6  # max (kd + damping) h / I_eff (20 % below the limit 2)
AUTO_SPRING_LIMIT = 1.0  # max h sqrt(kp / I_eff)
AUTO_MAX_SUBSTEPS = 64
FLUSH_HEIGHT_M = 1000.0  # m, where reset() lifts the robot to drop old contact points


class PybulletSettings(SimSettings):
    solver_iterations: int = Field(
        100, gt=0, description="sequential-impulse (PGS) iterations per step "
        "(numSolverIterations; pybullet's default is 50)")
    erp: float = Field(
        0.2, ge=0, le=1, description="error reduction parameter of joint (limit) constraints: "
        "fraction of the position error corrected per step (dimensionless)")
    contact_erp: float = Field(
        0.2, ge=0, le=1, description="error reduction parameter of contacts: fraction of the "
        "penetration corrected per step (dimensionless)")
    friction_erp: float = Field(
        0.2, ge=0, le=1, description="error reduction parameter of friction constraints "
        "(dimensionless)")
    restitution: float = Field(
        0.0, ge=0, le=1, description="coefficient of restitution of the robot's links and the "
        "plane (combined as a product; 0 = perfectly inelastic impacts)")
    enable_cone_friction: bool = Field(
        True, description="implicit friction cone (True) or pyramid approximation (False); "
        "MuJoCo's default here is an elliptic cone")
    deterministic_overlapping_pairs: bool = Field(
        True, description="sort the broadphase's overlapping pairs so that contact order, "
        "and hence the solver's result, does not depend on memory layout")
    substeps: int | Literal["auto"] = Field(
        "auto", description="engine steps per fallbench step (engine step h = timestep_s / "
        "substeps); the Python PD is re-evaluated and the push re-applied every engine step, "
        "contact forces are averaged over them. pybullet integrates the PD torque explicitly, "
        "which is unstable when (kd + damping) h / I_eff > 2 for a joint (MuJoCo's "
        "implicitfast treats kd implicitly). 'auto': the fewest substeps with "
        f"(kd + damping) h / I_eff <= {AUTO_DAMPING_LIMIT} and h sqrt(kp / I_eff) <= "
        f"{AUTO_SPRING_LIMIT} for every joint, using the robot's own gains and I_eff = "
        "1 / (M^-1)_ii of the free-floating robot in its standing posture")
    max_joint_velocity_radps: float = Field(
        1.0e4, gt=0, description="pybullet's cap on every generalised velocity of the robot "
        "(rad/s for joints, also m/s and rad/s for the base); default 100 would clip a fall "
        "and hide blow-ups, so it is set far above the divergence limits")


def _rotate(quat_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector(s) ``v`` by unit quaternion(s) ``quat_xyzw`` (vectorised, (..., 3))."""
    u, w = quat_xyzw[..., :3], quat_xyzw[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of xyzw quaternions (vectorised)."""
    av, aw = a[..., :3], a[..., 3:4]
    bv, bw = b[..., :3], b[..., 3:4]
    vec = aw * bv + bw * av + np.cross(av, bv)
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([vec, w], axis=-1)


def _quat_conj(q: np.ndarray) -> np.ndarray:
    return np.concatenate([-q[..., :3], q[..., 3:4]], axis=-1)


class PybulletSimulator(Simulator):
    name = "pybullet"
    Settings = PybulletSettings

    def __init__(self, robot: Robot, timestep_s: float, settings=None):
        super().__init__(robot, timestep_s, settings)
        s: PybulletSettings = self.settings
        self.client = c = BulletClient(connection_mode=pybullet.DIRECT)
        c.resetSimulation()
        c.setPhysicsEngineParameter(
            fixedTimeStep=self.timestep_s,  # set again below, once substeps are known
            numSubSteps=0,
            numSolverIterations=s.solver_iterations,
            erp=s.erp,
            contactERP=s.contact_erp,
            frictionERP=s.friction_erp,
            enableConeFriction=int(s.enable_cone_friction),
            deterministicOverlappingPairs=int(s.deterministic_overlapping_pairs),
        )
        c.setGravity(0.0, 0.0, -s.gravity_mps2)

        # Floor: a static infinite plane at z = 0.
        plane_shape = c.createCollisionShape(pybullet.GEOM_PLANE)
        self.plane = c.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=plane_shape,
                                       basePosition=[0.0, 0.0, 0.0])
        c.changeDynamics(self.plane, -1, lateralFriction=PLANE_FRICTION, rollingFriction=0.0,
                         spinningFriction=0.0, restitution=s.restitution)

        # Robot: the same URDF as every engine; fixed links stay links.
        self.body = b = c.loadURDF(str(robot.urdf_path), basePosition=[0.0, 0.0, 1.0],
                                   useFixedBase=False, flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        n_pb = c.getNumJoints(b)
        base_name = c.getBodyInfo(b)[0].decode()
        link_index = {base_name: -1}
        joint_index, effort, damping = {}, {}, {}
        for j in range(n_pb):
            info = c.getJointInfo(b, j)
            link_index[info[12].decode()] = j
            if info[2] != pybullet.JOINT_FIXED:
                joint_index[info[1].decode()] = j
                effort[info[1].decode()] = info[10]
                damping[info[1].decode()] = info[6]
        missing = [x for x in self.link_names if x not in link_index]
        missing += [x for x in self.joint_names if x not in joint_index]
        if missing:
            raise RuntimeError(f"pybullet: URDF loaded without {', '.join(missing)}")
        self._link_ids = np.array([link_index[x] for x in self.link_names])
        self._link_index = link_index
        self._jidx = [joint_index[x] for x in self.joint_names]
        self._effort = np.array([effort[x] for x in self.joint_names])
        # pybullet link index (-1 = base) -> position in link_names
        self._pb_to_link = np.full(n_pb + 1, -1)
        self._pb_to_link[self._link_ids + 1] = np.arange(len(self.link_names))

        for link in range(-1, n_pb):
            c.changeDynamics(b, link, lateralFriction=s.friction, rollingFriction=0.0,
                             spinningFriction=0.0, restitution=s.restitution,
                             linearDamping=0.0, angularDamping=0.0)
        c.changeDynamics(b, -1, maxJointVelocity=s.max_joint_velocity_radps)
        # Default velocity motors brake every joint: disable them (force 0).
        nj = len(self._jidx)
        c.setJointMotorControlArray(b, self._jidx, pybullet.VELOCITY_CONTROL,
                                    forces=[0.0] * nj)

        # Masses and inertial frames (link frame -> CoM frame) from the engine.
        dyn = [c.getDynamicsInfo(b, link) for link in range(-1, n_pb)]
        self._masses = np.array([d[0] for d in dyn])  # index = pybullet link + 1
        self._mass = float(self._masses.sum())
        self._base_inertial_pos = np.array(dyn[0][3])
        self._base_inertial_quat = np.array(dyn[0][4])
        self._link_pb_ids = list(range(n_pb))

        # Command and cached state (joint state after the last step).
        zeros = np.zeros(nj)
        self._q_des, self._kp, self._kd, self._tau_ff = zeros, zeros, zeros, zeros
        self._q, self._qd = zeros.copy(), zeros.copy()
        self._push_link: int | None = None
        self._push_force: list[float] | None = None
        self._k = 0
        self._auto_info: dict[str, Any] = {}
        if s.substeps == "auto":
            self._n_sub = self._auto_substeps(n_pb, damping)
        else:
            self._n_sub = int(s.substeps)
        c.setPhysicsEngineParameter(fixedTimeStep=self.timestep_s / self._n_sub)
        self._step_c_link: list[int] = []  # contacts of the last fallbench step
        self._step_c_force: list[float] = []
        self._rec_n = 0
        self._version = f"pybullet API {pybullet.getAPIVersion()}"
        # BulletClient builds a functools.partial on every attribute access: bind the
        # per-step calls once.
        self._set_motors = c.setJointMotorControlArray
        self._step_sim = c.stepSimulation
        self._joint_states = c.getJointStates
        self._base_pose = c.getBasePositionAndOrientation
        self._base_vel = c.getBaseVelocity
        self._contacts = c.getContactPoints
        self._link_state = c.getLinkState
        self._apply_force = c.applyExternalForce

    def _auto_substeps(self, n_pb: int, damping: dict[str, float]) -> int:
        """Fewest substeps that keep the explicit PD of every joint stable (with margin)."""
        c, b = self.client, self.body
        posture = self.robot.standing_posture()
        movable = [j for j in range(n_pb) if c.getJointInfo(b, j)[2] != pybullet.JOINT_FIXED]
        names = [c.getJointInfo(b, j)[1].decode() for j in movable]
        mass_matrix = np.array(c.calculateMassMatrix(b, [posture[x] for x in names]))
        inertia = 1.0 / np.diag(np.linalg.inv(mass_matrix))[-len(movable):]  # I_eff per dof
        need, worst = 1.0, ""
        for name, i_eff in zip(names, inertia, strict=True):
            gains = self.robot.gains(name)
            n_damp = (gains.kd_Nms_per_rad + damping[name]) * self.timestep_s / i_eff
            n_spring = math.sqrt(gains.kp_Nm_per_rad / i_eff) * self.timestep_s
            n = max(n_damp / AUTO_DAMPING_LIMIT, n_spring / AUTO_SPRING_LIMIT)
            if n > need:
                need, worst = n, name
        n_sub = min(AUTO_MAX_SUBSTEPS, max(1, math.ceil(need - 1e-9)))
        self._auto_info = {"limiting_joint": worst, "ratio_at_one_substep": round(float(need), 3)}
        return n_sub

    # Lifecycle ---------------------------------------------------------------------
    def reset(self, base_height_m: float) -> None:
        c, b = self.client, self.body
        posture = self.robot.standing_posture()
        q0 = np.array([posture[j] for j in self.joint_names])
        # Put the link origin at (0, 0, h), identity orientation: pybullet wants the CoM.
        origin = np.array([0.0, 0.0, base_height_m])
        com = origin + self._base_inertial_pos  # R_link = I
        # Bullet keeps contact manifolds (points and their impulses, used to warm-start
        # the solver) across resetBasePositionAndOrientation. Lift the robot far above
        # the floor and run collision detection once: every old point is then beyond the
        # breaking threshold and dropped, so the episode starts like a fresh simulator.
        c.resetBasePositionAndOrientation(b, [0.0, 0.0, FLUSH_HEIGHT_M], [0.0, 0.0, 0.0, 1.0])
        c.performCollisionDetection()
        c.resetBasePositionAndOrientation(b, com.tolist(), self._base_inertial_quat.tolist())
        c.resetBaseVelocity(b, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
        for j, q in zip(self._jidx, q0, strict=True):
            c.resetJointState(b, j, float(q), 0.0)
        self._push_link, self._push_force = None, None
        self._k = 0
        self._step_c_link, self._step_c_force = [], []
        self._q, self._qd = q0.copy(), np.zeros(len(q0))
        zeros = np.zeros(len(q0))
        self.apply(JointCommand(q0.copy(), zeros, zeros.copy()))

    def _read_joints(self) -> None:
        pos, vel, _, _ = zip(*self._joint_states(self.body, self._jidx), strict=True)
        self._q = np.array(pos)
        self._qd = np.array(vel)

    def step(self) -> None:
        b, plane = self.body, self.plane
        c_link: list[int] = []
        c_force: list[float] = []
        for _ in range(self._n_sub):
            tau = self._kp * (self._q_des - self._q) - self._kd * self._qd + self._tau_ff
            np.clip(tau, -self._effort, self._effort, out=tau)
            self._set_motors(b, self._jidx, pybullet.TORQUE_CONTROL, forces=tau.tolist())
            if self._push_force is not None:  # cleared by every stepSimulation: re-apply
                link = self._push_link
                com = self._base_pose(b)[0] if link == -1 else self._link_state(b, link)[0]
                self._apply_force(b, link, self._push_force, com, pybullet.WORLD_FRAME)
            self._step_sim()
            self._read_joints()
            cps = self._contacts(b, plane)
            c_link += [cp[3] for cp in cps]
            c_force += [cp[9] for cp in cps]
        self._k += 1
        self._step_c_link, self._step_c_force = c_link, c_force
        k = self._rec_k
        if k < self._rec_n:  # recording: raw engine values, converted once at the end
            pos, orn = self._base_pose(b)
            lin, ang = self._base_vel(b)
            raw = self._raw_base[k]
            raw[0:3] = pos
            raw[3:7] = orn
            raw[7:10] = lin
            raw[10:13] = ang
            self._raw_q[k] = self._q
            self._raw_qd[k] = self._qd
            self._raw_nc[k] = len(c_link)
            self._c_link += c_link
            self._c_force += c_force
            self._rec_k = k + 1

    @property
    def time_s(self) -> float:
        return self._k * self.timestep_s

    # Inputs ------------------------------------------------------------------------
    def set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        if force_W is None:
            self._push_link, self._push_force = None, None
            return
        self._push_link = self._link_index[link]
        self._push_force = [float(f) for f in np.asarray(force_W, float)]

    def apply(self, command: JointCommand) -> None:
        nj = len(self._jidx)
        self._q_des = np.array(command.q_des_rad, float).reshape(nj)
        self._kp = np.array(command.kp_Nm_per_rad, float).reshape(nj)
        self._kd = np.array(command.kd_Nms_per_rad, float).reshape(nj)
        self._tau_ff = (np.zeros(nj) if command.tau_ff_Nm is None
                        else np.array(command.tau_ff_Nm, float).reshape(nj))

    # Outputs -----------------------------------------------------------------------
    def _base_origin(self, com_pos, com_quat) -> tuple[np.ndarray, np.ndarray]:
        """Base link origin and orientation from the base's CoM frame (vectorised)."""
        quat = _quat_mul(np.asarray(com_quat, float), _quat_conj(self._base_inertial_quat))
        pos = np.asarray(com_pos, float) - _rotate(quat, self._base_inertial_pos)
        return pos, quat

    def state(self) -> State:
        c, b = self.client, self.body
        com, com_quat = c.getBasePositionAndOrientation(b)
        lin, ang = c.getBaseVelocity(b)
        pos, quat = self._base_origin(com, com_quat)
        ang = np.array(ang)
        return State(
            time_s=self.time_s,
            base_pos_W=pos,
            base_quat_xyzw=quat,
            base_linvel_W=np.array(lin) + np.cross(ang, pos - np.asarray(com)),
            base_angvel_W=ang,
            joint_pos_rad=self._q.copy(),
            joint_vel_radps=self._qd.copy(),
        )

    def contact_normal_forces(self) -> np.ndarray:
        """Normal force per link, averaged over the engine steps of the last step (N)."""
        out = np.zeros(len(self.link_names))
        if self._step_c_link:
            links = np.asarray(self._step_c_link, dtype=np.int64)
            np.add.at(out, self._pb_to_link[links + 1], self._step_c_force)
        return out / self._n_sub

    def com_pos_W(self) -> np.ndarray:
        c, b = self.client, self.body
        coms = np.empty((len(self._masses), 3))
        coms[0] = c.getBasePositionAndOrientation(b)[0]
        states = c.getLinkStates(b, self._link_pb_ids, computeForwardKinematics=1)
        coms[1:] = [st[0] for st in states]  # field 0: the link's CoM (world)
        return self._masses @ coms / self._mass

    def total_mass_kg(self) -> float:
        return self._mass

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        c, b = self.client, self.body
        i = self._link_index[link]
        if i == -1:
            com, com_quat = c.getBasePositionAndOrientation(b)
            return self._base_origin(com, com_quat)
        st = c.getLinkState(b, i, computeForwardKinematics=1)
        return np.array(st[4]), np.array(st[5])  # link frame, not the CoM frame

    def diverged(self) -> str | None:
        lin, ang = self.client.getBaseVelocity(self.body)
        base_speed = max(abs(x) for x in lin)
        spin = max(abs(x) for x in ang)
        joint_speed = np.abs(self._qd).max(initial=0.0)
        pos = self.client.getBasePositionAndOrientation(self.body)[0]
        if not np.isfinite(base_speed + spin + joint_speed + sum(pos) + self._q.sum()):
            return "non-finite state"
        # The CoM speed; the origin's differs by w x 3 cm, far below the limit's margin.
        if base_speed > MAX_LINEAR_SPEED_MPS:
            return "base speed above 100 m/s"
        if joint_speed > MAX_JOINT_SPEED_RADPS:
            return "joint speed above 1000 rad/s"
        return None

    def report(self) -> dict[str, Any]:
        s = self.settings
        params = self.client.getPhysicsEngineParameters()
        return {
            "engine": "pybullet",
            "version": self._version,
            "timestep_s": self.timestep_s,
            "engine_timestep_s": params["fixedTimeStep"],
            "substeps": self._n_sub,
            "substeps_setting": s.substeps,
            **({"substeps_auto": self._auto_info} if self._auto_info else {}),
            "num_sub_steps": params["numSubSteps"],
            "gravity_mps2": -params["gravityAccelerationZ"],
            "friction": s.friction,
            "friction_combination": (
                f"product of the two bodies' coefficients: robot links {s.friction} x "
                f"plane {PLANE_FRICTION}"),
            "rolling_friction": 0.0,
            "spinning_friction": 0.0,
            "restitution": s.restitution,
            "contact_model": "rigid LCP (sequential impulse)",
            "solver_iterations": params["numSolverIterations"],
            "erp": s.erp,
            "contact_erp": s.contact_erp,
            "friction_erp": s.friction_erp,
            "cone_friction": s.enable_cone_friction,
            "deterministic_overlapping_pairs": s.deterministic_overlapping_pairs,
            "max_joint_velocity_radps": s.max_joint_velocity_radps,
            "link_damping": "linear 0, angular 0",
            "joint_damping": "URDF <dynamics damping>, applied by pybullet (explicit)",
            "pd": "torque PD in Python, clipped to URDF effort, TORQUE_CONTROL",
            "self_collision": False,
        }

    # Recording: raw engine values per step, converted once at the end. -------------
    def start_recording(self, n_steps: int) -> None:
        nj = len(self._jidx)
        self._raw_t0 = self._k
        self._raw_base = np.full((n_steps, 13), np.nan)  # com pos, com quat, v_com, w
        self._raw_q = np.full((n_steps, nj), np.nan)
        self._raw_qd = np.full((n_steps, nj), np.nan)
        self._raw_nc = np.zeros(n_steps, dtype=np.int64)
        self._c_link: list[int] = []
        self._c_force: list[float] = []
        self._rec_k, self._rec_n = 0, n_steps

    def stop_recording(self) -> dict[str, np.ndarray]:
        n = self._rec_k
        self._rec_k = self._rec_n = 0
        raw = self._raw_base[:n]
        com, com_quat, lin, ang = raw[:, 0:3], raw[:, 3:7], raw[:, 7:10], raw[:, 10:13]
        pos, quat = self._base_origin(com, com_quat)
        forces = np.zeros((n, len(self.link_names)))
        counts = self._raw_nc[:n]
        m = int(counts.sum())
        if m:
            rows = np.repeat(np.arange(n), counts)
            cols = self._pb_to_link[np.asarray(self._c_link[:m], dtype=np.int64) + 1]
            np.add.at(forces, (rows, cols), np.asarray(self._c_force[:m], dtype=float))
            forces /= self._n_sub  # mean over the engine steps = impulse / timestep_s
        self._c_link, self._c_force = [], []
        return {
            "time_s": (self._raw_t0 + 1 + np.arange(n)) * self.timestep_s,
            "base_pos_W": pos,
            "base_quat_xyzw": quat,
            "base_linvel_W": lin + np.cross(ang, pos - com),
            "base_angvel_W": ang.copy(),
            "joint_pos_rad": self._raw_q[:n].copy(),
            "joint_vel_radps": self._raw_qd[:n].copy(),
            "contact_force_N": forces,
        }

    def close(self) -> None:
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            except pybullet.error:
                pass
            self.client = None

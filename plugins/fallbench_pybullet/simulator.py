"""The PyBullet simulator backend.

Setup (mirrors :mod:`fallbench_mujoco.simulator`: the same URDF, the same PD law):

- Each simulator owns its own physics client in DIRECT mode
  (``pybullet_utils.bullet_client.BulletClient``), so several can live in one process.
  Gravity (pybullet's default is 0) and the time step (default 1/240 s) are set
  explicitly, with ``numSubSteps = 0``.
- The robot's URDF is loaded with ``useFixedBase=False`` and
  ``URDF_USE_INERTIA_FROM_FILE`` only: no ``URDF_MERGE_FIXED_LINKS`` (the fixed torso
  and head stay links of their own) and no self-collision (MuJoCo filters robot-robot
  contacts too). Joints and links are mapped by name, never by index: pybullet orders
  its joints differently from the URDF (for ``fullsize`` the arms come before the legs).
- The floor is a static infinite plane (``GEOM_PLANE``) at z = 0.
- Friction: Bullet combines the friction of a contact pair as the *product* of the two
  coefficients (MuJoCo takes the max, DART the min). The robot's links get
  ``settings.friction`` and the plane 1.0, so every robot-floor pair has exactly
  ``settings.friction``. Rolling and spinning friction are 0 (MuJoCo's ``condim 3`` has
  neither); restitution is ``settings.restitution`` (default 0) on both, also combined
  as a product.
- Link linear/angular damping is 0 (pybullet's default is 0.04, a drag MuJoCo lacks).
- Joint damping: pybullet applies the URDF ``<dynamics damping>`` itself, as the explicit
  torque ``-damping * qd`` added before every ``stepSimulation`` (PhysicsServer-
  CommandProcessor, "todo move this damping inside Bullet"). Verified: changing a joint's
  ``jointDamping`` changes its free velocity decay. MuJoCo uses the same URDF damping,
  so nothing is added here.
- Joint PD: the default velocity motors (which brake every joint) are disabled with
  ``VELOCITY_CONTROL`` and force 0; then, before every engine step,
  ``tau = kp (q_des - q) - kd qd + tau_ff`` is computed with numpy from the current
  state, clipped to the URDF effort limits (pybullet does not clamp ``TORQUE_CONTROL``;
  MuJoCo clamps its actuators to the same limits) and applied with
  ``setJointMotorControlArray(TORQUE_CONTROL)``.
- pybullet caps every generalised velocity of a multibody (joint speeds *and* the base's
  linear and angular velocity) at 100 by default; the cap is raised to
  ``settings.max_joint_velocity_radps`` so it neither clips a fall nor hides a blow-up.

PD integration and sub-stepping (``settings.pd_integration``, ``settings.substeps``):
pybullet integrates a torque explicitly (semi-implicit Euler); MuJoCo's
``implicitfast`` integrates kd and the joint damping implicitly. An explicit damper is
unstable once ``(kd + damping) h / I_eff > 2``, with ``I_eff = 1 / (M^-1)_ii`` the
joint's effective inertia in the free-floating robot. For ``fullsize`` at 1 ms the wrists
(kd = 3, I_eff = 5.1e-4 kg m^2) are at 6.1 and the ankles of a foot in the air above 2:
with one engine step per 1 ms step, the wrists sit in a torque-saturated limit cycle
(+-25 rad/s while "standing still"; MuJoCo: 6e-5 rad/s). ``"auto"`` picks the fewest
substeps that bring every joint under :data:`AUTO_DAMPING_LIMIT` and keep the engine
step under 1 ms x sqrt(leg / 0.67 m) (:data:`AUTO_MAX_STEP_S`): for the explicit PD 4
engine steps of 0.25 ms for ``fullsize``, 2 for NAO and the G1, 1 for the Talos, the PD
re-evaluated and the push re-applied at each.

``pd_integration: implicit`` (the default) integrates the damping backward on exactly
the joints over the limit whose subtree does not hold the floor (a link of it pressing
on it at 2 loaded points or more: a standing foot, or one on a loaded edge, makes the
joint move much more than its subtree, and its explicit damper stable; one loaded point,
such as a sphere hand or a foot's corner, does not, nor does a point the solver left
without force): ``tau_damp = -(kd + d) qd / (1 + h (kd + d) / I_eff)``, as MuJoCo does
(there with the whole M); every other joint keeps the explicit law. ``substeps: auto``
then keeps the explicit PD's own substeps where they are at most
:data:`AUTO_MAX_EXPLICIT_SUBSTEPS` (2: NAO, the G1 and the Talos, whose joints then all
stay explicit, bit for bit as with ``explicit``), and otherwise takes the fewest that
bring the implicit joints' ratio under :data:`AUTO_IMPLICIT_DAMPING_LIMIT` (``fullsize``:
2 engine steps of 0.5 ms, the wrists at 3.1 and the ankles at 2.7, instead of 4
explicit ones; about half the time). Measured on the full-size robot's 21 pushes of
scenarios/push_sweep.yaml against 4 explicit substeps (docs/engines.md): ``none`` the
same first non-foot contact link on 21 of 21, within 2 ms, peak KE within 0.5 %,
impulse within 1.3 %; the knee fall the shanks first on 21/21, 11-82 ms later (the
explicit PD at 2 substeps is 15-34 ms late too: the 0.5 ms step, not the law); a landed
tripod at rest. ``pd_integration: explicit`` is the plain law everywhere, stable only
while ``(kd + d) h / I_eff < 2``: with ``substeps: auto``, 4 engine steps for
``fullsize`` (the default before 2026-12-25; every store learned before then records
it).
Scaling the whole PD torque by that factor (the springs too) was worse: a standing
robot's legs got too weak (first contact 41 ms early). Recorded and reported contact
forces are the mean over the substeps of a step, i.e. the step's impulse /
``timestep_s``.

Conventions and pitfalls handled here:

- ``getBasePositionAndOrientation`` / ``getBaseVelocity`` and
  ``resetBasePositionAndOrientation`` use the base's *inertial* (CoM) frame, not the URDF
  link origin (the pelvis CoM sits 3 cm above its origin). They are converted to the
  link-origin convention of :mod:`fallbench.core.recording`: R = R_com R_l^-1, origin = com -
  R l, velocity of the origin = v_com + w x (origin - com), with (l, R_l) the inertial
  frame in the link (checked against finite differences: 3.5e-3 m/s vs 0.11 m/s for the
  raw CoM velocity, mid-fall).
- Link frames come from ``getLinkState`` fields 4/5 (``worldLinkFramePosition`` /
  ``Orientation``); fields 0/1 are the link's CoM frame. Quaternions are xyzw already.
- pybullet clears external forces after every ``stepSimulation``; the push is stored and
  re-applied every engine step at the link's CoM (world position, ``WORLD_FRAME``).
- Contact normal forces: ``getContactPoints(robot, plane)`` field 9 (N), which describes
  the engine step just taken, summed per link (pybullet link index -1 = the base).
- Determinism: Bullet keeps contact manifolds (points and warm-start impulses) across
  ``resetBasePositionAndOrientation``; a reset after a fall whose feet stayed near the
  start then diverged from a fresh simulator. :meth:`reset` lifts the robot far above the
  floor and runs collision detection once, which drops every old point, so that reset
  trajectories are bit-identical to a fresh simulator's.
- Joint limits are rigid constraints here. MuJoCo's are soft (its default joint-limit
  solref, 0.02 s): in a ``limp`` collapse its knees pass the 2.4 rad limit by up to
  0.16 rad and the ankles the -1.0 rad limit by up to 0.24 rad, which changes which link
  lands first (240 N, 0 deg: MuJoCo l_shank at 0.459 s, here l_hand at 0.605 s). With
  MuJoCo's ``jnt_solref`` at 0.002 s the two engines agree (l_hand at 0.607 s).

Engine differences that remain (properties of the contact models, measured on the
``none`` controller, 280 N x 0.1 s forward push, 1 ms step; MuJoCo vs PyBullet):
max kinetic energy 272.5 J vs 270.9 J, first non-foot contact ``l_thigh`` at 1.053 s vs
1.052 s after the push, impact impulse 204.9 N s vs 200.0 N s. Raw one-step peaks differ
(41 kN vs 99 kN on the torso): Bullet's contact is rigid (an LCP solved by sequential
impulses, penetration corrected with ``contact_erp``) and reports about impulse / dt,
MuJoCo's is soft (solref time constant). Raw peaks are per-engine numbers; compare
impulses, windowed peaks or impact velocities. In a symmetric fall (both thighs at
once) the first contact is a tie broken by the URDF link order, and Bullet's sequential
solver is not left-right symmetric (per-link impulses differ by a few percent).
"""

from __future__ import annotations

import math
from importlib import metadata
from operator import itemgetter
from typing import Annotated, Any, Literal

import numpy as np
from scipy.spatial.transform import Rotation

from fallbench_pybullet._quiet import quiet_stdout

with quiet_stdout():  # pybullet prints its build time on import and on every connect
    import pybullet
    from pybullet_utils.bullet_client import BulletClient
from pydantic import Field

from fallbench.core.robot import Robot
from fallbench.core.simulator import JointCommand, SimSettings, Simulator, State
from fallbench.errors import InputError

PLANE_FRICTION = 1.0  # the plane's own coefficient; the pair gets robot x plane = friction
#: Explicit PD stability margins used by ``substeps: auto`` (the hard limits are 2 and 2).
AUTO_DAMPING_LIMIT = 1.6  # max (kd + damping) h / I_eff, 20 % under the limit 2
AUTO_SPRING_LIMIT = 1.0  # max h sqrt(kp / I_eff)
#: ``substeps: auto`` with the implicit PD: the explicit PD's substeps where they are at
#: most this many, else the fewest keeping the implicit joints' (kd + damping) h / I_eff
#: under AUTO_IMPLICIT_DAMPING_LIMIT (the diagonal correction agrees with 4 explicit
#: substeps at 3.1, the full-size robot's wrists at 0.5 ms, not at 6.1: docs/engines.md)
AUTO_MAX_EXPLICIT_SUBSTEPS = 2
AUTO_IMPLICIT_DAMPING_LIMIT = 3.2
AUTO_MAX_SUBSTEPS = 64
#: The longest engine step 'auto' takes, for a robot whose leg is REF_LEG_M long; a
#: robot's own is this times sqrt(leg / REF_LEG_M) (the same fraction of its pendulum
#: time sqrt(L / g)). At longer steps impacts resolve worse: NAO at 1 ms, the impulse of a
#: fall 12 % under MuJoCo's (0.5 ms: 3 %); the full-size robot at 1 ms: 2 %.
AUTO_MAX_STEP_S = 0.001
REF_LEG_M = 0.67
FLUSH_HEIGHT_M = 1000.0  # m, where reset() lifts the robot to drop old contact points

_POS, _VEL = itemgetter(0), itemgetter(1)  # getJointStates fields
_LINK_A, _NORMAL_FORCE = itemgetter(3), itemgetter(9)  # getContactPoints fields


class PybulletSettings(SimSettings):
    solver_iterations: int = Field(
        100, gt=0, description="sequential-impulse (projected Gauss-Seidel) iterations per "
        "engine step (numSolverIterations; pybullet's default is 50)")
    erp: float = Field(
        0.2, ge=0, le=1, description="error reduction parameter of joint (limit) constraints: "
        "fraction of the position error corrected per engine step (dimensionless)")
    contact_erp: float = Field(
        0.2, ge=0, le=1, description="error reduction parameter of contacts: fraction of the "
        "penetration corrected per engine step (dimensionless)")
    friction_erp: float = Field(
        0.2, ge=0, le=1, description="error reduction parameter of friction constraints "
        "(dimensionless)")
    restitution: float = Field(
        0.0, ge=0, le=1, description="coefficient of restitution of the robot's links and the "
        "plane (Bullet multiplies the two; 0 = perfectly inelastic impacts)")
    enable_cone_friction: bool = Field(
        True, description="implicit friction cone (True) or pyramid approximation (False); "
        "the MuJoCo backend uses an elliptic cone")
    deterministic_overlapping_pairs: bool = Field(
        True, description="sort the broadphase's overlapping pairs so that the contact order, "
        "and hence the sequential solver's result, does not depend on memory layout")
    pd_integration: Literal["implicit", "explicit"] = Field(
        "implicit", description="how the PD's damping is integrated on the joints where it "
        "would be unstable explicitly ((kd + d) h / I_eff above the limit with the robot's own "
        "gains, d the URDF joint damping, I_eff = 1 / (M^-1)_ii of the standing "
        "free-floating robot: light end links such as wrists and a foot in the air). "
        "'implicit' (the default): there, while no link of the joint's subtree presses on "
        "the floor at 2 loaded points or more, backward Euler on the damping, tau_damp = "
        "-(kd + d) qd / (1 + h (kd + d) / I_eff), as MuJoCo's implicitfast treats kd and d "
        "(there with the whole M), and the other joints explicit; with substeps 'auto' the "
        "full-size robot runs 2 engine steps a millisecond instead of 4, the other shipped "
        "robots as with 'explicit' (docs/engines.md). 'explicit': tau = kp e + tau_ff - kd "
        "qd and pybullet's own joint damping everywhere, stable only while (kd + d) h / "
        "I_eff < 2")
    substeps: Annotated[int, Field(ge=1, le=AUTO_MAX_SUBSTEPS)] | Literal["auto"] = Field(
        "auto", description="engine steps per fallbench step (engine step h = timestep_s / "
        "substeps); the Python PD is re-evaluated and the push re-applied every engine step, "
        "contact forces are averaged over them. 'auto': the fewest substeps with "
        f"h sqrt(kp / I_eff) <= {AUTO_SPRING_LIMIT} and (kd + damping) h / I_eff <= "
        f"{AUTO_DAMPING_LIMIT} for every joint (with the implicit PD, where that takes more "
        f"than {AUTO_MAX_EXPLICIT_SUBSTEPS}: <= {AUTO_IMPLICIT_DAMPING_LIMIT} instead), from the "
        "robot's own gains and I_eff = 1 / (M^-1)_ii of the free-floating robot in its "
        f"standing posture, and h <= {AUTO_MAX_STEP_S * 1e3:g} ms x sqrt(leg / "
        f"{REF_LEG_M} m) (impacts)")
    max_joint_velocity_radps: float = Field(
        1.0e4, gt=0, description="pybullet's cap on every generalised velocity of the robot "
        "(rad/s for joints, and m/s, rad/s for the base); pybullet's default 100 would clip "
        "a fall and hide blow-ups, so it is set far above the divergence limits")


def _holding_links(links: list[int], forces_N: list[float]) -> frozenset[int]:
    """The links among one engine step's contact points (one entry per point, with its
    normal force) that press on the floor at 2 points or more: a loaded edge or face
    holds its joint's subtree; a single loaded point (a sphere hand, a corner, a foot on
    an edge whose other end has lifted) lets it turn about that point. A point the
    solver left without force does not hold anything."""
    seen: set[int] = set()
    held: set[int] = set()
    for link, force in zip(links, forces_N):
        if force > 0.0:
            (held if link in seen else seen).add(link)
    return frozenset(held)


# Quaternion helpers (xyzw), vectorised over leading axes: used on whole recordings.
def _rotate(quat_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    u, w = quat_xyzw[..., :3], quat_xyzw[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    av, aw = a[..., :3], a[..., 3:4]
    bv, bw = b[..., :3], b[..., 3:4]
    vec = aw * bv + bw * av + np.cross(av, bv)
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([vec, w], axis=-1)


# The same for one vector in plain Python: np.cross on 3-vectors costs ~15 us.
def _cross3(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _rotate3(q, v) -> tuple[float, float, float]:
    t = _cross3(q, v)
    t = (2.0 * t[0], 2.0 * t[1], 2.0 * t[2])
    u = _cross3(q, t)
    w = q[3]
    return (v[0] + w * t[0] + u[0], v[1] + w * t[1] + u[1], v[2] + w * t[2] + u[2])


def _quat_mul3(a, b) -> tuple[float, float, float, float]:
    c = _cross3(a, b)
    return (a[3] * b[0] + b[3] * a[0] + c[0], a[3] * b[1] + b[3] * a[1] + c[1],
            a[3] * b[2] + b[3] * a[2] + c[2], a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2])


def _version() -> str:
    try:
        dist = metadata.version("pybullet")
    except metadata.PackageNotFoundError:
        dist = "?"
    return f"pybullet {dist} (API {pybullet.getAPIVersion()})"


class PybulletSimulator(Simulator):
    name = "pybullet"
    Settings = PybulletSettings

    def __init__(self, robot: Robot, timestep_s: float, settings=None):
        super().__init__(robot, timestep_s, settings)
        s: PybulletSettings = self.settings
        with quiet_stdout():
            self.client = c = BulletClient(connection_mode=pybullet.DIRECT)
        c.resetSimulation()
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
        link_index = {c.getBodyInfo(b)[0].decode(): -1}
        joint_index: dict[str, int] = {}
        effort: dict[str, float] = {}
        damping: dict[str, float] = {}
        for j in range(n_pb):
            info = c.getJointInfo(b, j)
            link_index[info[12].decode()] = j
            if info[2] != pybullet.JOINT_FIXED:
                name = info[1].decode()
                joint_index[name], damping[name], effort[name] = j, info[6], info[10]
        missing = [x for x in self.link_names if x not in link_index]
        missing += [x for x in self.joint_names if x not in joint_index]
        if missing:
            raise RuntimeError(f"pybullet: URDF loaded without {', '.join(missing)}")
        self._link_index = link_index
        self._jidx = [joint_index[x] for x in self.joint_names]
        self._effort = np.array([effort[x] for x in self.joint_names])
        self._neg_effort = -self._effort
        self._damping = np.array([damping[x] for x in self.joint_names])
        link_ids = np.array([link_index[x] for x in self.link_names])
        # pybullet link index + 1 (0 = base) -> position in link_names
        self._pb_to_link = np.full(n_pb + 1, -1)
        self._pb_to_link[link_ids + 1] = np.arange(len(self.link_names))

        for link in range(-1, n_pb):
            c.changeDynamics(b, link, lateralFriction=s.friction, rollingFriction=0.0,
                             spinningFriction=0.0, restitution=s.restitution,
                             linearDamping=0.0, angularDamping=0.0)
        c.changeDynamics(b, -1, maxJointVelocity=s.max_joint_velocity_radps)
        nj = len(self._jidx)
        # The default velocity motors brake every joint: disable them (force 0).
        c.setJointMotorControlArray(b, self._jidx, pybullet.VELOCITY_CONTROL,
                                    forces=[0.0] * nj)

        # Masses and inertial frames (link frame -> CoM frame) from the engine.
        dyn = [c.getDynamicsInfo(b, link) for link in range(-1, n_pb)]
        self._masses = np.array([d[0] for d in dyn])  # index = pybullet link + 1
        self._mass = float(self._masses.sum())
        self._base_l = np.array(dyn[0][3])  # base CoM in the base link frame
        self._base_Rl = np.array(dyn[0][4])  # base inertial orientation in the link (xyzw)
        self._base_Rl_inv = np.r_[-self._base_Rl[:3], self._base_Rl[3]]
        self._base_l_is_pure_offset = bool(np.allclose(self._base_Rl, [0, 0, 0, 1]))
        self._link_pb_ids = list(range(n_pb))
        self._base_l_tuple = tuple(float(x) for x in dyn[0][3])

        self._i_eff = self._effective_inertias(n_pb)
        self._auto_info: dict[str, Any] = {}
        if s.substeps == "auto":
            self._n_sub = self._auto_substeps(damping)
        else:
            self._n_sub = int(s.substeps)
        # Implicit integration only where the explicit damper would be unstable with the
        # robot's own gains at this engine step (light end links, like the wrists); every
        # other joint keeps the plain explicit law (the diagonal I_eff is an approximation
        # that makes a coupled chain like a leg weaker). Those joints' URDF damping goes
        # into the law too (pybullet's own is explicit).
        h = self.timestep_s / self._n_sub
        kd = np.array([self._default_kd(x) for x in self.joint_names])
        self._implicit_joints = ((h * (kd + self._damping) / self._i_eff > AUTO_DAMPING_LIMIT)
                                 if s.pd_integration == "implicit"
                                 else np.zeros(len(self.joint_names), bool))
        self._implicit = bool(self._implicit_joints.any())
        for j, implicit in zip(self._jidx, self._implicit_joints, strict=True):
            if implicit:
                c.changeDynamics(b, j, jointDamping=0.0)
        # I_eff is the free subtree's: once a link of a joint's subtree touches the floor
        # (a foot standing, a hand landed) the joint moves much more than its subtree and
        # its explicit damper is stable, so it is integrated explicitly until it lifts off.
        urdf = robot.urdf
        self._subtrees = [
            (i, frozenset(link_index[x] for x in urdf.subtree(urdf.joint(name).child)))
            for i, name in enumerate(self.joint_names) if self._implicit_joints[i]]
        self._touching: frozenset[int] = frozenset()
        self._damping_cache: tuple[frozenset[int], tuple[np.ndarray, np.ndarray]] | None = None
        c.setPhysicsEngineParameter(
            fixedTimeStep=self.timestep_s / self._n_sub,
            numSubSteps=0,
            numSolverIterations=s.solver_iterations,
            erp=s.erp,
            contactERP=s.contact_erp,
            frictionERP=s.friction_erp,
            enableConeFriction=int(s.enable_cone_friction),
            deterministicOverlappingPairs=int(s.deterministic_overlapping_pairs),
        )

        # Command and cached joint state (after the last engine step).
        zeros = np.zeros(nj)
        self._q_des, self._kp, self._kd, self._tau_ff = zeros, zeros, zeros, zeros
        self._implicit_scale = np.ones(nj)
        self._tau_act = np.zeros(nj)
        self._q, self._qd = zeros.copy(), zeros.copy()
        self._push_link: int | None = None
        self._push_force: list[float] | None = None
        self._k = 0  # fallbench steps since reset
        self._step_c_link: list[int] = []  # contacts of all engine steps of the last step
        self._step_c_force: list[float] = []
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

    def _effective_inertias(self, n_pb: int) -> np.ndarray:
        """I_eff = 1 / (M^-1)_ii of each actuated joint, free-floating robot, standing."""
        c, b = self.client, self.body
        posture = self.robot.standing_posture()
        names = [c.getJointInfo(b, j)[1].decode() for j in range(n_pb)
                 if c.getJointInfo(b, j)[2] != pybullet.JOINT_FIXED]
        mass_matrix = np.array(c.calculateMassMatrix(b, [posture[x] for x in names]))
        i_eff = dict(zip(names, 1.0 / np.diag(np.linalg.inv(mass_matrix))[-len(names):],
                         strict=True))  # after the 6 base dofs
        return np.array([i_eff[x] for x in self.joint_names])

    def _default_kd(self, joint: str) -> float:
        try:
            return self.robot.gains(joint).kd_Nms_per_rad
        except InputError:  # no default gains
            return 0.0

    def _auto_substeps(self, damping: dict[str, float]) -> int:
        """Fewest substeps that keep the PD of every joint stable, with margin: the spring
        and the explicit damping; with the implicit PD, where the explicit damping takes
        more than AUTO_MAX_EXPLICIT_SUBSTEPS, the implicit joints' damping ratio under
        AUTO_IMPLICIT_DAMPING_LIMIT instead."""
        from fallbench.physics.kinematics import kinematics_for

        spring, damp = {}, {}
        for name, inertia in zip(self.joint_names, self._i_eff, strict=True):
            try:
                gains = self.robot.gains(name)
            except InputError:  # no default gains: nothing to size the substeps on
                continue
            damp[name] = (gains.kd_Nms_per_rad + damping[name]) * self.timestep_s / inertia
            spring[name] = math.sqrt(gains.kp_Nm_per_rad / inertia) * self.timestep_s
        max_step = AUTO_MAX_STEP_S * math.sqrt(kinematics_for(self.robot).leg_length_m()
                                               / REF_LEG_M)
        by_size = self.timestep_s / max_step

        def needed(damping_limit: float) -> tuple[float, str]:
            need, worst = 1.0, ""
            for name in spring:
                n = max(damp[name] / damping_limit, spring[name] / AUTO_SPRING_LIMIT)
                if n > need:
                    need, worst = n, name
            return need, worst

        def count(need: float) -> int:
            return min(AUTO_MAX_SUBSTEPS, max(1, math.ceil(max(need, by_size) - 1e-9)))

        need, worst = needed(AUTO_DAMPING_LIMIT)
        implicit = (self.settings.pd_integration == "implicit"
                    and count(need) > AUTO_MAX_EXPLICIT_SUBSTEPS)
        if implicit:
            need, worst = needed(AUTO_IMPLICIT_DAMPING_LIMIT)
        self._auto_info = {"limiting_joint": worst, "ratio_to_limit_at_one_substep":
                           round(float(need), 3), "max_engine_step_s": round(max_step, 6),
                           "sized_for": "implicit damping" if implicit else "explicit PD"}
        return count(need)

    # Lifecycle ---------------------------------------------------------------------
    def reset(self, base_height_m: float) -> None:
        c, b = self.client, self.body
        # Drop the contact manifolds of the last episode (see the module docstring).
        c.resetBasePositionAndOrientation(b, [0.0, 0.0, FLUSH_HEIGHT_M], [0.0, 0.0, 0.0, 1.0])
        c.performCollisionDetection()
        # Link origin at (0, 0, h), turned by the robot's base yaw; pybullet places the
        # base's CoM frame.
        pos, quat = np.array([0.0, 0.0, base_height_m]) + self._base_l, self._base_Rl
        if self.robot.meta.base_yaw_deg:  # (pybullet's multiplyTransforms is float32)
            turn = Rotation.from_quat(self.robot.base_quat_xyzw)
            pos = np.array([0.0, 0.0, base_height_m]) + turn.apply(self._base_l)
            quat = (turn * Rotation.from_quat(self._base_Rl)).as_quat()
        c.resetBasePositionAndOrientation(b, pos.tolist(), list(quat))
        c.resetBaseVelocity(b, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
        posture = self.robot.standing_posture()
        q0 = np.array([posture[j] for j in self.joint_names])
        for j, q in zip(self._jidx, q0, strict=True):
            c.resetJointState(b, j, float(q), 0.0)
        self._push_link, self._push_force = None, None
        self._k = 0
        self._step_c_link, self._step_c_force = [], []
        self._touching = frozenset()
        self._read_joints()
        zeros = np.zeros(len(q0))
        self._apply(JointCommand(q0, zeros, zeros))

    def _damping_now(self) -> tuple[np.ndarray, np.ndarray | None]:
        """:meth:`damping_gains` for this engine step's holding links, cached until they
        or the command change."""
        if not self._implicit:
            return self._kd, None
        touching = self._touching
        if self._damping_cache is None or self._damping_cache[0] != touching:
            self._damping_cache = (touching, self.damping_gains(touching))
        return self._damping_cache[1]

    def damping_gains(self, holding: frozenset[int]) -> tuple[np.ndarray, np.ndarray | None]:
        """The commanded kd as the law applies it while the links ``holding`` hold the
        floor: implicit (scaled) on the joints whose subtree holds none of them, plain
        elsewhere; and the URDF damping of the implicit joints, which the law applies
        (pybullet's own is off there), scaled alike (None: no implicit joint)."""
        if not self._implicit:
            return self._kd, None
        free = self._implicit_joints.copy()
        for i, links in self._subtrees:
            if not holding.isdisjoint(links):
                free[i] = False
        scale = np.where(free, self._implicit_scale, 1.0)
        return self._kd * scale, self._damping * self._implicit_joints * scale

    def joint_torques(self) -> np.ndarray:
        """The actuator torques of the last step: the clipped PD, mean over the substeps."""
        return self._tau_act.copy()

    def _read_joints(self) -> None:
        js = self._joint_states(self.body, self._jidx)
        nj = len(js)
        self._q = np.fromiter(map(_POS, js), float, nj)
        self._qd = np.fromiter(map(_VEL, js), float, nj)

    def _step(self) -> None:
        b, plane, jidx = self.body, self.plane, self._jidx
        kp, q_des, tau_ff = self._kp, self._q_des, self._tau_ff
        hi, lo = self._effort, self._neg_effort
        c_link: list[int] = []
        c_force: list[float] = []
        tau_sum = None
        for _ in range(self._n_sub):
            kd_now, passive = self._damping_now()
            tau = kp * (q_des - self._q)
            tau -= kd_now * self._qd
            tau += tau_ff
            np.minimum(tau, hi, out=tau)
            np.maximum(tau, lo, out=tau)
            tau_sum = tau.copy() if tau_sum is None else tau_sum + tau
            if passive is not None:  # the URDF damping of the implicit joints
                tau -= passive * self._qd
            self._set_motors(b, jidx, pybullet.TORQUE_CONTROL, forces=tau.tolist())
            if self._push_force is not None:  # cleared by every stepSimulation: re-apply
                link = self._push_link
                com = (self._base_pose(b)[0] if link == -1
                       else self._link_state(b, link, computeForwardKinematics=1)[0])
                self._apply_force(b, link, self._push_force, com, pybullet.WORLD_FRAME)
            self._step_sim()
            self._read_joints()
            cps = self._contacts(b, plane)
            if cps:
                links = list(map(_LINK_A, cps))
                forces = list(map(_NORMAL_FORCE, cps))
                c_link += links
                c_force += forces
                if self._implicit:
                    self._touching = _holding_links(links, forces)
            elif self._implicit:
                self._touching = frozenset()
        self._k += 1
        self._step_c_link, self._step_c_force = c_link, c_force
        self._tau_act = tau_sum / self._n_sub  # the actuator torque, mean over the substeps

    def _record(self, k: int) -> None:  # raw engine values, converted once at the end
        b = self.body
        pos, orn = self._base_pose(b)
        lin, ang = self._base_vel(b)
        raw = self._raw_base[k]
        raw[0:3] = pos
        raw[3:7] = orn
        raw[7:10] = lin
        raw[10:13] = ang
        self._raw_q[k] = self._q
        self._raw_qd[k] = self._qd
        self._raw_tau[k] = self._tau_act
        self._raw_nc[k] = len(self._step_c_link)
        self._c_link += self._step_c_link
        self._c_force += self._step_c_force

    @property
    def time_s(self) -> float:
        return self._k * self.timestep_s

    # Inputs ------------------------------------------------------------------------
    def _set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        if force_W is None:
            self._push_link, self._push_force = None, None
            return
        self._push_link = self._link_index[link]
        self._push_force = [float(f) for f in np.asarray(force_W, float).reshape(3)]

    def _apply(self, command: JointCommand) -> None:
        nj = len(self._jidx)
        self._q_des = np.array(command.q_des_rad, float).reshape(nj)
        self._kp = np.array(command.kp_Nm_per_rad, float).reshape(nj)
        self._kd = np.array(command.kd_Nms_per_rad, float).reshape(nj)
        self._tau_ff = (np.zeros(nj) if command.tau_ff_Nm is None
                        else np.array(command.tau_ff_Nm, float).reshape(nj))
        self._implicit_scale = self._implicit_damping_scale(self._kd)
        self._damping_cache = None

    def _implicit_damping_scale(self, kd: np.ndarray) -> np.ndarray:
        """Per joint, the factor backward Euler puts on the damping c = kd + the URDF's:
        -c qd_next with qd_next = qd + h tau_c / I_eff, i.e. the damping c / (1 + h c /
        I_eff) at this engine step h (used only on the implicit joints)."""
        h = self.timestep_s / self._n_sub
        return 1.0 / (1.0 + h * (np.asarray(kd, float) + self._damping) / self._i_eff)

    # Outputs -----------------------------------------------------------------------
    def _base_origin(self, com: np.ndarray, com_quat: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Base link origin and orientation from the base's CoM frame, (..., 3/4) arrays."""
        quat = com_quat if self._base_l_is_pure_offset else _quat_mul(com_quat,
                                                                      self._base_Rl_inv)
        return com - _rotate(quat, self._base_l), quat

    def _base_origin_one(self, com, com_quat) -> tuple[tuple, tuple]:
        """:meth:`_base_origin` for one pose, in plain Python (numpy is slow on 3-vectors;
        pybullet's multiplyTransforms rounds to float32)."""
        quat = com_quat if self._base_l_is_pure_offset else _quat_mul3(com_quat,
                                                                       self._base_Rl_inv)
        r = _rotate3(quat, self._base_l_tuple)
        return (com[0] - r[0], com[1] - r[1], com[2] - r[2]), tuple(quat)

    def state(self) -> State:
        b = self.body
        com, com_quat = self._base_pose(b)
        lin, ang = self._base_vel(b)
        pos, quat = self._base_origin_one(com, com_quat)
        w_x_r = _cross3(ang, (pos[0] - com[0], pos[1] - com[1], pos[2] - com[2]))
        return State(
            time_s=self.time_s,
            base_pos_W=np.array(pos),
            base_quat_xyzw=np.array(quat),
            base_linvel_W=np.add(lin, w_x_r),  # velocity of the link origin
            base_angvel_W=np.array(ang),
            joint_pos_rad=self._q.copy(),
            joint_vel_radps=self._qd.copy(),
        )

    def contact_normal_forces(self) -> np.ndarray:
        """Normal force per link, the mean over the engine steps of the last step (N)."""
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
        coms[1:] = [st[0] for st in states]  # field 0: the link's CoM in the world
        return self._masses @ coms / self._mass

    def total_mass_kg(self) -> float:
        return self._mass

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        c, b = self.client, self.body
        i = self._link_index[link]
        if i == -1:
            pos, quat = self._base_origin_one(*c.getBasePositionAndOrientation(b))
            return np.array(pos), np.array(quat)
        st = c.getLinkState(b, i, computeForwardKinematics=1)
        return np.array(st[4]), np.array(st[5])  # the link frame, not the CoM frame

    def _speeds(self) -> tuple[float, float, float]:
        # The base CoM's speed: the origin's differs by w x 3 cm, far inside the margin.
        lin, ang = self._base_vel(self.body)
        pos = self._base_pose(self.body)[0]
        return (max(map(abs, lin)), float(np.abs(self._qd).max(initial=0.0)),
                max(map(abs, ang)) + sum(pos) + float(self._q.sum()))

    def report(self) -> dict[str, Any]:
        s = self.settings
        params = self.client.getPhysicsEngineParameters()
        return {
            "engine": "pybullet",
            "version": _version(),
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
            "contact_force": "mean normal force over the substeps of a step",
            "solver_iterations": params["numSolverIterations"],
            "erp": s.erp,
            "contact_erp": s.contact_erp,
            "friction_erp": s.friction_erp,
            "cone_friction": s.enable_cone_friction,
            "deterministic_overlapping_pairs": s.deterministic_overlapping_pairs,
            "max_joint_velocity_radps": s.max_joint_velocity_radps,
            "link_damping": "linear 0, angular 0",
            "joint_damping": "URDF <dynamics damping>, explicit torque applied by pybullet",
            "pd": ("torque PD in Python every engine step, clipped to the URDF effort; "
                   "integrated explicitly"
                   + (", but the damping (kd and the URDF's) implicitly (diagonal I_eff) on "
                      + ", ".join(np.array(self.joint_names)[self._implicit_joints])
                      if self._implicit else "")),
            "pd_integration": self.settings.pd_integration,
            "self_collision": False,
        }

    # Recording: raw engine values per step, converted once at the end. -------------
    def _allocate(self, n_steps: int) -> None:
        nj = len(self._jidx)
        self._raw_k0 = self._k
        self._raw_base = np.full((n_steps, 13), np.nan)  # com pos, com quat, v_com, w
        self._raw_q = np.full((n_steps, nj), np.nan)
        self._raw_qd = np.full((n_steps, nj), np.nan)
        self._raw_tau = np.full((n_steps, nj), np.nan)
        self._raw_nc = np.zeros(n_steps, dtype=np.int64)  # contact points per step
        self._c_link: list[int] = []
        self._c_force: list[float] = []

    def _recorded(self, n: int) -> dict[str, np.ndarray]:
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
            forces /= self._n_sub
        self._c_link, self._c_force = [], []
        return {
            "time_s": (self._raw_k0 + 1 + np.arange(n)) * self.timestep_s,
            "base_pos_W": pos,
            "base_quat_xyzw": quat.copy(),
            "base_linvel_W": lin + np.cross(ang, pos - com),  # velocity of the link origin
            "base_angvel_W": ang.copy(),
            "joint_pos_rad": self._raw_q[:n].copy(),
            "joint_vel_radps": self._raw_qd[:n].copy(),
            "contact_force_N": forces,
            "joint_torque_Nm": self._raw_tau[:n].copy(),
        }

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            self.client = None
            try:
                client.disconnect()
            except pybullet.error:
                pass

"""The DART simulator backend (dartpy).

The robot's URDF is loaded with ``dart.utils.DartLoader().parseSkeleton``: the same file
MuJoCo and PyBullet load. The loader gives the root link a ``FreeJoint``. Joints, DOFs,
body nodes and shape nodes are looked up by name, never by index. The floor is a static
skeleton: one body on a ``WeldJoint`` with a 1 m thick box whose top face is at z = 0.

These are set on purpose, because DART's defaults differ from the other engines:

- gravity (0, 0, -g) and the time step;
- sleeping of resting bodies (``DeactivationOptions``, on by default) is turned off;
- robot self-collision is off (MuJoCo filters robot-robot contacts too);
- joint position limits are enforced (``setLimitEnforcement``, off by default). DART's
  limit constraint then also enforces the URDF *velocity* limit (6-8 rad/s here), which
  neither MuJoCo nor PyBullet does, so the velocity limits are set to +-inf unless
  ``enforce_velocity_limits`` is on;
- joint damping: DartLoader reads the URDF ``<dynamics damping>``; it is set again from
  the URDF so that the match with MuJoCo and PyBullet is explicit. Coulomb joint friction
  and joint springs are 0;
- friction: every robot collision shape and the floor get ``settings.friction``. DART
  combines the two coefficients of a pair with ``min`` (MuJoCo takes the max, PyBullet
  the product), so equal values give the same pair coefficient in all three. Restitution
  is 0 everywhere (DART combines restitution as a product);
- collision detector: ``auto`` by default: Bullet for a robot that collides only with
  boxes, cylinders and spheres, ODE for one with mesh collisions (every mesh is a convex
  hull by then, fallbench.core.description). DART hands a mesh to Bullet as a concave
  GImpact triangle mesh: an episode of the Unitree G1 (26 hulls, 53 000 triangles) took
  14.3 s with Bullet and 2.0 s with ODE's trimesh collider, the Talos's 6.6 s and 3.4 s;
  on the G1's 36 `none` falls of every direction the peak kinetic energy agreed to 2 %
  and the impulse to 10 % (docs/engines.md). The FCL and DART detectors gave
  asymmetric left/right impulses on a symmetric fall; Bullet and ODE did not.

Joint PD (the ``JointCommand``): tau = kp (q_des - q) - kd qd + tau_ff, clipped to the
URDF effort, is computed with numpy each step and set with ``Skeleton.setForces``.
Two DART properties needed care to match MuJoCo:

1. An explicit -kd qd is unstable where kd dt / I > 2. At 1 ms that holds for the wrist
   (hand I = 1.3e-3 kg m^2, kd = 3): the arm chatters at 20 rad/s against the effort
   clip. It also holds for the ankles of a foot in the air. MuJoCo's ``implicitfast``
   integrates the actuator damping implicitly. Here kd is added to DART's joint damping
   coefficient, which DART integrates implicitly (``implicit_pd_damping``), and
   +kd qd is added to the applied torque, so the total is the clipped PD law with qd
   taken at the end of the step.
2. DART uses that implicit damping only in its unconstrained step, not in the
   contact/limit impulse step. Under contact a damper d therefore also absorbs
   d * (constraint velocity change dv). With kd = 15 the standing robot then sagged as
   if its legs were much softer: ankle torque 19 N m instead of 2, CoM 8 mm further
   forward at the push, and the thigh hit the floor 57 ms early. The term -d dv of the
   previous step (``Skeleton.getVelocityChanges()``) is added to the torque
   (``damping_constraint_correction``). This fixed-point correction converges to the
   consistent implicit step, and it restores MuJoCo's standing posture (every leg joint
   within 2e-4 rad). It corrects the URDF part of the damping too. The correction
   (kd + d) dv goes outside the effort clip, which applies to the PD law at the
   measured qd. Inside the clip, a saturated joint lost kd dv: on ``nao`` (light feet,
   3 N m ankles), tipping onto the toes gives dv = -3.6 rad/s per step at the ankle,
   so the saturated ankle delivered 1.6 N m instead of 3.0 N m, gave way, and the head
   hit the floor 0.25 s earlier than in MuJoCo and PyBullet (now within 5 ms of both).

Engine facts measured with dartpy 6.20 (pip wheel) that this backend relies on:

- ``FreeJoint`` positions are [rotation vector, translation] of the root link frame in
  the world. Its velocities are [angular velocity, linear velocity of the root origin],
  both expressed in the *world* frame. This was checked by finite differences and
  against ``BodyNode.getAngularVelocity()/getLinearVelocity()``. They map onto
  fallbench's ``base_angvel_W`` / ``base_linvel_W`` with no rotation.
- ``World.step()`` clears joint forces and external body forces after each step, so the
  PD torque and the push are applied again before every step. ``setForces`` is not
  clamped to the joint force limits (= URDF effort), so the PD torque is clipped here.
- ``World.step()`` is semi-implicit Euler: forward dynamics, then collision detection and
  the LCP at the pre-step positions, then velocity += impulse and position += dt v.
  ``Contact.force`` is the contact's LCP impulse / dt for that step (at rest the summed
  foot force is m g). It acts on ``collisionObject1``, and ``normal`` points from
  object 2 to object 1. The ground normal force on a link is the vertical component of
  the contact force on it, as in the MuJoCo backend (the floor's normal is +z).
- Contacts are rigid: an LCP with DART's built-in ERP/CFM. A single-step peak is
  therefore about impulse/dt, and raw peaks are much higher than MuJoCo's soft contacts.
  Rigid impacts also make light distal links jump: when the forearm hits the floor, the
  wrist reaches 70 rad/s for about 10 ms (MuJoCo: 3 rad/s). Compare engines on impulse,
  windowed peaks or energies (see docs/engines.md).
- Only the Dantzig LCP solver is usable. As the primary solver, PGS fails on the
  standing robot and DART then zeroes the impulses. dartpy binds no constructors for
  the LCP solvers.
- On a blow-up DART prints warnings and keeps going, so :meth:`DartSimulator.diverged`
  checks the state itself; with ODE collisions it does not keep going (ODE aborts the
  process on a body far out of range), so every step checks the state.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import dartpy as dart
import numpy as np
from pydantic import Field
from scipy.spatial.transform import Rotation

from fallbench.core.robot import Robot
from fallbench.core.simulator import DIVERGENCE, JointCommand, SimSettings, Simulator, State

_DETECTORS = {
    "bullet": dart.collision.BulletCollisionDetector,
    "ode": dart.collision.OdeCollisionDetector,
    "fcl": dart.collision.FCLCollisionDetector,
    "dart": dart.collision.DARTCollisionDetector,
}

FLOOR_SIZE_M = (100.0, 100.0, 1.0)  # floor box; its top face is z = 0
RESTITUTION = 0.0
# Root FreeJoint DOFs: [rotation vector (3), translation (3)], velocities in the world frame.
_ROT, _POS = slice(0, 3), slice(3, 6)
#: Every velocity (m/s, rad/s) under this is within DIVERGENCE: no full check needed.
_SURELY_FINE = min(DIVERGENCE.max_linear_speed_mps, DIVERGENCE.max_joint_speed_radps)


class DartSettings(SimSettings):
    collision_detector: Literal["auto", "bullet", "ode", "fcl", "dart"] = Field(
        "auto", description="DART collision detector. 'auto' (default): 'bullet' for a robot "
        "with only box, cylinder and sphere collisions, 'ode' for one with mesh collisions "
        "(Bullet collides DART's meshes as concave triangle meshes, 5-7x slower). 'bullet' "
        "and 'ode' gave left/right-symmetric impulses on a symmetric fall; 'fcl' (DART's own "
        "default) and 'dart' did not (docs/engines.md)")
    lcp_solver: Literal["dantzig"] = Field(
        "dantzig", description="boxed-LCP solver of the contact and joint-limit constraints: "
        "Dantzig, with DART's PGS as fallback (DART's default; Dantzig never failed here). "
        "PGS as the primary solver is not offered: in dartpy 6.20 it fails on the standing "
        "robot, DART then zeroes the impulses, and the robot rocks by 2 cm")
    split_impulse: bool = Field(
        False, description="DART's split-impulse penetration correction (off, DART's "
        "default: penetration is corrected by the contact ERP bias velocity)")
    implicit_pd_damping: bool = Field(
        True, description="integrate the PD's -kd qd term implicitly through DART's joint "
        "damping, as MuJoCo's implicitfast does for its actuators. An explicit -kd qd is "
        "unstable where kd dt / I > 2: at 1 ms the wrist (I = 1.3e-3 kg m^2, kd = 3) "
        "chatters at 20 rad/s")
    damping_constraint_correction: bool = Field(
        True, description="DART integrates joint damping implicitly in its unconstrained "
        "step but not in the contact/limit impulse step, so under contact a damper d also "
        "absorbs d * (constraint velocity change). The standing robot then sags as if its "
        "joints were softer (ankle torque 19 N m instead of 2 with kd = 15). On: add "
        "-d dv of the previous step, which restores MuJoCo's static equilibrium")
    enforce_velocity_limits: bool = Field(
        False, description="let DART's joint-limit constraint also clamp joint speeds to "
        "the URDF velocity limits (MuJoCo and PyBullet do not; off by default)")


def rotvec_to_quat_xyzw(rotvec: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of rotation vectors, vectorised over leading axes."""
    rotvec = np.asarray(rotvec, dtype=float)
    angle = np.linalg.norm(rotvec, axis=-1, keepdims=True)
    scale = 0.5 * np.sinc(angle / (2.0 * math.pi))  # sin(a/2) / a, finite at a = 0
    return np.concatenate([rotvec * scale, np.cos(0.5 * angle)], axis=-1)


def _floor_skeleton(friction: float) -> dart.dynamics.Skeleton:
    floor = dart.dynamics.Skeleton("floor")
    _, body = floor.createWeldJointAndBodyNodePair()
    body.setName("floor")
    shape = body.createShapeNode(dart.dynamics.BoxShape(np.array(FLOOR_SIZE_M)))
    shape.setName("floor_box")
    offset = dart.math.Isometry3()
    offset.set_translation([0.0, 0.0, -0.5 * FLOOR_SIZE_M[2]])
    shape.setRelativeTransform(offset)
    shape.createCollisionAspect()
    dyn = shape.createDynamicsAspect()
    dyn.setFrictionCoeff(friction)
    dyn.setRestitutionCoeff(RESTITUTION)
    floor.setMobile(False)
    return floor


def _detector_for(robot: Robot, setting: str) -> str:
    """``auto``: Bullet for primitives only, ODE where any collision is a mesh."""
    if setting != "auto":
        return setting
    meshes = any(c.kind == "mesh" for link in robot.urdf.links for c in link.collisions)
    return "ode" if meshes else "bullet"


def _index(indices: np.ndarray) -> slice | np.ndarray:
    """A slice where the indices are contiguous (views are cheaper than fancy indexing)."""
    if len(indices) and np.array_equal(indices, np.arange(indices[0], indices[0] + len(indices))):
        return slice(int(indices[0]), int(indices[0]) + len(indices))
    return indices


class DartSimulator(Simulator):
    name = "dart"
    Settings = DartSettings

    def __init__(self, robot: Robot, timestep_s: float, settings=None):
        super().__init__(robot, timestep_s, settings)
        s: DartSettings = self.settings
        self.world = world = dart.simulation.World()
        world.setGravity(np.array([0.0, 0.0, -s.gravity_mps2]))
        world.setTimeStep(self.timestep_s)
        deactivation = world.getDeactivationOptions()
        deactivation.mEnabled = False
        world.setDeactivationOptions(deactivation)
        world.getConstraintSolver().setSplitImpulseEnabled(s.split_impulse)

        skel = dart.utils.DartLoader().parseSkeleton(str(robot.urdf_path))
        if skel is None:
            raise RuntimeError(f"DART could not load {robot.urdf_path}")
        self.skeleton = skel
        skel.disableSelfCollisionCheck()
        self._implicit_kd = s.implicit_pd_damping
        self._correct_damping = s.damping_constraint_correction
        self._configure_robot(skel, s)
        world.addSkeleton(skel)
        self.floor = _floor_skeleton(s.friction)
        world.addSkeleton(self.floor)
        #: the detector in use: the setting, with ``auto`` resolved for this robot once
        self.collision_detector = _detector_for(robot, s.collision_detector)
        self._set_collision_detector()

        if skel.getRootBodyNode().getName() != robot.urdf.root:
            raise RuntimeError(f"DART root body {skel.getRootBodyNode().getName()!r} is not "
                               f"the URDF root {robot.urdf.root!r}")
        self._body_of = {link: skel.getBodyNode(link) for link in self.link_names}
        self._link_of_shape: dict[str, int] = {}  # shape node name -> link index (floor: -1)
        for i, link in enumerate(self.link_names):
            for shape in self._body_of[link].getShapeNodes():
                self._link_of_shape[shape.getName()] = i
        for shape in self.floor.getRootBodyNode().getShapeNodes():
            self._link_of_shape[shape.getName()] = -1
        self._dofs = np.array([skel.getDof(j).getIndexInSkeleton() for j in self.joint_names])
        self._j = _index(self._dofs)
        self._effort = np.array([robot.urdf.joint(j).effort_Nm for j in self.joint_names])
        self._ndof = skel.getNumDofs()
        posture = robot.standing_posture()
        self._q_stand = np.array([posture[j] for j in self.joint_names])

        nj = len(self.joint_names)
        self._kp = np.zeros(nj)
        self._kd = np.zeros(nj)
        self._kd_total = self._damping_urdf.copy()  # kd + URDF damping
        self._c0 = np.zeros(nj)  # kp q_des + tau_ff
        self._gen_forces = np.zeros(self._ndof)
        self._push: tuple[Any, np.ndarray, np.ndarray] | None = None  # (body, force, offset)
        self._pos = skel.getPositions()  # engine state after the last step
        self._vel = skel.getVelocities()
        self._dv = np.zeros(self._ndof)  # constraint velocity change of the last step
        self._forces = np.zeros(len(self.link_names))
        self._forces_stale = False

    # Setup ---------------------------------------------------------------------------
    def _configure_robot(self, skel, s: DartSettings) -> None:
        urdf = self.robot.urdf
        self._joints = [skel.getJoint(joint) for joint in self.joint_names]
        self._damping_urdf = np.array([urdf.joint(j).damping_Nms_per_rad
                                       for j in self.joint_names])
        self._kd_in_joint = np.zeros(len(self.joint_names))  # PD kd held in DART's damping
        for joint, j, d in zip(self.joint_names, self._joints, self._damping_urdf, strict=True):
            if j is None or j.getNumDofs() != 1:
                raise RuntimeError(f"DART joint {joint!r} missing or not 1-DOF")
            j.setActuatorType(dart.dynamics.ActuatorType.FORCE)
            j.setLimitEnforcement(True)
            j.setDampingCoefficient(0, float(d))
            j.setCoulombFriction(0, 0.0)
            j.setSpringStiffness(0, 0.0)
            if not s.enforce_velocity_limits:
                j.setVelocityLowerLimit(0, -math.inf)
                j.setVelocityUpperLimit(0, math.inf)
        for i in range(skel.getNumShapeNodes()):
            shape = skel.getShapeNode(i)
            if shape.hasCollisionAspect():
                dyn = shape.getDynamicsAspect() or shape.createDynamicsAspect()
                dyn.setFrictionCoeff(s.friction)
                dyn.setRestitutionCoeff(RESTITUTION)

    def _set_collision_detector(self) -> None:
        """A fresh detector (also on reset, so no contact cache outlives an episode)."""
        self.world.getConstraintSolver().setCollisionDetector(
            _DETECTORS[self.collision_detector]())
        # CollisionObject wrapper -> link index. Holding the wrappers keeps pybind11
        # returning the same Python object for the same engine object.
        self._link_of_object: dict[Any, int] = {}

    # Lifecycle -----------------------------------------------------------------------
    def reset(self, base_height_m: float) -> None:
        skel, world = self.skeleton, self.world
        world.reset()
        world.setTime(0.0)
        q = np.zeros(self._ndof)
        q[_POS] = (0.0, 0.0, base_height_m)
        q[_ROT] = (0.0, 0.0, math.radians(self.robot.meta.base_yaw_deg))  # about z
        q[self._dofs] = self._q_stand
        skel.setPositions(q)
        skel.setVelocities(np.zeros(self._ndof))
        skel.resetAccelerations()
        skel.clearExternalForces()
        skel.clearInternalForces()
        skel.clearConstraintImpulses()
        skel.resetCommands()
        world.getConstraintSolver().clearLastCollisionResult()
        self._set_collision_detector()
        self._push = None
        zeros = np.zeros(len(self.joint_names))
        self._apply(JointCommand(self._q_stand.copy(), zeros, zeros.copy()))
        self._pos = skel.getPositions()
        self._vel = skel.getVelocities()
        self._dv = np.zeros(self._ndof)
        self._forces[:] = 0.0
        self._forces_stale = False
        self._tau_act = np.zeros(len(self.joint_names))

    def _step(self) -> None:
        skel, j = self.skeleton, self._j
        q, qd = self._pos[j], self._vel[j]
        kd_qd = self._kd * qd
        tau = self._c0 - self._kp * q  # kp (q_des - q) + tau_ff
        tau -= kd_qd
        if self._implicit_kd:
            # DART's damping (urdf + kd) adds -(kd + d) qd_free implicitly, where
            # qd_free = qd - dv is the unconstrained velocity (dv: last step's constraint
            # velocity change). Clip the PD law at qd, then add kd qd - (kd + d) dv
            # outside the clip, so that a saturated joint in contact keeps its effort.
            dv = self._dv[j]
            np.minimum(tau, self._effort, out=tau)
            np.maximum(tau, -self._effort, out=tau)
            self._tau_act = tau.copy()  # the actuator torque (the clipped PD law)
            tau += kd_qd
            tau -= self._kd_total * dv
        else:
            np.minimum(tau, self._effort, out=tau)
            np.maximum(tau, -self._effort, out=tau)
            self._tau_act = tau.copy()
            tau -= self._damping_urdf * self._dv[j]
        self._gen_forces[j] = tau
        skel.setForces(self._gen_forces)  # World.step() clears it: set every step
        if self._push is not None:
            body, force, offset = self._push
            body.addExtForce(force, offset, False, True)  # world force at the local CoM
        self.world.step()
        self._pos = skel.getPositions()
        self._vel = skel.getVelocities()
        # The runner checks the state every few steps; ODE's collision check, made on the
        # next step's state, aborts the whole process on a body far out of range (an
        # assertion in collide(), e.g. after a 1e9 N push): check every step. A state
        # whose every velocity is under _SURELY_FINE passes (NaN fails the test): 2 us.
        if not np.abs(self._vel).max() <= _SURELY_FINE:
            self.check()
        if self._correct_damping:
            self._dv = skel.getVelocityChanges()
        self._forces_stale = True

    def _record(self, k: int) -> None:  # raw engine arrays, converted once at the end
        self._raw_t[k] = self.world.getTime()
        self._raw_q[k] = self._pos
        self._raw_v[k] = self._vel
        self._raw_tau[k] = self._tau_act
        self._contact_forces_into(self._raw_f[k])

    def joint_torques(self) -> np.ndarray:
        """The actuator torques of the last step (the PD law, clipped to the effort)."""
        return self._tau_act.copy()

    @property
    def time_s(self) -> float:
        return float(self.world.getTime())

    # Inputs --------------------------------------------------------------------------
    def _set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        if force_W is None:
            self._push = None
            return
        body = self._body_of[link]
        self._push = (body, np.array(force_W, dtype=float), body.getLocalCOM())

    def _apply(self, command: JointCommand) -> None:
        kp = np.array(command.kp_Nm_per_rad, dtype=float)
        kd = np.array(command.kd_Nms_per_rad, dtype=float)
        self._kp, self._kd = kp, kd
        self._kd_total = kd + self._damping_urdf  # the damping DART applies implicitly
        self._c0 = kp * np.asarray(command.q_des_rad, dtype=float)
        if command.tau_ff_Nm is not None:
            self._c0 += np.asarray(command.tau_ff_Nm, dtype=float)
        if self._implicit_kd:
            changed = np.flatnonzero(kd != self._kd_in_joint)
            for i in changed:
                self._joints[i].setDampingCoefficient(0, float(self._damping_urdf[i] + kd[i]))
            if len(changed):
                self._kd_in_joint[changed] = kd[changed]
                for tree in range(self.skeleton.getNumTrees()):
                    self.skeleton.dirtyArticulatedInertia(tree)

    # Outputs -------------------------------------------------------------------------
    def state(self) -> State:
        q, v = self.skeleton.getPositions(), self.skeleton.getVelocities()
        return State(
            time_s=self.time_s,
            base_pos_W=q[_POS].copy(),
            base_quat_xyzw=rotvec_to_quat_xyzw(q[_ROT]),
            base_linvel_W=v[_POS].copy(),  # FreeJoint velocities are in the world frame
            base_angvel_W=v[_ROT].copy(),
            joint_pos_rad=q[self._dofs],
            joint_vel_radps=v[self._dofs],
        )

    def _learn(self, obj) -> int:
        """Link index of a collision object from its shape node's name (-1: floor)."""
        link = self._link_of_shape.get(obj.getShapeFrame().getName(), -1)
        if len(self._link_of_object) < 4 * len(self._link_of_shape):
            self._link_of_object[obj] = link
        return link

    def _contact_forces_into(self, out: np.ndarray) -> None:
        """Vertical force on each link from the last step's contacts (all robot-floor)."""
        contacts = self.world.getLastCollisionResult().getContacts()
        if not contacts:
            out[:] = 0.0
            return
        known = self._link_of_object
        acc = [0.0] * len(out)
        for c in contacts:  # c.force acts on collisionObject1
            obj = c.collisionObject1
            i = known.get(obj)
            if i is None:
                i = self._learn(obj)
            if i >= 0:
                acc[i] += c.force[2]
                continue
            obj = c.collisionObject2
            i = known.get(obj)
            if i is None:
                i = self._learn(obj)
            if i >= 0:
                acc[i] -= c.force[2]
        out[:] = acc

    def contact_normal_forces(self) -> np.ndarray:
        """Ground normal force per link during the last step: the vertical LCP contact
        force (impulse / dt) of every robot-floor contact, summed per body node."""
        if self._forces_stale:
            self._contact_forces_into(self._forces)
            self._forces_stale = False
        return self._forces.copy()

    def com_pos_W(self) -> np.ndarray:
        return np.array(self.skeleton.getCOM())

    def total_mass_kg(self) -> float:
        return float(self.skeleton.getMass())

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        T = self._body_of[link].getTransform()
        return (np.array(T.translation()),
                Rotation.from_matrix(np.array(T.rotation())).as_quat())

    def _speeds(self) -> tuple[float, float, float]:
        q, v = self._pos, self._vel
        return (float(np.abs(v[_POS]).max()), float(np.abs(v[self._j]).max(initial=0.0)),
                float(q.sum() + v.sum()))

    def report(self) -> dict[str, Any]:
        s, solver = self.settings, self.world.getConstraintSolver()
        secondary = solver.getSecondaryBoxedLcpSolver()
        return {
            "engine": "dart",
            "version": dart.__version__,
            "timestep_s": self.world.getTimeStep(),
            "gravity_mps2": s.gravity_mps2,
            "gravity_W": [float(g) for g in self.world.getGravity()],
            "friction": s.friction,
            "friction_combination": "min of the two shapes (same value on robot and floor)",
            "restitution": RESTITUTION,
            "restitution_combination": "product of the two shapes",
            "contact_model": "rigid (boxed LCP, DART's built-in ERP/CFM)",
            "collision_detector": self.world.getCollisionDetector().getType(),
            "collision_detector_setting": s.collision_detector,
            "lcp_solver": solver.getBoxedLcpSolver().getType(),
            "secondary_lcp_solver": secondary.getType() if secondary is not None else None,
            "split_impulse": bool(solver.isSplitImpulseEnabled()),
            "deactivation": bool(self.world.getDeactivationOptions().mEnabled),
            "self_collision": bool(self.skeleton.isEnabledSelfCollisionCheck()),
            "joint_position_limits": "URDF, enforced (LCP joint-limit constraint)",
            "joint_velocity_limits": "URDF" if s.enforce_velocity_limits else "none",
            "joint_damping": "URDF <dynamics damping>"
                             + (" + PD kd, implicit" if s.implicit_pd_damping else ""),
            "damping_constraint_correction": s.damping_constraint_correction,
            "integrator": "semi-implicit Euler (DART World.step)",
            "pd": "tau = kp (q_des - q) - kd qd + tau_ff clipped to URDF effort, numpy, "
                  "Skeleton.setForces every step"
                  + ("; -kd qd through DART's implicit joint damping"
                     if s.implicit_pd_damping else "; explicit"),
            "floor": f"static box {list(FLOOR_SIZE_M)} m, top face z = 0",
        }

    # Recording: raw engine arrays per step, converted once at the end. ---------------
    def _allocate(self, n_steps: int) -> None:
        self._raw_t = np.full(n_steps, np.nan)
        self._raw_q = np.full((n_steps, self._ndof), np.nan)
        self._raw_v = np.full((n_steps, self._ndof), np.nan)
        self._raw_f = np.full((n_steps, len(self.link_names)), np.nan)
        self._raw_tau = np.full((n_steps, len(self.joint_names)), np.nan)

    def _recorded(self, n: int) -> dict[str, np.ndarray]:
        q, v = self._raw_q[:n], self._raw_v[:n]
        return {
            "time_s": self._raw_t[:n].copy(),
            "base_pos_W": q[:, _POS].copy(),
            "base_quat_xyzw": rotvec_to_quat_xyzw(q[:, _ROT]),
            "base_linvel_W": v[:, _POS].copy(),  # FreeJoint velocities: world frame
            "base_angvel_W": v[:, _ROT].copy(),
            "joint_pos_rad": q[:, self._dofs],
            "joint_vel_radps": v[:, self._dofs],
            "contact_force_N": self._raw_f[:n].copy(),
            "joint_torque_Nm": self._raw_tau[:n].copy(),
        }

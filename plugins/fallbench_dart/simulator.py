"""The DART simulator backend (dartpy).

The robot's URDF is loaded with ``dart.utils.DartLoader().parseSkeleton`` (the same file
MuJoCo and PyBullet load; the loader gives the root link a ``FreeJoint``). Joints, DOFs,
body nodes and shape nodes are looked up by name, never by index. The floor is a static
skeleton: one body on a ``WeldJoint`` with a 1 m thick box whose top face is z = 0.

Set deliberately, because DART's defaults differ from the other engines:

- gravity (0, 0, -g) and the time step;
- sleeping of resting bodies (``DeactivationOptions``, on by default) is turned off;
- robot self-collision is off (MuJoCo filters robot-robot contacts too);
- joint position limits are enforced (``setLimitEnforcement``, off by default). DART's
  limit constraint also enforces the URDF *velocity* limit (6-8 rad/s here), which
  neither MuJoCo nor PyBullet does: the velocity limits are set to +-inf unless
  ``enforce_velocity_limits`` is on;
- joint damping is set from the URDF ``<dynamics damping>`` (DartLoader reads it too;
  setting it again makes the match with MuJoCo/PyBullet explicit);
- friction: every robot shape and the floor get ``settings.friction``. DART combines the
  two coefficients of a contact pair with ``min`` (MuJoCo: max, PyBullet: product), so
  equal values give the same pair coefficient in all three. Restitution is 0 everywhere
  (DART combines restitution as a product);
- the collision detector: Bullet by default. The FCL and DART detectors gave asymmetric
  left/right impulses on a symmetric fall (ENGINE_NOTES); Bullet and ODE did not.

Engine facts measured with dartpy 6.20 (pip wheel) and relied on here:

- ``FreeJoint`` positions are [rotation vector, translation] of the root link frame in
  the world. Its velocities are [angular velocity, linear velocity of the root origin],
  both expressed in the *world* frame (checked by finite differences and against
  ``BodyNode.getAngularVelocity()/getLinearVelocity()``), so they map onto fallbench's
  ``base_angvel_W`` / ``base_linvel_W`` without a rotation.
- ``World.step()`` clears joint forces and external body forces after each step: the PD
  torque and the push are re-applied before every step. ``setForces`` is not clamped to
  the joint force limits (= URDF effort): the PD torque is clipped here.
- ``World.step()`` is semi-implicit Euler: forward dynamics, then collision detection and
  the LCP at the pre-step positions, then velocities += impulses, positions += dt v.
  ``Contact.force`` is the contact's LCP impulse / dt for that step (at rest the summed
  foot force is m g); it acts on ``collisionObject1`` and ``normal`` points from object 2
  to object 1, so the normal force magnitude is ``force . normal`` in either order.
- Contacts are rigid (LCP with DART's built-in ERP/CFM), so a single-step peak is about
  impulse/dt: raw peaks are much higher than MuJoCo's soft contacts. Compare engines on
  impulse, windowed peaks or energies (see ENGINE_NOTES).
- On a blow-up DART prints warnings and keeps going: :meth:`DartSimulator.diverged`
  checks the state itself.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any, Literal

import dartpy as dart
import numpy as np
from pydantic import Field
from scipy.spatial.transform import Rotation

from fallbench.robot import Robot
from fallbench.simulator import (
    MAX_JOINT_SPEED_RADPS,
    MAX_LINEAR_SPEED_MPS,
    JointCommand,
    SimSettings,
    Simulator,
    State,
)
from fallbench.urdf import parse_urdf

_DETECTORS = {
    "bullet": dart.collision.BulletCollisionDetector,
    "ode": dart.collision.OdeCollisionDetector,
    "fcl": dart.collision.FCLCollisionDetector,
    "dart": dart.collision.DARTCollisionDetector,
}

FLOOR_SIZE_M = (100.0, 100.0, 1.0)  # floor box; its top face is z = 0
RESTITUTION = 0.0
# Root FreeJoint DOFs: [rotation vector (3), translation (3)].
_ROT, _POS = slice(0, 3), slice(3, 6)


class DartSettings(SimSettings):
    collision_detector: Literal["bullet", "ode", "fcl", "dart"] = Field(
        "bullet", description="DART collision detector. 'bullet' (default) and 'ode' gave "
        "left/right-symmetric impulses on a symmetric fall; 'fcl' (DART's own default) and "
        "'dart' did not (ENGINE_NOTES).")
    lcp_solver: Literal["dantzig", "pgs"] = Field(
        "dantzig", description="boxed-LCP solver of the contact and joint-limit constraints: "
        "'dantzig' (DART default; falls back to PGS when Dantzig fails) or 'pgs' alone "
        "(projected Gauss-Seidel, DART's default options: 30 iterations, fixed order)")
    split_impulse: bool = Field(
        False, description="DART split-impulse penetration correction (off: DART default, "
        "penetration is corrected by the ERP bias velocity)")
    implicit_pd_damping: bool = Field(
        True, description="integrate the PD's -kd qd term implicitly through DART's joint "
        "damping (as MuJoCo's implicitfast does for its actuators). Explicit -kd qd is "
        "unstable where kd dt / I > 2: the wrist (I = 1.3e-3 kg m^2, kd = 3) at 1 ms "
        "chatters at 20 rad/s with it off")
    enforce_velocity_limits: bool = Field(
        False, description="let DART's joint-limit constraint also clamp joint speeds to "
        "the URDF velocity limits (MuJoCo and PyBullet do not; off by default)")


def _urdf_damping(urdf_path) -> dict[str, float]:
    """``<dynamics damping>`` of every joint (N m s / rad); 0 where absent."""
    out = {}
    for el in ET.parse(urdf_path).getroot().findall("joint"):
        dyn = el.find("dynamics")
        out[el.get("name")] = float(dyn.get("damping", 0.0)) if dyn is not None else 0.0
    return out


def rotvec_to_quat_xyzw(rotvec: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of rotation vectors, vectorised over leading axes."""
    rotvec = np.asarray(rotvec, dtype=float)
    angle = np.linalg.norm(rotvec, axis=-1, keepdims=True)
    # sin(a/2) / a, finite at a = 0 (np.sinc(x) = sin(pi x) / (pi x))
    scale = 0.5 * np.sinc(angle / (2.0 * math.pi))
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
        solver = world.getConstraintSolver()
        if s.lcp_solver == "pgs":  # dartpy binds no LCP-solver constructors: reuse DART's PGS
            pgs = solver.getSecondaryBoxedLcpSolver()
            solver.setSecondaryBoxedLcpSolver(None)
            solver.setBoxedLcpSolver(pgs)
        solver.setSplitImpulseEnabled(s.split_impulse)

        skel = dart.utils.DartLoader().parseSkeleton(str(robot.urdf_path))
        if skel is None:
            raise RuntimeError(f"DART could not load {robot.urdf_path}")
        self.skeleton = skel
        skel.disableSelfCollisionCheck()
        self._implicit_kd = s.implicit_pd_damping
        self._configure_robot(skel, s)
        world.addSkeleton(skel)
        self.floor = _floor_skeleton(s.friction)
        world.addSkeleton(self.floor)
        self._set_collision_detector()

        self._root = skel.getRootBodyNode()
        if self._root.getName() != self.link_names[0]:
            raise RuntimeError(f"DART root body {self._root.getName()!r} is not the URDF root "
                               f"{self.link_names[0]!r}")
        self._bodies = [skel.getBodyNode(link) for link in self.link_names]
        self._body_of = dict(zip(self.link_names, self._bodies, strict=True))
        self._link_of_shape = {}  # shape node name -> link index (floor: -1)
        for i, body in enumerate(self._bodies):
            for shape in body.getShapeNodes():
                self._link_of_shape[shape.getName()] = i
        for shape in self.floor.getRootBodyNode().getShapeNodes():
            self._link_of_shape[shape.getName()] = -1
        self._dofs = np.array([skel.getDof(j).getIndexInSkeleton() for j in self.joint_names])
        urdf = parse_urdf(robot.urdf_path)
        self._effort = np.array([urdf.joint(j).effort_Nm for j in self.joint_names])
        self._ndof = skel.getNumDofs()
        posture = robot.standing_posture()
        self._q_stand = np.array([posture[j] for j in self.joint_names])

        nj = len(self.joint_names)
        self._q_des = self._q_stand.copy()
        self._kp = np.zeros(nj)
        self._kd = np.zeros(nj)
        self._tau_ff = np.zeros(nj)
        self._tau = np.zeros(nj)
        self._gen_forces = np.zeros(self._ndof)
        self._push: tuple[Any, np.ndarray, np.ndarray] | None = None  # (body, force, offset)
        self._pos = skel.getPositions()  # cache of the engine state, refreshed every step
        self._vel = skel.getVelocities()
        self._forces = np.zeros(len(self.link_names))
        self._forces_stale = False
        self._rec_n = 0

    # Setup ---------------------------------------------------------------------------
    def _configure_robot(self, skel, s: DartSettings) -> None:
        damping = _urdf_damping(self.robot.urdf_path)
        self._joints = [skel.getJoint(joint) for joint in self.joint_names]
        self._damping_urdf = np.array([damping.get(joint, 0.0) for joint in self.joint_names])
        self._kd_in_joint = np.zeros(len(self.joint_names))  # PD kd held in DART's damping
        for joint, j in zip(self.joint_names, self._joints, strict=True):
            if j is None or j.getNumDofs() != 1:
                raise RuntimeError(f"DART joint {joint!r} missing or not 1-DOF")
            j.setLimitEnforcement(True)
            j.setDampingCoefficient(0, damping.get(joint, 0.0))
            j.setCoulombFriction(0, 0.0)
            j.setSpringStiffness(0, 0.0)
            j.setActuatorType(dart.dynamics.ActuatorType.FORCE)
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
        """A fresh detector (also on reset: no contact caches survive an episode)."""
        self.world.getConstraintSolver().setCollisionDetector(
            _DETECTORS[self.settings.collision_detector]())
        self._link_of_object: dict[Any, int] = {}  # CollisionObject wrapper -> link index

    # Lifecycle -----------------------------------------------------------------------
    def reset(self, base_height_m: float) -> None:
        skel, world = self.skeleton, self.world
        world.reset()  # time and frame counter
        world.setTime(0.0)
        q = np.zeros(self._ndof)
        q[_POS] = (0.0, 0.0, base_height_m)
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
        self.apply(JointCommand(self._q_stand.copy(), np.zeros_like(self._kp),
                                np.zeros_like(self._kd)))
        self._pos = skel.getPositions()
        self._vel = skel.getVelocities()
        self._forces[:] = 0.0
        self._forces_stale = False

    def step(self) -> None:
        skel, pos, vel, tau = self.skeleton, self._pos, self._vel, self._tau
        dofs = self._dofs
        # tau = kp (q_des - q) - kd qd + tau_ff, clipped to the URDF effort
        kd_qd = self._kd * vel[dofs]
        np.subtract(self._q_des, pos[dofs], out=tau)
        tau *= self._kp
        tau -= kd_qd
        tau += self._tau_ff
        np.clip(tau, -self._effort, self._effort, out=tau)
        if self._implicit_kd:
            # DART's joint damping (urdf + kd) adds -kd qd_next, implicitly: the applied
            # total is clip(tau) - kd dt qdd, i.e. tau with qd taken at the step's end.
            tau += kd_qd
        self._gen_forces[dofs] = tau
        skel.setForces(self._gen_forces)  # cleared by World.step(): set every step
        if self._push is not None:
            body, force, offset = self._push
            body.addExtForce(force, offset, False, True)  # world force at the local CoM
        self.world.step()
        self._pos = skel.getPositions()
        self._vel = skel.getVelocities()
        self._forces_stale = True
        k = self._rec_k
        if k < self._rec_n:  # recording: raw engine arrays, converted once at the end
            self._raw_t[k] = self.world.getTime()
            self._raw_q[k] = self._pos
            self._raw_v[k] = self._vel
            self._contact_forces_into(self._raw_f[k])
            self._rec_k = k + 1

    @property
    def time_s(self) -> float:
        return float(self.world.getTime())

    # Inputs --------------------------------------------------------------------------
    def set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        if force_W is None:
            self._push = None
            return
        body = self._body_of[link]
        self._push = (body, np.array(force_W, dtype=float), body.getLocalCOM())

    def apply(self, command: JointCommand) -> None:
        self._q_des = np.array(command.q_des_rad, dtype=float)
        self._kp = np.array(command.kp_Nm_per_rad, dtype=float)
        self._kd = np.array(command.kd_Nms_per_rad, dtype=float)
        if self._implicit_kd:
            changed = np.flatnonzero(self._kd != self._kd_in_joint)
            for i in changed:
                self._joints[i].setDampingCoefficient(0, self._damping_urdf[i] + self._kd[i])
            if len(changed):
                self._kd_in_joint[changed] = self._kd[changed]
                for tree in range(self.skeleton.getNumTrees()):
                    self.skeleton.dirtyArticulatedInertia(tree)
        if command.tau_ff_Nm is None:
            self._tau_ff = np.zeros(len(self.joint_names))
        else:
            self._tau_ff = np.array(command.tau_ff_Nm, dtype=float)

    # Outputs -------------------------------------------------------------------------
    def state(self) -> State:
        q, v = self.skeleton.getPositions(), self.skeleton.getVelocities()
        return State(
            time_s=self.time_s,
            base_pos_W=q[_POS].copy(),
            base_quat_xyzw=rotvec_to_quat_xyzw(q[_ROT]),
            base_linvel_W=v[_POS].copy(),  # FreeJoint velocities are world-frame
            base_angvel_W=v[_ROT].copy(),
            joint_pos_rad=q[self._dofs],
            joint_vel_radps=v[self._dofs],
        )

    def _link_of(self, obj) -> int:
        link = self._link_of_object.get(obj)
        if link is None:
            link = self._link_of_shape.get(obj.getShapeFrame().getName(), -1)
            if len(self._link_of_object) < 4 * len(self._link_of_shape):
                self._link_of_object[obj] = link  # keeps the wrapper (and its identity) alive
        return link

    def _contact_forces_into(self, out: np.ndarray) -> None:
        """Normal force per link from the last step's contacts (all robot-floor)."""
        contacts = self.world.getLastCollisionResult().getContacts()
        out[:] = 0.0
        if not contacts:
            return
        idx, forces, normals = [], [], []
        link_of = self._link_of
        for c in contacts:
            link = link_of(c.collisionObject1)
            if link < 0:
                link = link_of(c.collisionObject2)
            if link < 0:
                continue
            idx.append(link)
            forces.append(c.force)
            normals.append(c.normal)
        if idx:
            fn = np.einsum("ij,ij->i", np.array(forces), np.array(normals))
            out += np.bincount(idx, weights=fn, minlength=len(out))

    def contact_normal_forces(self) -> np.ndarray:
        """Ground normal force per link during the last step: ``force . normal`` of every
        robot-floor contact (the LCP impulse / dt), summed per body node."""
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

    def diverged(self) -> str | None:
        v = self.skeleton.getVelocities()
        q = self.skeleton.getPositions()
        base_speed = np.abs(v[_POS]).max()
        joint_speed = np.abs(v[self._dofs]).max(initial=0.0)
        if not np.isfinite(base_speed + joint_speed + q.sum() + v.sum()):
            return "non-finite state"
        if base_speed > MAX_LINEAR_SPEED_MPS:
            return "base speed above 100 m/s"
        if joint_speed > MAX_JOINT_SPEED_RADPS:
            return "joint speed above 1000 rad/s"
        return None

    def report(self) -> dict[str, Any]:
        s, solver = self.settings, self.world.getConstraintSolver()
        secondary = solver.getSecondaryBoxedLcpSolver()
        return {
            "engine": "dart",
            "version": dart.__version__,
            "timestep_s": self.world.getTimeStep(),
            "gravity_mps2": s.gravity_mps2,
            "gravity_W": list(map(float, self.world.getGravity())),
            "friction": s.friction,
            "friction_combination": "min of the two shapes (same value on robot and floor)",
            "restitution": RESTITUTION,
            "restitution_combination": "product of the two shapes",
            "contact_model": "rigid (boxed LCP, DART's built-in ERP/CFM)",
            "collision_detector": self.world.getCollisionDetector().getType(),
            "lcp_solver": solver.getBoxedLcpSolver().getType(),
            "secondary_lcp_solver": (secondary.getType() if secondary is not None else None),
            "split_impulse": bool(solver.isSplitImpulseEnabled()),
            "deactivation": bool(self.world.getDeactivationOptions().mEnabled),
            "self_collision": bool(self.skeleton.isEnabledSelfCollisionCheck()),
            "joint_position_limits": "enforced (LCP joint-limit constraint)",
            "joint_velocity_limits": "URDF" if s.enforce_velocity_limits else "none",
            "joint_damping": "URDF <dynamics damping>"
                             + (" + PD kd (implicit)" if s.implicit_pd_damping else ""),
            "integrator": "semi-implicit Euler (DART World.step)",
            "pd": "Python, tau = kp (q_des - q) - kd qd + tau_ff clipped to URDF effort, "
                  "applied with Skeleton.setForces every step"
                  + ("; the -kd qd term integrated implicitly by DART's joint damping"
                     if s.implicit_pd_damping else ""),
            "floor": f"static box {FLOOR_SIZE_M} m, top face z = 0",
        }

    # Recording: raw engine arrays per step, converted once at the end. ---------------
    def start_recording(self, n_steps: int) -> None:
        self._raw_t = np.full(n_steps, np.nan)
        self._raw_q = np.full((n_steps, self._ndof), np.nan)
        self._raw_v = np.full((n_steps, self._ndof), np.nan)
        self._raw_f = np.full((n_steps, len(self.link_names)), np.nan)
        self._rec_k, self._rec_n = 0, n_steps

    def stop_recording(self) -> dict[str, np.ndarray]:
        n = self._rec_k
        self._rec_k = self._rec_n = 0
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
        }

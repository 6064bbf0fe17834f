"""The MuJoCo simulator backend.

The robot's URDF is loaded with ``MjSpec`` (no MJCF copy is kept): a free joint is
added at the root, static bodies are not fused, robot-robot contacts are filtered,
and a floor plane is added. Joint PD runs in MuJoCo's own affine actuators
(tau = kp (q_des - q) - kd qd, clamped to the URDF effort), so the control law
costs no Python work per step.

Timing note: after ``mj_step`` the contacts (and their forces) describe the state at
the start of the step, while ``qpos``/``qvel`` are the integrated state.
"""

from __future__ import annotations

from typing import Any, Literal

import mujoco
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


class MujocoSettings(SimSettings):
    solref_timeconst_s: float = Field(
        0.005, gt=0, description="contact stiffness time constant (MuJoCo solref[0]); >= 2 dt")
    solref_dampratio: float = Field(1.0, gt=0, description="contact damping ratio (solref[1])")
    limit_timeconst_s: float = Field(
        0.002, gt=0, description="joint-limit stiffness time constant (joint solreflimit); "
        "MuJoCo's default 0.02 s lets a falling knee overshoot its limit by 0.16 rad")
    cone: Literal["elliptic", "pyramidal"] = "elliptic"
    integrator: Literal["implicitfast", "euler", "rk4", "implicit"] = "implicitfast"
    solver: Literal["newton", "cg", "pgs"] = "newton"
    iterations: int = Field(100, gt=0)


_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
_SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG,
            "pgs": mujoco.mjtSolver.mjSOL_PGS}
_CONES = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC, "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}

FLOOR_CONTYPE, ROBOT_CONTYPE = 1, 2  # robot geoms collide with the floor, not each other


def build_model(robot: Robot, timestep_s: float, s: MujocoSettings) -> mujoco.MjModel:
    """Compile the robot's URDF into an MjModel with floor, free joint and actuators."""
    spec = mujoco.MjSpec.from_file(str(robot.urdf_path))
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = True
    spec.option.timestep = timestep_s
    spec.option.gravity = [0.0, 0.0, -s.gravity_mps2]
    spec.option.integrator = _INTEGRATORS[s.integrator]
    spec.option.solver = _SOLVERS[s.solver]
    spec.option.cone = _CONES[s.cone]
    spec.option.iterations = s.iterations
    root = spec.body(robot.link_names[0])
    root.add_freejoint(name="root")

    solref = [s.solref_timeconst_s, s.solref_dampratio]
    friction = [s.friction, 0.005, 0.0001]  # sliding, torsional (m), rolling (m)
    for geom in spec.geoms:
        geom.contype, geom.conaffinity = ROBOT_CONTYPE, FLOOR_CONTYPE
        geom.solref, geom.friction, geom.condim = solref, friction, 3
    floor = spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 1.0])
    floor.contype, floor.conaffinity = FLOOR_CONTYPE, ROBOT_CONTYPE
    floor.solref, floor.friction, floor.condim = solref, friction, 3

    for joint in spec.joints:
        joint.solref_limit = [s.limit_timeconst_s, 1.0]
    for joint in robot.joint_names:
        act = spec.add_actuator(name=joint, target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    model = spec.compile()
    # Actuator force limits: the URDF effort limits (also imported as joint force limits).
    for i, joint in enumerate(robot.joint_names):
        jid = model.joint(joint).id
        model.actuator_forcerange[i] = model.jnt_actfrcrange[jid]
        model.actuator_forcelimited[i] = model.jnt_actfrclimited[jid]
    return model


class MujocoSimulator(Simulator):
    name = "mujoco"
    Settings = MujocoSettings

    def __init__(self, robot: Robot, timestep_s: float, settings=None):
        super().__init__(robot, timestep_s, settings)
        self.model = build_model(robot, self.timestep_s, self.settings)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._floor = m.geom("floor").id
        self._body_ids = np.array([m.body(link).id for link in self.link_names])
        # body id -> link index (world/floor -> -1)
        self._link_of_body = np.full(m.nbody, -1)
        self._link_of_body[self._body_ids] = np.arange(len(self.link_names))
        self._link_of_geom = self._link_of_body[m.geom_bodyid]
        jids = [m.joint(j).id for j in self.joint_names]
        self._qadr = np.array([m.jnt_qposadr[j] for j in jids])
        self._vadr = np.array([m.jnt_dofadr[j] for j in jids])
        self._forces = np.zeros(len(self.link_names))
        self._forces_stale = True
        self._rec_n = 0  # rows of the open recording (0: not recording)
        self._xfrc_log: list[tuple[int, int, float]] = []

    # Lifecycle ---------------------------------------------------------------------
    def reset(self, base_height_m: float) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        posture = self.robot.standing_posture()
        d.qpos[:3] = [0.0, 0.0, base_height_m]
        d.qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
        d.qpos[self._qadr] = [posture[j] for j in self.joint_names]
        d.xfrc_applied[:] = 0.0
        self.apply(JointCommand(d.qpos[self._qadr].copy(), np.zeros(m.nu), np.zeros(m.nu)))
        mujoco.mj_forward(m, d)
        self._forces[:] = 0.0
        self._forces_stale = False

    def step(self) -> None:
        m, d = self.model, self.data
        mujoco.mj_step(m, d)
        self._forces_stale = True
        k = self._rec_k
        if k < self._rec_n:  # recording: raw engine arrays, converted once at the end
            mujoco.mj_rnePostConstraint(m, d)  # fills cfrc_ext for this step's contacts
            self._raw_t[k] = d.time
            self._raw_qpos[k] = d.qpos
            self._raw_qvel[k] = d.qvel
            self._raw_fz[k] = d.cfrc_ext[:, 5]
            self._rec_k = k + 1

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    # Inputs ------------------------------------------------------------------------
    def set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        body = self.model.body(link).id
        self.data.xfrc_applied[body, :3] = 0.0 if force_W is None else force_W
        self.data.xfrc_applied[body, 3:] = 0.0
        if self._rec_n:  # cfrc_ext includes xfrc_applied: remember it to take it out
            self._xfrc_log.append((self._rec_k, body, float(self.data.xfrc_applied[body, 2])))

    def apply(self, command: JointCommand) -> None:
        m, d = self.model, self.data
        m.actuator_gainprm[:, 0] = command.kp_Nm_per_rad
        m.actuator_biasprm[:, 1] = -np.asarray(command.kp_Nm_per_rad)
        m.actuator_biasprm[:, 2] = -np.asarray(command.kd_Nms_per_rad)
        d.ctrl[:] = command.q_des_rad
        d.qfrc_applied[self._vadr] = 0.0 if command.tau_ff_Nm is None else command.tau_ff_Nm

    # Outputs -----------------------------------------------------------------------
    def state(self) -> State:
        d = self.data
        quat_wxyz = d.qpos[3:7]
        R_W_base = np.empty(9)
        mujoco.mju_quat2Mat(R_W_base, quat_wxyz)
        return State(
            time_s=float(d.time),
            base_pos_W=d.qpos[:3].copy(),
            base_quat_xyzw=np.r_[quat_wxyz[1:], quat_wxyz[0]],
            base_linvel_W=d.qvel[:3].copy(),  # free joint: linear velocity in world
            base_angvel_W=R_W_base.reshape(3, 3) @ d.qvel[3:6],  # angular is body-local
            joint_pos_rad=d.qpos[self._qadr].copy(),
            joint_vel_radps=d.qvel[self._vadr].copy(),
        )

    def contact_normal_forces(self) -> np.ndarray:
        """Vertical contact force per link from ``cfrc_ext`` (the floor is the plane z = 0).

        On a flat floor the normal is +z and friction is horizontal, so the z component
        of each body's external force, minus the push we applied, is its normal force.
        """
        if self._forces_stale:
            m, d, b = self.model, self.data, self._body_ids
            mujoco.mj_rnePostConstraint(m, d)
            np.subtract(d.cfrc_ext[b, 5], d.xfrc_applied[b, 2], out=self._forces)
            self._forces_stale = False
        return self._forces.copy()

    def com_pos_W(self) -> np.ndarray:
        return self.data.subtree_com[self._body_ids[0]].copy()

    def total_mass_kg(self) -> float:
        return float(self.model.body_subtreemass[self._body_ids[0]])

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        mujoco.mj_kinematics(self.model, self.data)
        body = self.model.body(link).id
        q = self.data.xquat[body]
        return self.data.xpos[body].copy(), np.r_[q[1:], q[0]]

    def diverged(self) -> str | None:
        d = self.data
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            return "MuJoCo reported bad accelerations (mjWARN_BADQACC) and reset the state"
        base_speed = np.abs(d.qvel[:3]).max()
        joint_speed = np.abs(d.qvel[6:]).max(initial=0.0)
        if not np.isfinite(base_speed + joint_speed):
            return "non-finite state"
        if base_speed > MAX_LINEAR_SPEED_MPS:
            return "base speed above 100 m/s"
        if joint_speed > MAX_JOINT_SPEED_RADPS:
            return "joint speed above 1000 rad/s"
        return None

    def report(self) -> dict[str, Any]:
        s = self.settings
        return {
            "engine": "mujoco",
            "version": mujoco.__version__,
            "timestep_s": self.model.opt.timestep,
            "gravity_mps2": s.gravity_mps2,
            "friction": s.friction,
            "friction_combination": "max of the two geoms (same value on all geoms)",
            "contact_model": "soft (MuJoCo convex optimisation)",
            "solref": [s.solref_timeconst_s, s.solref_dampratio],
            "joint_limit_solref": [s.limit_timeconst_s, 1.0],
            "solimp": list(map(float, self.model.geom_solimp[self._floor])),
            "cone": s.cone,
            "integrator": s.integrator,
            "solver": s.solver,
            "iterations": s.iterations,
            "pd": "MuJoCo affine actuators, forcerange = URDF effort",
        }

    # Recording: raw engine arrays per step, converted once at the end. -------------
    def start_recording(self, n_steps: int) -> None:
        m = self.model
        self._raw_t = np.full(n_steps, np.nan)
        self._raw_qpos = np.full((n_steps, m.nq), np.nan)
        self._raw_qvel = np.full((n_steps, m.nv), np.nan)
        self._raw_fz = np.full((n_steps, m.nbody), np.nan)
        self._xfrc_log = [(0, b, float(self.data.xfrc_applied[b, 2])) for b in range(m.nbody)
                          if self.data.xfrc_applied[b, 2]]
        self._rec_k, self._rec_n = 0, n_steps

    def stop_recording(self) -> dict[str, np.ndarray]:
        n = self._rec_k
        self._rec_k = self._rec_n = 0
        qpos, qvel = self._raw_qpos[:n], self._raw_qvel[:n]
        # cfrc_ext z = contact normal force + the vertical part of xfrc_applied.
        fz_applied = np.zeros((n, self.model.nbody))
        for k, body, fz in self._xfrc_log:
            fz_applied[k:, body] = fz
        forces = (self._raw_fz[:n] - fz_applied)[:, self._body_ids]
        quat_wxyz = qpos[:, 3:7]
        R_W_base = Rotation.from_quat(quat_wxyz, scalar_first=True).as_matrix()
        return {
            "time_s": self._raw_t[:n].copy(),
            "base_pos_W": qpos[:, :3].copy(),
            "base_quat_xyzw": np.concatenate([quat_wxyz[:, 1:], quat_wxyz[:, :1]], axis=1),
            "base_linvel_W": qvel[:, :3].copy(),  # free joint: world-frame linear velocity
            "base_angvel_W": np.einsum("kij,kj->ki", R_W_base, qvel[:, 3:6]),  # body-local
            "joint_pos_rad": qpos[:, self._qadr],
            "joint_vel_radps": qvel[:, self._vadr],
            "contact_force_N": forces,
        }

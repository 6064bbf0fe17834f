"""The MuJoCo simulator backend.

The robot's URDF is loaded with ``MjSpec`` (no MJCF copy is kept): a free joint is
added at the root, static bodies are not fused, robot-robot contacts are filtered,
and a floor plane is added. Joint PD runs in MuJoCo's own affine actuators
(tau = kp (q_des - q) - kd qd + tau_ff, clamped to the URDF effort), so the control law
costs no Python work per step.

Contact forces come from one touch sensor per link (the sum of the normal forces of
its contacts, computed by MuJoCo inside ``mj_step``), so they cost no Python work and
come out of ``rollout`` in bulk: :meth:`MujocoSimulator.advance` runs a stretch of
steps with constant inputs through ``mujoco.rollout`` (one C call; the same states and
forces, bit for bit, as stepping one by one).

Timing note: after ``mj_step`` the contacts (and their forces) describe the state at
the start of the step, while ``qpos``/``qvel`` are the integrated state.
"""

from __future__ import annotations

from typing import Any, Literal

import mujoco
import numpy as np
from mujoco import rollout
from pydantic import Field

from fallbench.core.robot import Robot
from fallbench.core.simulator import JointCommand, SimSettings, Simulator, State


def time_constant_used(time_constant_s: float, timestep_s: float) -> float:
    """The solref time constant MuJoCo uses: at least 2 time steps (its "refsafe")."""
    return max(time_constant_s, 2 * timestep_s)


def _engine_warning(text: str) -> None:
    """MuJoCo's warnings (a bad acceleration, a full contact buffer) are read from
    ``data.warning`` and reported in the episode's row; without a handler MuJoCo prints
    each one and appends it to ``MUJOCO_LOG.TXT`` in the working directory."""


mujoco.set_mju_user_warning(_engine_warning)


class MujocoSettings(SimSettings):
    solref_timeconst_s: float = Field(
        0.005, gt=0, description="contact stiffness time constant (MuJoCo solref[0]); >= 2 dt")
    solref_dampratio: float = Field(1.0, gt=0, description="contact damping ratio (solref[1])")

    def timestep_problem(self, timestep_s: float) -> tuple[str, str] | None:
        # MuJoCo clamps a time constant under 2 dt to 2 dt, without a word; a default is
        # clamped too (the joint limits' 0.002 s at a 2 ms step: run.json's *_used).
        for name in ("solref_timeconst_s", "limit_timeconst_s"):
            value = getattr(self, name)
            if name in self.model_fields_set and time_constant_used(value, timestep_s) > value:
                return name, (f"{value:g} s is under 2 x the time step ({timestep_s:g} s), "
                              f"which MuJoCo silently uses instead: give at least "
                              f"{2 * timestep_s:g} s, or a shorter time step")
        return None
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
TOUCH_SITE_RADIUS_M = 10.0  # touch-sensor zone: every contact of the link lies inside
FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS  # time, qpos, qvel, act, ...: what a step changes
CTRL = int(mujoco.mjtState.mjSTATE_CTRL)  # the inputs a held stretch passes to rollout
PUSHED = CTRL | int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)  # ... and while a push is on
MIN_ROLLOUT_STEPS = 8  # shorter stretches are stepped one by one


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
    root = spec.body(robot.urdf.root)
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

    # One touch sensor per link: the sum of the normal forces of the link's contacts
    # (MuJoCo counts a contact if it involves the site's body and lies in the site, here
    # a sphere far larger than any link). Read in bulk from rollouts.
    for link in robot.link_names:
        site = spec.body(link).add_site(name=f"touch_{link}", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                        size=[TOUCH_SITE_RADIUS_M, 0.0, 0.0])
        site.group = 5  # hidden
        spec.add_sensor(name=f"touch_{link}", type=mujoco.mjtSensor.mjSENS_TOUCH,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site.name)
    for joint in spec.joints:
        joint.solref_limit = [s.limit_timeconst_s, 1.0]
    for joint in robot.joint_names:
        act = spec.add_actuator(name=joint, target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    # The actuator forces (after the force range), recorded with the touch sensors.
    for joint in robot.joint_names:
        spec.add_sensor(name=f"torque_{joint}", type=mujoco.mjtSensor.mjSENS_ACTUATORFRC,
                        objtype=mujoco.mjtObj.mjOBJ_ACTUATOR, objname=joint)
    model = spec.compile()
    # Actuator force limits: the URDF effort limits (also imported as joint force limits).
    for i, joint in enumerate(robot.joint_names):
        jid = model.joint(joint).id
        model.actuator_forcerange[i] = model.jnt_actfrcrange[jid]
        model.actuator_forcelimited[i] = model.jnt_actfrclimited[jid]
    return model


def _rotate(quat_wxyz: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` (n, 3) turned by the unit quaternions (n, 4, w first):
    v + 2 w (u x v) + 2 u x (u x v)."""
    q = quat_wxyz / np.linalg.norm(quat_wxyz, axis=1, keepdims=True)
    w, u = q[:, :1], q[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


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
        self._root_id = m.body(robot.urdf.root).id
        # body id -> link index (world/floor -> -1)
        self._link_of_body = np.full(m.nbody, -1)
        self._link_of_body[self._body_ids] = np.arange(len(self.link_names))
        self._link_of_geom = self._link_of_body[m.geom_bodyid]
        jids = [m.joint(j).id for j in self.joint_names]
        self._qadr = np.array([m.jnt_qposadr[j] for j in jids])
        self._vadr = np.array([m.jnt_dofadr[j] for j in jids])
        touch = [m.sensor(f"touch_{link}").id for link in self.link_names]
        self._touch_adr = np.array([m.sensor_adr[i] for i in touch])
        assert np.array_equal(self._touch_adr, np.arange(len(touch))), "touch sensors first"
        self._torque_adr = np.array([m.sensor_adr[m.sensor(f"torque_{j}").id]
                                     for j in self.joint_names])
        self._nstate = mujoco.mj_stateSize(m, FULL)
        self._ninputs = {spec: mujoco.mj_stateSize(m, spec) for spec in (CTRL, PUSHED)}
        self._rollout = rollout.Rollout(nthread=0)  # runs on this thread; built once

    # Lifecycle ---------------------------------------------------------------------
    def reset(self, base_height_m: float) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        posture = self.robot.standing_posture()
        d.qpos[:3] = [0.0, 0.0, base_height_m]
        x, y, z, w = self.robot.base_quat_xyzw
        d.qpos[3:7] = [w, x, y, z]
        d.qpos[self._qadr] = [posture[j] for j in self.joint_names]
        d.xfrc_applied[:] = 0.0
        self._apply(JointCommand(d.qpos[self._qadr].copy(), np.zeros(m.nu), np.zeros(m.nu)))
        mujoco.mj_forward(m, d)
        d.sensordata[:] = 0.0  # no step yet: no contact force of a step

    def _step(self) -> None:
        mujoco.mj_step(self.model, self.data)

    def _record(self, k: int) -> None:  # the engine's state vector and sensors, raw
        mujoco.mj_getState(self.model, self.data, self._raw_state[k], FULL)
        self._raw_f[k] = self.data.sensordata

    def advance(self, n_steps: int) -> None:
        """``n_steps`` steps with the current inputs held, in one ``rollout`` call."""
        k = self._rec_k
        if n_steps < MIN_ROLLOUT_STEPS or (self._rec_n and k + n_steps > self._rec_n):
            return super().advance(n_steps)
        m, d = self.model, self.data
        state0 = np.empty((1, self._nstate))
        mujoco.mj_getState(m, d, state0[0], FULL)
        if self._rec_n:
            out_state = self._raw_state[None, k:k + n_steps]
            out_f = self._raw_f[None, k:k + n_steps]
        else:
            out_state = np.empty((1, n_steps, self._nstate))
            out_f = np.empty((1, n_steps, m.nsensordata))
        # `data` is rollout's scratch and keeps the last step's warm start; the state
        # vector does not hold it, so pass it in, as mj_step would use it. The held
        # inputs go in as the same row for every step: MuJoCo 4.2 runs a rollout given
        # no controls with zero inputs (4.1 kept the ones `data` held). Only what is set:
        # the controls, and the applied forces while a push is on (qfrc_applied is never
        # used), so that the tiled array stays small (26 values a step, not 218).
        spec = PUSHED if d.xfrc_applied.any() else CTRL
        held = np.empty(self._ninputs[spec])
        mujoco.mj_getState(m, d, held, spec)
        inputs = np.ascontiguousarray(np.broadcast_to(held, (1, n_steps, held.size)))
        self._rollout.rollout([m], [d], state0, inputs, control_spec=spec, skip_checks=True,
                              nstep=n_steps, initial_warmstart=d.qacc_warmstart[None].copy(),
                              state=out_state, sensordata=out_f)
        mujoco.mj_setState(m, d, out_state[0, -1], FULL)
        mujoco.mj_setState(m, d, held, spec)  # the inputs stay as they were set
        d.sensordata[:] = out_f[0, -1]
        if self._rec_n:
            self._rec_k = k + n_steps

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    # Inputs ------------------------------------------------------------------------
    def _set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        body = self.model.body(link).id
        self.data.xfrc_applied[body, :3] = 0.0 if force_W is None else force_W
        self.data.xfrc_applied[body, 3:] = 0.0

    def _apply(self, command: JointCommand) -> None:
        m, d = self.model, self.data
        m.actuator_gainprm[:, 0] = command.kp_Nm_per_rad
        m.actuator_biasprm[:, 1] = -np.asarray(command.kp_Nm_per_rad)
        m.actuator_biasprm[:, 2] = -np.asarray(command.kd_Nms_per_rad)
        # The feedforward is the actuator's constant bias term, so the whole law
        # kp (q_des - q) - kd qd + tau_ff is clamped to the effort and recorded by the
        # actuator-force sensors (qfrc_applied would be neither).
        m.actuator_biasprm[:, 0] = 0.0 if command.tau_ff_Nm is None else command.tau_ff_Nm
        d.ctrl[:] = command.q_des_rad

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
        """Normal contact force per link during the last step (its touch sensor).

        On the flat floor the normal is +z, so this is the vertical ground force; it
        equals ``cfrc_ext``'s z component minus the applied push to the last bit.
        """
        return self.data.sensordata[: len(self.link_names)].copy()

    def joint_torques(self) -> np.ndarray:
        """The actuator forces of the last step (after the force range = URDF effort)."""
        return self.data.sensordata[self._torque_adr].copy()

    def com_pos_W(self) -> np.ndarray:
        return self.data.subtree_com[self._root_id].copy()

    def total_mass_kg(self) -> float:
        return float(self.model.body_subtreemass[self._root_id])

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        mujoco.mj_kinematics(self.model, self.data)
        body = self.model.body(link).id
        q = self.data.xquat[body]
        return self.data.xpos[body].copy(), np.r_[q[1:], q[0]]

    def _engine_warning(self) -> str | None:
        if self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            return "MuJoCo reported bad accelerations (mjWARN_BADQACC) and reset the state"
        return None

    def _speeds(self) -> tuple[float, float, float]:
        d = self.data
        return (float(np.abs(d.qvel[:3]).max()), float(np.abs(d.qvel[6:]).max(initial=0.0)),
                float(d.qpos.sum() + d.qvel[3:6].sum()))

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
            # what MuJoCo uses: a time constant under 2 dt is taken as 2 dt
            "solref_used": [time_constant_used(s.solref_timeconst_s, self.timestep_s),
                            s.solref_dampratio],
            "joint_limit_solref_used": [time_constant_used(s.limit_timeconst_s,
                                                           self.timestep_s), 1.0],
            "solimp": list(map(float, self.model.geom_solimp[self._floor])),
            "cone": s.cone,
            "integrator": s.integrator,
            "solver": s.solver,
            "iterations": s.iterations,
            "pd": "MuJoCo affine actuators, forcerange = URDF effort",
        }

    # Recording: raw engine arrays per step, converted once at the end. -------------
    def _allocate(self, n_steps: int) -> None:
        # (only the rows recorded are read: _recorded(n))
        self._raw_state = np.empty((n_steps, self._nstate))
        self._raw_f = np.empty((n_steps, self.model.nsensordata))

    def _recorded(self, n: int) -> dict[str, np.ndarray]:
        m = self.model
        state = self._raw_state[:n]
        qpos, qvel = state[:, 1:1 + m.nq], state[:, 1 + m.nq:1 + m.nq + m.nv]
        quat_wxyz = qpos[:, 3:7]
        return {
            "time_s": state[:, 0].copy(),
            "base_pos_W": qpos[:, :3].copy(),
            "base_quat_xyzw": np.concatenate([quat_wxyz[:, 1:], quat_wxyz[:, :1]], axis=1),
            "base_linvel_W": qvel[:, :3].copy(),  # free joint: world-frame linear velocity
            "base_angvel_W": _rotate(quat_wxyz, qvel[:, 3:6]),  # body-local -> world
            "joint_pos_rad": qpos[:, self._qadr],
            "joint_vel_radps": qvel[:, self._vadr],
            "contact_force_N": self._raw_f[:n, : len(self.link_names)].copy(),
            "joint_torque_Nm": self._raw_f[:n, self._torque_adr],
        }

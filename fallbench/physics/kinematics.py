"""Engine-independent kinematics of a robot with pinocchio.

fallbench computes CoM, energies and link motion from the recorded joint state with
one model, so those numbers mean the same whichever engine produced the motion.
The state convention is the one in :mod:`fallbench.core.recording`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from fallbench.core.recording import frame_indices
from fallbench.core.robot import Robot
from fallbench.physics.batch import quaternions_xyzw

GRAVITY_MPS2 = 9.81  # m/s^2, standard gravity (the default of every engine's settings)
POSE_PERIOD_S = 0.01  # s, link poses are derived at this period (recordings, pictures)


def tilt_deg(R_W_imu: np.ndarray, up_B=(0.0, 0.0, 1.0)) -> np.ndarray | float:
    """Angle (deg) between world z and the IMU's "up" axis ``up_B`` (in the IMU frame;
    :meth:`Kinematics.imu_up_B`), for ``R_W_imu`` 3x3 or (n, 3, 3). An IMU frame mounted
    z up (the default) gives the angle between its z axis and world z."""
    cos = np.clip(np.asarray(R_W_imu)[..., 2, :] @ np.asarray(up_B, dtype=float), -1.0, 1.0)
    return np.degrees(np.arccos(cos))


class Kinematics:
    """A pinocchio model of ``robot`` (free-flyer root) and helpers on it."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        # Map fallbench's joint order onto pinocchio's q / v layout.
        self._q_idx = np.array([self.model.idx_qs[self.model.getJointId(j)]
                                for j in robot.joint_names])
        self._v_idx = np.array([self.model.idx_vs[self.model.getJointId(j)]
                                for j in robot.joint_names])
        self.frame_ids = [int(self.model.getFrameId(link)) for link in robot.link_names]

    @cached_property
    def mass_kg(self) -> float:
        return float(sum(inertia.mass for inertia in self.model.inertias))

    # Conversions -------------------------------------------------------------------
    def q(self, base_pos_W, base_quat_xyzw, joint_pos_rad) -> np.ndarray:
        q = np.zeros(self.model.nq)
        q[:3] = base_pos_W
        q[3:7] = base_quat_xyzw
        q[self._q_idx] = joint_pos_rad
        return q

    def v(self, base_quat_xyzw, base_linvel_W, base_angvel_W, joint_vel_radps) -> np.ndarray:
        """Pinocchio's free-flyer velocity is expressed in the base (local) frame."""
        R_W_base = pin.Quaternion(np.asarray(base_quat_xyzw, float)).toRotationMatrix()
        v = np.zeros(self.model.nv)
        v[:3] = R_W_base.T @ np.asarray(base_linvel_W)
        v[3:6] = R_W_base.T @ np.asarray(base_angvel_W)
        v[self._v_idx] = joint_vel_radps
        return v

    def q_v_of(self, state) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio q and v of a :class:`fallbench.core.simulator.State`."""
        quat = state.base_quat_xyzw / np.linalg.norm(state.base_quat_xyzw)
        return (self.q(state.base_pos_W, quat, state.joint_pos_rad),
                self.v(quat, state.base_linvel_W, state.base_angvel_W, state.joint_vel_radps))

    def kinetic_energy_J(self, state) -> float:
        """The whole body's kinetic energy at a :class:`fallbench.core.simulator.State`."""
        q, v = self.q_v_of(state)
        return float(pin.computeKineticEnergy(self.model, self.data, q, v))

    def neutral_q(self, posture: dict[str, float], base_pos_W=(0.0, 0.0, 0.0)) -> np.ndarray:
        joints = [posture.get(j, 0.0) for j in self.robot.joint_names]
        return self.q(base_pos_W, (0.0, 0.0, 0.0, 1.0), joints)

    # Queries -----------------------------------------------------------------------
    def com(self, q: np.ndarray) -> np.ndarray:
        return pin.centerOfMass(self.model, self.data, q).copy()

    def link_poses(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions (n, 3) and quaternions xyzw (n, 4) of every URDF link."""
        pin.framesForwardKinematics(self.model, self.data, q)
        pos = np.empty((len(self.frame_ids), 3))
        quat = np.empty((len(self.frame_ids), 4))
        for i, fid in enumerate(self.frame_ids):
            placement = self.data.oMf[fid]
            pos[i] = placement.translation
            quat[i] = pin.Quaternion(placement.rotation).coeffs()
        return pos, quat

    def lowest_collision_z(self, q: np.ndarray) -> float:
        """Height of the lowest point of any collision shape (boxes, cylinders, spheres)."""
        from fallbench.physics.geometry import lowest_point_z

        return lowest_point_z(self, q)

    def standing_base_height(self) -> float:
        """Base height that puts the lowest collision point of the standing robot at z = 0."""
        q = self.neutral_q(self.robot.standing_posture())
        return -self.lowest_collision_z(q)

    def leg_length_m(self) -> float:
        """The leg's length: the hip pitch axis's height above the sole's lowest point with
        every joint at 0 (the legs straight), the mean of both sides."""
        from fallbench.physics.geometry import link_lowest_point

        q = self.neutral_q({})
        pin.framesForwardKinematics(self.model, self.data, q)
        lengths = []
        for side in ("left", "right"):
            hip = self.robot.joint(f"{side}_leg", "hip_pitch")
            if hip is None:
                continue
            hip_z = self.data.oMi[self.model.getJointId(hip)].translation[2]
            sole_z = min(link_lowest_point(self, self.robot.link_names.index(link))[2]
                         for link in self.robot.role_links(f"{side}_foot"))
            lengths.append(hip_z - sole_z)
        if not lengths:
            raise ValueError(f"robot {self.robot.name}: no hip_pitch joint in robot.yaml joints")
        return float(np.mean(lengths))

    def standing_q(self) -> np.ndarray:
        """The standing robot: its posture, the lowest collision point at z = 0, the root
        turned by the robot's ``base_yaw_deg`` (it faces world +x)."""
        q = self.neutral_q(self.robot.standing_posture())
        q[2] = self.standing_base_height()
        q[3:7] = self.robot.base_quat_xyzw
        return q

    @cached_property
    def imu_up_B(self) -> np.ndarray:
        """World up, in the IMU link's frame, for the robot standing: the axis whose tilt
        from vertical is the trunk's lean. An IMU frame is not always mounted z up (the
        Talos's is upside down), so the lean is measured from the standing pose."""
        pin.framesForwardKinematics(self.model, self.data, self.standing_q())
        R = self.data.oMf[self.frame_ids[self.robot.link_names.index(
            self.robot.link("imu"))]].rotation
        return R[2, :].copy()  # R^T e_z

    def derive(self, rec, pose_period_s: float = POSE_PERIOD_S, *,
               link_poses: bool = True, gravity_mps2: float = GRAVITY_MPS2) -> np.ndarray:
        """Fill the derived arrays of an :class:`~fallbench.core.recording.EpisodeRecord`.

        CoM, energies and the IMU link's velocity and orientation are computed at every
        step; link poses (for recordings and pictures) at the rows
        ``frame_indices(time_s, pose_period_s)`` only, NaN elsewhere, and nowhere with
        ``link_poses=False``. No metric reads the link poses: they are built when first
        read (``EpisodeRecord.lazy``). The potential
        energy is ``m g z_CoM`` with the engine's own ``gravity_mps2``. Returns the IMU
        link's orientation (n, 3, 3), for :func:`~fallbench.metrics.imu.derive_imu`.
        """
        n, nl = rec.n, len(rec.link_names)
        imu = rec.link_index(self.robot.link("imu"))
        com, com_vel, ke_full, imu_rot, imu_vel = self.series(rec, self.frame_ids[imu])
        rows = frame_indices(rec.time_s, pose_period_s) if link_poses else np.zeros(0, int)
        mass = self.mass_kg
        rec.arrays.update(
            com_pos_W=com,
            com_vel_W=com_vel,
            ke_com_J=0.5 * mass * np.sum(com_vel**2, axis=1),
            ke_full_J=ke_full,
            pe_J=mass * gravity_mps2 * com[:, 2],
            imu_vel_W=imu_vel,
        )
        # Every link's pose and velocity, one row per step: no metric reads them, so they
        # are built when a recording or a picture first asks (EpisodeRecord.lazy).
        poses: dict = {}

        def at_rows(key: str, width: int) -> np.ndarray:
            if not poses:
                pos, rot = self.frame_poses(rec, rows)  # (rows, nl, 3), (rows, nl, 3, 3)
                poses.update(pos=pos, quat=quaternions_xyzw(rot))
            out = np.full((n, nl, width), np.nan)  # NaN off the pose rows
            out[rows] = poses[key]
            return out

        def link_quat() -> np.ndarray:
            out = at_rows("quat", 4)
            if n:  # the IMU link's orientation at every step (the lean, the IMU frame)
                out[:, imu] = quaternions_xyzw(imu_rot)
            return out

        def link_vel() -> np.ndarray:
            out = np.full((n, nl, 3), np.nan)  # NaN off the pose rows, as the poses
            out[rows] = self.frame_velocities(rec, rows)
            out[:, imu] = imu_vel  # the IMU link's at every step
            return out

        rec.set_lazy("link_pos_W", lambda: at_rows("pos", 3))
        rec.set_lazy("link_quat_xyzw", link_quat)
        rec.set_lazy("link_vel_W", link_vel)
        return imu_rot

    def series(self, rec, frame_id: int, *, batched: bool = True):
        """Per row of a recording: the CoM (n, 3), its velocity, the full kinetic energy
        (n,), and frame ``frame_id``'s orientation (n, 3, 3) and origin velocity (n, 3),
        world frame. Batched over the rows (:mod:`fallbench.physics.batch`) when the
        model allows it, else with pinocchio step by step (``batched=False``: always;
        the reference the batch is tested against)."""
        from fallbench.physics import batch

        bm = self._batch if batched else None
        if bm is not None and rec.n:
            frame = self.model.frames[frame_id]
            return batch.series(bm, rec, self._batch_columns, int(frame.parentJoint) - 1,
                                frame.placement.rotation, frame.placement.translation)
        Q, V = self.q_v_rows(rec)
        model, data, n = self.model, self.data, len(Q)
        com, com_vel, vel = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
        ke_full, rot = np.empty(n), np.empty((n, 3, 3))
        world_aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        center_of_mass, kinetic_energy = pin.centerOfMass, pin.computeKineticEnergy
        frame_placement, frame_velocity = pin.updateFramePlacement, pin.getFrameVelocity
        for k in range(n):  # centerOfMass(q, v) runs the forward kinematics the rest reads
            com[k] = center_of_mass(model, data, Q[k], V[k], False)
            com_vel[k] = data.vcom[0]
            ke_full[k] = kinetic_energy(model, data)
            rot[k] = frame_placement(model, data, frame_id).rotation
            vel[k] = frame_velocity(model, data, frame_id, world_aligned).linear
        return com, com_vel, ke_full, rot, vel

    def frame_poses(self, rec, rows: np.ndarray, *, batched: bool = True
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Every URDF link's world position (n, nl, 3) and orientation (n, nl, 3, 3) at
        the recording's ``rows``."""
        from fallbench.physics import batch

        n, nl = len(rows), len(self.frame_ids)
        bm = self._batch if batched else None
        if bm is not None and n:
            return batch.poses(bm, rec, rows, self._batch_columns, *self._link_frames)
        Q = self.q_v_rows(rec)[0][rows] if n else np.zeros((0, self.model.nq))
        pos, rot = np.empty((n, nl, 3)), np.empty((n, nl, 3, 3))
        oMf = self.data.oMf
        for k in range(n):
            pin.framesForwardKinematics(self.model, self.data, Q[k])
            for i, fid in enumerate(self.frame_ids):
                pos[k, i], rot[k, i] = oMf[fid].translation, oMf[fid].rotation
        return pos, rot

    def frame_velocities(self, rec, rows: np.ndarray) -> np.ndarray:
        """Every URDF link frame origin's world velocity (n, nl, 3) at ``rows``."""
        n, nl = len(rows), len(self.frame_ids)
        out = np.empty((n, nl, 3))
        if not n:
            return out
        Q, V = (x[rows] for x in self.q_v_rows(rec))
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for k in range(n):
            pin.forwardKinematics(self.model, self.data, Q[k], V[k])
            pin.updateFramePlacements(self.model, self.data)
            for i, fid in enumerate(self.frame_ids):
                out[k, i] = pin.getFrameVelocity(self.model, self.data, fid, frame).linear
        return out

    @cached_property
    def _link_frames(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every link frame's parent joint (batch numbering), rotation and translation."""
        frames = [self.model.frames[fid] for fid in self.frame_ids]
        return (np.array([int(f.parentJoint) - 1 for f in frames]),
                np.array([f.placement.rotation for f in frames]),
                np.array([f.placement.translation for f in frames]))

    @cached_property
    def _batch(self):
        from fallbench.physics.batch import batch_model

        bm = batch_model(self.model)
        if bm is None or not set(bm.iq[1:]) <= set(self._q_idx.tolist()):
            return None  # a joint the batch does not handle, or one fallbench does not record
        return bm

    @cached_property
    def _batch_columns(self) -> np.ndarray:
        """The recording's joint column of each batch joint (0 for the root)."""
        column = {int(iq): c for c, iq in enumerate(self._q_idx)}
        return np.array([0] + [column[int(iq)] for iq in self._batch.iq[1:]])

    def q_v_rows(self, rec) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio q (n, nq) and v (n, nv) for every row of a recording, vectorised."""
        n = rec.n
        quat = rec["base_quat_xyzw"] / np.linalg.norm(rec["base_quat_xyzw"], axis=1)[:, None]
        R_W_base = Rotation.from_quat(quat).as_matrix()  # (n, 3, 3)
        Q = np.zeros((n, self.model.nq))
        Q[:, :3] = rec["base_pos_W"]
        Q[:, 3:7] = quat
        Q[:, self._q_idx] = rec["joint_pos_rad"]
        V = np.zeros((n, self.model.nv))
        V[:, :3] = np.einsum("kji,kj->ki", R_W_base, rec["base_linvel_W"])
        V[:, 3:6] = np.einsum("kji,kj->ki", R_W_base, rec["base_angvel_W"])
        V[:, self._v_idx] = rec["joint_vel_radps"]
        return Q, V

    def lowest_point_velocity_W(self, q: np.ndarray, v: np.ndarray, link: str) -> np.ndarray:
        """World velocity of the lowest collision point of ``link`` (rigidly attached)."""
        from fallbench.physics.geometry import link_lowest_point

        i = self.robot.link_names.index(link)
        pin.forwardKinematics(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)
        fid = self.frame_ids[i]
        point_W = link_lowest_point(self, i)
        twist = pin.getFrameVelocity(self.model, self.data, fid,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        w, r = twist.angular, point_W - self.data.oMf[fid].translation
        return twist.linear + np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                                        w[0] * r[1] - w[1] * r[0]])

    def record_q_v(self, rec, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio q and v of row ``k`` of a recording."""
        quat = rec["base_quat_xyzw"][k] / np.linalg.norm(rec["base_quat_xyzw"][k])
        q = self.q(rec["base_pos_W"][k], quat, rec["joint_pos_rad"][k])
        v = self.v(quat, rec["base_linvel_W"][k], rec["base_angvel_W"][k],
                   rec["joint_vel_radps"][k])
        return q, v


_CACHE: dict = {}


def kinematics_for(robot: Robot) -> Kinematics:
    """A shared :class:`Kinematics` per robot URDF (building one takes a few ms)."""
    key = str(robot.urdf_path)
    if key not in _CACHE:
        _CACHE[key] = Kinematics(robot)
    return _CACHE[key]

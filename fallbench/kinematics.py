"""Engine-independent kinematics of a robot with pinocchio.

fallbench computes CoM, energies and link motion from the recorded joint state with
one model, so those numbers mean the same whichever engine produced the motion.
The state convention is the one in :mod:`fallbench.recording`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
import pinocchio as pin

from fallbench.robot import Robot

GRAVITY_MPS2 = 9.81  # m/s^2, standard gravity used by every backend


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
        from fallbench.geometry import lowest_point_z

        return lowest_point_z(self, q)

    def standing_base_height(self) -> float:
        """Base height that puts the lowest collision point of the standing robot at z = 0."""
        q = self.neutral_q(self.robot.standing_posture())
        return -self.lowest_collision_z(q)

    def standing_q(self) -> np.ndarray:
        q = self.neutral_q(self.robot.standing_posture())
        q[2] = self.standing_base_height()
        return q

    def derive(self, rec) -> None:
        """Fill the derived arrays of an :class:`~fallbench.recording.EpisodeRecord`."""
        n, nl = rec.n, len(rec.link_names)
        model, data = self.model, self.data
        com = np.empty((n, 3))
        com_vel = np.empty((n, 3))
        ke_full = np.empty(n)
        link_pos = np.empty((n, nl, 3))
        link_quat = np.empty((n, nl, 4))
        link_vel = np.empty((n, nl, 3))
        bp, bq = rec["base_pos_W"], rec["base_quat_xyzw"]
        bl, ba = rec["base_linvel_W"], rec["base_angvel_W"]
        jp, jv = rec["joint_pos_rad"], rec["joint_vel_radps"]
        world_aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for k in range(n):
            q = self.q(bp[k], bq[k] / np.linalg.norm(bq[k]), jp[k])
            v = self.v(bq[k] / np.linalg.norm(bq[k]), bl[k], ba[k], jv[k])
            pin.forwardKinematics(model, data, q, v)
            pin.updateFramePlacements(model, data)
            com[k] = pin.centerOfMass(model, data, q, v)
            com_vel[k] = data.vcom[0]
            ke_full[k] = pin.computeKineticEnergy(model, data, q, v)
            for i, fid in enumerate(self.frame_ids):
                placement = data.oMf[fid]
                link_pos[k, i] = placement.translation
                link_quat[k, i] = pin.Quaternion(placement.rotation).coeffs()
                link_vel[k, i] = pin.getFrameVelocity(model, data, fid, world_aligned).linear
        mass = self.mass_kg
        rec.arrays.update(
            com_pos_W=com,
            com_vel_W=com_vel,
            ke_com_J=0.5 * mass * np.sum(com_vel**2, axis=1),
            ke_full_J=ke_full,
            pe_J=mass * GRAVITY_MPS2 * com[:, 2],
            link_pos_W=link_pos,
            link_quat_xyzw=link_quat,
            link_vel_W=link_vel,
        )

    def lowest_point_velocity_W(self, q: np.ndarray, v: np.ndarray, link: str) -> np.ndarray:
        """World velocity of the lowest collision point of ``link`` (rigidly attached)."""
        from fallbench.geometry import link_lowest_point

        i = self.robot.link_names.index(link)
        pin.forwardKinematics(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)
        fid = self.frame_ids[i]
        point_W = link_lowest_point(self, i)
        twist = pin.getFrameVelocity(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return twist.linear + np.cross(twist.angular, point_W - self.data.oMf[fid].translation)

    def record_q_v(self, rec, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio q and v of row ``k`` of a recording."""
        quat = rec["base_quat_xyzw"][k] / np.linalg.norm(rec["base_quat_xyzw"][k])
        q = self.q(rec["base_pos_W"][k], quat, rec["joint_pos_rad"][k])
        v = self.v(quat, rec["base_linvel_W"][k], rec["base_angvel_W"][k],
                   rec["joint_vel_radps"][k])
        return q, v

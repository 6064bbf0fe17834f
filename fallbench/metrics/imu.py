"""The trunk IMU's series, derived from the recorded joint state (every engine alike).

- trunk (IMU) acceleration: the finite-difference acceleration of the IMU link origin,
  averaged over ``WINDOW_S`` (coordinate acceleration, gravity not included):
  ``peak_trunk_accel_mps2`` is the peak of its norm;
- the IMU's accelerometer (:func:`derive_imu`): the specific force at the IMU link
  origin in the IMU frame, ``f_B = R_W_imu^T (a_W - g_W)`` with ``g_W = (0, 0, -g)``
  and ``g`` the engine's own gravity: what NAO's accelerometer measures (+g along the
  IMU's z axis at rest, 0 in free fall). ``peak_imu_accel_mps2`` is the peak of its norm,
  ``|a_W - g_W|``, which does not depend on the IMU's orientation.

Both come from the IMU link velocity that
:meth:`fallbench.physics.kinematics.Kinematics.derive` computes from the recorded joint
state with one pinocchio model, so no engine's own accelerations or sensor models
enter; the ``WINDOW_S`` average (10 ms, NAO's IMU update period) keeps a rigid engine's
one-step velocity jumps from counting as impulsive accelerations.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from fallbench.core.recording import EpisodeRecord
from fallbench.metrics.impacts import WINDOW_S, moving_average
from fallbench.physics.kinematics import tilt_deg


def derive_imu(rec: EpisodeRecord, robot, gravity_mps2: float, up_B=(0.0, 0.0, 1.0),
               R_W_imu: np.ndarray | None = None) -> None:
    """Fill the IMU series of a derived record (one row per step, every engine alike).

    - ``imu_acc_W`` (m/s^2): the IMU link origin's acceleration in W, gravity excluded;
    - ``imu_specific_force_B`` (m/s^2): the accelerometer reading in the IMU frame,
      ``R_W_imu^T (a_W - g_W)``; ``(0, 0, +g)`` for an upright robot at rest;
    - ``imu_tilt_deg``: the lean: the angle between world z and the IMU axis that points
      up when the robot stands (:meth:`~fallbench.physics.kinematics.Kinematics.imu_up_B`).

    Accelerations are central finite differences of the IMU velocity, averaged over the
    trailing ``WINDOW_S``.
    """
    dt = rec.timestep_s
    imu = rec.link_index(robot.link("imu"))
    vel = rec["imu_vel_W"]
    n = len(vel)
    acc = np.gradient(vel, dt, axis=0) if n > 1 else np.zeros_like(vel)
    acc = moving_average(acc, int(round(WINDOW_S / dt))) if n else acc
    if R_W_imu is None:  # (Kinematics.derive gives them; else from the recorded quaternions)
        R_W_imu = Rotation.from_quat(rec["link_quat_xyzw"][:, imu]).as_matrix() if n else (
            np.zeros((0, 3, 3)))
    R = R_W_imu
    g_W = np.array([0.0, 0.0, -gravity_mps2])
    rec.arrays["imu_acc_W"] = acc
    rec.arrays["imu_specific_force_B"] = np.einsum("kji,kj->ki", R, acc - g_W)
    rec.arrays["imu_tilt_deg"] = tilt_deg(R, up_B) if n else np.zeros(0)

"""Engine-agnostic impact and energy metrics from a recorded episode.

Impact links (which ground contacts count as impacts):

- the stance feet's continuous support, from the push on, is *not* an impact;
- a foot that leaves the ground (no force for ``LIFTOFF_S``) and lands again *is*,
  from its landing on;
- every other link's contact is.

Definitions (``dt`` = the recording's time step):

- raw peak: the largest per-step normal force;
- windowed peak: the largest ``WINDOW_S`` (10 ms) trailing moving average of the force;
- impulse: the sum of force x dt over the ``IMPULSE_WINDOW_S`` (50 ms) after the link's
  first impact contact, so that lying on the floor afterwards does not count; the
  episode-long sum is kept as ``total_impulse_Ns`` per link;
- impact velocity: the downward speed of the link's lowest collision point one step
  before its first impact contact;
- kinetic energy: 0.5 m |v_CoM|^2 (as the paper plots it) and the full-body value;
- trunk (IMU) acceleration: the finite-difference acceleration of the IMU link origin,
  averaged over ``WINDOW_S`` (coordinate acceleration, gravity not included):
  ``peak_trunk_accel_mps2`` is the peak of its norm;
- the IMU's accelerometer (:func:`derive_imu`): the specific force at the IMU link
  origin in the IMU frame, ``f_B = R_W_imu^T (a_W - g_W)`` with ``g_W = (0, 0, -g)``:
  what NAO's accelerometer measures (+g along the IMU's z axis at rest, 0 in free fall).
  ``peak_imu_accel_mps2`` is the peak of its norm, ``|a_W - g_W|``, which does not depend
  on the IMU's orientation. Both come from the IMU link velocity that
  :meth:`fallbench.physics.kinematics.Kinematics.derive` computes from the recorded joint state
  with one pinocchio model, so no engine's own accelerations or sensor models enter;
  the ``WINDOW_S`` average (10 ms, NAO's IMU update period) keeps a rigid engine's
  one-step velocity jumps from counting as impulsive accelerations.
Only samples from the push start on are considered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fallbench.physics.kinematics import GRAVITY_MPS2
from fallbench.run.recording import EpisodeRecord
from fallbench.run.triggers import tilt_deg

WINDOW_S = 0.010  # s, windowed-peak averaging window
LIFTOFF_S = 0.005  # s, a foot without force this long has left the ground
CONTACT_THRESHOLD_N = 1.0  # N, a force above this is a contact
IMPULSE_WINDOW_S = 0.050  # s, impact impulse window after a link's first contact


def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along axis 0 (the first ``window - 1`` rows use what exists)."""
    window = max(1, int(window))
    c = np.cumsum(np.concatenate([np.zeros((1,) + x.shape[1:]), x], axis=0), axis=0)
    out = np.empty_like(x, dtype=float)
    n = len(x)
    idx = np.arange(1, n + 1)
    lo = np.maximum(idx - window, 0)
    counts = np.minimum(idx, window).reshape((-1,) + (1,) * (x.ndim - 1))
    out[:] = (c[idx] - c[lo]) / counts
    return out


def impact_forces(forces_N: np.ndarray, support: list[int], dt: float) -> np.ndarray:
    """Forces that count as impacts: support links are zeroed until their first lift-off."""
    out = forces_N.copy()
    liftoff_steps = max(1, int(round(LIFTOFF_S / dt)))
    for i in support:
        off = forces_N[:, i] <= CONTACT_THRESHOLD_N
        # first index where `off` has held for liftoff_steps consecutive samples
        run = moving_average(off.astype(float), liftoff_steps) >= 1.0 - 1e-12
        ended = np.flatnonzero(run)
        end = ended[0] if len(ended) else len(out)
        out[:end, i] = 0.0
    return out


@dataclass
class LinkImpact:
    link: str
    peak_N: float
    peak_10ms_N: float
    impulse_Ns: float
    total_impulse_Ns: float
    first_contact_s: float
    impact_velocity_mps: float


def link_impacts(rec: EpisodeRecord, start: int, support: list[int], kin=None
                 ) -> list[LinkImpact]:
    """Impact metrics of every link that hit the ground after sample ``start``."""
    dt = rec.timestep_s
    forces = impact_forces(rec["contact_force_N"][start:], support, dt)
    windowed = moving_average(forces, int(round(WINDOW_S / dt)))
    t = rec.time_s[start:]
    impulse_steps = int(round(IMPULSE_WINDOW_S / dt))
    out = []
    for i, link in enumerate(rec.link_names):
        hit = np.flatnonzero(forces[:, i] > CONTACT_THRESHOLD_N)
        if not len(hit):
            continue
        k0 = hit[0]
        velocity = float("nan")
        if kin is not None:
            q, v = kin.record_q_v(rec, max(start + k0 - 1, 0))
            velocity = float(-kin.lowest_point_velocity_W(q, v, link)[2])
        impulse_Ns = forces[k0:k0 + impulse_steps, i].sum() * dt
        out.append(LinkImpact(link, float(forces[:, i].max()), float(windowed[:, i].max()),
                              float(impulse_Ns), float(forces[:, i].sum() * dt), float(t[k0]),
                              velocity))
    return out


def derive_imu(rec: EpisodeRecord, robot) -> None:
    """Fill the IMU series of a derived record (one row per step, every engine alike).

    - ``imu_acc_W`` (m/s^2): the IMU link origin's acceleration in W, gravity excluded;
    - ``imu_specific_force_B`` (m/s^2): the accelerometer reading in the IMU frame,
      ``R_W_imu^T (a_W - g_W)``; ``(0, 0, +g)`` for an upright robot at rest;
    - ``imu_tilt_deg``: the angle between the IMU's z axis and world z (the lean).

    Accelerations are central finite differences of the IMU velocity, averaged over the
    trailing ``WINDOW_S``.
    """
    from scipy.spatial.transform import Rotation

    dt = rec.timestep_s
    imu = rec.link_index(robot.link("imu"))
    vel = rec["link_vel_W"][:, imu]
    n = len(vel)
    acc = np.gradient(vel, dt, axis=0) if n > 1 else np.zeros_like(vel)
    acc = moving_average(acc, int(round(WINDOW_S / dt))) if n else acc
    R = Rotation.from_quat(rec["link_quat_xyzw"][:, imu]).as_matrix() if n else np.zeros(
        (0, 3, 3))
    g_W = np.array([0.0, 0.0, -GRAVITY_MPS2])
    rec.arrays["imu_acc_W"] = acc
    rec.arrays["imu_specific_force_B"] = np.einsum("kji,kj->ki", R, acc - g_W)
    rec.arrays["imu_tilt_deg"] = tilt_deg(R) if n else np.zeros(0)


def episode_metrics(rec: EpisodeRecord, robot, kin=None) -> dict:
    """The summary metrics of one episode (see the module docstring)."""
    dt = rec.timestep_s
    start = int(np.searchsorted(rec.time_s, rec.meta["push_start_s"] - 0.5 * dt))
    feet = [robot.link("left_foot"), robot.link("right_foot")]
    foot_idx = [rec.link_index(f) for f in feet]
    impacts = link_impacts(rec, start, foot_idx, kin)
    by_link = {imp.link: imp for imp in impacts}
    order = sorted(impacts, key=lambda imp: (imp.first_contact_s, rec.link_index(imp.link)))
    non_foot = [imp for imp in order if imp.link not in feet]
    peak = max(impacts, key=lambda imp: imp.peak_N, default=None)

    def peak_of(links, attr="peak_N"):
        values = [getattr(by_link[x], attr) for x in links if x in by_link]
        return max(values, default=0.0)

    hands = [robot.link("left_hand"), robot.link("right_hand")]
    swing = robot.link("right_foot")  # the paper steps with the right foot
    com = rec["com_pos_W"][start:]
    ke = rec["ke_com_J"][start:]
    imu = rec.link_index(robot.link("imu"))
    imu_vel = rec["link_vel_W"][start:, imu]
    acc = np.gradient(imu_vel, dt, axis=0) if len(imu_vel) > 1 else np.zeros_like(imu_vel)
    acc = moving_average(acc, int(round(WINDOW_S / dt)))
    return {
        "peak_force_N": peak.peak_N if peak else 0.0,
        "peak_force_body": peak.link if peak else "",
        "peak_force_10ms_N": max((imp.peak_10ms_N for imp in impacts), default=0.0),
        "impulse_Ns": sum(imp.impulse_Ns for imp in impacts),
        "impulse_non_foot_Ns": sum(imp.impulse_Ns for imp in non_foot),
        "max_impact_velocity_mps": max((imp.impact_velocity_mps for imp in impacts),
                                       default=0.0),
        "first_contact_body": non_foot[0].link if non_foot else "",
        "first_contact_time_s": (non_foot[0].first_contact_s - rec.meta["push_start_s"]
                                 if non_foot else float("nan")),
        "contact_order": ";".join(imp.link for imp in order),
        "peak_hand_force_N": peak_of(hands),
        "peak_hand_force_10ms_N": peak_of(hands, "peak_10ms_N"),
        "peak_swing_foot_force_N": peak_of([swing]),
        "peak_swing_foot_force_10ms_N": peak_of([swing], "peak_10ms_N"),
        "max_kinetic_energy_J": float(ke.max()) if len(ke) else 0.0,
        "max_kinetic_energy_full_J": float(rec["ke_full_J"][start:].max()) if len(ke) else 0.0,
        "initial_com_height_m": float(rec["com_pos_W"][start, 2]),
        "min_com_height_m": float(com[:, 2].min()),
        "final_com_height_m": float(com[-1, 2]),
        "min_potential_energy_J": float(rec["pe_J"][start:].min()),
        "peak_trunk_accel_mps2": float(np.linalg.norm(acc, axis=1).max()) if len(acc) else 0.0,
        **imu_metrics(rec, start),
        **trigger_metrics(rec),
        "per_link": impacts,
    }


def imu_metrics(rec: EpisodeRecord, start: int) -> dict:
    """Peak accelerometer norm from the push start on (needs :func:`derive_imu`)."""
    if "imu_specific_force_B" not in rec:
        return {}
    f = rec["imu_specific_force_B"][start:]
    if not len(f):
        return {"peak_imu_accel_mps2": 0.0, "peak_imu_accel_time_s": float("nan")}
    norm = np.linalg.norm(f, axis=1)
    k = int(np.argmax(norm))
    return {"peak_imu_accel_mps2": float(norm[k]),
            "peak_imu_accel_time_s": float(rec.time_s[start + k] - rec.meta["push_start_s"])}


def trigger_metrics(rec: EpisodeRecord) -> dict:
    """When the push ended and the trigger fired (s from the push start), the push's
    impulse and its largest force."""
    meta = rec.meta
    t0 = meta["push_start_s"]
    trigger = meta.get("trigger_s")
    push = np.linalg.norm(rec["push_force_W"], axis=1)
    return {
        "trigger_s": float(trigger - t0) if trigger is not None else float("nan"),
        "trigger_lean_deg": float(meta.get("trigger_lean_deg", float("nan"))),
        "push_duration_s": float(meta.get("push_end_s", t0) - t0),
        "push_impulse_Ns": float(push.sum() * rec.timestep_s),
        "push_peak_N": float(push.max()) if len(push) else 0.0,
    }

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
  averaged over ``WINDOW_S`` (coordinate acceleration, gravity not included).
Only samples from the push start on are considered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fallbench.recording import EpisodeRecord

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
        "per_link": impacts,
    }

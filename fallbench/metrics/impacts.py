"""Engine-agnostic impacts from a recorded episode: which ground contacts are impacts,
and each link's peak force, impulse and impact velocity.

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

Only samples from the push start on are considered. The energy, CoM and IMU metrics
are in :mod:`fallbench.metrics.builtin` and :mod:`fallbench.metrics.imu`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fallbench.core.recording import EpisodeRecord

WINDOW_S = 0.010  # s, windowed-peak averaging window
LIFTOFF_S = 0.005  # s, a foot without force this long has left the ground
CONTACT_THRESHOLD_N = 1.0  # N, a force above this is a contact
IMPULSE_WINDOW_S = 0.050  # s, impact impulse window after a link's first contact


def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along axis 0 (the first ``window - 1`` rows use what exists)."""
    window = max(1, int(window))
    out = np.cumsum(x, axis=0, dtype=float)
    if len(x) > window:
        out[window:] -= out[:-window].copy()
    head = min(window, len(x))
    out[:head] /= np.arange(1, head + 1, dtype=float).reshape((-1,) + (1,) * (x.ndim - 1))
    out[head:] /= window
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
    touched = forces > CONTACT_THRESHOLD_N
    hit_links = np.flatnonzero(touched.any(axis=0))  # the links that ever touched
    first = touched.argmax(axis=0)  # their first contact sample
    windowed = moving_average(forces[:, hit_links], int(round(WINDOW_S / dt)))
    t = rec.time_s[start:]
    impulse_steps = int(round(IMPULSE_WINDOW_S / dt))
    out = []
    for col, i in enumerate(hit_links):
        link = rec.link_names[i]
        k0 = first[i]
        velocity = float("nan")
        if kin is not None:
            q, v = kin.record_q_v(rec, max(start + k0 - 1, 0))
            velocity = float(-kin.lowest_point_velocity_W(q, v, link)[2])
        impulse_Ns = forces[k0:k0 + impulse_steps, i].sum() * dt
        out.append(LinkImpact(link, float(forces[:, i].max()), float(windowed[:, col].max()),
                              float(impulse_Ns), float(forces[:, i].sum() * dt), float(t[k0]),
                              velocity))
    return out

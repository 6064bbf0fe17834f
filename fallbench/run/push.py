"""Pushes: horizontal forces at a link's centre of mass, as impulses or steady ramps."""

from __future__ import annotations

import math

import numpy as np


def push_force_W(magnitude_N: float, angle_deg: float) -> np.ndarray:
    """World-frame push force.

    ``angle_deg`` is measured from the forward (+x) direction, clockwise seen from the
    top (the paper's convention), so a positive angle pushes toward the robot's right
    (-y). The push comes from behind: 0 deg pushes the robot straight forward.
    """
    a = math.radians(angle_deg)
    return np.array([magnitude_N * math.cos(a), -magnitude_N * math.sin(a), 0.0])


class PushProfile:
    """The push force during each step after the push starts.

    - ``impulse``: ``magnitude_N`` during the first ``round(duration_s / dt)`` steps (at
      least one);
    - ``steady``: ``min(magnitude_N, rate_Nps * t)`` with ``t`` the middle of the step
      since the push start (so the applied impulse of a ramp is exactly ``rate t^2 / 2``),
      or ``magnitude_N`` throughout without a rate; it lasts ``round(duration_s / dt)``
      steps if a duration is given, else until the runner stops it (at the trigger).
    """

    def __init__(self, kind: str, magnitude_N: float, angle_deg: float, timestep_s: float,
                 duration_s: float | None = None, rate_Nps: float | None = None):
        self.kind = kind
        self.magnitude_N = float(magnitude_N)
        self.direction_W = push_force_W(1.0, angle_deg)
        self.dt = float(timestep_s)
        self.rate_Nps = rate_Nps
        if duration_s is None:
            self.n_steps: int | None = None
        else:
            self.n_steps = max(1, int(round(duration_s / self.dt)))
        self.stops_at_trigger = kind == "steady"

    @classmethod
    def of(cls, push, magnitude_N: float, angle_deg: float, timestep_s: float) -> PushProfile:
        """The profile of a scenario's :class:`~fallbench.config.scenario.PushSpec`."""
        return cls(push.kind, magnitude_N, angle_deg, timestep_s, push.duration_s,
                   push.rate_Nps)

    def magnitude_at(self, j: int) -> float:
        """The force (N) during step ``j`` counted from the push start (0 before it or
        after the push's own end)."""
        if j < 0 or (self.n_steps is not None and j >= self.n_steps):
            return 0.0
        if self.rate_Nps is None:
            return self.magnitude_N
        return min(self.magnitude_N, self.rate_Nps * (j + 0.5) * self.dt)

    def constant_until(self, j: int) -> int:
        """The first step after ``j`` whose force may differ from step ``j``'s."""
        if j < 0:
            return 0
        if self.n_steps is not None and j >= self.n_steps:
            return 2**62
        if self.rate_Nps is None or self.rate_Nps * (j + 0.5) * self.dt >= self.magnitude_N:
            return self.n_steps if self.n_steps is not None else 2**62
        return j + 1

    def force_W(self, j: int) -> np.ndarray:
        return self.magnitude_at(j) * self.direction_W

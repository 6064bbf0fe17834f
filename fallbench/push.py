"""Pushes: horizontal forces at a link's centre of mass."""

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

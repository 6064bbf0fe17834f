"""The foot placement estimator (FPE) and the generalized FPE (GFPE) of a robot state.

Planar FPE (Wight, Kubica & Wang 2008; the reference rows are in
``tests/data/fpe_cases.csv``): a rigid body of mass m and inertia J about its CoM,
CoM at height h, moving with horizontal speed v_u, vertical speed v_k and pitch rate w,
steps onto a massless leg. The impact is plastic and conserves the angular momentum
about the new contact; the step point is the one after which the body just comes to
rest above it. With phi the leg angle from vertical, it solves

    [cos^2(phi) J w + cos(phi) h m (v_u cos(phi) + v_k sin(phi))]^2 / (J cos^2(phi) + m h^2)
        - 2 m g h cos(phi) (1 - cos(phi)) = 0,      phi in (0, pi/2),

and the step lies d = h tan(phi) ahead of the CoM ground projection. ``v_k > 0`` and
``w > 0`` both add to the forward fall (a falling CoM, a forward pitch rate).

The 3D GFPE applies it in the fall plane of a robot state (see :func:`gfpe`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

GRAVITY_MPS2 = 9.81  # m/s^2, standard gravity (the default of every engine's settings)


def _residual(phi: float, m: float, h: float, J: float, vu: float, vk: float, w: float,
              g: float) -> float:
    c, s = math.cos(phi), math.sin(phi)
    momentum = c * c * J * w + c * h * m * (vu * c + vk * s)
    return momentum * momentum / (J * c * c + m * h * h) - 2 * m * g * h * c * (1 - c)


def fpe_angle_rad(mass_kg: float, com_height_m: float, inertia_kgm2: float,
                  v_horizontal_mps: float, v_vertical_mps: float = 0.0,
                  omega_radps: float = 0.0, gravity_mps2: float = GRAVITY_MPS2) -> float:
    """The leg angle phi of the FPE (radians)."""
    if mass_kg <= 0 or com_height_m <= 0 or inertia_kgm2 < 0 or gravity_mps2 <= 0:
        raise ValueError("mass, CoM height and gravity must be > 0 and inertia >= 0")
    args = (mass_kg, com_height_m, inertia_kgm2, v_horizontal_mps, v_vertical_mps, omega_radps,
            gravity_mps2)
    if _residual(1e-12, *args) <= 0.0:
        return 0.0  # at rest (or moving backward): the CoM is already captured
    hi = math.pi / 2 - 1e-9
    if _residual(hi, *args) > 0.0:
        raise ValueError("no foot placement stops this motion within a 90 deg leg angle")
    lo = 1e-12
    return brentq(_residual, lo, hi, args=args, xtol=1e-14, rtol=1e-12, maxiter=200)


def fpe_distance(mass_kg: float, com_height_m: float, inertia_kgm2: float,
                 v_horizontal_mps: float, v_vertical_mps: float = 0.0,
                 omega_radps: float = 0.0, gravity_mps2: float = GRAVITY_MPS2) -> float:
    """Horizontal distance (m) from the CoM ground projection to the FPE, along the fall."""
    phi = fpe_angle_rad(mass_kg, com_height_m, inertia_kgm2, v_horizontal_mps, v_vertical_mps,
                        omega_radps, gravity_mps2)
    return com_height_m * math.tan(phi)


def capture_point_distance(com_height_m: float, v_horizontal_mps: float,
                           gravity_mps2: float = GRAVITY_MPS2) -> float:
    """The linear inverted pendulum's capture point offset, v sqrt(h / g)."""
    return v_horizontal_mps * math.sqrt(com_height_m / gravity_mps2)


@dataclass(frozen=True)
class GFPE:
    """A generalized foot placement estimate, fixed once computed."""

    point_W: np.ndarray  # (3,) the step point on the floor, world frame
    fall_direction_W: np.ndarray  # (3,) unit, horizontal
    distance_m: float  # from the CoM ground projection along the fall direction
    com_height_m: float  # above the ground at the step point
    inertia_kgm2: float  # centroidal inertia about the fall axis
    v_horizontal_mps: float
    v_vertical_mps: float  # positive downward
    omega_radps: float  # about the fall axis, positive forward


def gfpe(kin, q: np.ndarray, v: np.ndarray, ground_height_m=lambda x, y: 0.0,
         iterations: int = 5, gravity_mps2: float = GRAVITY_MPS2) -> GFPE:
    """The GFPE of the state (q, v) of ``kin``'s robot (pinocchio conventions).

    - The fall plane is vertical and perpendicular to the horizontal part of the
      angular momentum about the CoM ground projection, L = k_G + (c - p) x m v_G.
    - J is the centroidal composite inertia projected on the fall axis (pinocchio's
      ``ccrba``); w is the centroidal average angular velocity about that axis.
    - h is the CoM height above the ground *at the step point*, found by fixed-point
      iteration, so the same code serves non-level ground.
    """
    import pinocchio as pin

    model, data = kin.model, kin.data
    pin.ccrba(model, data, q, v)  # fills data.Ag, data.Ig, data.hg, data.com[0]
    com = data.com[0].copy()
    m = data.Ig.mass
    vcom = data.hg.linear / m
    k = data.hg.angular.copy()
    I_G = data.Ig.inertia.copy()
    ground_z = ground_height_m(com[0], com[1])
    L = k + np.cross(np.array([0.0, 0.0, com[2] - ground_z]), m * vcom)
    axis = np.array([L[0], L[1], 0.0])
    if np.linalg.norm(axis) < 1e-9:  # no fall: step under the CoM
        axis = np.array([0.0, 1.0, 0.0])
    axis /= np.linalg.norm(axis)
    u = np.cross(axis, [0.0, 0.0, 1.0])  # fall direction (horizontal)
    J = float(axis @ I_G @ axis)
    omega = float(axis @ np.linalg.solve(I_G, k))
    vu, vk = float(vcom @ u), float(-vcom[2])
    point = np.array([com[0], com[1], ground_z])
    h = com[2] - ground_z
    d = 0.0
    for _ in range(iterations):
        d = fpe_distance(m, h, J, vu, vk, omega, gravity_mps2)
        xy = com[:2] + d * u[:2]
        z = ground_height_m(xy[0], xy[1])
        point = np.array([xy[0], xy[1], z])
        if abs((com[2] - z) - h) < 1e-9:
            break
        h = com[2] - z
    return GFPE(point, u, d, h, J, vu, vk, omega)

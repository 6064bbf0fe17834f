"""The foot placement estimator against its reference rows and its limits; the 3D GFPE."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from fallbench.physics.gfpe import capture_point_distance, fpe_angle_rad, fpe_distance, gfpe

REFERENCE = Path(__file__).resolve().parent / "data" / "fpe_cases.csv"
INPUTS = ("mass_kg", "com_height_m", "inertia_kgm2", "v_horizontal_mps", "v_vertical_mps",
          "omega_radps")


def reference_rows() -> list[dict]:
    """The reference rows (tests/data/fpe_cases.csv)."""
    with REFERENCE.open() as f:
        lines = [line for line in f if not line.startswith("#")]
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(lines)]


@pytest.mark.parametrize("row", reference_rows(), ids=lambda r: f"v{r['v_horizontal_mps']}")
def test_reference_rows(row):
    args = [row[k] for k in INPUTS]
    assert math.degrees(fpe_angle_rad(*args)) == pytest.approx(row["phi_deg"], abs=1e-3)
    assert fpe_distance(*args) == pytest.approx(row["d_m"], abs=1e-5)


def test_zero_velocity_gives_zero_distance():
    assert fpe_distance(55, 0.8, 8.0, 0.0) == 0.0


@pytest.mark.parametrize("v", [1e-3, 1e-2])
def test_small_velocity_tends_to_the_capture_point(v):
    assert fpe_distance(55, 0.8, 0.0, v) == pytest.approx(capture_point_distance(0.8, v),
                                                          rel=1e-4)


@pytest.mark.parametrize("v", [0.05, 0.3, 0.6, 1.0, 1.5])
@pytest.mark.parametrize("inertia", [0.0, 5.0])
def test_fpe_is_a_little_shorter_than_the_capture_point(v, inertia):
    d, cp = fpe_distance(55, 0.8, inertia, v), capture_point_distance(0.8, v)
    assert 0.8 * cp < d < cp


def test_gfpe_of_a_forward_and_an_angled_fall(kin):
    q = kin.standing_q()
    v = np.zeros(kin.model.nv)
    v[0] = 0.5  # forward (base frame = world frame when standing)
    forward = gfpe(kin, q, v)
    com = kin.com(q)
    assert forward.point_W[2] == 0.0
    assert forward.point_W[1] == pytest.approx(com[1], abs=1e-9)
    assert forward.point_W[0] > com[0] + 0.08
    v[:2] = 0.5 * np.cos(math.radians(30)), -0.5 * np.sin(math.radians(30))
    angled = gfpe(kin, q, v)
    direction = angled.point_W[:2] - com[:2]
    assert math.degrees(math.atan2(-direction[1], direction[0])) == pytest.approx(30, abs=0.5)


def test_gfpe_is_a_function_of_the_state(kin):
    q = kin.standing_q()
    v = np.linspace(-0.3, 0.5, kin.model.nv)
    a, b = gfpe(kin, q, v), gfpe(kin, q.copy(), v.copy())
    np.testing.assert_array_equal(a.point_W, b.point_W)


def test_gfpe_uses_the_ground_height_at_the_step_point(kin):
    q = kin.standing_q()
    v = np.zeros(kin.model.nv)
    v[0] = 0.6
    flat = gfpe(kin, q, v)
    step_up = gfpe(kin, q, v, ground_height_m=lambda x, y: 0.1 if x > 0.05 else 0.0)
    assert step_up.point_W[2] == pytest.approx(0.1)
    assert step_up.com_height_m == pytest.approx(flat.com_height_m - 0.1)
    assert step_up.distance_m < flat.distance_m  # a lower pendulum stops sooner

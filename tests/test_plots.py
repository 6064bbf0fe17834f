"""Plots: each writes a non-trivial PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fallbench.core.recording import EpisodeRecord
from fallbench.report.plots import plot_energies, plot_forces, plot_pe_ke
from fallbench_robots import fullsize

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def synthetic_episode(controller: str, fall_s: float, n_steps: int = 1500) -> EpisodeRecord:
    """A falling robot: feet unload, hands and pelvis take impacts, PE turns into KE."""
    robot = fullsize()
    links = robot.link_names
    dt_s, mass_kg = 0.002, 55.0
    meta = {"controller": controller, "simulator": "synthetic", "push_N": 100.0,
            "push_start_s": 0.2, "push_end_s": 0.4, "trigger_s": 0.5}
    rec = EpisodeRecord.allocate(links, robot.joint_names, dt_s, mass_kg, n_steps, meta)
    t = (np.arange(n_steps) + 1) * dt_s
    rec.arrays["time_s"][:] = t
    rec.arrays["push_force_W"][:] = 0.0
    force = np.zeros((n_steps, len(links)))
    before = t < fall_s
    force[before, links.index("l_foot")] = 270.0
    force[before, links.index("r_foot")] = 270.0
    for name, delay_s, peak_N in (("l_hand", 0.0, 600.0), ("r_hand", 0.02, 500.0),
                                  ("pelvis", 0.3, 900.0)):
        force[:, links.index(name)] = peak_N * np.exp(-((t - fall_s - delay_s) / 0.02) ** 2)
    force[:, links.index("head")] = 0.5  # below min_peak_N: not drawn
    rec.arrays["contact_force_N"][:] = force
    rec.n = n_steps

    z_m = 0.75 - 0.6 * np.clip((t - 0.3) / (fall_s - 0.3), 0.0, 1.0) ** 2
    vz = np.gradient(z_m, dt_s)
    com = np.stack([np.zeros(n_steps), np.zeros(n_steps), z_m], axis=1)
    ke = 0.5 * mass_kg * vz**2
    rec.arrays.update(com_pos_W=com, com_vel_W=np.stack([0 * vz, 0 * vz, vz], axis=1),
                      ke_com_J=ke, ke_full_J=1.3 * ke, pe_J=mass_kg * 9.81 * z_m)
    return rec


@pytest.fixture(scope="module")
def recs() -> dict[str, EpisodeRecord]:
    return {"tripod": synthetic_episode("tripod", 1.2),
            "passive": synthetic_episode("passive", 0.9)}


def check_png(path: Path, min_bytes: int = 20_000) -> None:
    assert path.is_file()
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert path.stat().st_size > min_bytes


def test_plot_forces(recs, tmp_path):
    out = plot_forces(recs, tmp_path / "forces.png", min_peak_N=1.0)
    assert out == tmp_path / "forces.png"
    check_png(out)


def test_plot_forces_nothing_above_threshold(recs, tmp_path):
    check_png(plot_forces(recs, tmp_path / "sub" / "forces.png", min_peak_N=1e6), 5_000)


def test_plot_energies(recs, tmp_path):
    check_png(plot_energies(recs, tmp_path / "energies.png"))


def test_plot_pe_ke(recs, tmp_path):
    check_png(plot_pe_ke(recs, tmp_path / "pe_ke.png"))


def test_single_episode(recs, tmp_path):
    one = {"tripod": recs["tripod"]}
    for fn in (plot_forces, plot_energies, plot_pe_ke):
        check_png(fn(one, tmp_path / f"{fn.__name__}.png"), 5_000)

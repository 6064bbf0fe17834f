"""The same push on MuJoCo, PyBullet and DART gives the same fall (issue: cross-engine)."""

from __future__ import annotations

import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.runner import EpisodeRunner

ENGINES = ("mujoco", "pybullet", "dart")
MANAGER = PluginManager()
if not all(MANAGER.registry("simulator").get(e).available for e in ENGINES):
    pytest.skip("needs all three engines", allow_module_level=True)


@pytest.fixture(scope="module")
def rows() -> dict[str, dict]:
    sc = Scenario.model_validate(dict(
        name="cross", robot="fullsize", simulators=list(ENGINES), controllers=["none"],
        timestep_s=0.001, settle_s=0.5, duration_s=2.5,
        push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0])))
    runner = EpisodeRunner(sc)
    return {spec.simulator: runner.run(spec).row for spec in sc.episodes()}


def spread(values) -> float:
    return max(values) / min(values)


def test_all_ran(rows):
    assert [rows[e]["status"] for e in ENGINES] == ["ok"] * 3


def test_peak_kinetic_energy_within_5_percent(rows):
    assert spread([rows[e]["max_kinetic_energy_J"] for e in ENGINES]) <= 1.05


def test_same_first_non_foot_contact_within_20_ms(rows):
    assert len({rows[e]["first_contact_body"] for e in ENGINES}) == 1
    times = [rows[e]["first_contact_time_s"] for e in ENGINES]
    assert max(times) - min(times) <= 0.020


def test_non_foot_impulse_within_10_percent(rows):
    assert spread([rows[e]["impulse_non_foot_Ns"] for e in ENGINES]) <= 1.10


def test_raw_peaks_differ_far_more_than_windowed_peaks(rows):
    """The raw one-step peak is engine-specific; the 10 ms window brings engines closer."""
    raw = spread([rows[e]["peak_force_N"] for e in ENGINES])
    windowed = spread([rows[e]["peak_force_10ms_N"] for e in ENGINES])
    assert raw > windowed

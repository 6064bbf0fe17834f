"""Open-loop stretches stepped in bulk (MuJoCo: one rollout call) give the same episode."""

from __future__ import annotations

import numpy as np
import pytest

import fallbench.run.runner as runner_mod
from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager

MANAGER = PluginManager()
ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if MANAGER.registry("simulator").get(e).available]


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("controller", ["none", "knee", "tripod"])
def test_bulk_stepping_changes_nothing(engine, controller, monkeypatch):
    sc = Scenario.model_validate(dict(
        name="bulk", robot="fullsize", simulators=[engine], controllers=[controller],
        timestep_s=0.002, settle_s=0.3, duration_s=1.4,
        push=dict(duration_s=0.1, magnitudes_N=[300], angles_deg=[20])))
    runner = runner_mod.EpisodeRunner(sc, MANAGER)
    spec = sc.episodes()[0]
    calls = []
    sim = runner.simulator(engine)
    real_advance = type(sim).advance

    def counted(self, n):
        calls.append(n)
        return real_advance(self, n)

    monkeypatch.setattr(type(sim), "advance", counted)
    bulk = runner.run(spec)
    assert calls and max(calls) > 100  # settle, push and fall went in long stretches
    monkeypatch.setattr(runner_mod, "BULK_STEPS", 1)
    calls.clear()
    stepwise = runner.run(spec)
    assert not calls
    for key in stepwise.record.arrays:
        assert np.array_equal(bulk.record[key], stepwise.record[key], equal_nan=True), key
    assert bulk.row["peak_force_10ms_N"] == stepwise.row["peak_force_10ms_N"]

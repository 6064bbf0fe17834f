"""One episode through fallbench against a bare ``mj_step`` loop on the same model.

Both run the same number of steps (settle + episode) from the same standing state,
with the same PD gains and the same push, so the ratio is fallbench's overhead.
``make bench`` runs this; the ratios are printed at the end of the run.
"""

from __future__ import annotations

import statistics
import time

import mujoco
import pytest

from fallbench.config.scenario import Scenario
from fallbench.run.push import push_force_W
from fallbench.run.runner import EpisodeRunner
from fallbench_mujoco.simulator import build_model

SCENARIO = Scenario.model_validate(dict(
    name="bench", robot="fullsize", simulators=["mujoco"], controllers=["none"],
    timestep_s=0.001, settle_s=0.5, duration_s=3.0,
    push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0])))
N_STEPS = 3500  # settle_s + duration_s at 1 ms
N_SETTLE, N_PUSH = 500, 100  # steps


@pytest.fixture(scope="module")
def runner():
    return EpisodeRunner(SCENARIO)


@pytest.fixture(scope="module")
def spec():
    return SCENARIO.episodes()[0]


def _bare_episode(runner, spec):
    """A plain ``mj_step`` loop over the same model, start state, PD gains and push."""
    sim = runner.simulator("mujoco")
    sim.reset(runner.base_height_m)
    sim.apply(runner.controller(spec.controller).reset(sim))
    model = build_model(runner.robot, SCENARIO.timestep_s, sim.settings)
    model.actuator_gainprm[:] = sim.model.actuator_gainprm
    model.actuator_biasprm[:] = sim.model.actuator_biasprm
    data = mujoco.MjData(model)
    torso = model.body(runner.robot.link("trunk")).id
    force_W = push_force_W(spec.push_N, spec.angle_deg)
    qpos, ctrl = sim.data.qpos.copy(), sim.data.ctrl.copy()

    def episode():
        mujoco.mj_resetData(model, data)
        data.qpos[:] = qpos
        data.ctrl[:] = ctrl
        for k in range(N_STEPS):
            if k == N_SETTLE:
                data.xfrc_applied[torso, :3] = force_W
            elif k == N_SETTLE + N_PUSH:
                data.xfrc_applied[torso, :3] = 0.0
            mujoco.mj_step(model, data)
        return float(data.qpos[2])

    return episode


@pytest.mark.benchmark(group="episode-mujoco")
def test_bare_mj_step_loop(benchmark, runner, spec):
    """The same model, start state, PD gains and push, stepped by plain ``mj_step``."""
    base_height_m = benchmark.pedantic(_bare_episode(runner, spec), rounds=5, warmup_rounds=1)
    assert base_height_m < 0.3  # it fell, like the fallbench episode


@pytest.mark.benchmark(group="episode-mujoco-pairs")
def test_episode_with_metrics_vs_bare_loop(benchmark, runner, spec):
    """The whole episode, metrics included, against the bare ``mj_step`` loop, one of
    each per round (a slow spell of this noisy machine hits both); the median of each
    and their ratio (goal: at least 0.8)."""
    bare = _bare_episode(runner, spec)
    times: dict[str, list[float]] = {"bare": [], "fallbench": []}

    def pair():
        t0 = time.perf_counter()
        base_height_m = bare()
        t1 = time.perf_counter()
        result = runner.run(spec)
        t2 = time.perf_counter()
        assert base_height_m < 0.3 and result.status == "ok"
        times["bare"].append(t1 - t0)
        times["fallbench"].append(t2 - t1)

    benchmark.pedantic(pair, rounds=11, warmup_rounds=1)
    bare_s = statistics.median(times["bare"][1:])  # the warm-up round is the first
    run_s = statistics.median(times["fallbench"][1:])
    benchmark.extra_info.update({"bare_ms": round(bare_s * 1e3, 1),
                                 "fallbench_ms": round(run_s * 1e3, 1),
                                 "ratio": round(bare_s / run_s, 3)})


@pytest.mark.benchmark(group="episode-mujoco")
def test_fallbench_simulation_loop(benchmark, runner, spec):
    """Settle, push, controller calls, divergence checks and per-step recording."""
    sim = runner.simulator("mujoco")

    def episode():
        return runner._simulate(sim, runner.controller(spec.controller), spec)

    record, status, _ = benchmark.pedantic(episode, rounds=5, warmup_rounds=1)
    assert status == "ok" and record.n == N_STEPS


@pytest.mark.benchmark(group="episode-mujoco")
def test_fallbench_episode_with_metrics(benchmark, runner, spec):
    """The whole episode: simulation plus pinocchio post-processing and metrics."""
    result = benchmark.pedantic(runner.run, args=(spec,), rounds=5, warmup_rounds=1)
    assert result.status == "ok"

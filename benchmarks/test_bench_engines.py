"""Steps per second on every engine, through fallbench and in the engine's own step.

Each benchmark runs the episode loop of a 280 N push with the ``none`` controller (PD
every step, push, divergence checks, per-step recording of state and contact forces),
and times, inside the same episode, every call of the engine's own step function
(``mj_step``, and ``rollout`` for the open-loop stretches; pybullet's
``stepSimulation`` times its substeps; DART's ``World.step``). So both numbers come
from the same trajectory with the same contacts, in the same run:

- ``engine_steps_per_s``: steps per second if only the engine's step ran;
- ``fallbench_steps_per_s``: steps per second of the whole loop;
- ``ratio``: fallbench / engine (1.0 would be no overhead at all).

``test_bench_mujoco.py`` also times a true bare ``mj_step`` loop for MuJoCo.
"""

from __future__ import annotations

import time

import pytest

from fallbench.config.scenario import Scenario
from fallbench.core.plugins import PluginManager
from fallbench.run.runner import EpisodeRunner

MANAGER = PluginManager()
ENGINES = [e for e in ("mujoco", "pybullet", "dart")
           if MANAGER.registry("simulator").get(e).available]
N_STEPS = 2000  # 0.5 s settle + 1.5 s after the push, at 1 ms


class _Timed:
    """Wrap a callable and add up the seconds spent in it."""

    def __init__(self, fn):
        self.fn, self.seconds = fn, 0.0

    def __call__(self, *args, **kwargs):
        t0 = time.perf_counter()
        out = self.fn(*args, **kwargs)
        self.seconds += time.perf_counter() - t0
        return out


class _Sum:
    """Several timers read as one."""

    def __init__(self, *timers):
        self.timers = timers

    @property
    def seconds(self) -> float:
        return sum(t.seconds for t in self.timers)

    @seconds.setter
    def seconds(self, value: float) -> None:
        for t in self.timers:
            t.seconds = value


class _WorldProxy:
    """A DART world whose ``step`` is timed; everything else passes through."""

    def __init__(self, world):
        self._world, self.step = world, _Timed(world.step)

    def __getattr__(self, name):
        return getattr(self._world, name)


class _RolloutProxy:
    """A MuJoCo ``Rollout`` whose ``rollout`` is timed."""

    def __init__(self, roller):
        self.rollout = _Timed(roller.rollout)


def timed_engine(sim, monkeypatch) -> _Timed:
    if sim.name == "mujoco":  # single steps and the rollouts of open-loop stretches
        import fallbench_mujoco.simulator as backend

        step = _Timed(backend.mujoco.mj_step)
        monkeypatch.setattr(backend.mujoco, "mj_step", step)
        roller = _RolloutProxy(sim._rollout)  # the simulator's own Rollout object
        monkeypatch.setattr(sim, "_rollout", roller)
        return _Sum(step, roller.rollout)
    if sim.name == "pybullet":
        timed = _Timed(sim._step_sim)
        sim._step_sim = timed
        return timed
    if sim.name == "dart":
        sim.world = _WorldProxy(sim.world)
        return sim.world.step
    raise ValueError(sim.name)


@pytest.mark.parametrize("engine", ENGINES)
def test_episode_loop_vs_engine_step(benchmark, engine, monkeypatch):
    benchmark.group = "steps-per-engine"
    sc = Scenario.model_validate(dict(
        name="bench", robot="fullsize", simulators=[engine], controllers=["none"],
        timestep_s=0.001, settle_s=0.5, duration_s=1.5,
        push=dict(duration_s=0.1, magnitudes_N=[280], angles_deg=[0])))
    runner = EpisodeRunner(sc)
    spec = sc.episodes()[0]
    sim = runner.simulator(engine)
    timed = timed_engine(sim, monkeypatch)
    laps = []

    def loop():
        timed.seconds = 0.0
        t0 = time.perf_counter()
        out = runner._simulate(sim, runner.controller(spec.controller), spec)
        laps.append((time.perf_counter() - t0, timed.seconds))
        return out

    record, status, _ = benchmark.pedantic(loop, rounds=3, warmup_rounds=1)
    assert status == "ok" and record.n == N_STEPS
    total_s, engine_s = sorted(laps)[len(laps) // 2]
    info = {"engine_steps_per_s": round(N_STEPS / engine_s),
            "fallbench_steps_per_s": round(N_STEPS / total_s),
            "ratio": round(engine_s / total_s, 3)}
    benchmark.extra_info.update(info)



@pytest.mark.skipif("pybullet" not in ENGINES, reason="pybullet not installed")
def test_pybullet_episode_before_and_after(benchmark):
    """A whole PyBullet episode (280 N, ``none``, metrics included) before and after the
    implicit PD became the default: ``pd_integration: explicit`` (4 substeps of 0.25 ms
    for the full-size robot's wrists) and the default (the light joints' damping
    implicit: 2 substeps), alternating rounds."""
    import statistics

    def runner(settings):
        scenario = Scenario.model_validate({
            "name": "pb", "robot": "fullsize", "simulators": ["pybullet"],
            "controllers": ["none"], "timestep_s": 0.001, "settle_s": 0.5, "duration_s": 3.0,
            "mcap": False, "engine": {"pybullet": settings},
            "push": {"duration_s": 0.1, "magnitudes_N": [280], "angles_deg": [0]}})
        r = EpisodeRunner(scenario, manager=MANAGER)
        return r, scenario.episodes()[0]

    pairs = {"explicit": runner({"pd_integration": "explicit"}), "default": runner({})}
    times: dict[str, list[float]] = {k: [] for k in pairs}

    def pair():
        for name, (r, spec) in pairs.items():
            t0 = time.perf_counter()
            assert r.run(spec).status == "ok"
            times[name].append(time.perf_counter() - t0)

    benchmark.group = "pybullet-before-after"
    benchmark.pedantic(pair, rounds=4, warmup_rounds=1)
    before, after = (statistics.median(times[k][1:]) for k in ("explicit", "default"))
    benchmark.extra_info.update(pybullet_before_s=round(before, 3),
                                pybullet_after_s=round(after, 3),
                                pybullet_after_over_before=round(after / before, 3))

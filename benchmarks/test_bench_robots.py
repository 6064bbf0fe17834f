"""Episode speed per robot and engine: the G1 and Talos (mesh collisions, convex hulls)
against the full-size robot (box, cylinder and sphere collisions).

Each benchmark runs, on one engine, the same episode for two robots in alternating
rounds (the full-size robot, then the other, round after round), so that both see the
same machine load: a 1.5 s episode from the push start (0.5 s settle), the ``none``
controller, the push scaled to each robot's mass (the full-size robot's 280 N x 0.1 s
on 55 kg). It reports simulated steps per second of each and the ratio
other / full-size (1.0: the meshes cost nothing).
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
OUTSIDE = [r for r in ("g1", "talos") if MANAGER.registry("robot").get(r).available]
ROUNDS = 3


def _runner(robot: str, engine: str) -> tuple[EpisodeRunner, object]:
    mass = MANAGER.robot(robot)().total_mass_kg
    scenario = Scenario.model_validate({
        "name": f"bench_{robot}", "robot": robot, "simulators": [engine],
        "controllers": ["none"], "timestep_s": 0.001, "settle_s": 0.5, "duration_s": 1.5,
        "mcap": False,
        "push": {"duration_s": 0.1, "magnitudes_N": [round(280.0 * mass / 55.0, 2)],
                 "angles_deg": [0]}})
    runner = EpisodeRunner(scenario, manager=MANAGER)
    spec = scenario.episodes()[0]
    runner.run(spec)  # warm: models loaded, caches filled
    return runner, spec


@pytest.mark.parametrize("robot", OUTSIDE)
@pytest.mark.parametrize("engine", ENGINES)
def test_episode_speed_against_fullsize(benchmark, engine, robot):
    pairs = {name: _runner(name, engine) for name in ("fullsize", robot)}
    steps = {name: runner.scenario.steps_per_episode(0.001) for name, (runner, _) in pairs.items()}
    times: dict[str, list[float]] = {name: [] for name in pairs}

    def rounds():
        for name, (runner, spec) in pairs.items():
            t0 = time.perf_counter()
            result = runner.run(spec)
            times[name].append(time.perf_counter() - t0)
            assert result.status == "ok", result.row.get("error")

    benchmark.group = f"robots-{engine}"
    benchmark.pedantic(rounds, rounds=ROUNDS, iterations=1)
    rate = {name: steps[name] / sorted(t)[len(t) // 2] for name, t in times.items()}
    benchmark.extra_info.update(
        robot=robot, engine=engine, robot_steps_per_s=int(rate[robot]),
        fullsize_steps_per_s=int(rate["fullsize"]),
        robot_vs_fullsize=rate[robot] / rate["fullsize"])

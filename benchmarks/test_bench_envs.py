"""Environment steps per second of ``fallbench/Fall-v0`` in Gymnasium's vector
environments: one process, and two processes (``AsyncVectorEnv``, one env each).

An environment step is one control period (50 Hz: 20 physics steps at 1 ms) of the
full-size robot on MuJoCo with the default scenario (the paper's 21 pushes, an episode
ending at rest or 3 s after the push), actions drawn from the action space with a fixed
seed; the resets (settle and push, about 0.6 s simulated each) and each episode's
metrics and cost are inside the time, as a learner sees them. The processes are started
and stepped once before timing. The 2-process figure is the number of steps of both
environments per wall second.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from fallbench.envs import ENV_ID  # noqa: E402

VECTOR_STEPS = 400  # per environment
_RATES: dict[int, float] = {}


def steps_per_second(n_envs: int) -> tuple[float, int]:
    vec = gym.make_vec(f"fallbench.envs:{ENV_ID}", num_envs=n_envs,
                       vectorization_mode="async" if n_envs > 1 else "sync")
    try:
        vec.action_space.seed(0)
        vec.reset(seed=0)
        vec.step(vec.action_space.sample())  # warm: the worker processes are running
        episodes = 0
        t0 = time.perf_counter()
        for _ in range(VECTOR_STEPS):
            _, _, terminated, _, _ = vec.step(vec.action_space.sample())
            episodes += int(np.sum(terminated))
        seconds = time.perf_counter() - t0
    finally:
        vec.close()
    return n_envs * VECTOR_STEPS / seconds, episodes


@pytest.mark.parametrize("processes", [1, 2])
def test_vector_env_steps_per_second(benchmark, processes):
    benchmark.group = "fall-env-vector"
    rate, episodes = benchmark.pedantic(steps_per_second, args=(processes,), rounds=1,
                                        iterations=1)
    _RATES[processes] = rate
    benchmark.extra_info.update(env_steps_per_s=round(rate, 1), episodes=episodes,
                                processes=processes)
    print(f"\n{ENV_ID}: {processes} process(es): {rate:.0f} env steps/s "
          f"({episodes} episodes ended)")
    if len(_RATES) == 2:
        benchmark.extra_info["speedup_2_vs_1"] = round(_RATES[2] / _RATES[1], 2)
        print(f"{ENV_ID}: 2 processes / 1 = {_RATES[2] / _RATES[1]:.2f}x")
    assert rate > 0 and episodes > 0

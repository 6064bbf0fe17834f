"""Learned fall policies: a Gymnasium environment on every engine (docs/policies.md).

- :class:`FallEnv` (:mod:`fallbench.envs.fall_env`), registered with Gymnasium as
  ``fallbench/Fall-v0`` when this package is imported (Gymnasium 1.x has no entry-point
  discovery), so ``gymnasium.make("fallbench.envs:fallbench/Fall-v0")`` works without an
  import of its own;
- the observation and action layout a policy declares (:mod:`fallbench.envs.layout`) and
  the one observation builder the environment and the ``policy`` controller share
  (:mod:`fallbench.envs.observation`);
- the episode cost the reward is the negative of (:mod:`fallbench.envs.cost`).

Gymnasium is needed for the environment only (``pip install 'fallbench[policy]'``); the
layout and observation modules import without it.
"""

from __future__ import annotations

ENV_ID = "fallbench/Fall-v0"

try:
    import gymnasium as _gym
except ImportError:  # the layout and the observation builder still work
    _gym = None

if _gym is not None and ENV_ID not in _gym.registry:
    _gym.register(id=ENV_ID, entry_point="fallbench.envs.fall_env:FallEnv")


def __getattr__(name: str):
    if name == "FallEnv":
        from fallbench.envs.fall_env import FallEnv

        return FallEnv
    raise AttributeError(name)


__all__ = ["ENV_ID", "FallEnv"]

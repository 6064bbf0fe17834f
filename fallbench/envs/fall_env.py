"""``fallbench/Fall-v0``: a Gymnasium environment of one humanoid fall, on any engine.

Each :meth:`FallEnv.reset` resets the robot standing, settles it, samples a push from
the scenario and pushes until the scenario's trigger fires (by default when the push
ends): the first observation is the state at the trigger. From then on each
:meth:`FallEnv.step` applies the action (joint position targets through the robot's PD,
:mod:`fallbench.envs.layout`) for one control period (default 50 Hz: 20 physics steps
at 1 ms). The episode ends when the fall is over: the robot at rest
(:class:`fallbench.envs.episode.RestRule`, default on) or the scenario's ``duration_s``
after the push start. Both end the task (``terminated``; the cost is final, so a
learner must not bootstrap past it); ``truncated`` is always False.

The reward is 0 at every step but the last, and ``-cost`` at the last: the damage cost
of the whole recorded episode (:mod:`fallbench.envs.cost`), computed from fallbench's
own metrics of that episode, exactly as ``fallbench run`` computes them, and from
``fallbench learn``'s trial cost. The last step's ``info`` holds ``cost``, its
``cost_parts``, the episode's ``metrics`` (its finite summary numbers), ``status`` and the
push.

Everything goes through the core interfaces (the plugin manager's robot and simulator,
:class:`~fallbench.core.simulator.Simulator`), so the environment runs on every
registered engine: ``FallEnv(simulator="pybullet")``.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from pydantic import ValidationError

from fallbench.config.learning import CostSpec
from fallbench.config.scenario import Scenario
from fallbench.core.validation import format_validation_error
from fallbench.envs.cost import EnvCostSpec, episode_cost, resolve_weights
from fallbench.envs.episode import FallEpisode, RestRule
from fallbench.envs.layout import PolicyLayout, default_layout
from fallbench.errors import InputError

SOURCE = "FallEnv"
#: The scenario used when none is given: scenarios/push_sweep.yaml's robot, times and the
#: paper's 21 pushes, on MuJoCo (with that scenario's learning cost, :data:`DEFAULT_COST`).
DEFAULT_SCENARIO: dict[str, Any] = {
    "name": "fall_env", "robot": "fullsize", "simulators": ["mujoco"],
    "controllers": ["none"], "timestep_s": 0.001, "settle_s": 0.5, "duration_s": 3.0,
    "mcap": False,
    "push": {"body": "trunk", "duration_s": 0.1,
             "magnitudes_N": [240, 260, 280, 300, 320, 340, 360], "angles_deg": [0, 20, 30]},
}
DEFAULT_COST = CostSpec(ke_weight_N_per_J=30.0, com_threshold_m=0.35)


def load_env_scenario(scenario: str | Path | dict | Scenario | None, manager=None) -> Scenario:
    """A validated scenario from a file, a mapping or a :class:`Scenario` (None: the
    default); every problem is one ``FILE: FIELD: problem`` line."""
    from fallbench.config.loading import load_scenario
    from fallbench.config.validate import check_scenario_plugins

    if scenario is None:
        scenario = DEFAULT_SCENARIO
    if isinstance(scenario, (str, Path)):
        return load_scenario(scenario, manager=manager)
    if isinstance(scenario, dict):
        try:
            scenario = Scenario.model_validate(scenario)
        except ValidationError as exc:
            raise format_validation_error(f"{SOURCE}(scenario=...)", exc) from None
    check_scenario_plugins(scenario, f"{SOURCE}(scenario=...)", manager)
    return scenario


def resolve_layout(robot, layout: PolicyLayout | dict | str | Path | None, **changes
                   ) -> PolicyLayout:
    """The layout: a :class:`PolicyLayout`, a layout file, or fields over the default
    (:func:`~fallbench.envs.layout.default_layout`); checked against ``robot``."""
    source = f"{SOURCE}(layout=...)"
    if isinstance(layout, (str, Path)):
        source = str(layout)
        layout = PolicyLayout.load(layout)
    elif isinstance(layout, dict):
        changes = {**layout, **{k: v for k, v in changes.items() if v is not None}}
        layout = None
    if layout is None:
        try:
            layout = default_layout(robot, **changes)
        except ValidationError as exc:
            raise format_validation_error(source, exc) from None
    layout.check(robot, source)
    return layout


class FallEnv(gym.Env):
    """One fall of a scenario's robot on one engine (see the module docstring).

    Arguments: ``scenario`` (a file, a mapping or a Scenario; default
    :data:`DEFAULT_SCENARIO`; the trial cost's settings are its ``learning.cost``, else
    the defaults, or ``cost: {cost: {...}}``), ``simulator`` (default: the scenario's
    first), the layout (``layout``: a PolicyLayout, a layout file or a mapping of its fields; or
    ``observation``, ``action``, ``control_rate_Hz``, ``action_mode``,
    ``action_scale_rad`` over the default), ``cost`` (:class:`EnvCostSpec` fields),
    ``push_sampling`` (``listed``: one of the scenario's magnitude x angle pushes,
    uniformly; ``range``: magnitude and angle uniform over the scenario's ranges),
    ``rest`` (a :class:`RestRule`, its fields, or False: always run to ``duration_s``).
    ``reset(options={"push_N": 280, "angle_deg": 0})`` runs a given push.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: str | Path | dict | Scenario | None = None,
                 simulator: str | None = None, *, layout=None, observation=None, action=None,
                 control_rate_Hz=None, action_mode=None, action_scale_rad=None,
                 cost: EnvCostSpec | dict | None = None, push_sampling: str = "listed",
                 rest: RestRule | dict | bool = True, render_mode: str | None = None,
                 manager=None):
        from fallbench.core.plugins import get_plugin_manager
        from fallbench.run.runner import EpisodeRunner

        if render_mode is not None:
            raise InputError.at(SOURCE, "render_mode", "no render modes (record an episode "
                                "with `fallbench run` and the policy controller to view it)")
        if push_sampling not in ("listed", "range"):
            raise InputError.at(SOURCE, "push_sampling", f"'{push_sampling}': give listed "
                                "(the scenario's pushes) or range (uniform over their ranges)")
        pm = manager or get_plugin_manager()
        self.scenario = load_env_scenario(scenario, pm)
        self.simulator_name = simulator or self.scenario.simulators[0]
        try:
            pm.simulator(self.simulator_name)
        except InputError as exc:
            raise InputError.at(SOURCE, "simulator", str(exc)) from None
        self.runner = EpisodeRunner(self.scenario, manager=pm)
        robot = self.runner.robot
        self.layout = resolve_layout(
            robot, layout, observation=observation, action=action,
            control_rate_Hz=control_rate_Hz, action_mode=action_mode,
            action_scale_rad=action_scale_rad)
        self.cost_spec = self._cost_spec(cost)
        learning = self.scenario.learning
        self.trial_cost_spec = self.cost_spec.cost or (
            learning.cost if learning else DEFAULT_COST if scenario is None else CostSpec())
        columns = [m.column for m in pm.metrics()]
        try:
            self.metric_weights = resolve_weights(self.cost_spec, columns)
        except ValueError as exc:
            raise InputError.at(SOURCE, "cost.metric_weights", str(exc)) from None
        self.cost_unit_N = self.cost_spec.cost_unit_N or robot.total_mass_kg * 9.81
        if rest is True:
            rest = RestRule()
        elif rest is False:
            rest = RestRule(rest_s=None)
        elif isinstance(rest, dict):
            rest = RestRule(**rest)
        self.episode = FallEpisode(self.runner, self.simulator_name, self.layout, rest)
        self.push_sampling = push_sampling
        self.pushes = list(itertools.product(self.scenario.push.magnitudes_N,
                                             self.scenario.push.angles_deg))
        b = self.episode.builder
        self.observation_space = gym.spaces.Box(b.low, b.high, dtype=np.float32)
        self.action_space = gym.spaces.Box(b.low_action.astype(np.float32),
                                           b.high_action.astype(np.float32), dtype=np.float32)
        self.render_mode = None
        self._push = (math.nan, math.nan)

    @staticmethod
    def _cost_spec(cost) -> EnvCostSpec:
        if isinstance(cost, EnvCostSpec):
            return cost
        try:
            return EnvCostSpec.model_validate(cost or {})
        except ValidationError as exc:
            raise format_validation_error(SOURCE, exc, "cost") from None

    # Gymnasium ---------------------------------------------------------------------
    def sample_push(self) -> tuple[float, float]:
        """A push ``(magnitude N, angle deg)`` from the scenario, with this env's RNG."""
        rng = self.np_random
        if self.push_sampling == "listed":
            return tuple(float(x) for x in self.pushes[int(rng.integers(len(self.pushes)))])
        mags, angles = self.scenario.push.magnitudes_N, self.scenario.push.angles_deg
        return (float(rng.uniform(min(mags), max(mags))),
                float(rng.uniform(min(angles), max(angles))))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        unknown = sorted(set(options) - {"push_N", "angle_deg"})
        if unknown:
            raise InputError.at(SOURCE, "reset(options)", (
                f"unknown option(s) {', '.join(map(str, unknown))} (known: push_N, "
                "angle_deg)"))
        for name, ok in (("push_N", lambda v: 0 < v), ("angle_deg", lambda v: -360 <= v <= 360)):
            value = options.get(name)
            if value is not None and (isinstance(value, bool) or not isinstance(
                    value, (int, float, np.integer, np.floating))
                    or not math.isfinite(value) or not ok(value)):
                raise InputError.at(SOURCE, f"reset(options).{name}", (
                    f"must be a finite number {'> 0' if name == 'push_N' else 'in -360..360'}"
                    f" (got {value!r})"))
        push_N, angle_deg = self.sample_push()
        push_N = float(options.get("push_N", push_N))
        angle_deg = float(options.get("angle_deg", angle_deg))
        self._push = (push_N, angle_deg)
        obs = self.episode.start(push_N, angle_deg)
        info = {"push_N": push_N, "angle_deg": angle_deg,
                "triggered": self.episode.builder.trigger_step is not None}
        return obs, info

    def step(self, action):
        ep = self.episode
        obs = ep.builder.observe(ep.sim, ep.k) if ep.done else ep.act(action)
        if not ep.done:
            return obs, 0.0, False, False, {}
        row, per_link = ep.finish()
        runner = self.runner
        cost, parts = episode_cost(row, per_link, runner.robot, self.trial_cost_spec,
                                   runner.standing_com_m, self.cost_unit_N,
                                   self.metric_weights, self.cost_spec.learn_cost)
        info = {"cost": cost, "cost_parts": _finite(parts), "metrics": _finite(row),
                "status": row["status"], "error": row.get("error", ""),
                "push_N": self._push[0], "angle_deg": self._push[1],
                "duration_s": (ep.k - ep.n_settle) * ep.dt}
        return obs, -float(cost), True, False, info

    def close(self):
        for sim in self.runner._sims.values():
            sim.close()
        self.runner._sims.clear()


def _finite(values: dict) -> dict:
    """The numbers and strings of ``values``; NaN, inf and anything else dropped."""
    out = {}
    for key, value in values.items():
        if isinstance(value, str):
            out[key] = value
        elif isinstance(value, (int, float, np.number)) and math.isfinite(float(value)):
            out[key] = float(value)
    return out

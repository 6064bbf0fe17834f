"""One fall episode stepped from the outside, a control period at a time.

:class:`FallEpisode` runs what :class:`fallbench.run.runner.EpisodeRunner` runs for one
episode (settle, the scenario's push and trigger, the recording, every registered
metric), but hands control to the caller at the trigger and then at every control
tick, instead of to a :class:`~fallbench.core.controller.Controller`. The robot stands
with its own PD gains until the trigger. Step ``k`` integrates from ``k dt`` to
``(k + 1) dt``, the push starts at step ``n_settle``, and at a control tick the command
is applied before that step, as the runner applies a controller's command. So an
action sequence gives the same episode, bit for bit, as the ``policy`` controller
giving the same actions in ``fallbench run`` (tests/test_envs.py checks it).

The episode ends at the scenario's ``duration_s`` after the push start, or, with a rest
rule, once the robot has been at rest for ``rest_s`` (base speed below
``rest_speed_mps`` and angular speed below ``rest_angvel_radps``, checked at the ticks
from ``min_fall_s`` after the trigger on). Its metrics are then computed from the
recording, as for any episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from fallbench.core.controller import Controller
from fallbench.core.recording import EpisodeRecord
from fallbench.envs.layout import PolicyLayout
from fallbench.envs.observation import ActionMap, ObservationBuilder
from fallbench.errors import DivergenceError
from fallbench.run.push import PushProfile
from fallbench.run.runner import DIVERGENCE_CHECK_STEPS, EpisodeRunner
from fallbench.run.triggers import make_trigger


@dataclass(frozen=True)
class RestRule:
    """When a fall is over before the scenario's duration (None fields: never)."""

    rest_s: float | None = 0.3  # s at rest
    rest_speed_mps: float = 0.05  # base linear speed, m/s
    rest_angvel_radps: float = 0.3  # base angular speed, rad/s
    min_fall_s: float = 0.5  # s after the trigger before rest is looked for


class _Standing(Controller):
    """The robot's standing PD, used until the trigger (the runner's controllers'
    ``reset``), and the swing foot (none) the metrics read."""

    name = "env_standing"
    open_loop = True

    def command(self, t_s, sim):  # pragma: no cover - never called
        return None


class FallEpisode:
    """Settle, push and trigger; then the caller acts every control period."""

    def __init__(self, runner: EpisodeRunner, simulator: str, layout: PolicyLayout,
                 rest: RestRule | None = None, timestep_s: float | None = None):
        self.runner = runner
        self.robot = runner.robot
        self.sim = runner.simulator(simulator, timestep_s)
        self.dt = self.sim.timestep_s
        self.layout = layout
        self.rest = rest or RestRule(rest_s=None)
        self.standing = _Standing(self.robot, {})
        self.builder = ObservationBuilder(self.robot, runner.kin, layout, self.dt)
        self.actions = ActionMap(self.robot, layout, self.standing.q_stand, self.standing.kp,
                                 self.standing.kd)
        sc = runner.scenario
        self.n_settle = int(round(sc.settle_s / self.dt))
        self.n_total = self.n_settle + int(round(sc.duration_s / self.dt))
        self.k = 0
        self.done = True
        self.finished = True  # finish() called: start() must come next

    # Lifecycle -----------------------------------------------------------------------
    def start(self, push_N: float, angle_deg: float) -> np.ndarray:
        """Reset the robot, settle, push until the trigger fires; the observation at the
        trigger (or, if it never fires, at the end: the episode is then over)."""
        sc, sim, robot = self.runner.scenario, self.sim, self.robot
        dt = self.dt
        self.push_link = robot.link(sc.push.body)
        self.profile = PushProfile.of(sc.push, push_N, angle_deg, dt)
        self.trigger = make_trigger(sc.trigger, self.profile.n_steps, self.runner.kin,
                                    robot.link("imu"))
        self.push = np.zeros((self.n_total, 3))
        self.meta = {
            "simulator": sim.name, "robot": robot.name, "controller": "policy",
            "controller_name": "policy", "controller_params": {}, "push_N": float(push_N),
            "angle_deg": float(angle_deg), "push_body": self.push_link,
            "push_kind": sc.push.kind, "push_rate_Nps": sc.push.rate_Nps,
            "push_start_s": self.n_settle * dt, "trigger_kind": sc.trigger.kind,
            "trigger_s": None, "timestep_s": dt,
        }
        self.builder.reset()
        self.pushing, self.applied, self.k_end = True, None, None
        self.status, self.error = "ok", ""
        self.rest_since: int | None = None
        self._prepared = -1  # the step whose inputs are set
        self.done = self.finished = False
        sim.reset(self.runner.base_height_m)
        sim.apply(self.standing.standing_command())
        sim.start_recording(self.n_total)
        first = max(0, self.n_settle - self.builder.window)  # accelerometer samples from here
        try:
            if first:
                sim.advance(first)
                sim.check()
            self.k = first
            while self.k < self.n_total:
                if self._inputs(self.k):
                    self.builder.trigger_step = self.k
                    return self.builder.observe(sim, self.k)
                self.builder.sample(sim, self.k)
                self._step()
        except DivergenceError as exc:
            self._diverged(exc)
        self.done = True
        return self.builder.observe(sim, min(self.k, self.n_total))

    def act(self, action: np.ndarray) -> np.ndarray:
        """Apply ``action`` for one control period (or up to the episode's end); the
        observation at the next tick. :attr:`done` says whether the episode is over."""
        if self.done:
            raise RuntimeError("the episode is over: start a new one")
        sim, b = self.sim, self.builder
        sim.apply(self.actions.command(action))
        b.set_action(action)
        end = min(self.k + b.period, self.n_total)
        try:
            while self.k < end:
                k = self.k
                if self._prepared != k:
                    self._inputs(k)
                if b.needs_sample(k):
                    b.sample(sim, k)
                if self._quiet:  # no push and no trigger to check: step up to the next sample
                    nxt = next((j for j in range(k + 1, end) if b.needs_sample(j)), end)
                    sim.advance(nxt - k)
                    sim.check()
                    self.k = nxt
                else:
                    self._step()
            sim.check()
        except DivergenceError as exc:
            self._diverged(exc)
            return b.observe(sim, self.k)
        if self.k >= self.n_total or self._at_rest():
            self.done = True
        return b.observe(sim, self.k)

    @property
    def _quiet(self) -> bool:
        """The trigger has fired and the push is over: no per-step inputs any more."""
        return self.meta["trigger_s"] is not None and not self.pushing

    # The physics ---------------------------------------------------------------------
    def _inputs(self, k: int) -> bool:
        """The runner's per-step inputs for step ``k``, set before it: the trigger check
        and the push force. True if the trigger fires at ``k``."""
        self._prepared = k
        j = k - self.n_settle
        if j < 0 or self._quiet:
            return False
        fired = False
        if self.meta["trigger_s"] is None and self.trigger.check(j, self.sim):
            self.meta["trigger_s"] = k * self.dt
            if self.profile.stops_at_trigger:
                self.pushing = False
            fired = True
        magnitude = self.profile.magnitude_at(j) if self.pushing else 0.0
        if magnitude == 0.0 and self.k_end is None:
            self.k_end, self.pushing = k, False
        if magnitude != self.applied:
            force_W = magnitude * self.profile.direction_W
            self.sim.set_external_force(self.push_link, force_W if magnitude else None)
            self.applied = magnitude
            self.push[k] = force_W
        elif magnitude:
            self.push[k] = self.push[k - 1]
        return fired

    def _step(self) -> None:
        self.sim.step()
        if self.k % DIVERGENCE_CHECK_STEPS == 0:
            self.sim.check()
        self.k += 1

    def _diverged(self, exc: DivergenceError) -> None:
        self.status, self.error = "diverged", str(exc)
        self.done = True

    def _at_rest(self) -> bool:
        rule = self.rest
        if rule.rest_s is None or self.builder.trigger_step is None:
            return False
        if (self.k - self.builder.trigger_step) * self.dt < rule.min_fall_s:
            return False
        st = self.sim.state()
        still = (np.linalg.norm(st.base_linvel_W) < rule.rest_speed_mps
                 and np.linalg.norm(st.base_angvel_W) < rule.rest_angvel_radps)
        if not still:
            self.rest_since = None
            return False
        if self.rest_since is None:
            self.rest_since = self.k
        return (self.k - self.rest_since) * self.dt >= rule.rest_s

    # The result ----------------------------------------------------------------------
    def finish(self) -> tuple[dict, list]:
        """Close the recording; the episode's summary row (every registered metric, as
        in ``fallbench run``) and its per-link impacts."""
        if self.finished:
            raise RuntimeError("the episode is finished: start a new one (reset)")
        self.finished = True
        sim, runner = self.sim, self.runner
        meta = self.meta
        meta["push_end_s"] = (self.k_end if self.k_end is not None else self.n_total) * self.dt
        meta.update({key: value for key, value in self.trigger.info.items()
                     if key != "trigger"})
        meta.update(controller_info={}, params_source="policy", swing_foot=None,
                    gravity_mps2=sim.gravity_mps2)
        raw = sim.stop_recording()
        n = len(raw.get("time_s", ()))
        raw["push_force_W"] = self.push[:n]
        record = EpisodeRecord(self.robot.link_names, self.robot.joint_names, self.dt,
                               runner.kin.mass_kg, meta, raw, n)
        if self.status == "diverged":
            finite = np.all(np.isfinite(record["joint_vel_radps"]), axis=1)
            record.n = int(np.argmin(finite)) if not finite.all() else n
        record.truncate()
        self.record = record
        row = {"status": self.status, "error": self.error}
        per_link: list = []
        if self.status == "ok" and record.n > 1 and record.time_s[-1] > meta["push_start_s"]:
            per_link = runner._measure(record, sim, SimpleNamespace(swing_foot=None), None,
                                       row, False)
        return row, per_link

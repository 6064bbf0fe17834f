"""Run episodes: settle, push, trigger the controller, record, measure.

The push (:class:`fallbench.run.push.PushProfile`) and the trigger
(:mod:`fallbench.run.triggers`) come from the scenario; the runner evaluates them the same
way for every robot and engine. Times in the summary are from the push start:
``trigger_s`` (NaN if the trigger never fired), ``push_duration_s``, and
``first_contact_time_s``; the episode meta keeps the absolute ``push_start_s``,
``push_end_s`` and ``trigger_s`` (None if it never fired) and, for a lean trigger, the
lean at the trigger (``trigger_lean_deg``).
"""

from __future__ import annotations

import json
import os
import time
import traceback
from dataclasses import dataclass, field

import numpy as np

from fallbench.config.scenario import EpisodeSpec, Scenario
from fallbench.core.controller import Controller
from fallbench.core.intent import LandingIntent, check_landing
from fallbench.core.recording import EpisodeRecord
from fallbench.core.robot import Robot
from fallbench.core.simulator import Simulator
from fallbench.errors import CommandError, DivergenceError, NonFiniteCommandError
from fallbench.metrics.context import EpisodeData
from fallbench.metrics.imu import derive_imu
from fallbench.physics.kinematics import Kinematics
from fallbench.run.push import PushProfile
from fallbench.run.triggers import make_trigger

DIVERGENCE_CHECK_STEPS = 20  # check for a blow-up every this many steps
BULK_STEPS = 500  # longest stretch stepped in one call (then a divergence check)
DEBUG_ENV = "FALLBENCH_DEBUG"  # set: an episode that fails prints its traceback

#: The columns of every row before the metrics, and after them.
IDENTITY_COLUMNS = ("episode_id", "simulator", "robot", "controller", "controller_name",
                    "push_N", "angle_deg", "status")
OUTCOME_COLUMNS = ("landing_as_intended", "landing_detail", "params_source", "swing_foot")
BOOKKEEPING_COLUMNS = ("timestep_s", "wall_s", "error", "controller_info")


def summary_columns(manager) -> list[str]:
    """Every column of ``summary.csv``: identity, the registered metrics, outcome."""
    return [*IDENTITY_COLUMNS, *(m.column for m in manager.metrics()), *OUTCOME_COLUMNS,
            *BOOKKEEPING_COLUMNS]


@dataclass
class EpisodeResult:
    spec: EpisodeSpec
    status: str  # "ok" | "diverged" | "error"
    row: dict
    record: EpisodeRecord | None = None
    per_link: list = field(default_factory=list)
    #: the episode's data files as bytes (suffix -> bytes), when a worker serialised
    #: them (:func:`fallbench.run.tasks.run_episode_files`); the record is then dropped
    files: dict[str, bytes] | None = None
    #: the controller's declared landing intent (JSON), None if it declares none
    intent: dict | None = None


class EpisodeRunner:
    """Runs the episodes of one scenario; one simulator instance per engine is reused."""

    def __init__(self, scenario: Scenario, manager=None):
        from fallbench.core.plugins import get_plugin_manager

        self.scenario = scenario
        self.pm = manager or get_plugin_manager()
        self.robot: Robot = self.pm.robot(scenario.robot)()
        self.kin = Kinematics(self.robot)
        self.base_height_m = self.kin.standing_base_height()
        #: the standing CoM height (m), the robot's yardstick for its thresholds
        self.standing_com_m = float(self.kin.com(self.kin.standing_q())[2])
        self._sims: dict[tuple[str, float], Simulator] = {}

    def simulator(self, name: str, timestep_s: float | None = None) -> Simulator:
        """The (reused) simulator ``name`` at ``timestep_s`` (default: the first one)."""
        dt = self.scenario.timesteps_s[0] if timestep_s is None else timestep_s
        if (name, dt) not in self._sims:
            cls = self.pm.simulator(name)
            self._sims[name, dt] = cls(self.robot, dt, self.scenario.engine.get(name, {}))
        return self._sims[name, dt]

    def controller(self, spec) -> Controller:
        return self.pm.controller(spec.name)(self.robot, spec.params)

    def columns(self) -> list[str]:
        return summary_columns(self.pm)

    def run(self, spec: EpisodeSpec, *, link_poses: bool = True,
            end_at_rest=None) -> EpisodeResult:
        """Simulate one episode and compute its metrics. ``link_poses=False`` skips the
        100 Hz link poses (for recordings and pictures; no metric uses them), which a
        learning trial does not need. ``end_at_rest`` (a
        :class:`fallbench.config.learning.RestSpec`) ends the episode once the robot is at
        rest after the trigger (a learning trial's ``learning.end_at_rest``).

        Every episode gets a row, whatever happens: a diverged or failed episode has its
        reason in ``error`` and its metrics blank (the finite part of a diverged episode
        is kept in its record, not in the row)."""
        wall0 = time.perf_counter()
        row = self._identity(spec)
        record, controller, per_link, intent = None, None, [], None
        try:
            sim = self.simulator(spec.simulator, spec.timestep_s)
            controller = self.controller(spec.controller)
            record, status, error = self._simulate(sim, controller, spec, end_at_rest)
            # What it aimed for, asked after the episode: a controller that chooses its
            # landing when the fall is detected (directional) declares the one it chose.
            intent = controller.intent()
            if intent is not None and not isinstance(intent, LandingIntent):
                raise TypeError(f"controller '{spec.controller.name}': intent() returned "
                                f"{type(intent).__name__}, not a LandingIntent (or None)")
            push_start_s = record.meta["push_start_s"]
            if status == "ok" and record.n > 1 and record.time_s[-1] > push_start_s:
                per_link = self._measure(record, sim, controller, intent, row, link_poses)
        except Exception as exc:  # noqa: BLE001 - one broken episode must not stop a sweep
            status, error = "error", f"{type(exc).__name__}: {exc}"
            if isinstance(exc, CommandError):
                error = f"controller '{spec.controller.display}' sent a bad joint command: {exc}"
            per_link = []
            if os.environ.get(DEBUG_ENV):
                traceback.print_exc()
        intent_json = None
        if controller is not None:
            try:  # a third party's attributes: a broken one is this row's error, not a lost row
                row["params_source"] = str(controller.params_source)
                row["swing_foot"] = controller.swing_foot or ""
                if controller.info:
                    row["controller_info"] = json.dumps(_jsonable(controller.info),
                                                        sort_keys=True)
                intent_json = intent.to_json() if intent else None
            except Exception as exc:  # noqa: BLE001
                status, per_link = "error", []
                row = {k: row[k] for k in (*IDENTITY_COLUMNS, "timestep_s") if k in row}
                error = "; ".join(x for x in (error, f"controller '{spec.controller.name}': "
                                                     f"{type(exc).__name__}: {exc}") if x)
        row["status"] = status
        row["error"] = error
        row["wall_s"] = round(time.perf_counter() - wall0, 3)
        return EpisodeResult(spec, status, {c: row.get(c, "") for c in self.columns()},
                             record, per_link, intent=intent_json)

    def _identity(self, spec: EpisodeSpec) -> dict:
        """The row's columns that name the episode (no outcome yet)."""
        return {"episode_id": spec.episode_id, "simulator": spec.simulator,
                "robot": self.robot.name, "controller": spec.controller.display,
                "controller_name": spec.controller.name, "push_N": spec.push_N,
                "angle_deg": spec.angle_deg, "timestep_s": spec.timestep_s, "error": ""}

    def lost(self, spec: EpisodeSpec, reason: str) -> EpisodeResult:
        """The result of an episode whose task never came back (its worker process died):
        its row, status ``error`` with ``reason``, metrics blank, no data files."""
        row = {**self._identity(spec), "status": "error", "error": reason}
        return EpisodeResult(spec, "error", {c: row.get(c, "") for c in self.columns()},
                             files={})

    def _measure(self, record, sim, controller, intent, row: dict, link_poses: bool) -> list:
        """Derive the record, fill ``row`` with every registered metric and the landing
        verdict; return the per-link impacts."""
        gravity = sim.gravity_mps2
        imu_R = self.kin.derive(record, link_poses=link_poses, gravity_mps2=gravity)
        derive_imu(record, self.robot, gravity, self.kin.imu_up_B, imu_R)
        episode = EpisodeData(record, self.robot, self.kin, gravity, controller.swing_foot,
                              standing_com_m=self.standing_com_m,
                              damage=self.scenario.damage,
                              min_final_com_fraction=self.scenario.report.min_final_com_fraction)
        values: dict = {}
        for entry, compute in self.pm.providers():
            out = compute(episode)
            declared = {c.column for c in entry.columns}
            extra = set(out) - declared
            if extra:
                raise RuntimeError(f"metric '{entry.name}' returned undeclared columns "
                                   f"{sorted(extra)}")
            values.update(out)
        verdict, detail = check_landing(intent, episode.first_contact_s,
                                        record.meta["angle_deg"])
        row.update(values)
        row.update(landing_as_intended=verdict, landing_detail=detail)
        return episode.impacts

    @staticmethod
    def _held_steps(k: int, n_settle: int, n_total: int, trigger, profile, pushing: bool,
                    armed: bool) -> int:
        """How many steps from ``k`` on have the inputs of step ``k``: up to the next
        event (push start, push change, a step where the trigger may fire), at most
        :data:`BULK_STEPS`."""
        j = k - n_settle
        nxt = n_total
        if j < 0:
            nxt = n_settle
        else:
            if armed:
                nxt = min(nxt, n_settle + trigger.next_check(j + 1))
            if pushing:
                nxt = min(nxt, n_settle + profile.constant_until(j))
        return max(1, min(nxt - k, BULK_STEPS))

    def _simulate(self, sim: Simulator, controller: Controller, spec: EpisodeSpec,
                  rest=None):
        """Settle, push, trigger, run; the trigger and the push follow the scenario.

        Step ``k`` integrates from ``k dt`` to ``(k + 1) dt``. The push starts at step
        ``n_settle``. From then on the trigger is asked at the start of every step, with
        the state at that time; when it fires, a steady push stops from that step on and
        the controller's ``trigger`` is called before the step's ``command``. With
        ``rest``, once the trigger has fired and the push is over, the kinetic energy is
        read every ``rest.check_s``; the episode ends when it has stayed under the
        threshold for ``rest.window_s`` with the CoM within ``rest.com_travel_m`` of where
        that stretch began.
        """
        sc = self.scenario
        dt = sim.timestep_s
        n_settle = int(round(sc.settle_s / dt))
        n_total = n_settle + int(round(sc.duration_s / dt))
        push_link = self.robot.link(sc.push.body)
        profile = PushProfile.of(sc.push, spec.push_N, spec.angle_deg, dt)
        trigger = make_trigger(sc.trigger, profile.n_steps, self.kin, self.robot.link("imu"))
        push = np.zeros((n_total, 3))  # recorded as applied during each step
        meta = {
            "simulator": spec.simulator, "robot": self.robot.name,
            "controller": spec.controller.display, "controller_name": spec.controller.name,
            "controller_params": spec.controller.params, "push_N": spec.push_N,
            "angle_deg": spec.angle_deg, "push_body": push_link, "push_kind": sc.push.kind,
            "push_rate_Nps": sc.push.rate_Nps, "push_start_s": n_settle * dt,
            "trigger_kind": sc.trigger.kind, "trigger_s": None, "timestep_s": dt,
        }
        sim.reset(self.base_height_m)
        command = controller.reset(sim)
        if command is not None:
            sim.apply(command)
        sim.start_recording(n_total)
        status, error = "ok", ""
        pushing, applied = True, None  # is the push still on; the force last set (N)
        k_end = None  # the first step without push force
        rest_check = rest_window = 0
        rest_J = 0.0
        if rest is not None:
            rest_check = max(1, int(round(rest.check_s / dt)))
            rest_window = int(round(rest.window_s / dt))
            rest_J = rest.kinetic_energy_J_per_kg * self.kin.mass_kg
        rest_since = None  # the first step of the current stretch at rest
        rest_com = None  # the CoM there
        meta["ended_at_rest_s"] = None
        checked = stepped = 0  # steps known finite by the last check; steps taken
        try:
            k = 0
            while k < n_total:
                watching = rest_check and not pushing and meta["trigger_s"] is not None
                if watching and k % rest_check == 0:
                    state = sim.state()
                    if self.kin.kinetic_energy_J(state) < rest_J:
                        com = self.kin.com(self.kin.q_v_of(state)[0])
                        if (rest_since is None
                                or np.linalg.norm(com - rest_com) > rest.com_travel_m):
                            rest_since, rest_com = k, com  # a new stretch starts here
                        elif k - rest_since >= rest_window:
                            meta["ended_at_rest_s"] = k * dt
                            break
                    else:
                        rest_since = None
                j = k - n_settle  # steps since the push start
                if j >= 0:
                    if meta["trigger_s"] is None and trigger.check(j, sim):
                        meta["trigger_s"] = k * dt
                        if profile.stops_at_trigger:
                            pushing = False
                        fired = True
                    else:
                        fired = False
                    magnitude = profile.magnitude_at(j) if pushing else 0.0
                    if magnitude == 0.0 and k_end is None:
                        k_end, pushing = k, False
                    if magnitude != applied:
                        force_W = magnitude * profile.direction_W
                        sim.set_external_force(push_link, force_W if magnitude else None)
                        applied = magnitude
                        push[k] = force_W
                    elif magnitude:
                        push[k] = push[k - 1]
                    if fired:
                        command = controller.trigger(k * dt, sim)
                        if command is not None:
                            sim.apply(command)
                command = controller.command(k * dt, sim)
                if command is not None:
                    sim.apply(command)
                n = 1
                if command is None and controller.holding:
                    n = self._held_steps(k, n_settle, n_total, trigger, profile, pushing,
                                         meta["trigger_s"] is None)
                    if watching:  # up to the next look at the kinetic energy
                        n = min(n, rest_check - k % rest_check)
                if n == 1:
                    sim.step()
                    stepped = k + 1
                    if k % DIVERGENCE_CHECK_STEPS == 0:
                        sim.check()
                        checked = stepped
                else:  # nothing changes for n steps: one batched call (MuJoCo: rollout)
                    sim.advance(n)
                    stepped = k + n
                    push[k + 1:k + n] = push[k]
                    sim.check()
                    checked = stepped
                k += n
            sim.check()
        except DivergenceError as exc:
            status, error = "diverged", str(exc)
            if exc.time_s is not None and stepped > checked:
                # The runner's clock (an engine may reset its own, as MuJoCo does): the
                # state went bad after the last check that passed.
                error = (f"{exc.reason} between t={checked * dt:.4f} s (the last check "
                         f"that passed) and t={stepped * dt:.4f} s")
            if isinstance(exc, NonFiniteCommandError) and not sim.diverged():
                # The state the controller read was finite: its own fault.
                status = "error"
                error = (f"controller '{spec.controller.display}' sent a non-finite joint "
                         f"command: {exc}")
        meta["push_end_s"] = (k_end if k_end is not None else n_total) * dt
        meta.update({key: value for key, value in trigger.info.items() if key != "trigger"})
        meta["controller_info"] = _jsonable(dict(getattr(controller, "info", {}) or {}))
        meta["params_source"] = controller.params_source
        meta["swing_foot"] = controller.swing_foot
        meta["gravity_mps2"] = sim.gravity_mps2
        raw = sim.stop_recording()
        n = len(raw.get("time_s", ()))
        raw["push_force_W"] = push[:n]
        record = EpisodeRecord(self.robot.link_names, self.robot.joint_names, dt,
                               self.kin.mass_kg, meta, raw, n)
        if status == "diverged":
            # Keep only the finite prefix of the data (for a look at how it went wrong).
            finite = np.all(np.isfinite(record["joint_vel_radps"]), axis=1)
            record.n = int(np.argmin(finite)) if not finite.all() else n
        record.truncate()
        return record, status, error


def _jsonable(value):
    """``value`` with numpy scalars and arrays as plain numbers and lists."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value

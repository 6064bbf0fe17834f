"""Run episodes: settle, push, trigger the controller, record, measure."""

from __future__ import annotations

import json
import time
import traceback
from dataclasses import dataclass, field

import numpy as np

from fallbench.controller import Controller
from fallbench.errors import DivergenceError
from fallbench.kinematics import Kinematics
from fallbench.metrics import episode_metrics
from fallbench.push import push_force_W
from fallbench.recording import EpisodeRecord
from fallbench.robot import Robot
from fallbench.scenario import EpisodeSpec, Scenario
from fallbench.simulator import Simulator

DIVERGENCE_CHECK_STEPS = 20  # check for a blow-up every this many steps

SUMMARY_COLUMNS = [
    "episode_id", "simulator", "robot", "controller", "push_N", "angle_deg", "status",
    "peak_force_N", "peak_force_body", "peak_force_10ms_N", "impulse_Ns", "impulse_non_foot_Ns",
    "max_impact_velocity_mps", "first_contact_body", "first_contact_time_s", "contact_order",
    "peak_hand_force_N", "peak_hand_force_10ms_N", "peak_swing_foot_force_N",
    "peak_swing_foot_force_10ms_N", "max_kinetic_energy_J", "max_kinetic_energy_full_J",
    "initial_com_height_m", "min_com_height_m", "final_com_height_m", "min_potential_energy_J",
    "peak_trunk_accel_mps2", "timestep_s", "wall_s", "error", "controller_info",
]


@dataclass
class EpisodeResult:
    spec: EpisodeSpec
    status: str  # "ok" | "diverged" | "error"
    row: dict
    record: EpisodeRecord | None = None
    per_link: list = field(default_factory=list)


class EpisodeRunner:
    """Runs the episodes of one scenario; one simulator instance per engine is reused."""

    def __init__(self, scenario: Scenario, manager=None):
        from fallbench.plugins import get_plugin_manager

        self.scenario = scenario
        self.pm = manager or get_plugin_manager()
        self.robot: Robot = self.pm.robot(scenario.robot)()
        self.kin = Kinematics(self.robot)
        self.base_height_m = self.kin.standing_base_height()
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

    def run(self, spec: EpisodeSpec) -> EpisodeResult:
        wall0 = time.perf_counter()
        row = {
            "episode_id": spec.episode_id, "simulator": spec.simulator, "robot": self.robot.name,
            "controller": spec.controller.display, "push_N": spec.push_N,
            "angle_deg": spec.angle_deg, "timestep_s": spec.timestep_s, "error": "",
        }
        record = None
        try:
            sim = self.simulator(spec.simulator, spec.timestep_s)
            controller = self.controller(spec.controller)
            record, status, error = self._simulate(sim, controller, spec)
        except Exception as exc:  # noqa: BLE001 - one broken episode must not stop a sweep
            status, error = "error", f"{type(exc).__name__}: {exc}"
            traceback.print_exc()
        per_link = []
        push_start_s = record.meta["push_start_s"] if record is not None else 0.0
        if record is not None and record.n > 1 and record.time_s[-1] > push_start_s:
            self.kin.derive(record)
            metrics = episode_metrics(record, self.robot, self.kin)
            per_link = metrics.pop("per_link")
            row.update(metrics)
        row["status"] = status
        row["error"] = error
        if record is not None and record.meta.get("controller_info"):
            row["controller_info"] = json.dumps(record.meta["controller_info"], sort_keys=True)
        row["wall_s"] = round(time.perf_counter() - wall0, 3)
        return EpisodeResult(spec, status, {c: row.get(c, "") for c in SUMMARY_COLUMNS},
                             record, per_link)

    def _simulate(self, sim: Simulator, controller: Controller, spec: EpisodeSpec):
        sc = self.scenario
        dt = sim.timestep_s
        n_settle = int(round(sc.settle_s / dt))
        n_push = max(1, int(round(sc.push.duration_s / dt)))
        n_total = n_settle + int(round(sc.duration_s / dt))
        push_link = self.robot.link(sc.push.body)
        force_W = push_force_W(spec.push_N, spec.angle_deg)
        push = np.zeros((n_total, 3))
        push[n_settle:n_settle + n_push] = force_W  # recorded as applied during each step
        meta = {
            "simulator": spec.simulator, "robot": self.robot.name,
            "controller": spec.controller.display, "controller_name": spec.controller.name,
            "controller_params": spec.controller.params, "push_N": spec.push_N,
            "angle_deg": spec.angle_deg, "push_body": push_link,
            "push_start_s": n_settle * dt, "push_end_s": (n_settle + n_push) * dt,
            "trigger_s": (n_settle + n_push) * dt, "timestep_s": dt,
        }
        sim.reset(self.base_height_m)
        command = controller.reset(sim)
        if command is not None:
            sim.apply(command)
        sim.start_recording(n_total)
        status, error = "ok", ""
        k_trigger = n_settle + n_push
        try:
            for k in range(n_total):
                if k == n_settle:
                    sim.set_external_force(push_link, force_W)
                elif k == k_trigger:
                    sim.set_external_force(push_link, None)
                    command = controller.trigger(k * dt, sim)
                    if command is not None:
                        sim.apply(command)
                command = controller.command(k * dt, sim)
                if command is not None:
                    sim.apply(command)
                sim.step()
                if k % DIVERGENCE_CHECK_STEPS == 0:
                    sim.check()
            sim.check()
        except DivergenceError as exc:
            status, error = "diverged", str(exc)
        meta["controller_info"] = dict(getattr(controller, "info", {}) or {})
        raw = sim.stop_recording()
        n = len(raw.get("time_s", ()))
        raw["push_force_W"] = push[:n]
        record = EpisodeRecord(self.robot.link_names, self.robot.joint_names, dt,
                               self.kin.mass_kg, meta, raw, n)
        if status == "diverged":
            # Keep only the finite prefix of the data for the metrics.
            finite = np.all(np.isfinite(record["joint_vel_radps"]), axis=1)
            record.n = int(np.argmin(finite)) if not finite.all() else n
        record.truncate()
        return record, status, error

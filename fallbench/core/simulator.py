"""The engine-agnostic simulator interface. Backends live in plugins.

State convention (see :mod:`fallbench.core.recording` for the full statement): world
frame z up, x the robot's initial forward direction; base pose = root link origin and
quaternion (x, y, z, w); base velocities in the world frame; joints in
``robot.joint_names`` order; per-link arrays in ``robot.link_names`` order.

The base class owns the work every backend shares: the checks of the inputs (a
non-finite joint command or force never reaches an engine), the divergence check with
its limits (:data:`DIVERGENCE`), and the recording of an episode. A backend supplies
the engine step (:meth:`Simulator._step`) and the reads: :meth:`Simulator.state`,
:meth:`Simulator.contact_normal_forces`, and, for speed, raw recording
(:meth:`Simulator._allocate`, :meth:`Simulator._record`, :meth:`Simulator._recorded`:
copy the engine's own arrays each step, convert once at the end).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from pydantic import Field

from fallbench.core.params import StrictModel
from fallbench.core.robot import Robot
from fallbench.errors import CommandError, DivergenceError, NonFiniteCommandError


@dataclass(frozen=True)
class DivergenceLimits:
    """A state beyond these is a blow-up: the episode is recorded as ``diverged``."""

    max_linear_speed_mps: float = 100.0  # m/s, the base
    max_joint_speed_radps: float = 1000.0  # rad/s, any joint


DIVERGENCE = DivergenceLimits()
#: The arrays :meth:`Simulator.stop_recording` returns (see :mod:`fallbench.core.recording`).
RECORDED = ("time_s", "base_pos_W", "base_quat_xyzw", "base_linvel_W", "base_angvel_W",
            "joint_pos_rad", "joint_vel_radps", "contact_force_N")


class SimSettings(StrictModel):
    """Settings every backend understands; a backend extends this with its own."""

    gravity_mps2: float = Field(9.81, gt=0, description="magnitude of gravity, along -z")
    friction: float = Field(1.0, gt=0, description="floor-robot Coulomb friction coefficient")

    def timestep_problem(self, timestep_s: float) -> tuple[str, str] | None:
        """``(setting, problem)`` if a setting cannot work at ``timestep_s`` (a backend's
        override: one the engine would silently change); checked with the scenario."""
        return None


@dataclass
class State:
    """A snapshot of the robot's state in fallbench's convention."""

    time_s: float
    base_pos_W: np.ndarray
    base_quat_xyzw: np.ndarray
    base_linvel_W: np.ndarray
    base_angvel_W: np.ndarray
    joint_pos_rad: np.ndarray
    joint_vel_radps: np.ndarray

    def is_finite(self) -> bool:
        return all(np.all(np.isfinite(a)) for a in (
            self.base_pos_W, self.base_quat_xyzw, self.base_linvel_W, self.base_angvel_W,
            self.joint_pos_rad, self.joint_vel_radps))


@dataclass
class JointCommand:
    """Joint-space PD with feedforward: tau = kp (q_des - q) - kd qd + tau_ff, clipped to effort.

    Arrays are in ``robot.joint_names`` order. A backend keeps the last command until a
    new one arrives.
    """

    q_des_rad: np.ndarray
    kp_Nm_per_rad: np.ndarray
    kd_Nms_per_rad: np.ndarray
    tau_ff_Nm: np.ndarray | None = None


class Simulator(ABC):
    """One robot on a flat floor in one physics engine."""

    #: Registered name, e.g. ``"mujoco"``.
    name: ClassVar[str] = "?"
    #: The backend's settings model; scenario ``engine: {<name>: {...}}`` is validated by it.
    Settings: ClassVar[type[SimSettings]] = SimSettings

    def __init__(self, robot: Robot, timestep_s: float, settings: SimSettings | dict | None = None):
        if not (timestep_s > 0 and math.isfinite(timestep_s)):
            raise ValueError("timestep_s must be a finite number > 0")
        self.robot = robot
        self.timestep_s = float(timestep_s)
        if settings is None or isinstance(settings, dict):
            settings = self.Settings.model_validate(settings or {})
        self.settings = settings
        self.link_names = list(robot.link_names)
        self.joint_names = list(robot.joint_names)
        self._rec_k = 0  # rows recorded
        self._rec_n = 0  # rows of the open recording (0: not recording)

    @property
    def gravity_mps2(self) -> float:
        """The magnitude of gravity this engine simulates (along -z)."""
        return float(self.settings.gravity_mps2)

    # Lifecycle ---------------------------------------------------------------------
    @abstractmethod
    def reset(self, base_height_m: float) -> None:
        """Put the robot in its standing posture, at rest, t = 0: the root link's origin at
        ``(0, 0, base_height_m)``, turned ``robot.base_quat_xyzw`` (identity for most
        robots: the robot faces world +x)."""

    def step(self) -> None:
        """Advance one time step (recording it if a recording is open)."""
        self._step()
        k = self._rec_k
        if k < self._rec_n:
            self._record(k)
            self._rec_k = k + 1

    @abstractmethod
    def _step(self) -> None:
        """Advance the engine one time step (the backend's own work)."""

    def advance(self, n_steps: int) -> None:
        """Advance ``n_steps`` steps with every input held (joint command, external force).

        The same as calling :meth:`step` ``n_steps`` times, which is what this default
        does; a backend with batched stepping (MuJoCo's ``rollout``) overrides it.
        """
        for _ in range(n_steps):
            self.step()

    @property
    @abstractmethod
    def time_s(self) -> float:
        """Simulated time since reset."""

    # Inputs ------------------------------------------------------------------------
    def set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        """Apply ``force_W`` (N, world frame) at the link's centre of mass until changed.
        ``None`` removes it."""
        if force_W is not None:
            force_W = np.asarray(force_W, dtype=float).reshape(3)
            if not np.all(np.isfinite(force_W)):
                raise DivergenceError(f"{self.name}: non-finite external force {force_W}",
                                      self.time_s)
        self._set_external_force(link, force_W)

    @abstractmethod
    def _set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        """The backend's part of :meth:`set_external_force` (the force is finite)."""

    def apply(self, command: JointCommand) -> None:
        """Use ``command`` from the next step on. A non-finite command is a divergence:
        it never reaches the engine (MuJoCo, for one, would run on with zeros)."""
        if not isinstance(command, JointCommand):
            raise CommandError(f"a {type(command).__name__}, not a JointCommand (or None)")
        nj = len(self.joint_names)
        for name in ("q_des_rad", "kp_Nm_per_rad", "kd_Nms_per_rad", "tau_ff_Nm"):
            value = getattr(command, name)
            if value is None:
                continue
            if np.shape(value) != (nj,):
                raise CommandError(f"JointCommand.{name} has shape {np.shape(value)}, "
                                   f"expected ({nj},) (one per joint of robot "
                                   f"'{self.robot.name}')")
            if not np.all(np.isfinite(value)):
                raise NonFiniteCommandError(f"{self.name}: non-finite joint command ({name})",
                                            self.time_s)
            if name in ("kp_Nm_per_rad", "kd_Nms_per_rad") and np.any(np.asarray(value) < 0):
                raise CommandError(f"JointCommand.{name} is negative for "
                                   f"{int(np.sum(np.asarray(value) < 0))} joint(s) (smallest "
                                   f"{float(np.min(value)):g}): gains are >= 0")
        self._apply(command)

    @abstractmethod
    def _apply(self, command: JointCommand) -> None:
        """The backend's part of :meth:`apply` (the command is finite, of the right size)."""

    # Outputs -----------------------------------------------------------------------
    @abstractmethod
    def state(self) -> State:
        """The current state (copies, in fallbench's convention)."""

    @abstractmethod
    def contact_normal_forces(self) -> np.ndarray:
        """Ground normal force (N) on each link during the last step, ``link_names`` order."""

    @abstractmethod
    def com_pos_W(self) -> np.ndarray:
        """The engine's own whole-body centre of mass (m)."""

    @abstractmethod
    def total_mass_kg(self) -> float:
        """The engine's own total mass of the robot."""

    @abstractmethod
    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (m) and quaternion (x, y, z, w) of a link's frame."""

    @abstractmethod
    def report(self) -> dict[str, Any]:
        """What was used: time step, gravity, friction, contact model, solver, versions."""

    # Divergence --------------------------------------------------------------------
    def _speeds(self) -> tuple[float, float, float]:
        """``(max |base linear velocity| m/s, max |joint velocity| rad/s, s)`` where ``s``
        is any sum over the rest of the state (non-finite if any of it is). Backends
        override this with a cheap read of their own arrays."""
        st = self.state()
        rest = float(np.sum(st.base_pos_W) + np.sum(st.base_quat_xyzw)
                     + np.sum(st.base_angvel_W) + np.sum(st.joint_pos_rad))
        return (float(np.max(np.abs(st.base_linvel_W))),
                float(np.max(np.abs(st.joint_vel_radps), initial=0.0)), rest)

    def _engine_warning(self) -> str | None:
        """A backend's own report of an unstable state (MuJoCo's bad accelerations)."""
        return None

    def diverged(self) -> str | None:
        """A reason if the state is non-finite or beyond :data:`DIVERGENCE`, else None."""
        warning = self._engine_warning()
        if warning:
            return warning
        base, joint, rest = self._speeds()
        if not math.isfinite(base + joint + rest):
            return "non-finite state"
        if base > DIVERGENCE.max_linear_speed_mps:
            return f"base speed above {DIVERGENCE.max_linear_speed_mps:g} m/s"
        if joint > DIVERGENCE.max_joint_speed_radps:
            return f"joint speed above {DIVERGENCE.max_joint_speed_radps:g} rad/s"
        return None

    def check(self) -> None:
        """Raise :class:`DivergenceError` if :meth:`diverged`."""
        reason = self.diverged()
        if reason:
            raise DivergenceError(f"{self.name}: {reason}", self.time_s)

    # Recording -----------------------------------------------------------------------
    def start_recording(self, n_steps: int) -> None:
        """Record the next ``n_steps`` steps (the rows :meth:`stop_recording` returns)."""
        self._allocate(int(n_steps))
        self._rec_k, self._rec_n = 0, int(n_steps)

    def stop_recording(self) -> dict[str, np.ndarray]:
        """Close the recording; return its rows as the arrays of :data:`RECORDED`."""
        n = self._rec_k
        out = self._recorded(n)
        self._rec_k = self._rec_n = 0
        nj, nl = len(self.joint_names), len(self.link_names)
        shapes = {"time_s": (n,), "base_pos_W": (n, 3), "base_quat_xyzw": (n, 4),
                  "base_linvel_W": (n, 3), "base_angvel_W": (n, 3), "joint_pos_rad": (n, nj),
                  "joint_vel_radps": (n, nj), "contact_force_N": (n, nl)}
        wrong = [f"{k} {np.shape(out.get(k))} (expected {s})" for k, s in shapes.items()
                 if np.shape(out.get(k)) != s]
        if wrong:
            raise RuntimeError(f"{self.name}: recording has wrong arrays: {'; '.join(wrong)}")
        if np.shape(out.get("joint_torque_Nm")) != (n, nj):  # optional: NaN if not reported
            out["joint_torque_Nm"] = np.full((n, nj), np.nan)
        return out

    def joint_torques(self) -> np.ndarray:
        """The actuator torques of the last step (N m, ``joint_names`` order): the PD
        output clipped to the effort limits. NaN where the backend does not report it."""
        return np.full(len(self.joint_names), np.nan)

    # The generic, slow recording through state(); backends override all three.
    def _allocate(self, n_steps: int) -> None:
        nj, nl = len(self.joint_names), len(self.link_names)
        self._rows = {
            "time_s": np.full(n_steps, np.nan),
            "base_pos_W": np.full((n_steps, 3), np.nan),
            "base_quat_xyzw": np.full((n_steps, 4), np.nan),
            "base_linvel_W": np.full((n_steps, 3), np.nan),
            "base_angvel_W": np.full((n_steps, 3), np.nan),
            "joint_pos_rad": np.full((n_steps, nj), np.nan),
            "joint_vel_radps": np.full((n_steps, nj), np.nan),
            "contact_force_N": np.full((n_steps, nl), np.nan),
            "joint_torque_Nm": np.full((n_steps, nj), np.nan),
        }

    def _record(self, k: int) -> None:
        """Copy the step just taken into row ``k`` of the recording."""
        st, rows = self.state(), self._rows
        rows["time_s"][k] = st.time_s
        rows["base_pos_W"][k] = st.base_pos_W
        rows["base_quat_xyzw"][k] = st.base_quat_xyzw
        rows["base_linvel_W"][k] = st.base_linvel_W
        rows["base_angvel_W"][k] = st.base_angvel_W
        rows["joint_pos_rad"][k] = st.joint_pos_rad
        rows["joint_vel_radps"][k] = st.joint_vel_radps
        rows["contact_force_N"][k] = self.contact_normal_forces()
        rows["joint_torque_Nm"][k] = self.joint_torques()

    def _recorded(self, n: int) -> dict[str, np.ndarray]:
        """The first ``n`` rows, in fallbench's convention."""
        return {key: value[:n] for key, value in self._rows.items()}

    def close(self) -> None:  # noqa: B027 - optional hook, nothing to release by default
        """Release engine resources."""

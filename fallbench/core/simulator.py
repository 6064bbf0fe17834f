"""The engine-agnostic simulator interface. Backends live in plugins.

State convention (see :mod:`fallbench.run.recording` for the full statement): world frame
z up, x the robot's initial forward direction; base pose = root link origin and
quaternion (x, y, z, w); base velocities in the world frame; joints in
``robot.joint_names`` order; per-link arrays in ``robot.link_names`` order.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from fallbench.core.robot import Robot
from fallbench.errors import DivergenceError

#: A state whose speeds exceed these is treated as a blow-up.
MAX_LINEAR_SPEED_MPS = 100.0  # m/s
MAX_JOINT_SPEED_RADPS = 1000.0  # rad/s


class SimSettings(BaseModel):
    """Settings every backend understands; a backend extends this with its own."""

    model_config = ConfigDict(extra="forbid")
    gravity_mps2: float = Field(9.81, gt=0, description="magnitude of gravity, along -z")
    friction: float = Field(1.0, gt=0, description="floor-robot Coulomb friction coefficient")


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
        if timestep_s <= 0:
            raise ValueError("timestep_s must be > 0")
        self.robot = robot
        self.timestep_s = float(timestep_s)
        if settings is None or isinstance(settings, dict):
            settings = self.Settings.model_validate(settings or {})
        self.settings = settings
        self.link_names = list(robot.link_names)
        self.joint_names = list(robot.joint_names)
        self._rec: dict[str, np.ndarray] | None = None
        self._rec_k = 0

    # Lifecycle ---------------------------------------------------------------------
    @abstractmethod
    def reset(self, base_height_m: float) -> None:
        """Put the robot in its standing posture, base at ``base_height_m``, at rest, t = 0."""

    @abstractmethod
    def step(self) -> None:
        """Advance one time step (recording the step if a recording is open)."""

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
    @abstractmethod
    def set_external_force(self, link: str, force_W: np.ndarray | None) -> None:
        """Apply ``force_W`` (N, world frame) at the link's centre of mass until changed.
        ``None`` removes it."""

    @abstractmethod
    def apply(self, command: JointCommand) -> None:
        """Use ``command`` from the next step on."""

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

    def diverged(self) -> str | None:
        """A reason if the state is non-finite or exploding, else ``None``. Cheap."""
        st = self.state()
        if not st.is_finite():
            return "non-finite state"
        if np.max(np.abs(st.base_linvel_W)) > MAX_LINEAR_SPEED_MPS:
            return "base speed above 100 m/s"
        if np.max(np.abs(st.joint_vel_radps), initial=0.0) > MAX_JOINT_SPEED_RADPS:
            return "joint speed above 1000 rad/s"
        return None

    def check(self) -> None:
        """Raise :class:`DivergenceError` if :meth:`diverged`."""
        reason = self.diverged()
        if reason:
            raise DivergenceError(f"{self.name}: {reason}", self.time_s)

    # Recording -----------------------------------------------------------------------
    # Backends may override these with faster raw-buffer versions; the result must be the
    # canonical arrays of :data:`fallbench.run.recording.RAW_FIELDS` (without push_force_W).
    def start_recording(self, n_steps: int) -> None:
        nj, nl = len(self.joint_names), len(self.link_names)
        self._rec = {
            "time_s": np.full(n_steps, np.nan),
            "base_pos_W": np.full((n_steps, 3), np.nan),
            "base_quat_xyzw": np.full((n_steps, 4), np.nan),
            "base_linvel_W": np.full((n_steps, 3), np.nan),
            "base_angvel_W": np.full((n_steps, 3), np.nan),
            "joint_pos_rad": np.full((n_steps, nj), np.nan),
            "joint_vel_radps": np.full((n_steps, nj), np.nan),
            "contact_force_N": np.full((n_steps, nl), np.nan),
        }
        self._rec_k = 0

    def _record(self) -> None:
        """Append the current step to the open recording (generic, slow path)."""
        if self._rec is None or self._rec_k >= len(self._rec["time_s"]):
            return
        k, st = self._rec_k, self.state()
        rec = self._rec
        rec["time_s"][k] = st.time_s
        rec["base_pos_W"][k] = st.base_pos_W
        rec["base_quat_xyzw"][k] = st.base_quat_xyzw
        rec["base_linvel_W"][k] = st.base_linvel_W
        rec["base_angvel_W"][k] = st.base_angvel_W
        rec["joint_pos_rad"][k] = st.joint_pos_rad
        rec["joint_vel_radps"][k] = st.joint_vel_radps
        rec["contact_force_N"][k] = self.contact_normal_forces()
        self._rec_k += 1

    def stop_recording(self) -> dict[str, np.ndarray]:
        """Close the recording; return the recorded rows."""
        rec, n = self._rec or {}, self._rec_k
        self._rec = None
        return {key: value[:n] for key, value in rec.items()}

    def close(self) -> None:  # noqa: B027 - optional hook, nothing to release by default
        """Release engine resources."""

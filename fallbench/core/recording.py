"""Per-step episode data in preallocated arrays, and its compact on-disk form.

Conventions (the same for every engine):

- World frame W: z up, x the robot's initial forward direction, origin on the floor.
- ``base_pos_W``: the root link's origin; ``base_quat_xyzw``: its orientation (x, y, z, w).
- ``base_linvel_W`` / ``base_angvel_W``: the root origin's linear and the root's angular
  velocity, both expressed in W.
- ``joint_pos_rad`` / ``joint_vel_radps``: actuated joints in ``joint_names`` order.
- ``contact_force_N[k, i]``: ground normal force on link ``link_names[i]`` during step k.
- ``joint_torque_Nm[k, j]``: the actuator torque of joint ``joint_names[j]`` during step k:
  the PD law's output clipped to the URDF effort (the mean over an engine's substeps),
  without passive joint damping; NaN where a backend does not report it.
- Row k is the state at ``time_s[k]``, after step k was integrated.

Derived quantities (CoM, energies, link poses) are filled in afterwards from the joint
state by :mod:`fallbench.physics.kinematics`, so they mean the same on every engine.
The bulky ones that no metric reads (every link's pose and velocity, one row per step,
NaN between the 100 Hz pose rows) are *lazy*: computed the first time they are read or
saved, so a learning trial or a metrics-only run never builds them.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fallbench.fileio import atomic_write_bytes

RAW_FIELDS = (
    "time_s",
    "base_pos_W",
    "base_quat_xyzw",
    "base_linvel_W",
    "base_angvel_W",
    "joint_pos_rad",
    "joint_vel_radps",
    "contact_force_N",
    "joint_torque_Nm",
    "push_force_W",
)
DERIVED_FIELDS = (
    "com_pos_W",
    "com_vel_W",
    "ke_com_J",
    "ke_full_J",
    "pe_J",
    "link_pos_W",
    "link_quat_xyzw",
    "link_vel_W",  # m/s, each link frame's origin, world frame, at the pose rows (100 Hz)
    "imu_vel_W",  # m/s, IMU link origin, world frame (every step; link_vel_W has it too)
    "imu_acc_W",  # m/s^2, IMU link origin, world frame, gravity excluded (10 ms average)
    "imu_specific_force_B",  # m/s^2, the accelerometer reading, IMU frame, +g up at rest
    "imu_tilt_deg",  # deg, angle between the IMU's z axis and world z
)


@dataclass
class EpisodeRecord:
    """Everything recorded in one episode. Arrays have one row per step."""

    link_names: list[str]
    joint_names: list[str]
    timestep_s: float
    mass_kg: float
    meta: dict = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    n: int = 0
    #: Derived arrays not built yet: key -> a function that builds it (see the module).
    lazy: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def allocate(
        cls, link_names: list[str], joint_names: list[str], timestep_s: float,
        mass_kg: float, n_steps: int, meta: dict | None = None,
    ) -> EpisodeRecord:
        nl, nj = len(link_names), len(joint_names)
        shapes = {
            "time_s": (n_steps,),
            "base_pos_W": (n_steps, 3),
            "base_quat_xyzw": (n_steps, 4),
            "base_linvel_W": (n_steps, 3),
            "base_angvel_W": (n_steps, 3),
            "joint_pos_rad": (n_steps, nj),
            "joint_vel_radps": (n_steps, nj),
            "contact_force_N": (n_steps, nl),
            "joint_torque_Nm": (n_steps, nj),
            "push_force_W": (n_steps, 3),
        }
        arrays = {k: np.full(s, np.nan) for k, s in shapes.items()}
        return cls(list(link_names), list(joint_names), timestep_s, mass_kg, dict(meta or {}),
                   arrays, 0)

    def __getitem__(self, key: str) -> np.ndarray:
        if key in RAW_FIELDS:
            return self.arrays[key][: self.n]
        if key not in self.arrays and key in self.lazy:
            self.arrays[key] = self.lazy.pop(key)()
        return self.arrays[key]

    def __contains__(self, key: str) -> bool:
        return key in self.arrays or key in self.lazy

    def set_lazy(self, key: str, build) -> None:
        """Register a derived array that ``build()`` computes when it is first read."""
        self.arrays.pop(key, None)
        self.lazy[key] = build

    def materialise(self) -> None:
        """Build every lazy array now (before saving, or sending to another process)."""
        for key in list(self.lazy):
            self[key]

    def __getstate__(self) -> dict:
        self.materialise()  # the builders are closures over this process's models
        return dict(self.__dict__)

    @property
    def time_s(self) -> np.ndarray:
        return self["time_s"]

    def link_index(self, link: str) -> int:
        return self.link_names.index(link)

    def truncate(self) -> None:
        """Drop unused preallocated rows (after an early stop or a divergence)."""
        for key in RAW_FIELDS:
            self.arrays[key] = self.arrays[key][: self.n]

    # Storage ---------------------------------------------------------------------
    def npz_bytes(self) -> bytes:
        """The compressed ``.npz`` form (float32 for the bulky arrays), as bytes: a worker
        can serialise an episode and leave only the writing to the driver."""
        self.truncate()
        self.materialise()
        header = {
            "link_names": self.link_names,
            "joint_names": self.joint_names,
            "timestep_s": self.timestep_s,
            "mass_kg": self.mass_kg,
            "meta": self.meta,
        }
        out = {"header": np.array(json.dumps(header))}
        order = {key: i for i, key in enumerate(RAW_FIELDS + DERIVED_FIELDS)}
        for key in sorted(self.arrays, key=lambda k: order.get(k, len(order))):
            value = self.arrays[key]
            bulky = value.ndim >= 2 and key not in ("base_pos_W", "base_quat_xyzw")
            with np.errstate(over="ignore"):  # a diverged episode's huge values: inf
                out[key] = value.astype(np.float32) if bulky else value
        # An .npz is a zip of .npy files. The state arrays hardly compress (to ~88 %) and
        # deflating them was most of the time, so only the mostly-NaN or zero arrays
        # (contacts, link poses at 100 Hz) are deflated: 11 ms instead of 52 ms for a
        # 3.5 s episode, 10 % larger. A fixed timestamp makes the bytes reproducible.
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", allowZip64=True) as archive:
            for key, value in out.items():
                npy = io.BytesIO()
                np.lib.format.write_array(npy, np.asanyarray(value), allow_pickle=False)
                entry = zipfile.ZipInfo(f"{key}.npy", date_time=_ZIP_TIME)
                sparse = value.dtype.kind == "f" and _mostly_empty(value)
                archive.writestr(entry, npy.getvalue(), compresslevel=1 if sparse else None,
                                 compress_type=zipfile.ZIP_DEFLATED if sparse
                                 else zipfile.ZIP_STORED)
        return buffer.getvalue()

    def save(self, path: str | Path) -> None:
        """Write :meth:`npz_bytes` to ``path`` (atomically: tmp file, then rename)."""
        atomic_write_bytes(path, self.npz_bytes())

    @classmethod
    def load(cls, path: str | Path) -> EpisodeRecord:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            arrays = {k: data[k].astype(np.float64) for k in data.files if k != "header"}
        n = len(arrays["time_s"])
        return cls(header["link_names"], header["joint_names"], header["timestep_s"],
                   header["mass_kg"], header["meta"], arrays, n)


_ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # the zip format's earliest date


def _mostly_empty(a: np.ndarray) -> bool:
    """More than half of the values are NaN or exactly zero."""
    return a.size > 0 and int(np.count_nonzero(np.isnan(a) | (a == 0))) > a.size // 2


def frame_indices(time_s: np.ndarray, frame_period_s: float) -> np.ndarray:
    """Indices of the first sample in each ``frame_period_s`` bin, plus the last sample."""
    n = len(time_s)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    if frame_period_s <= 0:
        return np.arange(n)
    bins = np.floor((time_s - time_s[0]) / frame_period_s + 1e-6).astype(np.int64)
    idx = np.flatnonzero(np.diff(bins, prepend=bins[0] - 1) != 0)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx

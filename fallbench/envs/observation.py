"""What a fall policy senses and how its actions reach the joints: one module, shared by
:class:`fallbench.envs.FallEnv` and the ``policy`` controller, so a policy trained in
the environment runs identically in ``fallbench run``.

Everything is read through the core interfaces (:class:`~fallbench.core.simulator.Simulator`
``state()`` and ``contact_normal_forces()``, the engine-independent pinocchio model of
:class:`~fallbench.physics.kinematics.Kinematics`), so it is the same on every engine.
The entries and their units: :mod:`fallbench.envs.layout`.

Timing: call :meth:`ObservationBuilder.sample` at the start of a physics step (the state
after the previous step) for every step the accelerometer may need (:meth:`needs_sample`),
and :meth:`ObservationBuilder.observe` at a control tick, after that step's sample.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from fallbench.core.robot import Robot
from fallbench.core.simulator import DIVERGENCE, JointCommand, Simulator
from fallbench.envs.layout import JOINT_ENTRIES, SCALAR_ENTRIES, VECTOR_ENTRIES, PolicyLayout
from fallbench.errors import InputError
from fallbench.metrics.impacts import WINDOW_S
from fallbench.physics.kinematics import Kinematics

#: A foot is in contact when its links take more than this fraction of the robot's weight.
CONTACT_FRACTION = 0.01
#: The observation's bounds (every value is clipped to them): beyond a joint's URDF limits
#: by this much (rad), and the speeds and accelerations no episode reaches undiverged.
JOINT_MARGIN_RAD = 0.5
MAX_JOINT_SPEED_RADPS = DIVERGENCE.max_joint_speed_radps
MAX_ANGULAR_SPEED_RADPS = 1000.0
MAX_ACCEL_MPS2 = 1.0e4
MAX_TIME_S = 3600.0


#: A policy acts at its control_rate_Hz to within this fraction, or is refused.
RATE_TOLERANCE = 0.01


def control_period_steps(layout: PolicyLayout, timestep_s: float) -> int:
    """Physics steps per control period: a whole number, so the rate must be one the
    time step can keep (to :data:`RATE_TOLERANCE`), else :class:`InputError`."""
    requested = layout.control_rate_Hz
    period = max(1, int(round(1.0 / (requested * timestep_s))))
    used = 1.0 / (period * timestep_s)
    if abs(used - requested) > RATE_TOLERANCE * requested:
        raise InputError(
            f"control_rate_Hz: {requested:g} Hz is not a whole number of {timestep_s:g} s "
            f"engine steps (it would act at {used:g} Hz): give {used:g} Hz, or another "
            "time step")
    return period


def accel_window_steps(timestep_s: float) -> int:
    """Physics steps of the accelerometer's window (10 ms, the metrics' window)."""
    return max(1, int(round(WINDOW_S / timestep_s)))


class ObservationBuilder:
    """Builds the observation vector of a layout from a simulator (see the module)."""

    def __init__(self, robot: Robot, kin: Kinematics, layout: PolicyLayout, timestep_s: float):
        self.robot, self.kin, self.layout = robot, kin, layout
        self.dt = float(timestep_s)
        self.window = accel_window_steps(self.dt)
        self.period = control_period_steps(layout, self.dt)
        self.imu_fid = kin.frame_ids[robot.link_names.index(robot.link("imu"))]
        nj = len(robot.joint_names)
        self._feet = [[robot.link_names.index(x) for x in robot.role_links(f"{side}_foot")]
                      for side in ("left", "right")]
        self._contact_N = CONTACT_FRACTION * robot.total_mass_kg * 9.81
        self.low_action, self.high_action = action_bounds(robot, layout)
        # The full sensor vector: q, qd, quat, gravity, gyro, accel, contacts, t, action.
        offsets, k = {}, 0
        for quantity, size in (("joint_pos_rad", nj), ("joint_vel_radps", nj),
                               *((q, len(c)) for q, c in VECTOR_ENTRIES.items()),
                               ("time_since_trigger_s", 1),
                               ("previous_action", len(layout.action))):
            offsets[quantity] = k
            k += size
        self._size = k
        index = []
        for entry in layout.observation:
            quantity, _, component = entry.partition("/")
            base = offsets[quantity]
            if quantity in SCALAR_ENTRIES:
                index.append(base)
            elif quantity in VECTOR_ENTRIES:
                index.append(base + VECTOR_ENTRIES[quantity].index(component))
            elif quantity == "previous_action":
                index.append(base + layout.action.index(component))
            else:
                assert quantity in JOINT_ENTRIES
                index.append(base + robot.joint_names.index(component))
        self.index = np.array(index, int)
        low, high = self._full_bounds(robot, layout)
        self.low = low[self.index].astype(np.float32)
        self.high = high[self.index].astype(np.float32)
        self.reset()

    def _full_bounds(self, robot: Robot, layout: PolicyLayout) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of the full sensor vector (see :data:`JOINT_MARGIN_RAD` and below)."""
        urdf = robot.urdf
        lim = np.array([[urdf.joint(j).lower_rad, urdf.joint(j).upper_rad]
                        for j in robot.joint_names], float)
        lim = np.where(np.isfinite(lim), lim, np.sign(lim) * 1.0e3)
        act_low, act_high = action_bounds(robot, layout)
        nj = len(robot.joint_names)
        low = np.concatenate([lim[:, 0] - JOINT_MARGIN_RAD, np.full(nj, -MAX_JOINT_SPEED_RADPS),
                              -np.ones(4), -np.ones(3), np.full(3, -MAX_ANGULAR_SPEED_RADPS),
                              np.full(3, -MAX_ACCEL_MPS2), np.zeros(2), [0.0], act_low])
        high = np.concatenate([lim[:, 1] + JOINT_MARGIN_RAD, np.full(nj, MAX_JOINT_SPEED_RADPS),
                               np.ones(4), np.ones(3), np.full(3, MAX_ANGULAR_SPEED_RADPS),
                               np.full(3, MAX_ACCEL_MPS2), np.ones(2), [MAX_TIME_S], act_high])
        return low, high

    @property
    def size(self) -> int:
        return len(self.index)

    def set_action(self, action: np.ndarray) -> None:
        """The policy's action of this tick (the next observations' ``previous_action``),
        clipped to the action bounds."""
        self.previous_action = np.clip(np.asarray(action, float).reshape(-1),
                                       self.low_action, self.high_action)

    def reset(self) -> None:
        """A new episode: no samples, no previous action."""
        self._samples: dict[int, np.ndarray] = {}
        self.previous_action = np.zeros(len(self.layout.action))
        self.trigger_step: int | None = None

    # Sampling ----------------------------------------------------------------------
    def needs_sample(self, k: int) -> bool:
        """Whether step ``k`` must be sampled: every step until the trigger (its time is
        not known in advance), then the control ticks and the start of their
        accelerometer windows."""
        t0 = self.trigger_step
        if t0 is None or k < t0:
            return True
        return (k - t0) % self.period == 0 or (
            k + self.window >= t0 and (k + self.window - t0) % self.period == 0)

    def sample(self, sim: Simulator, k: int) -> None:
        """Read the IMU link's velocity at the start of step ``k`` (kept for the
        accelerometer; samples older than its window are dropped)."""
        if k in self._samples:
            return
        q, v = self.kin.q_v_of(sim.state())
        model, data = self.kin.model, self.kin.data
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacement(model, data, self.imu_fid)
        twist = pin.getFrameVelocity(model, data, self.imu_fid,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        self._samples[k] = twist.linear.copy()
        for old in [s for s in self._samples if s < k - self.window]:
            del self._samples[old]

    # Observing ---------------------------------------------------------------------
    def observe(self, sim: Simulator, k: int) -> np.ndarray:
        """The observation at the start of step ``k`` (float32, the layout's order)."""
        self.sample(sim, k)
        st = sim.state()
        q, v = self.kin.q_v_of(st)
        model, data = self.kin.model, self.kin.data
        pin.forwardKinematics(model, data, q, v)
        placement = pin.updateFramePlacement(model, data, self.imu_fid)
        R = placement.rotation  # R_W_imu
        gyro_B = pin.getFrameVelocity(model, data, self.imu_fid,
                                      pin.ReferenceFrame.LOCAL).angular
        quat = pin.Quaternion(R).coeffs().copy()  # x, y, z, w
        if quat[3] < 0:
            quat = -quat
        oldest = min(self._samples)
        k0 = k - self.window if (k - self.window) in self._samples else oldest
        span_s = (k - k0) * self.dt
        acc_W = (self._samples[k] - self._samples[k0]) / span_s if span_s > 0 else np.zeros(3)
        g_W = np.array([0.0, 0.0, -sim.gravity_mps2])
        forces = sim.contact_normal_forces()
        contact = [float(forces[links].sum() > self._contact_N) if links else 0.0
                   for links in self._feet]
        t_since = 0.0 if self.trigger_step is None else (k - self.trigger_step) * self.dt
        full = np.concatenate([
            st.joint_pos_rad, st.joint_vel_radps, quat, R.T @ np.array([0.0, 0.0, -1.0]),
            gyro_B, R.T @ (acc_W - g_W), contact, [t_since], self.previous_action])
        return np.clip(full[self.index], self.low, self.high).astype(np.float32)


def action_bounds(robot: Robot, layout: PolicyLayout) -> tuple[np.ndarray, np.ndarray]:
    """The action space's bounds: [-1, 1] in offset mode, the joints' URDF limits in
    absolute mode."""
    n = len(layout.action)
    if layout.action_mode == "offset":
        return -np.ones(n), np.ones(n)
    urdf = robot.urdf
    return (np.array([urdf.joint(j).lower_rad for j in layout.action]),
            np.array([urdf.joint(j).upper_rad for j in layout.action]))


class ActionMap:
    """Actions of a layout -> the :class:`JointCommand` (the robot's PD gains)."""

    def __init__(self, robot: Robot, layout: PolicyLayout, q_stand: np.ndarray,
                 kp: np.ndarray, kd: np.ndarray):
        self.layout = layout
        self.idx = np.array([robot.joint_names.index(j) for j in layout.action], int)
        self.q_stand = np.asarray(q_stand, float)
        self.kp, self.kd = np.asarray(kp, float), np.asarray(kd, float)
        urdf = robot.urdf
        self.lower = np.array([urdf.joint(j).lower_rad for j in layout.action])
        self.upper = np.array([urdf.joint(j).upper_rad for j in layout.action])

    def targets(self, action: np.ndarray) -> np.ndarray:
        """Joint position targets (rad, every joint) for ``action``."""
        a = np.asarray(action, float).reshape(-1)
        if a.shape != self.idx.shape:
            raise ValueError(f"an action has {len(self.idx)} values (the layout's action); "
                             f"got {a.size}")
        a = np.where(np.isfinite(a), a, 0.0)  # a policy's NaN holds the standing posture
        if self.layout.action_mode == "offset":
            target = self.q_stand[self.idx] + self.layout.action_scale_rad * np.clip(a, -1, 1)
        else:
            target = a
        q = self.q_stand.copy()
        q[self.idx] = np.clip(target, self.lower, self.upper)
        return q

    def command(self, action: np.ndarray) -> JointCommand:
        return JointCommand(self.targets(action), self.kp.copy(), self.kd.copy())

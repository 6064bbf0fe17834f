"""The declared observation and action layout of a fall policy (docs/policies.md).

A layout names every value a policy reads and writes, in order, so a policy trained
anywhere runs in ``fallbench run`` (the ``policy`` controller) and in
:class:`fallbench.envs.FallEnv` alike, and a mismatch is found before anything runs.

Observation entries, ``<quantity>/<component>`` (units in the name; frames: W is the
world frame, z up; B is the IMU link's frame, the robot's ``imu`` role):

=============================  ======================================================
``joint_pos_rad/<joint>``      the joint's position (rad)
``joint_vel_radps/<joint>``    its velocity (rad/s)
``imu_quat_xyzw/x|y|z|w``      the IMU link's orientation in W (quaternion, w >= 0)
``imu_gravity_B/x|y|z``        the unit vector of gravity (down) in B
``imu_angvel_radps_B/x|y|z``   the gyroscope: the IMU link's angular velocity in B
``imu_accel_mps2_B/x|y|z``     the accelerometer: specific force in B over the trailing
                               10 ms, ``R^T ((v(t) - v(t - 10 ms)) / 10 ms - g_W)``
                               (+g along B's up axis at rest)
``foot_contact/left|right``    1.0 if the foot's links took a normal force above 1 %
                               of the robot's weight during the last step, else 0.0
``time_since_trigger_s``       the time since the controller was triggered (s)
``previous_action/<joint>``    the policy's last action for that joint (0 at first)
=============================  ======================================================

Every value is clipped to the observation space's bounds (the joint's URDF limits
+- 0.5 rad; speeds of 1000 rad/s; accelerations of 1e4 m/s^2; the action bounds).

Actions are one value per joint of ``action`` (joint names), turned into joint
position targets tracked by the robot's own PD gains
(:class:`fallbench.envs.observation.ActionMap`):

- ``action_mode: offset`` (default): ``q_des = q_stand + action_scale_rad * clip(a, -1, 1)``;
  an action of 0 holds the standing posture;
- ``action_mode: absolute``: ``q_des = a`` (rad).

Either way the target is clipped to the joint's URDF limits; joints not in ``action``
hold the standing posture. The policy acts at ``control_rate_Hz`` from the trigger on
(the action is held in between), the first action at the trigger itself.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

from pydantic import Field, ValidationError

from fallbench.core.params import StrictModel
from fallbench.core.robot import Robot
from fallbench.core.validation import format_validation_error
from fallbench.errors import InputError

#: The components of the fixed-size observation quantities.
VECTOR_ENTRIES = {
    "imu_quat_xyzw": ("x", "y", "z", "w"),
    "imu_gravity_B": ("x", "y", "z"),
    "imu_angvel_radps_B": ("x", "y", "z"),
    "imu_accel_mps2_B": ("x", "y", "z"),
    "foot_contact": ("left", "right"),
}
#: Quantities with one entry per joint.
JOINT_ENTRIES = ("joint_pos_rad", "joint_vel_radps", "previous_action")
SCALAR_ENTRIES = ("time_since_trigger_s",)
DEFAULT_CONTROL_RATE_HZ = 50.0
DEFAULT_ACTION_SCALE_RAD = 1.0
#: Where a layout's sidecar file lives, beside its ONNX model.
SIDECAR_SUFFIX = ".layout.json"


class PolicyLayout(StrictModel):
    """What a policy reads and writes, and how often (see the module docstring)."""

    observation: list[str] = Field(min_length=1, description="observation entries, in order")
    action: list[str] = Field(min_length=1, description="the joints the actions command, "
                              "in order")
    control_rate_Hz: float = Field(DEFAULT_CONTROL_RATE_HZ, gt=0, le=10_000,
                                   description="how often the policy acts (Hz)")
    action_mode: Literal["offset", "absolute"] = Field(
        "offset", description="offset: q_stand + action_scale_rad * clip(a, -1, 1); "
        "absolute: the target in rad")
    action_scale_rad: float = Field(DEFAULT_ACTION_SCALE_RAD, gt=0, le=10.0,
                                    description="offset mode: the target change (rad) of "
                                    "an action of 1")

    def problems(self, robot: Robot) -> list[tuple[str, str]]:
        """``(field, problem)`` for every entry this robot does not have."""
        out = []
        joints = set(robot.joint_names)
        for i, entry in enumerate(self.observation):
            problem = entry_problem(entry, joints, self.action)
            if problem:
                out.append((f"observation[{i}]", problem))
        for i, joint in enumerate(self.action):
            if joint not in joints:
                out.append((f"action[{i}]", f"robot {robot.name} has no joint '{joint}'"))
        for field, names in (("observation", self.observation), ("action", self.action)):
            dup = sorted({x for x in names if names.count(x) > 1})
            if dup:
                out.append((field, f"entries repeat: {', '.join(dup)}"))
        return out

    def check(self, robot: Robot, source: str) -> None:
        """Raise :class:`InputError` (one line) on the first problem with ``robot``."""
        problems = self.problems(robot)
        if problems:
            field, problem = problems[0]
            raise InputError.at(source, field, problem)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.model_dump(mode="json"), indent=1) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path) -> PolicyLayout:
        """Read a layout file (JSON; YAML is accepted too); errors name the file."""
        from fallbench.yamlio import load_yaml

        path = Path(path)
        if not path.is_file():
            raise InputError.at(str(path), "-", "no such layout file (write one with "
                                "PolicyLayout.save, or give the layout in the params)")
        data = load_yaml(path, "layout")
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise format_validation_error(str(path), exc) from None


def entry_problem(entry: str, joints: set[str], action: list[str]) -> str | None:
    """Why ``entry`` is not an observation entry of a robot with ``joints`` (None: it is)."""
    quantity, _, component = entry.partition("/")
    if quantity in SCALAR_ENTRIES:
        return None if not component else f"'{entry}': {quantity} has no components"
    if quantity in VECTOR_ENTRIES:
        allowed = VECTOR_ENTRIES[quantity]
        return None if component in allowed else (
            f"'{entry}': the components of {quantity} are {', '.join(allowed)}")
    if quantity in JOINT_ENTRIES:
        if component not in joints:
            return f"'{entry}': the robot has no joint '{component}'"
        if quantity == "previous_action" and component not in action:
            return f"'{entry}': '{component}' is not in the action layout"
        return None
    known = ", ".join((*JOINT_ENTRIES, *VECTOR_ENTRIES, *SCALAR_ENTRIES))
    return f"unknown observation entry '{entry}' (known quantities: {known})"


def default_observation(robot: Robot) -> list[str]:
    """Every joint's position and velocity, the IMU (orientation, gyroscope,
    accelerometer) and the two foot contacts."""
    out = [f"joint_pos_rad/{j}" for j in robot.joint_names]
    out += [f"joint_vel_radps/{j}" for j in robot.joint_names]
    for quantity in ("imu_quat_xyzw", "imu_angvel_radps_B", "imu_accel_mps2_B", "foot_contact"):
        out += [f"{quantity}/{c}" for c in VECTOR_ENTRIES[quantity]]
    return out


def default_layout(robot: Robot, **changes) -> PolicyLayout:
    """The default layout for ``robot``: :func:`default_observation`, every joint
    commanded, 50 Hz, offsets of up to 1 rad from the standing posture."""
    data = {"observation": default_observation(robot), "action": list(robot.joint_names)}
    data.update({k: v for k, v in changes.items() if v is not None})
    return PolicyLayout.model_validate(data)


def sidecar_path(model_path: str | Path) -> Path:
    """The layout file beside an ONNX model: ``policy.onnx`` -> ``policy.layout.json``."""
    path = Path(model_path)
    return path.with_name(path.stem + SIDECAR_SUFFIX)

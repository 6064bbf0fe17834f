"""Scenario files: the one validated configuration of a run (and of a learning job).

A scenario is data: it names registered parts (robot, simulators, controllers), their
parameters, the sweep of pushes, what ``fallbench learn`` learns (``learning:``) and
what the reports compare against (``report:``). :func:`fallbench.config.loading.load_scenario`
reads one, and :func:`fallbench.config.validate.check_scenario_plugins` checks every
name and parameter against the registered plugins and the robot; every problem is
reported as one ``FILE: FIELD: problem`` line.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Annotated, Any, Literal

from pydantic import Field, NonNegativeInt, ValidationInfo, field_validator, model_validator

from fallbench.config.learning import (
    IDENTIFIER,
    DamageSpec,
    LearningSpec,
    ReportSpec,
    distinct_push_values,
)
from fallbench.core.params import StrictModel

#: A finite number > 0.
PositiveFloat = Annotated[float, Field(gt=0)]
#: Bounds of the times (what fits in memory is checked before anything runs, by
#: fallbench.config.validate).
MAX_DURATION_S = 3600.0  # s, simulated time per episode
MAX_TIMESTEP_S = 0.1  # s
MAX_NAME_CHARS = 100  # a scenario's name is a folder's


class ControllerSpec(StrictModel):
    """A controller entry: a registered name and its parameters."""

    name: str = Field(pattern=IDENTIFIER)
    label: str | None = Field(None, pattern=IDENTIFIER,
                              description="column/label in results; default: name")
    params: dict[str, Any] = Field(default_factory=dict)

    @property
    def display(self) -> str:
        return self.label or self.name


class PushSpec(StrictModel):
    """Horizontal pushes at the CoM of ``body``, from behind.

    ``angles_deg`` are measured from the forward direction, clockwise seen from the top
    (the paper's convention): 0 pushes straight forward, 30 forward and to the right.

    Two kinds (``kind``):

    - ``impulse`` (default): the force ``magnitudes_N`` for ``duration_s``, whatever the
      trigger does;
    - ``steady``: a slow push that lasts until the trigger fires (or ``duration_s``, if
      given, whichever comes first). With ``rate_Nps`` the force ramps from 0 at that
      rate up to ``magnitudes_N`` and is held there; without it, ``magnitudes_N`` acts
      from the start.
    """

    body: str = Field("trunk", pattern=IDENTIFIER, description="a robot role or link name")
    kind: Literal["impulse", "steady"] = Field(
        "impulse", description="impulse: a force for duration_s; steady: held (or ramped) "
        "until the trigger fires")
    duration_s: PositiveFloat | None = Field(
        None, validate_default=True, description="impulse: how long the force acts; steady: "
        "the longest it acts (default: until the trigger fires)")
    magnitudes_N: list[PositiveFloat] = Field(
        min_length=1, description="impulse: the force; steady: the force held (the ramp's end)")
    rate_Nps: PositiveFloat | None = Field(
        None, validate_default=True, description="steady only: ramp the force up from 0 at "
        "this rate (N/s); absent: the full magnitude from the start")
    angles_deg: list[Annotated[float, Field(ge=-360, le=360)]] = Field(min_length=1)

    @field_validator("duration_s")
    @classmethod
    def _duration(cls, value: float | None, info: ValidationInfo) -> float | None:
        if value is None and info.data.get("kind") == "impulse":
            raise ValueError("an impulse push needs a duration (or set `kind: steady`)")
        return value

    @field_validator("rate_Nps")
    @classmethod
    def _rate(cls, value: float | None, info: ValidationInfo) -> float | None:
        if value is not None and info.data.get("kind") == "impulse":
            raise ValueError("a ramp rate is for a steady push (set `kind: steady`)")
        return value

    @field_validator("magnitudes_N", "angles_deg")
    @classmethod
    def _distinct(cls, values: list[float], info: ValidationInfo) -> list[float]:
        return distinct_push_values(values, info.field_name)


class TriggerSpec(StrictModel):
    """When the fall is detected and the controller starts.

    - ``push_end`` (default): when the push ends (the paper's full-size experiments);
    - ``lean``: when the trunk's tilt from vertical first exceeds ``lean_deg``, from the
      push start on; the tilt is the angle between world z and the IMU link's axis that
      is up when the robot stands, as an IMU's attitude estimate gives it (the paper's
      NAO experiment: 15 deg).

    A bare name is short for ``{kind: <name>}`` (``trigger: push_end``).
    """

    kind: Literal["push_end", "lean"] = "push_end"
    lean_deg: float | None = Field(
        None, gt=0, lt=90, validate_default=True,
        description="lean only: the IMU tilt from vertical (deg) that triggers")

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, value):
        return {"kind": value} if isinstance(value, str) else value

    @field_validator("lean_deg")
    @classmethod
    def _lean(cls, value: float | None, info: ValidationInfo) -> float | None:
        kind = info.data.get("kind")
        if kind == "lean" and value is None:
            raise ValueError("a lean trigger needs its threshold in degrees")
        if kind == "push_end" and value is not None:
            raise ValueError("only a lean trigger has a threshold (set `kind: lean`)")
        return value


#: a registered robot's name, or the path of a robot.yaml
ROBOT = r"^(?:(?!\.{1,2}$)[A-Za-z0-9_.-]+|[^\x00-\x1f]+\.ya?ml)$"


class Scenario(StrictModel):
    """The contents of a scenario YAML file."""

    name: str = Field(pattern=IDENTIFIER, max_length=MAX_NAME_CHARS,
                      description="results go to results/<name>/")
    description: str = ""
    robot: str = Field(pattern=ROBOT, description="a registered robot's name, or a "
                       "robot.yaml file (relative to the scenario file)")
    simulators: list[Annotated[str, Field(pattern=IDENTIFIER)]] = Field(min_length=1)
    controllers: list[Annotated[str, Field(pattern=IDENTIFIER)] | ControllerSpec] = Field(
        min_length=1)
    timestep_s: Annotated[float, Field(gt=0, le=MAX_TIMESTEP_S)] | list[
        Annotated[float, Field(gt=0, le=MAX_TIMESTEP_S)]] = Field(
        description="physics time step; a list runs every episode at each step (a study)")
    settle_s: Annotated[float, Field(gt=0, le=MAX_DURATION_S)] = Field(
        description="standing time before the push")
    duration_s: Annotated[float, Field(gt=0, le=MAX_DURATION_S)] = Field(
        description="simulated time from the push start")
    seed: NonNegativeInt = 0
    push: PushSpec
    trigger: TriggerSpec = Field(
        default_factory=TriggerSpec, validate_default=True,
        description="when the controller starts: push_end (default) or lean (with lean_deg)")
    engine: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="per-simulator settings, e.g. {mujoco: {friction: 1}}")
    mcap: bool = Field(True, description="write an MCAP recording per episode")
    learning: LearningSpec | None = Field(
        None, description="what `fallbench learn` learns for each push (default settings if "
        "absent)")
    report: ReportSpec = Field(
        default_factory=ReportSpec, description="what the reports compare against")
    damage: DamageSpec = Field(
        default_factory=DamageSpec, description="the weights of the damage score "
        "(docs/damage.md)")

    @field_validator("controllers")
    @classmethod
    def _normalise(cls, entries: list[str | ControllerSpec]) -> list[str | ControllerSpec]:
        labels = [e if isinstance(e, str) else e.display for e in entries]
        dup = sorted({x for x in labels if labels.count(x) > 1})
        if dup:
            raise ValueError(f"controller labels repeat ({', '.join(dup)}); give each a `label`")
        return entries

    @field_validator("simulators")
    @classmethod
    def _simulators_once(cls, names: list[str]) -> list[str]:
        dup = sorted({x for x in names if names.count(x) > 1})
        if dup:
            raise ValueError(f"simulators repeat ({', '.join(dup)})")
        return names

    @field_validator("trigger")
    @classmethod
    def _push_ends(cls, trigger: TriggerSpec, info: ValidationInfo) -> TriggerSpec:
        push = info.data.get("push")
        if trigger.kind == "push_end" and push is not None and push.duration_s is None:
            raise ValueError("a push_end trigger needs a push that ends: give push.duration_s "
                             "or use a lean trigger")
        return trigger

    @field_validator("push")
    @classmethod
    def _push_fits(cls, push: PushSpec, info: ValidationInfo) -> PushSpec:
        duration_s = info.data.get("duration_s")
        if duration_s is not None and push.duration_s is not None and (
                push.duration_s >= duration_s):
            raise ValueError(f"the push ({push.duration_s:g} s) outlasts the episode "
                             f"(duration_s {duration_s:g} s): give a longer duration_s, long "
                             "enough for the fall")
        return push

    @field_validator("report")
    @classmethod
    def _focus_is_a_push(cls, report, info: ValidationInfo):
        push = info.data.get("push")
        if push is None:
            return report
        for field, pushes in (("focus_push_N", "magnitudes_N"), ("focus_angle_deg", "angles_deg")):
            value, given = getattr(report, field), getattr(push, pushes)
            if value is not None and not any(abs(value - v) < 1e-9 for v in given):
                raise ValueError(f"{field} {value:g} is not one of push.{pushes} "
                                 f"({', '.join(f'{v:g}' for v in given)}): give one of them")
        return report

    @field_validator("timestep_s")
    @classmethod
    def _timesteps(cls, value):
        if isinstance(value, list) and (not value or len({f"{v:g}" for v in value}) != len(value)):
            raise ValueError("give at least one time step, each once")
        return value

    @property
    def timesteps_s(self) -> list[float]:
        return list(self.timestep_s) if isinstance(self.timestep_s, list) else [self.timestep_s]

    def controller_specs(self) -> list[ControllerSpec]:
        return [ControllerSpec(name=e) if isinstance(e, str) else e for e in self.controllers]

    def episodes(self) -> list[EpisodeSpec]:
        """Every (simulator, controller, push) combination, in a fixed order."""
        study = isinstance(self.timestep_s, list)
        out = []
        for sim, dt, ctrl, mag, ang in itertools.product(
            self.simulators, self.timesteps_s, self.controller_specs(), self.push.magnitudes_N,
            self.push.angles_deg,
        ):
            out.append(EpisodeSpec(sim, ctrl, float(mag), float(ang), float(dt), study))
        return out

    def steps_per_episode(self, timestep_s: float) -> int:
        return int(round(self.settle_s / timestep_s)) + int(round(self.duration_s / timestep_s))

    def focus_push(self) -> tuple[float, float]:
        """The push of interest of the reports (``report.focus_push_N`` / ``_angle_deg``;
        by default the median magnitude and the angle closest to 0)."""
        mags = sorted(self.push.magnitudes_N)
        mag = self.report.focus_push_N
        if mag is None:
            mag = mags[(len(mags) - 1) // 2]
        angle = self.report.focus_angle_deg
        if angle is None:
            angle = min(self.push.angles_deg, key=lambda a: (abs(a), a))
        return float(mag), float(angle)


def push_key(push_N: float, angle_deg: float) -> str:
    """A push's id in episode ids, learning jobs and store entries: ``280N_20deg``."""
    return f"{push_N:g}N_{angle_deg:g}deg"


@dataclass(frozen=True)
class EpisodeSpec:
    simulator: str
    controller: ControllerSpec
    push_N: float
    angle_deg: float
    timestep_s: float
    in_timestep_study: bool = False

    @property
    def episode_id(self) -> str:
        dt = f"__dt{self.timestep_s * 1e3:g}ms" if self.in_timestep_study else ""
        return f"{self.simulator}{dt}__{self.controller.display}__{self.push_key}"

    @property
    def push_key(self) -> str:
        return push_key(self.push_N, self.angle_deg)

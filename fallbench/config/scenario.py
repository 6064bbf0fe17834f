"""Scenario files: strict YAML schemas and their one-line error messages.

A scenario is data: it names registered parts (robot, simulators, controllers), their
parameters, and the sweep of pushes. Every problem is reported as one
``FILE: FIELD: problem`` line.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    NonNegativeInt,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from fallbench.errors import InputError, MissingDependencyError, PluginError
from fallbench.learn.jobs import LearningSpec

#: A finite number > 0 (pydantic's PositiveFloat lets ``.inf`` through).
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class ControllerSpec(BaseModel):
    """A controller entry: a registered name and its parameters."""

    model_config = ConfigDict(extra="forbid")
    name: str
    label: str | None = Field(None, description="column/label in results; default: name")
    params: dict[str, Any] = Field(default_factory=dict)

    @property
    def display(self) -> str:
        return self.label or self.name


class PushSpec(BaseModel):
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

    model_config = ConfigDict(extra="forbid")
    body: str = Field("trunk", description="a robot role or link name")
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
    angles_deg: list[float] = Field(min_length=1)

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

    @field_validator("angles_deg")
    @classmethod
    def _finite(cls, angles: list[float]) -> list[float]:
        if not all(math.isfinite(a) for a in angles):
            raise ValueError("angles must be finite numbers")
        return angles


class TriggerSpec(BaseModel):
    """When the fall is detected and the controller starts.

    - ``push_end`` (default): when the push ends (the paper's full-size experiments);
    - ``lean``: when the trunk's tilt from vertical first exceeds ``lean_deg``, from the
      push start on; the tilt is the angle between the IMU link's z axis and the world
      z axis, as an IMU's attitude estimate gives it (the paper's NAO experiment: 15 deg).

    A bare name is short for ``{kind: <name>}`` (``trigger: push_end``).
    """

    model_config = ConfigDict(extra="forbid")
    kind: Literal["push_end", "lean"] = "push_end"
    lean_deg: float | None = Field(
        None, gt=0, lt=90, allow_inf_nan=False, validate_default=True,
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


class Scenario(BaseModel):
    """The contents of a scenario YAML file."""

    model_config = ConfigDict(extra="forbid")
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", description="results go to results/<name>/")
    description: str = ""
    robot: str
    simulators: list[str] = Field(min_length=1)
    controllers: list[str | ControllerSpec] = Field(min_length=1)
    timestep_s: PositiveFloat | list[PositiveFloat] = Field(
        description="physics time step; a list runs every episode at each step (a study)")
    settle_s: PositiveFloat = Field(description="standing time before the push")
    duration_s: PositiveFloat = Field(description="simulated time from the push start")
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

    @field_validator("controllers")
    @classmethod
    def _normalise(cls, entries: list[str | ControllerSpec]) -> list[str | ControllerSpec]:
        labels = [e if isinstance(e, str) else e.display for e in entries]
        dup = sorted({x for x in labels if labels.count(x) > 1})
        if dup:
            raise ValueError(f"controller labels repeat ({', '.join(dup)}); give each a `label`")
        return entries

    @field_validator("trigger")
    @classmethod
    def _push_ends(cls, trigger: TriggerSpec, info: ValidationInfo) -> TriggerSpec:
        push = info.data.get("push")
        if trigger.kind == "push_end" and push is not None and push.duration_s is None:
            raise ValueError("a push_end trigger needs a push that ends: give push.duration_s "
                             "or use a lean trigger")
        return trigger

    @field_validator("timestep_s")
    @classmethod
    def _timesteps(cls, value):
        if isinstance(value, list) and (not value or len(set(value)) != len(value)):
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
        return (f"{self.simulator}{dt}__{self.controller.display}__"
                f"{self.push_N:g}N_{self.angle_deg:g}deg")


# Loading and error formatting ----------------------------------------------------------
def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("str", "ControllerSpec") or "[" in part or part.startswith("constrained"):
            continue  # union branch names ("str", "list[constrained-float]") add nothing
        else:
            out += f".{part}" if out else str(part)
    return out or "-"


def format_validation_error(source: str, exc: ValidationError, prefix: str = "") -> InputError:
    lines = []
    errors = exc.errors()
    fields = [_loc(tuple(e["loc"])) for e in errors]
    for err, field_name in zip(errors, fields):
        if err["loc"][-1:] == ("str",) and isinstance(err.get("input"), dict):
            continue  # a mapping was meant as the model branch of a `str | Model` union
        others = [e for e, f in zip(errors, fields) if e is not err and (
            f == field_name or f.startswith(field_name + "[") or f.startswith(field_name + "."))]
        if err["type"].endswith("_type") and any(not e["type"].endswith("_type")
                                                 for e in others):
            continue  # the wrong-type report of the union branch the input was not meant for
        unset = err["type"] == "value_error" and (
            err.get("input") is None or isinstance(err.get("input"), BaseModel))
        if unset and any(e["type"] == "extra_forbidden" and e["loc"][:-1] == err["loc"][:-1]
                         for e in errors):
            continue  # an unset key beside a misspelt one: the unknown key says it all
        loc = _loc(tuple(err["loc"]))
        field = f"{prefix}.{loc}" if prefix and loc != "-" else (prefix or loc)
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; `fallbench schema` lists the keys)"
        elif "input" in err and err["type"] not in ("missing",) and not unset:
            msg = f"{msg} (got {err['input']!r})"
        lines.append(f"{source}: {field}: {msg}")
    # One line per field: a union of str|model reports each branch; keep the first.
    seen, unique = set(), []
    for line in lines:
        key = line.split(": ")[1]
        if key not in seen:
            seen.add(key)
            unique.append(line)
    return InputError(*unique)


def load_scenario(path: str | Path, *, check_plugins: bool = True) -> Scenario:
    """Read and validate a scenario file; raise :class:`InputError` on any problem."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError.at(source, "-", "file not found") from None
    except UnicodeDecodeError as exc:
        raise InputError.at(source, "-", f"not a UTF-8 text file ({exc.reason})") from None
    except OSError as exc:
        raise InputError.at(source, "-", f"cannot read file ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "-"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError.at(source, where, f"YAML syntax error: {problem}") from None
    if not isinstance(data, dict):
        raise InputError.at(source, "-", "a scenario must be a YAML mapping of keys to values")
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise format_validation_error(source, exc) from None
    if check_plugins:
        check_scenario_plugins(scenario, source)
    return scenario


def check_scenario_plugins(scenario: Scenario, source: str, manager=None) -> None:
    """Check names against the registries and ``params`` against each plugin's model."""
    from fallbench.core.plugins import get_plugin_manager

    pm = manager or get_plugin_manager()

    def load(kind: str, name: str, field: str):
        try:
            return pm.registry(kind).load(name)
        except (PluginError, MissingDependencyError) as exc:
            raise InputError.at(source, field, str(exc)) from None

    robot = load("robot", scenario.robot, "robot")()
    if scenario.push.body not in robot.meta.roles and scenario.push.body not in robot.link_names:
        raise InputError.at(source, "push.body", (
            f"'{scenario.push.body}' is neither a role nor a link of robot '{robot.name}' "
            f"(roles: {', '.join(sorted(robot.meta.roles))})"))
    sims = {}
    for i, name in enumerate(scenario.simulators):
        sims[name] = load("simulator", name, f"simulators[{i}]")
    for i, spec in enumerate(scenario.controller_specs()):
        field = f"controllers[{i}]"
        cls = load("controller", spec.name, field)
        defaults = robot.controller_defaults(cls.name)
        try:
            cls.Params.model_validate(defaults)
        except ValidationError as exc:
            raise format_validation_error(str(robot.root / "robot.yaml"), exc,
                                          f"controllers.{cls.name}") from None
        try:
            cls.Params.model_validate({**defaults, **spec.params})
        except ValidationError as exc:
            raise format_validation_error(source, exc, f"{field}.params") from None
    for name, settings in scenario.engine.items():
        if name not in sims:
            known = ", ".join(scenario.simulators)
            raise InputError.at(source, f"engine.{name}", (
                f"settings for a simulator this scenario does not run (it runs: {known})"))
        try:
            sims[name].Settings.model_validate(settings)
        except ValidationError as exc:
            raise format_validation_error(source, exc, f"engine.{name}") from None

"""Reading a scenario file: strict YAML (:mod:`fallbench.yamlio`), the schema, and the
plugins it names; every problem is one ``FILE: FIELD: problem`` line."""

from __future__ import annotations

from pathlib import Path

from pydantic import ValidationError

from fallbench.core.plugins import is_robot_file
from fallbench.core.validation import format_validation_error
from fallbench.errors import InputError
from fallbench.yamlio import load_yaml


def load_scenario(path: str | Path, *, check_plugins: bool = True, manager=None):
    """Read and validate a scenario file, the plugins and parameters it names included;
    raise :class:`InputError` (one line per problem) on anything wrong."""
    from fallbench.config.scenario import Scenario
    from fallbench.config.validate import check_scenario_plugins

    source = str(path)
    data = load_yaml(path, "scenario")
    if not isinstance(data, dict):
        raise InputError.at(source, "-", "a scenario must be a YAML mapping of keys to values")
    if "urdf" in data and "roles" in data and "push" not in data:
        raise InputError.at(source, "-", (
            "this is a robot.yaml, not a scenario: check it with `fallbench check-robot "
            f"{source}`, or name it in a scenario's `robot:`"))
    robot = data.get("robot")
    if isinstance(robot, str) and not is_robot_file(robot) and (
            Path(path).parent / robot).is_dir():
        inside = Path(robot) / "robot.yaml"
        hint = (f"give the robot.yaml inside it: robot: {inside.as_posix()}"
                if (Path(path).parent / inside).is_file() else "it holds no robot.yaml")
        raise InputError.at(source, "robot", f"'{robot}' is a folder; {hint}")
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise format_validation_error(source, exc) from None
    if is_robot_file(scenario.robot):  # a robot.yaml, relative to the scenario file
        robot_file = (Path(path).parent / scenario.robot).resolve()
        if not robot_file.is_file():
            raise InputError.at(source, "robot", f"no robot.yaml {robot_file} (give a "
                                "registered robot's name, or a robot.yaml path relative "
                                "to this file)")
        scenario = scenario.model_copy(update={"robot": str(robot_file)})
    if check_plugins:
        scenario = _resolve_files(scenario, Path(path).parent, manager)
        check_scenario_plugins(scenario, source, manager)
    return scenario


def _resolve_files(scenario, base: Path, manager=None):
    """The scenario with every controller parameter that names a file (marked
    :data:`fallbench.core.params.FILE`) looked for beside the scenario file first
    (:func:`fallbench.core.params.resolve_file`), in its controllers and in the learning
    section's fixed parameters. Names that do not resolve are left to the checks."""
    from fallbench.core.params import file_fields, resolve_file
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.errors import FallbenchError

    pm = manager or get_plugin_manager()

    def resolved(name: str | None, params: dict) -> dict:
        try:
            fields = file_fields(pm.controller(name).Params) if name else []
        except FallbenchError:
            return params  # an unknown controller: the checks say so
        return {k: resolve_file(v, base) if k in fields and isinstance(v, str) else v
                for k, v in params.items()}

    controllers = [c if isinstance(c, str) else
                   c.model_copy(update={"params": resolved(c.name, c.params)})
                   for c in scenario.controllers]
    update = {"controllers": controllers}
    learning = scenario.learning
    if learning is not None and learning.controller_params:
        name = learning.controller or next(
            (c.name for c in scenario.controller_specs()), None)
        update["learning"] = learning.model_copy(update={
            "controller_params": resolved(name, learning.controller_params)})
    return scenario.model_copy(update=update)

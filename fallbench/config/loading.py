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
        check_scenario_plugins(scenario, source, manager)
    return scenario

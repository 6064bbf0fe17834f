"""Reading a scenario file: strict YAML (:mod:`fallbench.yamlio`), the schema, and the
plugins it names; every problem is one ``FILE: FIELD: problem`` line."""

from __future__ import annotations

from pathlib import Path

from pydantic import ValidationError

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
    if check_plugins:
        check_scenario_plugins(scenario, source, manager)
    return scenario

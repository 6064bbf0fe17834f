"""The base of every parameter and settings model: strict, finite, no unknown keys.

Every number in a scenario, a robot's defaults or a ``--set`` is validated by a model
derived from :class:`StrictModel`: unknown keys are refused, a number must be a finite
number (``.nan``, ``.inf`` are refused) and strings and booleans are not numbers (``'280'``
and ``true`` are refused where a number is due).
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict

#: ``json_schema_extra`` of a parameter that names a file: a relative path in a scenario
#: is looked for beside the scenario file, then in the working directory
#: (:func:`resolve_file`).
FILE = {"file": True}


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True,
                              regex_engine="python-re")


class ControllerParams(StrictModel):
    """Base of every controller's parameter model."""


class LearnerParams(StrictModel):
    """Base of every learner's parameter model."""


def file_fields(model: type[BaseModel]) -> list[str]:
    """The fields of ``model`` that name a file (marked with :data:`FILE`)."""
    return [name for name, f in model.model_fields.items()
            if isinstance(f.json_schema_extra, dict) and f.json_schema_extra.get("file")]


def resolve_file(value: str, base: Path) -> str:
    """A file a scenario names: absolute as given; relative, beside the scenario file
    (``base``, its folder) if it is there, else as given (the working directory)."""
    path = Path(value).expanduser()
    if path.is_absolute():
        return str(path)
    beside = base / path
    return str(beside.resolve()) if beside.exists() else value

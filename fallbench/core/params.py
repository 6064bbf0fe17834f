"""The base of every parameter and settings model: strict, finite, no unknown keys.

Every number in a scenario, a robot's defaults or a ``--set`` is validated by a model
derived from :class:`StrictModel`: unknown keys are refused, a number must be a finite
number (``.nan``, ``.inf`` are refused) and strings and booleans are not numbers (``'280'``
and ``true`` are refused where a number is due).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True,
                              regex_engine="python-re")


class ControllerParams(StrictModel):
    """Base of every controller's parameter model."""


class LearnerParams(StrictModel):
    """Base of every learner's parameter model."""

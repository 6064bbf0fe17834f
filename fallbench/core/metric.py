"""Metrics as declared data: every column of ``summary.csv`` that a metric fills.

A metric *provider* is a function of one episode
(:class:`~fallbench.metrics.context.EpisodeData`) that returns a dict of columns; it is
registered with the columns it fills, each a :class:`Metric`::

    @fallbench.hookimpl
    def register_metrics(register):
        register("max_tilt", max_tilt, columns=[
            Metric("max_trunk_tilt_deg", "deg", "largest trunk tilt from vertical",
                   engine_agnostic="yes", show="max tilt deg", compare=True)])

Every list of columns derives from the registry: ``summary.csv``, ``fallbench show``
(``show``: its column title), the cross-engine and time-step reports (``compare``), and
what a learning trial keeps (``trial``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

#: Unit suffixes a numeric column's name ends with (units in identifiers); ``hits``,
#: ``count`` and ``score`` are dimensionless counts and scores.
UNIT_SUFFIX = re.compile(
    r"_(N|Ns|Nm|mps|mps2|J|m|s|deg|rad|radps|kg|W|fraction|ratio|count|hits|score)$")


@dataclass(frozen=True)
class Metric:
    """One summary column."""

    column: str
    unit: str  # "N", "N s", "m/s", "J", ...; "" for a link name or text
    description: str
    #: "yes": the same on every engine (kinematics, energy, impulse); "roughly": within
    #: tens of percent (windowed peaks); "no": a property of the engine (raw peaks)
    engine_agnostic: Literal["yes", "roughly", "no"] = "yes"
    kind: Literal["number", "link", "text"] = "number"
    show: str | None = None  # its title in `fallbench show` (None: not shown)
    compare: bool = False  # in the cross-engine and time-step reports
    trial: bool = False  # kept with every learning trial
    label: str | None = None  # a longer title for reports (default: description)

    def __post_init__(self) -> None:
        if not self.column.isidentifier():
            raise ValueError(f"metric column {self.column!r} must be an identifier")
        if self.kind == "number" and not UNIT_SUFFIX.search(self.column):
            raise ValueError(f"metric column {self.column!r}: a number's column ends with its "
                             f"unit (e.g. _N, _m, _s, _J, _deg, _fraction, _count)")

    @property
    def title(self) -> str:
        return self.label or self.description

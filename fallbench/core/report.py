"""The report interface: a document written from a results folder.

A report is registered by a plugin (``register_reports``) like every other part and
runs over one view of a folder (:class:`fallbench.report.view.RunView` for ``run`` and
``compare``; :class:`fallbench.report.view.LearnView` for ``learn``)::

    class MyReport(Report):
        name = "my_report"
        kind = "run"

        def applies(self, view) -> bool:
            return len(view.engines) > 1

        def write(self, view) -> list[Path]:
            return [view.write_text("my_report.md", "...")]

``fallbench run`` and ``fallbench compare`` write every ``run`` report that applies;
``fallbench learn`` every ``learn`` report. A report reads rows only through the view
(its index, its ratio-to-baseline rule, its thresholds) and writes only through it
(atomic writes inside the folder).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any, ClassVar, Literal


class Report(ABC):
    name: ClassVar[str] = "?"
    kind: ClassVar[Literal["run", "learn"]] = "run"

    @abstractmethod
    def applies(self, view: Any) -> bool:
        """Whether this folder has what the report needs."""

    @abstractmethod
    def write(self, view: Any) -> list[Path]:
        """Write the report's files; return their paths."""

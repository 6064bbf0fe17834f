"""Where a report writes: files under a results folder, created as needed and written
atomically (an interrupted report never leaves half a file)."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from pathlib import Path

from fallbench.fileio import atomic_write_text, save_figure


class ReportFolder:
    """Writing under ``self.root``; the run and learning views both report through it."""

    root: Path

    def path(self, relpath: str) -> Path:
        path = self.root / relpath
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    def write_text(self, relpath: str, text: str) -> Path:
        path = self.path(relpath)
        atomic_write_text(path, text)
        return path

    def write_csv(self, relpath: str, header: list[str], rows: Iterable[list]) -> Path:
        text = io.StringIO(newline="")
        writer = csv.writer(text)
        writer.writerow(header)
        writer.writerows(rows)
        return self.write_text(relpath, text.getvalue())

    def write_dicts(self, relpath: str, rows: list[dict], fields: list[str] | None = None
                    ) -> Path:
        text = io.StringIO(newline="")
        writer = csv.DictWriter(text, fieldnames=fields or list(rows[0]), extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
        return self.write_text(relpath, text.getvalue())

    def save_figure(self, fig, relpath: str, dpi: int = 110) -> Path:
        return save_figure(fig, self.path(relpath), dpi=dpi)

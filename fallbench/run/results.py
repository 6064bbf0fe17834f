"""The results folder of a run: summary.csv, run.json and per-episode files.

Layout of ``results/<scenario>/``::

    run.json                  versions, engine settings, the scenario, the git commit
    summary.csv               one row per finished episode, in scenario order
    episodes/<id>.json        the episode's row, its per-link impacts, the controller's
                              declared intent, its files, its key (fallbench.run.cache)
    episodes/<id>.npz         its time series (see fallbench.core.recording)
    episodes/<id>.mcap        its recording (open in Foxglove)
    plots/                    figures

Each episode is written as soon as it finishes (the ``.json`` last, atomically), so an
interrupted sweep keeps what it finished and a rerun skips it, unless its settings
changed (its key differs), it failed, or one of its files is missing or cut off.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
import platform
import subprocess
import zipfile
from importlib import metadata
from pathlib import Path
from typing import Any

from fallbench.config.scenario import EpisodeSpec, Scenario
from fallbench.fileio import atomic_write_bytes, atomic_write_text
from fallbench.run.cache import episode_key
from fallbench.run.runner import EpisodeResult

PACKAGES = ("fallbench", "numpy", "pin", "pydantic", "mujoco", "pybullet", "dartpy", "placo",
            "mcap")


def episode_files(result, urdf_path: Path | None, mcap: bool = True) -> dict[str, bytes]:
    """An episode's data files (suffix -> bytes): the ``.npz`` record and, with ``mcap``,
    the ``.mcap`` recording. Workers call this so that the driver only writes bytes."""
    rec = result.record
    if rec is None or not rec.n:
        return {}
    files = {".npz": rec.npz_bytes()}
    if mcap and "link_pos_W" in rec and urdf_path is not None:
        from fallbench.run.mcap_io import episode_mcap_bytes

        files[".mcap"] = episode_mcap_bytes(rec, urdf_path)
    return files


def package_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def git_commit() -> dict[str, Any]:
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=here, capture_output=True, text=True, timeout=5).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": sha or None, "dirty": bool(dirty.strip()) if sha else None}


class ResultsDir:
    """One scenario's results folder; ``runner`` gives the robot and the plugins that
    the episode keys (:func:`fallbench.run.cache.episode_key`) depend on."""

    def __init__(self, root: str | Path, scenario: Scenario, runner):
        self.root = Path(root)
        self.scenario = scenario
        self.robot = runner.robot
        self.manager = runner.pm
        self.columns = runner.columns()
        self.urdf_path = self.robot.display_urdf_path  # what recordings attach
        self.episodes_dir = self.root / "episodes"
        self.plots_dir = self.root / "plots"
        self._keys: dict[str, str] = {}
        self.episodes_dir.mkdir(parents=True, exist_ok=True)

    def path(self, spec: EpisodeSpec, suffix: str) -> Path:
        return self.episodes_dir / f"{spec.episode_id}{suffix}"

    def key(self, spec: EpisodeSpec) -> str:
        if spec.episode_id not in self._keys:
            self._keys[spec.episode_id] = episode_key(self.scenario, spec, self.manager,
                                                      self.robot)
        return self._keys[spec.episode_id]

    def saved(self, spec: EpisodeSpec) -> dict | None:
        """The episode's saved ``.json`` if it is of these settings, else None."""
        try:
            saved = json.loads(self.path(spec, ".json").read_text())
        except (OSError, ValueError, RecursionError):
            return None
        if not isinstance(saved, dict) or not isinstance(saved.get("row"), dict):
            return None
        return saved if saved.get("config_hash") == self.key(spec) else None

    def is_done(self, spec: EpisodeSpec) -> bool:
        """Finished with these settings: its ``.json`` matches, it did not fail (an
        ``error`` reruns), and its ``.npz`` is readable."""
        saved = self.saved(spec)
        if saved is None or saved["row"].get("status") not in ("ok", "diverged"):
            return False
        return saved.get("files") is not None and all(
            _readable(self.path(spec, suffix)) for suffix in saved["files"])

    def write_run_json(self, simulator_reports: dict[str, dict], robot_info: dict,
                       stores_learned_otherwise: list[dict] | None = None) -> None:
        """``stores_learned_otherwise``: the stores this run reads that were learned
        under other conditions (:func:`fallbench.run.conditions.store_mismatches`)."""
        info = {
            "scenario": self.scenario.model_dump(mode="json"),
            "versions": package_versions(),
            "plugins": dict(self.manager.versions),
            "git": git_commit(),
            "robot": robot_info,
            "simulators": simulator_reports,
            "stores_learned_otherwise": stores_learned_otherwise or [],
            "platform": {"machine": platform.machine(), "system": platform.system(),
                         "cpu_count": os.cpu_count()},
        }
        atomic_write_text(self.root / "run.json", json.dumps(info, indent=2, default=str))

    def write_episode(self, result: EpisodeResult) -> None:
        """Write an episode's files (serialised by the worker when ``result.files`` is
        set, else here), then its ``.json``: an episode is done once that exists."""
        spec = result.spec
        files = result.files if result.files is not None else episode_files(
            result, self.urdf_path, self.scenario.mcap)
        for suffix, data in files.items():
            atomic_write_bytes(self.path(spec, suffix), data)
        payload = {
            "row": result.row,
            "per_link": [dataclasses.asdict(x) for x in result.per_link],
            "intent": result.intent,
            "files": sorted(files),
            "config_hash": self.key(spec),
        }
        atomic_write_text(self.path(spec, ".json"), json.dumps(payload, indent=1))

    def rows(self) -> list[dict]:
        """Summary rows of every episode of this scenario saved with these settings, in
        scenario order (rows of other settings are left out)."""
        out = []
        for spec in self.scenario.episodes():
            saved = self.saved(spec)
            if saved is not None:
                out.append(saved["row"])
        return out

    def write_summary(self) -> Path:
        path = self.root / "summary.csv"
        text = io.StringIO(newline="")
        writer = csv.DictWriter(text, fieldnames=self.columns, extrasaction="ignore")
        writer.writeheader()
        for row in self.rows():
            writer.writerow({k: _fmt(row.get(k, "")) for k in self.columns})
        atomic_write_text(path, text.getvalue())
        return path


def _readable(path: Path) -> bool:
    """The file exists and, for a ``.npz`` or ``.mcap``, is whole (not cut off)."""
    if not path.is_file():
        return False
    if path.suffix == ".npz":
        try:
            with zipfile.ZipFile(path) as archive:
                return "time_s.npy" in archive.namelist()
        except (zipfile.BadZipFile, OSError):
            return False
    return path.stat().st_size > 0


def _fmt(value: Any) -> Any:
    if isinstance(value, float):
        return f"{value:.6g}"
    return value


def num(row: dict | None, key: str) -> float:
    """A summary row's value as a float; NaN if the row or the value is missing or not a
    number."""
    try:
        return float(row[key])
    except (TypeError, KeyError, ValueError):
        return float("nan")


def count(row: dict | None, key: str) -> int:
    """A count column of a summary row (``protected_part_hits``); 0 if missing or not a
    number."""
    x = num(row, key)
    return int(x) if math.isfinite(x) else 0


def ratio_or_nan(value: float, base: float) -> float:
    """``value / base`` against a baseline (e.g. a controller against ``none``); NaN when
    the baseline is not positive (no impact) or missing."""
    return value / base if base > 0 else float("nan")


def read_summary(path: str | Path) -> list[dict[str, str]]:
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))

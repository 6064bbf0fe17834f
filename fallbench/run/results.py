"""The results folder of a run: summary.csv, run.json and per-episode files.

Layout of ``results/<scenario>/``::

    run.json                  versions, engine settings, the scenario, the git commit
    summary.csv               one row per finished episode, in scenario order
    episodes/<id>.json        the episode's summary row, its per-link impacts, a config hash
    episodes/<id>.npz         its time series (see fallbench.run.recording)
    episodes/<id>.mcap        its recording (open in Foxglove)
    plots/                    figures

Each episode is written as soon as it finishes (the ``.json`` last, atomically), so an
interrupted sweep keeps what it finished and a rerun skips it.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from fallbench.config.scenario import EpisodeSpec, Scenario
from fallbench.fileio import atomic_write_bytes, atomic_write_text
from fallbench.run.runner import SUMMARY_COLUMNS, EpisodeResult

#: Bump when the metrics or the episode files change meaning: old episodes then rerun.
RESULTS_FORMAT = 2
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


def robot_files_hash(root: Path | None) -> str:
    """A hash of a robot folder's description files (URDF, metadata, parameter stores)."""
    if root is None or not Path(root).is_dir():
        return ""
    digest = hashlib.sha256()
    for path in sorted(Path(root).glob("*")):
        if path.suffix in (".urdf", ".yaml", ".json") and path.is_file():
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def episode_config_hash(scenario: Scenario, spec: EpisodeSpec,
                        robot_root: Path | None = None) -> str:
    """What determines an episode's result; a rerun reuses an episode only if it matches.

    The robot's files count too: a new URDF, gains or learned store reruns its episodes.
    """
    relevant = {
        "robot_files": robot_files_hash(robot_root),
        "robot": scenario.robot, "timestep_s": spec.timestep_s,
        "settle_s": scenario.settle_s, "duration_s": scenario.duration_s,
        "seed": scenario.seed, "push_body": scenario.push.body,
        "push_duration_s": scenario.push.duration_s,
        "engine": scenario.engine.get(spec.simulator, {}),
        "simulator": spec.simulator, "controller": spec.controller.model_dump(),
        "push_N": spec.push_N, "angle_deg": spec.angle_deg,
        "results_format": RESULTS_FORMAT,
    }
    # A steady push and a lean trigger change the result; the defaults add nothing, so
    # the hashes of impulse / push_end episodes stay as they were.
    if scenario.push.kind != "impulse":
        relevant["push"] = scenario.push.model_dump(include={"kind", "rate_Nps"})
    if scenario.trigger.kind != "push_end":
        relevant["trigger"] = scenario.trigger.model_dump()
    blob = json.dumps(relevant, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


class ResultsDir:
    def __init__(self, root: str | Path, scenario: Scenario, urdf_path: Path | None = None):
        self.root = Path(root)
        self.urdf_path = urdf_path
        self.scenario = scenario
        self.robot_root = Path(urdf_path).parent if urdf_path is not None else None
        self.episodes_dir = self.root / "episodes"
        self.plots_dir = self.root / "plots"
        self.episodes_dir.mkdir(parents=True, exist_ok=True)

    def path(self, spec: EpisodeSpec, suffix: str) -> Path:
        return self.episodes_dir / f"{spec.episode_id}{suffix}"

    def is_done(self, spec: EpisodeSpec) -> bool:
        path = self.path(spec, ".json")
        if not path.is_file():
            return False
        try:
            saved = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            return False
        expected = episode_config_hash(self.scenario, spec, self.robot_root)
        return saved.get("config_hash") == expected

    def write_run_json(self, simulator_reports: dict[str, dict], robot_info: dict) -> None:
        info = {
            "scenario": self.scenario.model_dump(mode="json"),
            "versions": package_versions(),
            "git": git_commit(),
            "robot": robot_info,
            "simulators": simulator_reports,
            "platform": {"machine": platform.machine(), "system": platform.system(),
                         "cpu_count": os.cpu_count()},
        }
        atomic_write_text(self.root / "run.json", json.dumps(info, indent=2, default=str))

    def write_episode(self, result: EpisodeResult, *, urdf_path: Path | None,
                      mcap: bool = True) -> None:
        """Write an episode's files (serialised by the worker when ``result.files`` is
        set, else here), then its ``.json``: an episode is done once that exists."""
        spec = result.spec
        files = result.files if result.files is not None else episode_files(
            result, urdf_path, mcap)
        for suffix, data in files.items():
            atomic_write_bytes(self.path(spec, suffix), data)
        payload = {
            "row": result.row,
            "per_link": [dataclasses.asdict(x) for x in result.per_link],
            "config_hash": episode_config_hash(self.scenario, spec, self.robot_root),
        }
        atomic_write_text(self.path(spec, ".json"), json.dumps(payload, indent=1))

    def rows(self) -> list[dict]:
        """Summary rows of every finished episode of this scenario, in scenario order."""
        out = []
        for spec in self.scenario.episodes():
            path = self.path(spec, ".json")
            if path.is_file():
                out.append(json.loads(path.read_text())["row"])
        return out

    def write_summary(self) -> Path:
        path = self.root / "summary.csv"
        text = io.StringIO(newline="")
        writer = csv.DictWriter(text, fieldnames=SUMMARY_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in self.rows():
            writer.writerow({k: _fmt(row.get(k, "")) for k in SUMMARY_COLUMNS})
        atomic_write_text(path, text.getvalue())
        return path


def _fmt(value: Any) -> Any:
    if isinstance(value, float):
        return f"{value:.6g}"
    return value


def row_float(row: dict | None, key: str) -> float:
    """A summary row's value as a float; NaN if the row or the value is missing."""
    try:
        return float(row[key])
    except (TypeError, KeyError, ValueError):
        return float("nan")


def ratio_or_nan(value: float, base: float) -> float:
    """``value / base`` against a baseline (e.g. a controller against ``none``); NaN when
    the baseline is not positive (no impact) or missing."""
    return value / base if base > 0 else float("nan")


def read_summary(path: str | Path) -> list[dict[str, str]]:
    with Path(path).open(newline="") as f:
        return list(csv.DictReader(f))

"""The one view of a results folder that every report reads (and writes through).

:class:`RunView` loads a folder once: its scenario (from ``run.json``), its rows
(``summary.csv``), and its robot (through the robot's plugin; a missing plugin is a
one-line error, never a fallback to another robot's names). It gives the reports

- the index of the rows (:meth:`RunView.get`), the engines, labels, pushes and time
  steps in scenario order;
- the ratio-to-baseline rule (:meth:`RunView.ratio`): the baseline is
  ``report.baseline`` (``none``), and there is no ratio where the baseline did not fall
  (no impact);
- the one definition of a landing that stops high and of a real tripod
  (:meth:`RunView.stops_high`, :meth:`RunView.real_tripod`), relative to the robot's
  standing CoM height;
- the push of interest (:meth:`RunView.focus`) and where a row's parameters came from
  (:meth:`RunView.learned_here`);
- atomic writers for text, CSV and figures.
"""

from __future__ import annotations

import csv
import io
import json
import math
from functools import cached_property
from pathlib import Path

from pydantic import ValidationError

from fallbench.config.scenario import Scenario
from fallbench.errors import InputError, PluginError
from fallbench.report.folder import ReportFolder
from fallbench.run.results import num, ratio_or_nan

MAX_SUMMARY_BYTES = 200_000_000


def parse_source(source: str) -> dict:
    """A row's ``params_source`` as parts: ``{"kind": "initial" | "explicit" | "store" |
    "mixed", "engine": ..., "robot": ..., "file": ..., "entries": [...]}``."""
    parts = (source or "").split("+")
    stores = [p for p in parts if p.startswith("store:")]
    if len(parts) != 1:
        return {"kind": "mixed" if parts != [""] else ""}
    if not stores:
        return {"kind": parts[0]}
    body = stores[0][len("store:"):]
    where, _, owner = body.rpartition("@")
    file, _, entries = where.partition("#")
    engine, _, robot = owner.partition("/")
    return {"kind": "store", "file": file, "entries": entries.split(",") if entries else [],
            "engine": engine, "robot": robot}


def read_summary(root: str | Path) -> list[dict[str, str]]:
    """The rows of a folder's summary.csv; one-line error if it is not one."""
    path = Path(root) / "summary.csv"
    try:
        if path.stat().st_size > MAX_SUMMARY_BYTES:
            raise InputError.at(str(path), "-", "too large to be a summary")
        text = path.read_text()
        reader = csv.DictReader(io.StringIO(text, newline=""))
        rows = list(reader)
        header = set(reader.fieldnames or ())
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError.at(str(path), "-", f"not a summary written by fallbench "
                            f"({type(exc).__name__}); rerun `fallbench run`") from None
    except OSError as exc:
        raise InputError.at(str(path), "-", f"cannot read ({exc.strerror})") from None
    needed = {"episode_id", "simulator", "controller", "push_N", "angle_deg", "status",
              "timestep_s"}
    if not needed <= header or any(None in r for r in rows):
        raise InputError.at(str(path), "-", (
            f"not a summary written by fallbench (needs the columns "
            f"{', '.join(sorted(needed))}); rerun `fallbench run`"))
    cut = next((i for i, r in enumerate(rows) if any(v is None for v in r.values())), None)
    if cut is not None:  # fewer fields than the header: the file ends mid-row
        raise InputError.at(str(path), f"row {cut + 1}", (
            f"has {sum(v is not None for v in rows[cut].values())} of {len(header)} fields "
            "(the file was cut off?); rerun `fallbench run` to write it again from the "
            "episodes"))
    bad = [r["episode_id"] for r in rows if not all(
        math.isfinite(num(r, k)) for k in ("push_N", "angle_deg", "timestep_s"))]
    if bad:
        raise InputError.at(str(path), bad[0], "push_N, angle_deg and timestep_s must "
                            "be numbers; rerun `fallbench run`")
    return rows


class RunView(ReportFolder):
    """One results folder, loaded once (see the module docstring)."""

    def __init__(self, root: str | Path, manager=None):
        from fallbench.core.plugins import get_plugin_manager

        self.root = Path(root)
        self.manager = manager or get_plugin_manager()
        self.scenario = self._read_scenario()
        self.rows = read_summary(self.root)
        try:
            self.robot = self.manager.robot(self.scenario.robot)()
        except PluginError as exc:
            raise InputError.at(str(self.root / "run.json"), "scenario.robot", (
                f"{exc}; install the robot's plugin to report on this folder")) from None
        self.ok = [r for r in self.rows if r.get("status") == "ok"]
        self._index = {self._key(r): r for r in self.ok}

    # Reading -------------------------------------------------------------------------
    def _read_scenario(self) -> Scenario:
        path = self.root / "run.json"
        if not (self.root / "summary.csv").is_file():
            raise InputError.at(str(self.root), "-", "no summary.csv here (run `fallbench run`)")
        try:
            data = json.loads(path.read_text())
            return Scenario.model_validate(data["scenario"])
        except FileNotFoundError:
            raise InputError.at(str(path), "-", "missing (this folder was not written by "
                                "`fallbench run`)") from None
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError,
                RecursionError, ValidationError) as exc:
            raise InputError.at(str(path), "scenario", (
                f"unreadable ({type(exc).__name__}); rerun `fallbench run`")) from None

    @staticmethod
    def _key(row: dict) -> tuple:
        return (row["simulator"], row["controller"], float(row["push_N"]),
                float(row["angle_deg"]), float(row["timestep_s"]))

    # The index ---------------------------------------------------------------------
    @cached_property
    def engines(self) -> list[str]:
        """Engines with rows, in scenario order."""
        have = {r["simulator"] for r in self.ok}
        return [e for e in self.scenario.simulators if e in have] + sorted(
            have - set(self.scenario.simulators))

    @cached_property
    def labels(self) -> list[str]:
        """Controller labels with rows, in scenario order."""
        return list(dict.fromkeys(r["controller"] for r in self.ok))

    @cached_property
    def pushes(self) -> list[tuple[float, float]]:
        return sorted({(float(r["push_N"]), float(r["angle_deg"])) for r in self.ok})

    @cached_property
    def timesteps(self) -> list[float]:
        return sorted({float(r["timestep_s"]) for r in self.ok})

    def get(self, engine: str, label: str, push: tuple[float, float],
            timestep_s: float | None = None) -> dict | None:
        """The ``ok`` row of one episode (the first time step by default)."""
        dt = self.timesteps[0] if timestep_s is None and self.timesteps else timestep_s
        return self._index.get((engine, label, float(push[0]), float(push[1]), dt))

    def of(self, engine: str | None = None, label: str | None = None) -> list[dict]:
        return [r for r in self.ok if (engine is None or r["simulator"] == engine)
                and (label is None or r["controller"] == label)]

    # Baseline and ratios -------------------------------------------------------------
    @property
    def baseline_label(self) -> str:
        return self.scenario.report.baseline

    def has_baseline(self) -> bool:
        return self.baseline_label in self.labels

    def baseline(self, row: dict) -> dict | None:
        return self._index.get((row["simulator"], self.baseline_label, float(row["push_N"]),
                                float(row["angle_deg"]), float(row["timestep_s"])))

    @staticmethod
    def fell(base: dict | None) -> bool:
        """The baseline fell (it had an impact): only then does a ratio mean anything."""
        return num(base, "peak_force_10ms_N") > 0

    def ratio(self, row: dict | None, column: str, *, require_fall: bool = True) -> float:
        """``row[column]`` over its baseline's; NaN without a baseline, or where the
        baseline did not fall (with ``require_fall``)."""
        if row is None:
            return math.nan
        base = self.baseline(row)
        if base is None or (require_fall and not self.fell(base)):
            return math.nan
        return ratio_or_nan(num(row, column), num(base, column))

    # Robot-relative thresholds ---------------------------------------------------------
    @cached_property
    def standing_com_m(self) -> float:
        """The robot's standing CoM height (m), from its kinematics."""
        from fallbench.physics.kinematics import kinematics_for

        kin = kinematics_for(self.robot)
        return float(kin.com(kin.standing_q())[2])

    @property
    def min_final_com_m(self) -> float:
        """A landing stops high when its final CoM is at least this high (m): the
        fraction of the robot's standing CoM height (from its kinematics)."""
        return self.scenario.report.min_final_com_fraction * self.standing_com_m

    def min_final_com_of(self, row: dict | None) -> float:
        """The same, for one episode: the fraction of its CoM height at the push start
        (the robot standing, settled on that engine); the kinematic standing CoM if the
        row does not say."""
        standing = num(row, "initial_com_height_m")
        if not math.isfinite(standing):
            return self.min_final_com_m
        return self.scenario.report.min_final_com_fraction * standing

    def stops_high(self, row: dict | None) -> bool:
        return num(row, "final_com_height_m") >= self.min_final_com_of(row)

    def real_tripod(self, row: dict | None) -> bool:
        """A landing as its controller intended (feet, then both hands; nothing
        forbidden) whose CoM stops high."""
        return bool(row) and row.get("landing_as_intended") == "yes" and self.stops_high(row)

    def focus(self) -> tuple[float, float]:
        """The push of interest (``report.focus_push_N`` / ``focus_angle_deg``)."""
        return self.scenario.focus_push()

    def learned_here(self, row: dict | None) -> bool:
        """Its parameters came from a store learned for this robot on this engine."""
        if not row:
            return False
        src = parse_source(row.get("params_source", ""))
        return (src["kind"] == "store" and src.get("engine") == row["simulator"]
                and src.get("robot") == self.robot.name)

    def source_kind(self, row: dict | None) -> str:
        return parse_source((row or {}).get("params_source", "")).get("kind", "")

    def learnable_names(self) -> list[str]:
        """Labels of rows whose controller declares learnable parameters."""
        out = []
        for label in self.labels:
            row = next(r for r in self.ok if r["controller"] == label)
            name = row.get("controller_name") or label
            try:
                cls = self.manager.controller(name)
            except PluginError:
                continue
            if cls.learnable is not None:
                out.append(label)
        return out

    # Staleness -----------------------------------------------------------------------
    def stale(self) -> list[str]:
        """Episodes of this folder saved with other settings than the scenario's now
        (their key differs, :mod:`fallbench.run.cache`): left out of the summary."""
        from fallbench.run.cache import episode_key

        out = []
        for spec in self.scenario.episodes():
            path = self.root / "episodes" / f"{spec.episode_id}.json"
            try:
                saved = json.loads(path.read_text()).get("config_hash")
            except (OSError, ValueError, AttributeError, RecursionError):
                continue
            try:
                current = episode_key(self.scenario, spec, self.manager, self.robot)
            except PluginError:
                current = None
            if saved != current:
                out.append(spec.episode_id)
        return out

    # Records -------------------------------------------------------------------------
    def record_path(self, row: dict) -> Path:
        return self.root / "episodes" / f"{row['episode_id']}.npz"

    def record(self, row: dict | None):
        """The episode's recorded time series (None if it has none)."""
        from fallbench.core.recording import EpisodeRecord

        if row is None or not self.record_path(row).is_file():
            return None
        try:
            return EpisodeRecord.load(self.record_path(row))
        except (OSError, ValueError, KeyError):
            return None


def write_reports(view, kind: str = "run") -> tuple[list[Path], list[str]]:
    """Write every report of ``kind`` that applies (and that the scenario does not skip;
    reports off by default only when the scenario asks for them). A report that fails
    does not stop the others: ``(written, one line per failed report)``."""
    spec = view.scenario.report
    written, failed = [], []
    for report in view.manager.reports(kind):
        wanted = report.name in spec.write or (getattr(report, "default", True)
                                               and report.name not in spec.skip)
        try:
            if wanted and report.applies(view):
                written += report.write(view)
        except Exception as exc:  # noqa: BLE001 - one broken report must not stop the rest
            failed.append(f"report {report.name}: {type(exc).__name__}: {exc}")
    return written, failed

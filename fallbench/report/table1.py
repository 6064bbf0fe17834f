"""The paper's Table I per engine, and the sim-to-sim transfer table.

:class:`Table1Report` writes ``table1_<engine>.csv`` / ``.md``: per push, the 10 ms
windowed and the raw peak impact force of the baseline (``none``), of a learnable
controller at its initial values and with values learned *for this robot on this
engine* (rows whose ``params_source`` is such a store; nothing else is ever listed as
learned), their ratios to the baseline (none where the baseline did not fall), the peak
kinetic energy, and whether the learned landing was a real tripod (as its controller
intends, final CoM at least ``report.min_final_com_fraction`` of the standing CoM). With
``report.compare_with_paper`` the paper's numbers (``paper_table1.csv``) sit beside
them; otherwise the peak trunk IMU acceleration does. It also draws the energies at the
push of interest (Figs. 9-10).

:class:`TransferReport` writes ``transfer.md`` / ``.csv`` when a run evaluates stores
learned on other engines: mean (worst) ratio of the 10 ms windowed peak to the baseline,
learned on (rows) x run on (columns).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from importlib import resources
from pathlib import Path

import numpy as np

from fallbench.core.report import Report
from fallbench.report.view import RunView, num, parse_source, ratio_or_nan

PAPER_CSV = "paper_table1.csv"


def paper_table() -> dict[tuple[float, float], dict[str, float]]:
    """Table I of the paper by (push_N, angle_deg); empty if the file is not shipped."""
    path = Path(str(resources.files("fallbench") / "data" / PAPER_CSV))
    if not path.is_file():
        return {}
    rows = [r for r in path.read_text().splitlines() if r and not r.startswith("#")]
    out = {}
    for row in csv.DictReader(rows):
        out[float(row["push_N"]), float(row["angle_deg"])] = {
            k: float(v) for k, v in row.items() if k not in ("push_N", "angle_deg")}
    return out


def _fmt(x: float, digits: int = 0) -> str:
    return "" if not np.isfinite(x) else f"{x:.{digits}f}"


def _first(rows: list[dict | None]) -> dict | None:
    return next((r for r in rows if r is not None), None)


def table1(view: RunView, engine: str, labels: list[str], timestep_s: float) -> list[dict]:
    """One record per push of ``engine`` at ``timestep_s``: baseline, initial and learned
    rows of the controller behind ``labels``."""
    paper = paper_table() if view.scenario.report.compare_with_paper else {}
    base_label = view.baseline_label
    out = []
    for push in view.pushes:
        none = view.get(engine, base_label, push, timestep_s)
        if none is None:
            continue
        rows = [view.get(engine, label, push, timestep_s) for label in labels]
        init = _first([r for r in rows if r is not None and view.source_kind(r) == "initial"])
        learned = _first([r for r in rows if view.learned_here(r)])
        p = paper.get(push, {})
        rec = {"push_N": push[0], "angle_deg": push[1]}
        for key, tag in (("peak_force_10ms_N", "10ms"), ("peak_force_N", "raw")):
            base = num(none, key)
            for label, row in (("none", none), ("initial", init), ("learned", learned)):
                rec[f"{label}_{tag}_N"] = num(row, key)
                if label != "none":
                    rec[f"{label}_{tag}_ratio"] = ratio_or_nan(num(row, key), base)
        rec["paper_none_N"] = p.get("no_control_N", math.nan)
        rec["paper_initial_N"] = p.get("start_of_learning_N", math.nan)
        rec["paper_learned_N"] = p.get("end_of_learning_N", math.nan)
        rec["paper_initial_ratio"] = rec["paper_initial_N"] / rec["paper_none_N"]
        rec["paper_learned_ratio"] = rec["paper_learned_N"] / rec["paper_none_N"]
        for label, row in (("none", none), ("initial", init), ("learned", learned)):
            rec[f"{label}_max_ke_J"] = num(row, "max_kinetic_energy_J")
        # No ratio where the baseline does not fall (no impact): its IMU peak is the push.
        base = num(none, "peak_imu_accel_mps2") if view.fell(none) else math.nan
        for label, row in (("none", none), ("initial", init), ("learned", learned)):
            rec[f"{label}_imu_mps2"] = num(row, "peak_imu_accel_mps2")
            if label != "none":
                rec[f"{label}_imu_ratio"] = ratio_or_nan(rec[f"{label}_imu_mps2"], base)
        rec["learned_final_com_m"] = num(learned, "final_com_height_m")
        rec["learned_is_tripod"] = view.real_tripod(learned)
        rec["learned_contacts"] = (learned or {}).get("contact_order", "")
        rec["learned_landing"] = (learned or {}).get("landing_detail", "")
        out.append(rec)
    return out


def _has_paper(recs: list[dict]) -> bool:
    return any(np.isfinite(r["paper_none_N"]) for r in recs)


def _tripod_note(view: RunView) -> str:
    return (f"*tripod*: landed as the controller intends (its declared contact sequence, "
            f"no forbidden contact) with a final CoM at least "
            f"{view.scenario.report.min_final_com_fraction:g} of the CoM height at the push "
            f"start (standing: {view.standing_com_m:.3f} m).")


def _column(header: str, key: str, digits: int = 0) -> tuple[str, Callable[[dict], str]]:
    return header, lambda r: _fmt(r[key], digits)


_PUSH = [("push N", lambda r: f"{r['push_N']:g}"), ("deg", lambda r: f"{r['angle_deg']:g}"),
         _column("none 10ms", "none_10ms_N"), _column("initial 10ms", "initial_10ms_N"),
         _column("learned 10ms", "learned_10ms_N"),
         _column("initial/none", "initial_10ms_ratio", 2),
         _column("learned/none", "learned_10ms_ratio", 2), _column("none raw", "none_raw_N")]
_TRIPOD = ("tripod", lambda r: "yes" if r["learned_is_tripod"] else "NO")

#: For a robot the paper gives no numbers for (NAO, G1, ...): the trunk IMU's peak
#: acceleration beside the impact forces.
_COLUMNS_NO_PAPER = [
    *_PUSH, _column("learned raw", "learned_raw_N"),
    _column("learned/none raw", "learned_raw_ratio", 2),
    _column("IMU none m/s2", "none_imu_mps2"), _column("IMU initial", "initial_imu_mps2"),
    _column("IMU learned", "learned_imu_mps2"),
    _column("IMU learned/none", "learned_imu_ratio", 2),
    _column("KE none J", "none_max_ke_J", 2), _column("KE learned J", "learned_max_ke_J", 2),
    _column("final CoM m", "learned_final_com_m", 3), _TRIPOD]
_COLUMNS_PAPER = [
    *_PUSH, _column("initial raw", "initial_raw_N"), _column("learned raw", "learned_raw_N"),
    _column("learned/none raw", "learned_raw_ratio", 2),
    _column("paper none", "paper_none_N"), _column("paper initial", "paper_initial_N"),
    _column("paper learned", "paper_learned_N"),
    _column("paper initial/none", "paper_initial_ratio", 2),
    _column("paper learned/none", "paper_learned_ratio", 2),
    _column("KE none J", "none_max_ke_J"), _column("KE learned J", "learned_max_ke_J"),
    _column("final CoM m", "learned_final_com_m", 3), _TRIPOD]


def _table1_md(view: RunView, engine: str, recs: list[dict], timestep_s: float) -> str:
    paper = _has_paper(recs)
    columns = _COLUMNS_PAPER if paper else _COLUMNS_NO_PAPER
    measured = ("10 ms windowed and raw (per step). Paper: Table I (Webots, raw peaks, "
                "rounded to 100 N)." if paper else
                "10 ms windowed and raw (per step); the peak trunk IMU acceleration (the "
                "accelerometer's norm |a - g|, 10 ms average). The paper gives no numbers "
                "for this robot.")
    lines = [f"# Table I on {engine}", "",
             f"Time step {timestep_s:g} s (the engine's settings and contact model are in "
             "`run.json`). Peak impact force (N) over the impact links (see "
             f"`fallbench.metrics`): {measured} *none* is the baseline "
             f"`{view.baseline_label}`; *learned* holds "
             "only parameters learned for this robot on this engine. " + _tripod_note(view),
             "", "| " + " | ".join(h for h, _ in columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r) for _, cell in columns) + " |" for r in recs]
    lines += ["", *summary_lines(view, engine, recs)]
    return "\n".join(lines) + "\n"


def summary_lines(view: RunView, engine: str, recs: list[dict]) -> list[str]:
    def stats(key):
        x = np.array([r[key] for r in recs], float)
        x = x[np.isfinite(x)]
        return (float(x.mean()), float(x.max())) if len(x) else (math.nan, math.nan)

    # Only the variants the scenario ran (a run without the tripod's initial values has
    # no initial/none ratio, and no "learned below initial" to count).
    labels = [label for label in ("initial", "learned")
              if any(np.isfinite(r[f"{label}_10ms_N"]) for r in recs)]
    out = []
    for tag in ("10ms", "raw"):
        for label in labels:
            mean, worst = stats(f"{label}_{tag}_ratio")
            out.append(f"- {engine}, {tag} peak, {label}/none: mean {mean:.3f}, worst "
                       f"{worst:.3f}")
    if _has_paper(recs):
        pm, pw = stats("paper_learned_ratio")
        out.append(f"- paper, learned/none: mean {pm:.3f}, worst {pw:.3f}")
    else:
        for label in labels:
            mean, worst = stats(f"{label}_imu_ratio")
            out.append(f"- {engine}, peak IMU acceleration, {label}/none: mean {mean:.3f}, "
                       f"worst {worst:.3f}")
    still = [f"{r['push_N']:g} N {r['angle_deg']:g} deg" for r in recs
             if not r["none_10ms_N"] > 0]
    if still:
        out.append(f"- without fall control the robot does not fall from {len(still)} "
                   f"push(es): {'; '.join(still)} (no ratio there)")
    if labels == ["initial", "learned"]:
        beats = [r for r in recs if r["learned_10ms_N"] < r["initial_10ms_N"]]
        out.append(f"- learned below initial (10 ms peak) on {len(beats)} of {len(recs)} "
                   "pushes")
    missing = [f"{r['push_N']:g} N {r['angle_deg']:g} deg" for r in recs
               if not np.isfinite(r["learned_10ms_N"])]
    if missing:
        out.append(f"- no parameters learned for this robot on {engine} at: "
                   f"{'; '.join(missing)}")
    bad = [f"{r['push_N']:g} N {r['angle_deg']:g} deg ({r['learned_contacts']}, final CoM "
           f"{r['learned_final_com_m']:.2f} m" + (f"; {r['learned_landing']}"
                                                   if r["learned_landing"] else "") + ")"
           for r in recs if np.isfinite(r["learned_10ms_N"]) and not r["learned_is_tripod"]]
    have = len(recs) - len(missing)
    out.append(f"- real tripods: {have - len(bad)} of {have}"
               + (f"; not: {'; '.join(bad)}" if bad else ""))
    focus = view.focus()
    ke = next((r for r in recs if (r["push_N"], r["angle_deg"]) == focus), None)
    if ke:
        paper = "; paper 40/147 = 0.27" if _has_paper(recs) else ""
        def joules(x: float) -> str:
            return f"{x:.0f} J" if np.isfinite(x) else "-"

        out.append(f"- peak KE at {focus[0]:g} N, {focus[1]:g} deg: none "
                   f"{joules(ke['none_max_ke_J'])}, initial {joules(ke['initial_max_ke_J'])}, "
                   f"learned {joules(ke['learned_max_ke_J'])} (learned/none "
                   f"{ke['learned_max_ke_J'] / ke['none_max_ke_J']:.2f}{paper})")
    return out


def _csv_rows(recs: list[dict]) -> list[dict]:
    return [{k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()}
            for r in recs]


class Table1Report(Report):
    name = "table1"

    def applies(self, view: RunView) -> bool:
        return view.has_baseline() and any(view.learned_here(r) for r in view.ok)

    def write(self, view: RunView) -> list[Path]:
        written = []
        groups: dict[str, list[str]] = {}
        for label in view.learnable_names():
            name = next(r for r in view.ok if r["controller"] == label).get(
                "controller_name") or label
            groups.setdefault(name, []).append(label)
        study = len(view.timesteps) > 1  # one table per time step, named by it
        for name, labels in groups.items():
            for dt in view.timesteps:
                suffix = ("" if len(groups) == 1 else f"_{name}") + (f"_{dt:g}s" if study
                                                                     else "")
                for engine in view.engines:
                    recs = table1(view, engine, labels, dt)
                    if not recs or all(not np.isfinite(r["learned_10ms_N"]) for r in recs):
                        continue
                    written.append(view.write_dicts(f"table1_{engine}{suffix}.csv",
                                                    _csv_rows(recs)))
                    written.append(view.write_text(f"table1_{engine}{suffix}.md",
                                                   _table1_md(view, engine, recs, dt)))
                    written += self._energy_plots(view, engine, labels, suffix, dt)
        return written

    @staticmethod
    def _energy_plots(view: RunView, engine: str, labels: list[str], suffix: str,
                      timestep_s: float) -> list[Path]:
        from fallbench.report.plots import plot_energies, plot_pe_ke

        focus = view.focus()
        rows = [view.get(engine, label, focus, timestep_s) for label in labels]
        chosen = [view.get(engine, view.baseline_label, focus, timestep_s),
                  _first([r for r in rows if r is not None and view.source_kind(r) == "initial"]),
                  _first([r for r in rows if view.learned_here(r)])]
        recs = {}
        for row in chosen:
            rec = view.record(row)
            if rec is not None:
                recs[row["controller"]] = rec
        if len(recs) < 2:
            return []
        stem = f"plots/table1_{engine}{suffix}_{focus[0]:g}N_{focus[1]:g}deg"
        return [plot_energies(recs, view.path(f"{stem}_energies.png")),
                plot_pe_ke(recs, view.path(f"{stem}_pe_ke.png"))]


def transfer(view: RunView) -> tuple[list[str], list[str], dict]:
    """Mean 10 ms peak ratio to the baseline: {(learned on, run on): (mean, worst, n)}."""
    ratios: dict[tuple[str, str], list[float]] = {}
    for row in view.ok:
        src = parse_source(row.get("params_source", ""))
        if src.get("kind") != "store" or src.get("robot") != view.robot.name:
            continue
        ratios.setdefault((src["engine"], row["simulator"]), []).append(
            view.ratio(row, "peak_force_10ms_N", require_fall=False))
    sources = sorted({s for s, _ in ratios})
    targets = sorted(view.engines)
    def finite(v):  # a baseline with no impact gives NaN ratios
        v = [x for x in v if np.isfinite(x)]
        return (float(np.mean(v)), float(np.max(v))) if v else (float("nan"), float("nan"))

    table = {key: (*finite(v), len(v)) for key, v in ratios.items()}
    return sources, targets, table


class TransferReport(Report):
    name = "transfer"

    def applies(self, view: RunView) -> bool:
        if not view.has_baseline():
            return False
        sources, _, table = transfer(view)
        return any(src != dst for src, dst in table)

    def write(self, view: RunView) -> list[Path]:
        sources, targets, table = transfer(view)
        lines = ["# Sim-to-sim transfer", "",
                 "Parameters learned on one engine (rows) evaluated on each engine "
                 "(columns): mean (worst) ratio of the 10 ms windowed peak impact force to "
                 f"`{view.baseline_label}` on the same engine and push.", "",
                 "| learned on \\ run on | " + " | ".join(targets) + " |",
                 "|---|" + "---|" * len(targets)]
        csv_rows = []
        for src in sources:
            cells = []
            for dst in targets:
                mean, worst, n = table.get((src, dst), (math.nan, math.nan, 0))
                cells.append(f"{mean:.3f} ({worst:.2f})" if n else "")
                csv_rows.append({"learned_on": src, "run_on": dst, "mean_ratio": mean,
                                 "worst_ratio": worst, "pushes": n})
            lines.append(f"| {src} | " + " | ".join(cells) + " |")
        md = view.write_text("transfer.md", "\n".join(lines) + "\n")
        return [md, view.write_dicts("transfer.csv", _csv_rows(csv_rows))]

"""The paper's Table I per engine, the tripod checks, and the sim-to-sim transfer table.

``paper_reports(results_dir)`` reads ``summary.csv`` and writes, when the run has the
controllers they need (by label):

- ``table1_<engine>.csv`` / ``.md`` (labels ``none``, ``tripod_initial``, ``tripod``):
  per push, the 10 ms windowed and the raw peak impact force of no control, the initial
  and the learned tripod, their ratios to ``none``, the paper's numbers
  (``paper_table1.csv``) beside them, the peak kinetic energy and whether the landing
  was a real tripod: no trunk, pelvis or head contact and a final CoM height of at
  least :func:`tripod_com_m` (half the standing CoM height, at most ``TRIPOD_COM_M``);
  for a robot the paper has no numbers for (NAO) the paper columns give way to the
  peak trunk IMU acceleration;
- ``transfer.md`` / ``.csv`` (labels ``tripod_from_<engine>``): parameters learned on
  each engine evaluated on every engine, as the mean ratio of the 10 ms windowed peak
  to ``none``;
- ``table1_<engine>_280N_0deg_energies.png`` and ``..._pe_ke.png`` (Figs. 9-10).
"""

from __future__ import annotations

import csv
import math
from importlib import resources
from pathlib import Path

import numpy as np

from fallbench.report.strategies import trunk_links
from fallbench.run.results import ratio_or_nan, row_float

TRIPOD_COM_M = 0.35  # m, half of the full-size robot's standing CoM height
LEARNED, INITIAL, NONE = "tripod", "tripod_initial", "none"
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


_f = row_float  # a summary value as a float, NaN if missing


def tripod_com_m(row: dict) -> float:
    """The final CoM height of a real tripod: half the standing CoM height
    (``initial_com_height_m``), at most TRIPOD_COM_M (so 0.35 m for the full-size robot,
    0.13 m for NAO); TRIPOD_COM_M if the row does not say."""
    half = 0.5 * _f(row, "initial_com_height_m")
    return min(TRIPOD_COM_M, half) if math.isfinite(half) else TRIPOD_COM_M


def is_tripod(row: dict) -> bool:
    """No trunk, pelvis or head contact, and the CoM ends at least :func:`tripod_com_m`
    high."""
    links = set((row.get("contact_order") or "").split(";"))
    touched = links & trunk_links(row.get("robot"))
    return not touched and _f(row, "final_com_height_m") >= tripod_com_m(row)


def _index(rows: list[dict]) -> dict:
    return {(r["simulator"], r["controller"], float(r["push_N"]), float(r["angle_deg"])): r
            for r in rows if r.get("status") == "ok"}


def _fmt(x: float, digits: int = 0) -> str:
    return "" if not np.isfinite(x) else f"{x:.{digits}f}"


def table1(rows: list[dict], engine: str) -> list[dict]:
    by, paper = _index(rows), paper_table()
    pushes = sorted({(k[2], k[3]) for k in by if k[0] == engine and k[1] == NONE})
    out = []
    for push in pushes:
        none, init, learned = (by.get((engine, c, *push)) for c in (NONE, INITIAL, LEARNED))
        p = paper.get(push, {})
        rec = {"push_N": push[0], "angle_deg": push[1]}
        for key, tag in (("peak_force_10ms_N", "10ms"), ("peak_force_N", "raw")):
            base = _f(none, key)
            for label, row in (("none", none), ("initial", init), ("learned", learned)):
                rec[f"{label}_{tag}_N"] = _f(row, key)
                if label != "none":
                    rec[f"{label}_{tag}_ratio"] = ratio_or_nan(_f(row, key), base)
        rec["paper_none_N"] = p.get("no_control_N", math.nan)
        rec["paper_initial_N"] = p.get("start_of_learning_N", math.nan)
        rec["paper_learned_N"] = p.get("end_of_learning_N", math.nan)
        rec["paper_initial_ratio"] = rec["paper_initial_N"] / rec["paper_none_N"]
        rec["paper_learned_ratio"] = rec["paper_learned_N"] / rec["paper_none_N"]
        for label, row in (("none", none), ("initial", init), ("learned", learned)):
            rec[f"{label}_max_ke_J"] = _f(row, "max_kinetic_energy_J")
        # No ratio where `none` does not fall (no impact): its IMU peak is only the push.
        base = _f(none, "peak_imu_accel_mps2") if _f(none, "peak_force_10ms_N") > 0 \
            else math.nan
        for label, row in (("none", none), ("initial", init), ("learned", learned)):
            rec[f"{label}_imu_mps2"] = _f(row, "peak_imu_accel_mps2")
            if label != "none":
                rec[f"{label}_imu_ratio"] = ratio_or_nan(rec[f"{label}_imu_mps2"], base)
        rec["learned_final_com_m"] = _f(learned, "final_com_height_m")
        rec["learned_is_tripod"] = bool(learned) and is_tripod(learned)
        rec["learned_contacts"] = (learned or {}).get("contact_order", "")
        out.append(rec)
    return out


def _has_paper(recs: list[dict]) -> bool:
    return any(np.isfinite(r["paper_none_N"]) for r in recs)


def _table1_md_no_paper(engine: str, recs: list[dict]) -> str:
    """Table I for a robot the paper gives no numbers for (NAO): the trunk IMU's peak
    acceleration beside the impact forces."""
    head = ("| push N | deg | none 10ms | initial 10ms | learned 10ms | initial/none | "
            "learned/none | none raw | learned raw | learned/none raw | IMU none m/s2 | "
            "IMU initial | IMU learned | IMU learned/none | KE none J | KE learned J | "
            "final CoM m | tripod |")
    lines = [f"# Table I on {engine}", "",
             "Peak impact force (N) over the impact links (see `fallbench.metrics.episode`): "
             "10 ms windowed and raw (per step); the peak trunk IMU acceleration (the "
             "accelerometer's norm |a - g|, 10 ms average). The paper gives no numbers for "
             "this robot. *tripod*: no trunk, pelvis or head contact and a final CoM at "
             "least half the standing CoM height.", "", head,
             "|" + "---|" * (head.count("|") - 1)]
    for r in recs:
        cells = [f"{r['push_N']:g}", f"{r['angle_deg']:g}", _fmt(r["none_10ms_N"]),
                 _fmt(r["initial_10ms_N"]), _fmt(r["learned_10ms_N"]),
                 _fmt(r["initial_10ms_ratio"], 2), _fmt(r["learned_10ms_ratio"], 2),
                 _fmt(r["none_raw_N"]), _fmt(r["learned_raw_N"]),
                 _fmt(r["learned_raw_ratio"], 2), _fmt(r["none_imu_mps2"]),
                 _fmt(r["initial_imu_mps2"]), _fmt(r["learned_imu_mps2"]),
                 _fmt(r["learned_imu_ratio"], 2), _fmt(r["none_max_ke_J"], 2),
                 _fmt(r["learned_max_ke_J"], 2), _fmt(r["learned_final_com_m"], 3),
                 "yes" if r["learned_is_tripod"] else "NO"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", *summary_lines(engine, recs)]
    return "\n".join(lines) + "\n"


def _table1_md(engine: str, recs: list[dict]) -> str:
    if not _has_paper(recs):
        return _table1_md_no_paper(engine, recs)
    head = ("| push N | deg | none 10ms | initial 10ms | learned 10ms | initial/none | "
            "learned/none | none raw | initial raw | learned raw | learned/none raw | "
            "paper none | paper initial | paper learned | paper initial/none | "
            "paper learned/none | KE none J | KE learned J | final CoM m | tripod |")
    lines = [f"# Table I on {engine}", "",
             "Peak impact force (N) over the impact links (see `fallbench.metrics.episode`): "
             "10 ms windowed and raw (per step). Paper: Table I (Webots, raw peaks, rounded "
             "to 100 N). *tripod*: no trunk, pelvis or head contact and final CoM >= "
             f"{TRIPOD_COM_M} m.", "", head, "|" + "---|" * (head.count("|") - 1)]
    for r in recs:
        cells = [f"{r['push_N']:g}", f"{r['angle_deg']:g}", _fmt(r["none_10ms_N"]),
                 _fmt(r["initial_10ms_N"]), _fmt(r["learned_10ms_N"]),
                 _fmt(r["initial_10ms_ratio"], 2), _fmt(r["learned_10ms_ratio"], 2),
                 _fmt(r["none_raw_N"]), _fmt(r["initial_raw_N"]), _fmt(r["learned_raw_N"]),
                 _fmt(r["learned_raw_ratio"], 2), _fmt(r["paper_none_N"]),
                 _fmt(r["paper_initial_N"]), _fmt(r["paper_learned_N"]),
                 _fmt(r["paper_initial_ratio"], 2), _fmt(r["paper_learned_ratio"], 2),
                 _fmt(r["none_max_ke_J"]), _fmt(r["learned_max_ke_J"]),
                 _fmt(r["learned_final_com_m"], 3), "yes" if r["learned_is_tripod"] else "NO"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", *summary_lines(engine, recs)]
    return "\n".join(lines) + "\n"


def summary_lines(engine: str, recs: list[dict]) -> list[str]:
    def stats(key):
        x = np.array([r[key] for r in recs], float)
        x = x[np.isfinite(x)]
        return (float(x.mean()), float(x.max())) if len(x) else (math.nan, math.nan)

    out = []
    for tag in ("10ms", "raw"):
        for label in ("initial", "learned"):
            mean, worst = stats(f"{label}_{tag}_ratio")
            out.append(f"- {engine}, {tag} peak, {label}/none: mean {mean:.3f}, worst "
                       f"{worst:.3f}")
    if _has_paper(recs):
        pm, pw = stats("paper_learned_ratio")
        out.append(f"- paper, learned/none: mean {pm:.3f}, worst {pw:.3f}")
    else:
        for label in ("initial", "learned"):
            mean, worst = stats(f"{label}_imu_ratio")
            out.append(f"- {engine}, peak IMU acceleration, {label}/none: mean {mean:.3f}, "
                       f"worst {worst:.3f}")
    still = [f"{r['push_N']:g} N {r['angle_deg']:g} deg" for r in recs
             if not r["none_10ms_N"] > 0]
    if still:
        out.append(f"- without fall control the robot does not fall from {len(still)} "
                   f"push(es): {'; '.join(still)} (no ratio there)")
    beats = [r for r in recs if r["learned_10ms_N"] < r["initial_10ms_N"]]
    out.append(f"- learned below initial (10 ms peak) on {len(beats)} of {len(recs)} pushes")
    bad = [f"{r['push_N']:g} N {r['angle_deg']:g} deg ({r['learned_contacts']}, final CoM "
           f"{r['learned_final_com_m']:.2f} m)" for r in recs if not r["learned_is_tripod"]]
    out.append(f"- real tripods: {len(recs) - len(bad)} of {len(recs)}"
               + (f"; not: {'; '.join(bad)}" if bad else ""))
    ke = next((r for r in recs if (r["push_N"], r["angle_deg"]) == (280.0, 0.0)), None)
    if ke:
        out.append(f"- peak KE at 280 N, 0 deg: none {ke['none_max_ke_J']:.0f} J, initial "
                   f"{ke['initial_max_ke_J']:.0f} J, learned {ke['learned_max_ke_J']:.0f} J "
                   f"(learned/none {ke['learned_max_ke_J'] / ke['none_max_ke_J']:.2f}; paper "
                   "40/147 = 0.27)")
    return out


def _write_csv(path: Path, recs: list[dict]) -> Path:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(recs[0]))
        writer.writeheader()
        for r in recs:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v)
                             for k, v in r.items()})
    return path


def transfer(rows: list[dict]) -> tuple[list[str], list[str], dict]:
    """Mean 10 ms peak ratio to none: {(learned on, evaluated on): ratio}."""
    by = _index(rows)
    sources = sorted({k[1][len("tripod_from_"):] for k in by
                      if k[1].startswith("tripod_from_")})
    targets = sorted({k[0] for k in by})
    table = {}
    for src in sources:
        for dst in targets:
            ratios = []
            for (sim, ctrl, *push), row in by.items():
                if sim == dst and ctrl == f"tripod_from_{src}":
                    base = _f(by.get((dst, NONE, *push)), "peak_force_10ms_N")
                    ratios.append(_f(row, "peak_force_10ms_N") / base)
            if ratios:
                table[src, dst] = (float(np.nanmean(ratios)), float(np.nanmax(ratios)),
                                   len(ratios))
    return sources, targets, table


def _write_transfer(root: Path, rows: list[dict]) -> list[Path]:
    sources, targets, table = transfer(rows)
    if not table:
        return []
    lines = ["# Sim-to-sim transfer", "",
             "Tripod parameters learned on one engine (rows) evaluated on each engine "
             "(columns): mean (worst) ratio of the 10 ms windowed peak impact force to "
             "`none` on the same engine and push.", "",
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
    md = root / "transfer.md"
    md.write_text("\n".join(lines) + "\n")
    return [md, _write_csv(root / "transfer.csv", csv_rows)]


def _energy_plots(root: Path, engine: str) -> list[Path]:
    from fallbench.report.plots import plot_energies, plot_pe_ke
    from fallbench.run.recording import EpisodeRecord

    recs = {}
    for label in (NONE, INITIAL, LEARNED):
        path = root / "episodes" / f"{engine}__{label}__280N_0deg.npz"
        if path.is_file():
            recs[label] = EpisodeRecord.load(path)
    if len(recs) < 2:
        return []
    plots = root / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    stem = f"table1_{engine}_280N_0deg"
    return [plot_energies(recs, plots / f"{stem}_energies.png"),
            plot_pe_ke(recs, plots / f"{stem}_pe_ke.png")]


def paper_reports(results_dir: str | Path) -> list[Path]:
    from fallbench.run.results import read_summary

    root = Path(results_dir)
    rows = read_summary(root / "summary.csv")
    written = []
    controllers = {r["controller"] for r in rows}
    if {NONE, LEARNED} <= controllers:
        for engine in dict.fromkeys(r["simulator"] for r in rows):
            recs = table1(rows, engine)
            if not recs:
                continue
            md = root / f"table1_{engine}.md"
            md.write_text(_table1_md(engine, recs))
            written += [_write_csv(root / f"table1_{engine}.csv", recs), md]
            written += _energy_plots(root, engine)
    if NONE in controllers:
        written += _write_transfer(root, rows)
    return written

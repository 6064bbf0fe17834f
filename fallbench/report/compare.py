"""Cross-engine comparison and time-step convergence reports from a results folder.

``compare_report(results_dir)`` writes to ``<results_dir>/compare/``:

- ``engines.csv`` / ``engines.md``: for each metric and episode (controller, push,
  angle, time step), one column per engine and the spread (max / min). The Markdown
  says which metrics agree across engines (median spread within ``AGREE_SPREAD``) and
  which are engine-specific; ``engines.png`` plots every metric per engine.
- when the run compares controllers with ``none``: ``strategies.*`` (see
  :mod:`fallbench.report.strategies`);
- when the run has several time steps: ``timestep.csv`` / ``timestep.md`` /
  ``timestep.png``: each metric against the time step per engine, and whether it
  converges (changes by less than ``CONVERGED_REL`` between the two smallest steps).
"""

from __future__ import annotations

import csv
import math
import statistics
from collections import defaultdict
from pathlib import Path

from fallbench.run.results import read_summary

#: Metrics compared across engines: (summary column, label)
METRICS = [
    ("peak_force_N", "raw peak force (N)"),
    ("peak_force_10ms_N", "10 ms windowed peak force (N)"),
    ("impulse_Ns", "impact impulse (N s)"),
    ("impulse_non_foot_Ns", "impact impulse on non-foot links (N s)"),
    ("max_impact_velocity_mps", "max impact velocity (m/s)"),
    ("max_kinetic_energy_J", "max kinetic energy (J)"),
    ("first_contact_time_s", "first non-foot contact time after the push (s)"),
    ("min_com_height_m", "min CoM height (m)"),
    ("peak_trunk_accel_mps2", "peak trunk acceleration (m/s^2)"),
]
AGREE_SPREAD = 1.10  # max/min across engines at or below this: the metric agrees
ROUGH_SPREAD = 1.50  # at or below this: it agrees roughly; above: engine-specific
CONVERGED_REL = 0.05  # relative change between the two smallest time steps


def _float(value: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def spread(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) < 2:
        return math.nan
    lo, hi = min(finite), max(finite)
    return hi / lo if lo > 0 else math.inf


def _episode_key(row: dict) -> tuple:
    return (row["controller"], float(row["push_N"]), float(row["angle_deg"]),
            float(row["timestep_s"]))


def engine_table(rows: list[dict]) -> tuple[list[str], dict]:
    """{metric: {episode key: {engine: value}}} over the rows with status ok."""
    engines = sorted({r["simulator"] for r in rows})
    table: dict = defaultdict(lambda: defaultdict(dict))
    for r in rows:
        if r.get("status") != "ok":
            continue
        for metric, _ in METRICS:
            table[metric][_episode_key(r)][r["simulator"]] = _float(r.get(metric))
        table["first_contact_body"][_episode_key(r)][r["simulator"]] = r["first_contact_body"]
    return engines, table


def _sideless(link: str | None) -> str | None:
    """``l_thigh`` and ``r_thigh`` alike: symmetric links often land in the same step."""
    if link and link[:2] in ("l_", "r_"):
        return link[2:]
    return link


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return "-"
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def compare_report(results_dir: str | Path) -> list[Path]:
    results_dir = Path(results_dir)
    rows = read_summary(results_dir / "summary.csv")
    out_dir = results_dir / "compare"
    out_dir.mkdir(exist_ok=True)
    written = []
    engines, table = engine_table(rows)
    if len(engines) > 1:
        written += _write_engines(out_dir, engines, table)
    timesteps = sorted({float(r["timestep_s"]) for r in rows})
    if len(timesteps) > 1:
        written += _write_timestep(out_dir, rows, engines, timesteps)
    else:
        from fallbench.report.strategies import strategy_report

        written += strategy_report(rows, out_dir)
    return written


def _write_engines(out_dir: Path, engines: list[str], table: dict) -> list[Path]:
    csv_path, md_path = out_dir / "engines.csv", out_dir / "engines.md"
    verdicts = []
    with csv_path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["metric", "controller", "push_N", "angle_deg", "timestep_s",
                         *engines, "spread_max_over_min"])
        for metric, _ in METRICS:
            for key, values in sorted(table[metric].items()):
                vals = [values.get(e, math.nan) for e in engines]
                writer.writerow([metric, *key, *[f"{v:.6g}" for v in vals],
                                 f"{spread(vals):.4g}"])
    lines = ["# Cross-engine comparison", "",
             f"Engines: {', '.join(engines)}. Spread = max / min across engines. A metric "
             f"*agrees* when its median spread over the episodes is at most "
             f"{AGREE_SPREAD:.2f}, *agrees roughly* up to {ROUGH_SPREAD:.2f}, and is "
             f"*engine-specific* above.", ""]
    summary = ["| metric | median spread | worst spread | verdict |", "|---|---|---|---|"]
    body = []
    for metric, label in METRICS:
        spreads = [spread([v.get(e, math.nan) for e in engines])
                   for v in table[metric].values()]
        spreads = [s for s in spreads if math.isfinite(s)]
        if not spreads:
            continue
        med, worst = statistics.median(spreads), max(spreads)
        verdict = ("agrees" if med <= AGREE_SPREAD else
                   "agrees roughly" if med <= ROUGH_SPREAD else "engine-specific")
        verdicts.append((metric, verdict))
        summary.append(f"| {label} | {med:.3f} | {worst:.3f} | {verdict} |")
        body += [f"## {label}", "", "| controller | push N | angle deg | dt s | "
                 + " | ".join(engines) + " | spread |",
                 "|---|---|---|---|" + "---|" * (len(engines) + 1)]
        for key, values in sorted(table[metric].items()):
            vals = [values.get(e, math.nan) for e in engines]
            body.append(f"| {key[0]} | {key[1]:g} | {key[2]:g} | {key[3]:g} | "
                        + " | ".join(_fmt(v) for v in vals) + f" | {spread(vals):.3f} |")
        body.append("")
    firsts = list(table["first_contact_body"].values())
    same = sum(len({v.get(e) for e in engines}) == 1 for v in firsts)
    same_side_free = sum(len({_sideless(v.get(e)) for e in engines}) == 1 for v in firsts)
    summary.append(f"| first non-foot contact link | - | - | same on {same} of {len(firsts)} "
                   f"episodes; same up to left/right on {same_side_free} |")
    lines += summary + ["", "The raw one-step peak depends on each engine's contact model and "
                        "time step; compare engines with the windowed peak, the impulse, the "
                        "impact velocity and the energy.", ""] + body
    md_path.write_text("\n".join(lines))
    return [csv_path, md_path, _plot_engines(out_dir / "engines.png", engines, table)]


def _plot_engines(path: Path, engines: list[str], table: dict) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 2.4 * math.ceil(len(METRICS) / 2)), layout="constrained")
    axes = fig.subplots(math.ceil(len(METRICS) / 2), 2).ravel()
    for ax, (metric, label) in zip(axes, METRICS):
        keys = sorted(table[metric])
        for e in engines:
            ax.plot(range(len(keys)), [table[metric][k].get(e, math.nan) for k in keys],
                    marker="o", ms=3, label=e)
        ax.set_title(label, fontsize=9)
        ax.set_xticks(range(len(keys)))
        ax.set_xticklabels([f"{k[0]}\n{k[1]:g}N {k[2]:g}°" for k in keys], fontsize=6)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    for ax in axes[len(METRICS):]:
        ax.set_visible(False)
    fig.suptitle("The same episodes on each engine")
    fig.savefig(path, dpi=110)
    return path


def _write_timestep(out_dir: Path, rows: list[dict], engines: list[str],
                    timesteps: list[float]) -> list[Path]:
    # mean of each metric over the episodes, per (engine, dt)
    means: dict = defaultdict(dict)
    for metric, _ in METRICS:
        for e in engines:
            for dt in timesteps:
                vals = [_float(r.get(metric)) for r in rows if r["simulator"] == e
                        and float(r["timestep_s"]) == dt and r.get("status") == "ok"]
                vals = [v for v in vals if math.isfinite(v)]
                means[metric][e, dt] = statistics.mean(vals) if vals else math.nan
    csv_path, md_path = out_dir / "timestep.csv", out_dir / "timestep.md"
    small = sorted(timesteps)[:2]
    header = ["metric", "engine", *[f"dt={dt:g}s" for dt in timesteps],
              "change_between_two_smallest", "converges"]
    lines = ["# Time-step study", "",
             f"Each value is the mean over the run's episodes. A metric converges on an "
             f"engine when it changes by less than {CONVERGED_REL:.0%} between the two "
             f"smallest steps ({small[0]:g} s and {small[1]:g} s).", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    with csv_path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for metric, label in METRICS:
            for e in engines:
                vals = [means[metric][e, dt] for dt in timesteps]
                a, b = means[metric][e, small[0]], means[metric][e, small[1]]
                change = abs(a - b) / abs(a) if a else math.nan
                ok = "yes" if change < CONVERGED_REL else "no"
                writer.writerow([metric, e, *[f"{v:.6g}" for v in vals], f"{change:.4g}", ok])
                lines.append(f"| {label} | {e} | " + " | ".join(_fmt(v) for v in vals)
                             + f" | {change:.1%} | {ok} |")
    md_path.write_text("\n".join(lines) + "\n")
    return [csv_path, md_path, _plot_timestep(out_dir / "timestep.png", engines, timesteps,
                                              means)]


def _plot_timestep(path: Path, engines, timesteps, means) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 2.4 * math.ceil(len(METRICS) / 2)), layout="constrained")
    axes = fig.subplots(math.ceil(len(METRICS) / 2), 2).ravel()
    for ax, (metric, label) in zip(axes, METRICS):
        for e in engines:
            ax.plot([dt * 1e3 for dt in timesteps], [means[metric][e, dt] for dt in timesteps],
                    marker="o", label=e)
        ax.set_xscale("log")
        ax.set_xlabel("time step (ms)", fontsize=8)
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    for ax in axes[len(METRICS):]:
        ax.set_visible(False)
    fig.suptitle("Metrics against the time step")
    fig.savefig(path, dpi=110)
    return path

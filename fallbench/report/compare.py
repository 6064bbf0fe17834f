"""Cross-engine comparison and time-step convergence reports.

- :class:`EnginesReport` (a run on several engines) writes ``compare/engines.csv`` /
  ``.md`` / ``.png``: for each compared metric (the registry's ``compare`` columns) and
  episode (controller, push, angle, time step), one column per engine and the spread
  (max / min). The Markdown says which metrics agree across engines (median spread
  within ``AGREE_SPREAD``) and which are engine-specific; a link metric (the first
  contact) is compared for sameness, up to left and right.
- :class:`TimestepReport` (a run at several time steps) writes ``compare/timestep.*``:
  each metric against the time step per engine, and whether it converges (changes by
  less than ``CONVERGED_REL`` between the two smallest steps).
"""

from __future__ import annotations

import math
import re
import statistics
from collections import defaultdict
from pathlib import Path

from fallbench.core.report import Report
from fallbench.report.view import RunView, num

AGREE_SPREAD = 1.10  # max/min across engines at or below this: the metric agrees
ROUGH_SPREAD = 1.50  # at or below this: it agrees roughly; above: engine-specific
CONVERGED_REL = 0.05  # relative change between the two smallest time steps
_SIDE = re.compile(r"(?i)(^|[_\-])(l|r|left|right)(?=[_\-]|$)")


def spread(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    if len(finite) < 2:
        return math.nan
    lo, hi = min(finite), max(finite)
    return hi / lo if lo > 0 else math.inf


def compared(view: RunView) -> tuple[list, list]:
    """The registry's compared metrics: (numbers, links), as (column, title) pairs."""
    metrics = [m for m in view.manager.metrics() if m.compare]
    return ([(m.column, m.title) for m in metrics if m.kind == "number"],
            [(m.column, m.title) for m in metrics if m.kind == "link"])


def _episode_key(row: dict) -> tuple:
    return (row["controller"], float(row["push_N"]), float(row["angle_deg"]),
            float(row["timestep_s"]))


def engine_table(view: RunView) -> tuple[list[str], dict]:
    """{metric: {episode key: {engine: value}}} over the rows with status ok."""
    numbers, links = compared(view)
    engines = sorted(view.engines)
    table: dict = defaultdict(lambda: defaultdict(dict))
    for r in view.ok:
        for metric, _ in numbers:
            table[metric][_episode_key(r)][r["simulator"]] = num(r, metric)
        for metric, _ in links:
            table[metric][_episode_key(r)][r["simulator"]] = r.get(metric, "")
    return engines, table


def sideless(link: str | None) -> str | None:
    """``l_thigh`` and ``r_thigh`` (``left_knee_link``, ``leg_right_4_link``) alike:
    symmetric links often land in the same step."""
    return _SIDE.sub(r"\1", link) if link else link


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return "-"
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


class EnginesReport(Report):
    name = "engines"

    def applies(self, view: RunView) -> bool:
        return len(view.engines) > 1

    def write(self, view: RunView) -> list[Path]:
        engines, table = engine_table(view)
        numbers, links = compared(view)
        verdicts = []
        csv_rows = []
        for metric, _ in numbers:
            for key, values in sorted(table[metric].items()):
                vals = [values.get(e, math.nan) for e in engines]
                csv_rows.append([metric, *key, *[f"{v:.6g}" for v in vals],
                                 f"{spread(vals):.4g}"])
        csv_path = view.write_csv("compare/engines.csv", [
            "metric", "controller", "push_N", "angle_deg", "timestep_s", *engines,
            "spread_max_over_min"], csv_rows)
        lines = ["# Cross-engine comparison", "",
                 f"Engines: {', '.join(engines)}. Spread = max / min across engines. A metric "
                 f"*agrees* when its median spread over the episodes is at most "
                 f"{AGREE_SPREAD:.2f}, *agrees roughly* up to {ROUGH_SPREAD:.2f}, and is "
                 f"*engine-specific* above.", ""]
        summary = ["| metric | median spread | worst spread | verdict |", "|---|---|---|---|"]
        body = []
        for metric, label in numbers:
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
        for metric, label in links:
            firsts = list(table[metric].values())
            same = sum(len({v.get(e) for e in engines}) == 1 for v in firsts)
            same_side_free = sum(len({sideless(v.get(e)) for e in engines}) == 1
                                 for v in firsts)
            summary.append(f"| {label} | - | - | same on {same} of {len(firsts)} "
                           f"episodes; same up to left/right on {same_side_free} |")
        lines += summary + ["", "The raw one-step peak depends on each engine's contact model "
                            "and time step; compare engines with the windowed peak, the "
                            "impulse, the impact velocity and the energy.", ""] + body
        md_path = view.write_text("compare/engines.md", "\n".join(lines))
        return [csv_path, md_path, self._plot(view, engines, table, numbers)]

    @staticmethod
    def _plot(view: RunView, engines: list[str], table: dict, numbers: list) -> Path:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12, 2.4 * math.ceil(len(numbers) / 2)), layout="constrained")
        axes = fig.subplots(math.ceil(len(numbers) / 2), 2, squeeze=False).ravel()
        for ax, (metric, label) in zip(axes, numbers):
            keys = sorted(table[metric])
            for e in engines:
                ax.plot(range(len(keys)), [table[metric][k].get(e, math.nan) for k in keys],
                        marker="o", ms=3, label=e)
            ax.set_title(label, fontsize=9)
            ax.set_xticks(range(len(keys)))
            ax.set_xticklabels([f"{k[0]}\n{k[1]:g}N {k[2]:g}°" for k in keys], fontsize=6)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        for ax in axes[len(numbers):]:
            ax.set_visible(False)
        fig.suptitle("The same episodes on each engine")
        return view.save_figure(fig, "compare/engines.png")


class TimestepReport(Report):
    name = "timestep"

    def applies(self, view: RunView) -> bool:
        return len(view.timesteps) > 1

    def write(self, view: RunView) -> list[Path]:
        numbers, _ = compared(view)
        engines, timesteps = sorted(view.engines), view.timesteps
        means: dict = defaultdict(dict)  # mean of each metric over the episodes, per (e, dt)
        for metric, _ in numbers:
            for e in engines:
                for dt in timesteps:
                    vals = [num(r, metric) for r in view.of(e)
                            if float(r["timestep_s"]) == dt]
                    vals = [v for v in vals if math.isfinite(v)]
                    means[metric][e, dt] = statistics.mean(vals) if vals else math.nan
        small = timesteps[:2]
        header = ["metric", "engine", *[f"dt={dt:g}s" for dt in timesteps],
                  "change_between_two_smallest", "converges"]
        lines = ["# Time-step study", "",
                 f"Each value is the mean over the run's episodes. A metric converges on an "
                 f"engine when it changes by less than {CONVERGED_REL:.0%} between the two "
                 f"smallest steps ({small[0]:g} s and {small[1]:g} s).", "",
                 "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        csv_rows = []
        for metric, label in numbers:
            for e in engines:
                vals = [means[metric][e, dt] for dt in timesteps]
                a, b = means[metric][e, small[0]], means[metric][e, small[1]]
                # (0 at the smallest step and not at the next: no relative change to give)
                change = 0.0 if a == b else abs(a - b) / abs(a) if a else math.inf
                ok = "yes" if change < CONVERGED_REL else "no"
                shown = ("n/a (0 at the smallest step)" if math.isinf(change)
                         else "n/a" if math.isnan(change) else f"{change:.1%}")
                csv_rows.append([metric, e, *[f"{v:.6g}" for v in vals], f"{change:.4g}", ok])
                lines.append(f"| {label} | {e} | " + " | ".join(_fmt(v) for v in vals)
                             + f" | {shown} | {ok} |")
        csv_path = view.write_csv("compare/timestep.csv", header, csv_rows)
        md_path = view.write_text("compare/timestep.md", "\n".join(lines) + "\n")
        return [csv_path, md_path, self._plot(view, engines, timesteps, means, numbers)]

    @staticmethod
    def _plot(view, engines, timesteps, means, numbers) -> Path:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12, 2.4 * math.ceil(len(numbers) / 2)), layout="constrained")
        axes = fig.subplots(math.ceil(len(numbers) / 2), 2, squeeze=False).ravel()
        for ax, (metric, label) in zip(axes, numbers):
            for e in engines:
                ax.plot([dt * 1e3 for dt in timesteps],
                        [means[metric][e, dt] for dt in timesteps], marker="o", label=e)
            ax.set_xscale("log")
            ax.set_xlabel("time step (ms)", fontsize=8)
            ax.set_title(label, fontsize=9)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        for ax in axes[len(numbers):]:
            ax.set_visible(False)
        fig.suptitle("Metrics against the time step")
        return view.save_figure(fig, "compare/timestep.png")

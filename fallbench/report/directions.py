"""Falls in every direction: each controller against the baseline, direction by direction.

:class:`DirectionsReport` (for a folder whose pushes come from four or more directions,
``scenarios/directions.yaml``) writes ``compare/directions.md`` and ``.csv`` and
``plots/directions_<engine>.png``. Per engine, controller and push direction, over the
direction's push magnitudes:

- the mean 10 ms windowed peak over the baseline's (``none``) on the same push;
- the largest peak joint-torque fraction (actuator torque over its effort limit), and
  the baseline's; the longest time a joint spends at its limit (the engines clip the
  torque at the limit, so the fraction saturates at 1 and the time tells more);
- the protected-part hits (the head, by default) against the baseline's;
- the mean damage score, and the baseline's;
- the landings as intended (``k/n``).

A controller whose declared intent says it is not built for a direction
(``landing_as_intended: not_applicable``) gets *n/a* there, not a ratio: it is reported as
not applicable, never as a failure. Its numbers stay in the CSV.
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path

from fallbench.core.report import Report
from fallbench.report.view import RunView, num
from fallbench.run.results import count

#: A folder is a direction study when its pushes come from at least this many angles.
MIN_DIRECTIONS = 4
NA = "n/a"


def _mean(xs: list[float]) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return statistics.mean(xs) if xs else math.nan


def _max(xs: list[float]) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return max(xs) if xs else math.nan


def direction_cells(view: RunView, engine: str, label: str, angle_deg: float) -> dict | None:
    """The numbers of one controller in one direction on one engine (None: no rows)."""
    base = view.baseline_label
    pairs = [(view.get(engine, label, p), view.get(engine, base, p)) for p in view.pushes
             if p[1] == angle_deg]
    pairs = [(r, b) for r, b in pairs if r is not None and b is not None]
    if not pairs:
        return None
    verdicts = [r.get("landing_as_intended") or "unchecked" for r, _ in pairs]
    return {
        "n": len(pairs),
        "applicable": not all(v == "not_applicable" for v in verdicts),
        "peak_ratio": _mean([view.ratio(r, "peak_force_10ms_N") for r, _ in pairs]),
        "torque_fraction": _max([num(r, "peak_joint_torque_fraction") for r, _ in pairs]),
        "base_torque_fraction": _max([num(b, "peak_joint_torque_fraction") for _, b in pairs]),
        "limit_s": _max([num(r, "time_at_effort_limit_s") for r, _ in pairs]),
        "hits": sum(count(r, "protected_part_hits") for r, _ in pairs),
        "base_hits": sum(count(b, "protected_part_hits") for _, b in pairs),
        "damage": _mean([num(r, "damage_score") for r, _ in pairs]),
        "base_damage": _mean([num(b, "damage_score") for _, b in pairs]),
        "yes": sum(v == "yes" for v in verdicts),
        "checked": sum(v in ("yes", "no") for v in verdicts),
        "fell": sum(view.fell(b) and not view.stops_high(b) for _, b in pairs),
    }


def _fmt(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "-"


class DirectionsReport(Report):
    name = "directions"

    def applies(self, view: RunView) -> bool:
        return (len(view.timesteps) == 1 and view.has_baseline()
                and len({p[1] for p in view.pushes}) >= MIN_DIRECTIONS)

    def write(self, view: RunView) -> list[Path]:
        base = view.baseline_label
        angles = sorted({p[1] for p in view.pushes})
        controllers = [c for c in view.labels if c != base]
        rule = "|---|" + "---|" * (len(angles) + 1)
        lines = [
            "# Falls in every direction", "",
            f"Push directions in deg (0: from behind, 90: from the robot's left toward its "
            "right, 180: from the front; the figure shows where each push drives the "
            "robot). Over each direction's magnitudes: the mean 10 ms windowed peak over "
            f"`{base}`'s; the largest peak joint-torque fraction (torque over the effort "
            "limit; the engines clip at 1); protected-part hits against "
            f"`{base}`'s; the mean damage score (docs/damage.md). *n/a*: the controller "
            "declares it is not built for that direction.", ""]
        csv_rows = []
        files = []
        for e in view.engines:
            cells = {(c, a): direction_cells(view, e, c, a) for c in [base, *controllers]
                     for a in angles}
            fell = [cells[base, a]["fell"] if cells[base, a] else 0 for a in angles]
            counts = [cells[base, a]["n"] if cells[base, a] else 0 for a in angles]
            lines += [f"## {e}", "",
                      f"`{base}` fell (final CoM below "
                      f"{view.scenario.report.min_final_com_fraction:g} of standing) on "
                      f"{sum(fell)}/{sum(counts)} pushes"
                      + ("" if sum(fell) == sum(counts) else " (per direction: " + ", ".join(
                          f"{a:g}: {f}/{n}" for a, f, n in zip(angles, fell, counts)) + ")"),
                      ""]
            for title, key, digits in (("10 ms peak over " + base, "peak_ratio", 2),
                                       ("peak joint-torque fraction", "torque_fraction", 2),
                                       ("longest time at an effort limit (s)", "limit_s", 2),
                                       ("protected-part hits (" + base + ")", "hits", 0),
                                       ("damage score", "damage", 1)):
                last = "all" if key == "hits" else "mean"
                head = ("| controller | " + " | ".join(f"{a:g}" for a in angles)
                        + f" | {last} |")
                lines += [f"### {title}", "", head, rule]
                for c in ([base] if key != "peak_ratio" else []) + controllers:
                    row, vals = [], []
                    for a in angles:
                        cell = cells[c, a]
                        if cell is None:
                            row.append("")
                            continue
                        if not cell["applicable"]:
                            row.append(NA)
                            continue
                        if key == "hits":
                            vals.append(cell["hits"])
                            row.append(f"{cell['hits']}" + (
                                f" ({cell['base_hits']})" if c != base else ""))
                        else:
                            vals.append(cell[key])
                            row.append(_fmt(cell[key], digits))
                    total = (f"{sum(vals)}" if key == "hits" else _fmt(_mean(vals), digits))
                    lines.append(f"| {c} | " + " | ".join(row) + f" | {total} |")
                lines.append("")
            for c in controllers:
                for a in angles:
                    cell = cells[c, a]
                    if cell:
                        csv_rows.append([e, c, a, cell["n"], cell["applicable"],
                                         _fmt(cell["peak_ratio"], 4),
                                         _fmt(cell["torque_fraction"], 4),
                                         _fmt(cell["base_torque_fraction"], 4),
                                         cell["hits"], cell["base_hits"],
                                         _fmt(cell["damage"], 3), _fmt(cell["base_damage"], 3),
                                         f"{cell['yes']}/{cell['checked']}"])
            files.append(self._figure(view, e, angles, controllers, cells))
        files.append(view.write_text("compare/directions.md", "\n".join(lines)))
        files.append(view.write_csv(
            "compare/directions.csv",
            ["engine", "controller", "angle_deg", "pushes", "applicable",
             "peak_10ms_ratio_mean", "peak_joint_torque_fraction_max",
             "baseline_peak_joint_torque_fraction_max", "protected_part_hits",
             "baseline_protected_part_hits", "damage_score_mean", "baseline_damage_score_mean",
             "as_intended"], csv_rows))
        return files

    @staticmethod
    def _figure(view: RunView, engine: str, angles, controllers, cells) -> Path:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(7.0, 5.2))
        ax = fig.add_subplot(projection="polar")
        # The direction the push drives the robot, seen from the top: 0 deg forward (up),
        # positive toward the robot's right (clockwise), as the pushes are given.
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        closed = [*angles, angles[0]]
        # Earlier controllers drawn larger, so a later one on the same values (the
        # directional controller is the tripod forward) leaves them visible.
        for k, c in enumerate(controllers):
            ys = [cells[c, a]["peak_ratio"] if cells[c, a] and cells[c, a]["applicable"]
                  else math.nan for a in angles]
            ax.plot([math.radians(a) for a in closed], [*ys, ys[0]], marker="o",
                    markersize=max(3.0, 9.0 - 2.0 * k), lw=max(1.0, 3.0 - 0.6 * k), label=c)
        ax.plot([math.radians(a) for a in closed], [1.0] * len(closed), "k--", lw=0.8,
                label=view.baseline_label)
        ax.set_title(f"{engine}: 10 ms peak over {view.baseline_label}, by push direction",
                     fontsize=9)
        ax.legend(loc="center left", bbox_to_anchor=(1.1, 0.5), fontsize=8,
                  title="n/a: no point", title_fontsize=7)
        fig.subplots_adjust(left=0.04, right=0.72)
        path = view.save_figure(fig, f"plots/directions_{engine}.png")
        plt.close(fig)
        return path

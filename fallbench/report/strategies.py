"""How much each fall strategy reduces the damage against the baseline, per engine.

:class:`StrategiesReport` writes ``compare/strategies.md`` and ``.csv``: for every engine
and push, each controller's 10 ms windowed peak as a ratio to the baseline's
(``report.baseline``, ``none``), whether it landed as its controller declares it means
to (``landing_as_intended``: a controller that declares nothing is *unchecked*, never
"ok"), the peak kinetic energy at the push of interest and the final CoM height; and
``strategies.png``, the mean windowed and raw peaks per controller and engine (like the
paper's Fig. 7).

A controller that declares a push outside what it is built for (``not_applicable``, e.g.
the tripod pushed from the side) still runs there, but its mean and worst ratio are
taken over the pushes it is built for, with their number beside them; the figure
averages every controller over the same pushes: those every controller is built for.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from pathlib import Path

from fallbench.core.report import Report
from fallbench.report.view import RunView, num, ratio_or_nan


def intended_cell(verdicts: list[str]) -> str:
    """``21/21``, ``unchecked``, ``not applicable``, or ``18/21 (3 unchecked)``."""
    checked = [v for v in verdicts if v in ("yes", "no")]
    n_na = sum(v == "not_applicable" for v in verdicts)
    if not checked:
        return "not applicable" if n_na == len(verdicts) and n_na else "unchecked"
    yes = sum(v == "yes" for v in checked)
    rest = len(verdicts) - len(checked) - n_na
    notes = [f"{rest} unchecked"] * bool(rest) + [f"{n_na} not applicable"] * bool(n_na)
    return f"{yes}/{len(checked)}" + (f" ({', '.join(notes)})" if notes else "")


class StrategiesReport(Report):
    name = "strategies"

    def applies(self, view: RunView) -> bool:
        return (len(view.timesteps) == 1 and view.has_baseline()
                and any(c != view.baseline_label for c in view.labels))

    def write(self, view: RunView) -> list[Path]:
        base = view.baseline_label
        engines = sorted(view.engines)
        controllers = [c for c in view.labels if c != base]
        pushes = view.pushes
        focus = view.focus()
        lines = ["# Fall strategies against no control", "",
                 f"Ratios are the controller's 10 ms windowed peak impact force over "
                 f"`{base}`'s on the same push and engine. *as intended*: the landings that "
                 "match what the controller declares it aims for (its contact sequence and "
                 "the links that must not touch); *unchecked*: the controller declares "
                 f"nothing. KE ratio at the push of interest ({focus[0]:g} N, {focus[1]:g} "
                 "deg).", ""]
        summary = ["| engine | controller | pushes | mean ratio | worst ratio | as intended | "
                   f"KE ratio at {focus[0]:g} N, {focus[1]:g} deg | mean final CoM m | "
                   "min final CoM m |", "|---|---|---|---|---|---|---|---|---|"]
        detail = []
        peaks: dict = defaultdict(dict)  # engine -> controller -> push -> (10 ms, raw)
        csv_rows = []
        for e in engines:
            for c in [base, *controllers]:
                ratios, verdicts, finals = [], [], []
                for push in pushes:
                    r, n = view.get(e, c, push), view.get(e, base, push)
                    if r is None or n is None:
                        continue
                    ratio = ratio_or_nan(num(r, "peak_force_10ms_N"), num(n, "peak_force_10ms_N"))
                    verdict = r.get("landing_as_intended") or "unchecked"
                    verdicts.append(verdict)
                    if verdict != "not_applicable":
                        ratios.append(ratio)
                        finals.append(num(r, "final_com_height_m"))
                        peaks[e].setdefault(c, {})[push] = (num(r, "peak_force_10ms_N"),
                                                            num(r, "peak_force_N"))
                    raw_ratio = ratio_or_nan(num(r, "peak_force_N"), num(n, "peak_force_N"))
                    csv_rows.append([e, c, push[0], push[1], r["peak_force_10ms_N"],
                                     n["peak_force_10ms_N"], f"{ratio:.4f}", r["peak_force_N"],
                                     f"{raw_ratio:.4f}", r["max_kinetic_energy_J"],
                                     r["final_com_height_m"], r["contact_order"], verdict])
                    if c != base and verdict == "no":
                        detail.append(f"- {e}, {c}, {push[0]:g} N at {push[1]:g} deg: "
                                      f"{r.get('landing_detail', '')} (order "
                                      f"`{r['contact_order']}`)")
                if c == base or not verdicts:
                    continue
                rf, nf = view.get(e, c, focus), view.get(e, base, focus)
                ke_key = "max_kinetic_energy_J"
                ke = (f"{ratio_or_nan(num(rf, ke_key), num(nf, ke_key)):.2f}"
                      if rf and nf else "-")
                if not ratios:
                    summary.append(f"| {e} | {c} | 0 | - | - | {intended_cell(verdicts)} | "
                                   f"{ke} | - | - |")
                    continue
                summary.append(f"| {e} | {c} | {len(ratios)} | {statistics.mean(ratios):.2f} | "
                               f"{max(ratios):.2f} | {intended_cell(verdicts)} | {ke} | "
                               f"{statistics.mean(finals):.2f} | {min(finals):.2f} |")
        csv_path = view.write_csv("compare/strategies.csv", [
            "simulator", "controller", "push_N", "angle_deg", "peak_10ms_N",
            "baseline_peak_10ms_N", "ratio_10ms", "peak_N", "ratio_raw", "max_kinetic_energy_J",
            "final_com_height_m", "contact_order", "landing_as_intended"], csv_rows)
        lines += summary + ["", "Episodes that did not land as their controller intended:",
                            ""]
        lines += detail or ["- none"]
        md_path = view.write_text("compare/strategies.md", "\n".join(lines) + "\n")
        return [csv_path, md_path, self._plot(view, engines, peaks)]

    @staticmethod
    def _plot(view: RunView, engines, peaks) -> Path:
        import numpy as np
        from matplotlib.figure import Figure

        controllers = list(dict.fromkeys(c for e in engines for c in peaks[e]))
        means: dict = defaultdict(dict)
        counts = []
        for e in engines:
            common = set.intersection(*(set(p) for p in peaks[e].values())) if peaks[e] else set()
            counts.append(len(common))
            for c, by_push in peaks[e].items():
                if common:
                    means[e][c] = tuple(statistics.mean(by_push[p][i] for p in common)
                                        for i in (0, 1))
        fig = Figure(figsize=(3.2 * len(engines) + 1, 3.4), layout="constrained")
        axes = np.atleast_1d(fig.subplots(1, len(engines), sharey=True))
        for ax, e in zip(axes, engines):
            x = np.arange(len(controllers))
            win = [means[e].get(c, (math.nan, math.nan))[0] for c in controllers]
            raw = [means[e].get(c, (math.nan, math.nan))[1] for c in controllers]
            ax.bar(x - 0.2, raw, 0.4, color="0.75", label="raw peak (engine-specific)")
            ax.bar(x + 0.2, win, 0.4, color="C3", label="10 ms windowed peak")
            ax.set_xticks(x)
            ax.set_xticklabels(controllers)
            ax.set_title(e, fontsize=9)
            ax.grid(axis="y", alpha=0.3)
        axes[0].set_ylabel("mean max impact force over the pushes (N)")
        axes[0].legend(fontsize=7)
        over = (f"the {counts[0]} pushes" if len(set(counts)) == 1
                else "the pushes") + " every controller is built for"
        fig.suptitle(f"Maximum impact force by strategy\n(mean over {over})", fontsize=9)
        return view.save_figure(fig, "compare/strategies.png")

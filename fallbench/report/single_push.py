"""Figures of a single-push run, per engine: forces per link (like the paper's Fig. 8),
energies (Fig. 9), PE vs KE (Fig. 10), a filmstrip (Fig. 4) and the peak forces (Fig. 7)."""

from __future__ import annotations

from pathlib import Path

from fallbench.core.report import Report
from fallbench.report.view import RunView


class SinglePushReport(Report):
    name = "single_push"

    def applies(self, view: RunView) -> bool:
        sc = view.scenario
        return len(sc.push.magnitudes_N) == 1 and len(sc.push.angles_deg) == 1

    def write(self, view: RunView) -> list[Path]:
        from fallbench.report.pictures import plot_filmstrip, plot_peak_bars
        from fallbench.report.plots import plot_energies, plot_forces, plot_pe_ke

        written = []
        push = view.scenario.push
        for sim in view.scenario.simulators:
            recs = {}
            for row in view.of(sim):  # diverged and failed episodes are left out
                rec = view.record(row)
                if rec is not None and "pe_J" in rec:
                    recs[row["controller"]] = rec
            if not recs:
                continue
            stem = f"plots/{sim}_{push.magnitudes_N[0]:g}N_{push.angles_deg[0]:g}deg"
            written.append(plot_forces(recs, view.path(f"{stem}_forces.png")))
            written.append(plot_energies(recs, view.path(f"{stem}_energies.png")))
            written.append(plot_pe_ke(recs, view.path(f"{stem}_pe_ke.png")))
            written.append(plot_filmstrip(recs, view.robot.urdf_path,
                                          view.path(f"{stem}_filmstrip.png")))
            rows = view.of(sim)
            if rows:
                title = (f"Maximum impact force, {sim}, {push.magnitudes_N[0]:g} N at "
                         f"{push.angles_deg[0]:g} deg")
                written.append(plot_peak_bars(rows, view.path(f"{stem}_peak_force.png"),
                                              title=title))
        return written

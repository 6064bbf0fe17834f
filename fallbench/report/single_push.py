"""Figures written after a run."""

from __future__ import annotations

from pathlib import Path

from fallbench.run.recording import EpisodeRecord


def write_single_push_plots(results, scenario) -> list[Path]:
    """Forces (Fig. 8), energies (Fig. 9) and PE vs KE (Fig. 10) per simulator."""
    from fallbench.report.pictures import plot_filmstrip, plot_peak_bars
    from fallbench.report.plots import plot_energies, plot_forces, plot_pe_ke

    written = []
    for sim in scenario.simulators:
        recs = {}
        for spec in scenario.episodes():
            path = results.path(spec, ".npz")
            if spec.simulator == sim and path.is_file():
                recs[spec.controller.display] = EpisodeRecord.load(path)
        if not recs:
            continue
        push = scenario.push
        stem = f"{sim}_{push.magnitudes_N[0]:g}N_{push.angles_deg[0]:g}deg"
        results.plots_dir.mkdir(parents=True, exist_ok=True)
        written.append(plot_forces(recs, results.plots_dir / f"{stem}_forces.png"))
        written.append(plot_energies(recs, results.plots_dir / f"{stem}_energies.png"))
        written.append(plot_pe_ke(recs, results.plots_dir / f"{stem}_pe_ke.png"))
        written.append(plot_filmstrip(recs, results.urdf_path, results.plots_dir /
                                      f"{stem}_filmstrip.png"))
        rows = [r for r in results.rows() if r["simulator"] == sim and r["status"] == "ok"]
        if rows:
            title = (f"Maximum impact force, {sim}, {push.magnitudes_N[0]:g} N at "
                     f"{push.angles_deg[0]:g} deg")
            written.append(plot_peak_bars(rows, results.plots_dir / f"{stem}_peak_force.png",
                                          title=title))
    return written

"""The tripod's own learning plots (a ``learn`` report of this plugin):

- ``plots/steps_<engine>_<push>.png``: the step points tried at the push of interest,
  against its GFPE and the initial footprints (the paper's Fig. 5b);
- ``plots/shoulders_<engine>_<push>.png``: the four shoulder angles per trial (Fig. 6b);
- ``plots/learned_steps_<engine>.png``: the learned step of every push with its GFPE
  (Fig. 11).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fallbench.core.report import Report

SHOULDERS = ("left_shoulder_pitch_deg", "left_shoulder_roll_deg", "right_shoulder_pitch_deg",
             "right_shoulder_roll_deg")


def _footprints(ax, robot) -> None:
    """The standing feet as rectangles (the first box collision of each foot link)."""
    import matplotlib.patches as patches

    from fallbench.physics.kinematics import kinematics_for

    kin = kinematics_for(robot)
    pos, _ = kin.link_poses(kin.standing_q())
    links = {link.name: link for link in robot.urdf.links}
    for role in ("left_foot", "right_foot"):
        link = robot.link(role)
        boxes = [c for c in links[link].collisions if c.kind == "box"]
        if not boxes:
            continue
        x, y = pos[robot.link_names.index(link)][:2] + np.array(boxes[0].xyz[:2])
        lx, ly = boxes[0].size[:2]
        ax.add_patch(patches.Rectangle((x - lx / 2, y - ly / 2), lx, ly, fill=False,
                                       ls="--", color="0.4"))


class TripodStepsReport(Report):
    name = "tripod_steps"
    kind = "learn"

    def applies(self, view) -> bool:
        return view.spec.controller == "tripod" and bool(view.results)

    def write(self, view) -> list[Path]:
        from matplotlib.figure import Figure

        out = []
        for engine in view.engines:
            mine = view.of(engine)
            shown = view.focus(engine)
            tag = f"{shown.job.push_N:g}N_{shown.job.angle_deg:g}deg"
            info = shown.trials[0]["info"]
            steps = np.array([[t["info"].get("step_x_m", np.nan),
                               t["info"].get("step_y_m", np.nan)] for t in shown.trials])
            fig = Figure(figsize=(5, 4.5), layout="tight")
            ax = fig.subplots()
            _footprints(ax, view.robot)
            sc = ax.scatter(steps[:, 0], steps[:, 1], c=np.arange(len(steps)), cmap="viridis",
                            s=12)
            best = shown.best["info"]
            ax.plot(best["step_x_m"], best["step_y_m"], "o", mfc="none", mec="r", ms=10,
                    label="learned")
            ax.plot(info["gfpe_x_m"], info["gfpe_y_m"], "k*", ms=12, label="GFPE")
            fig.colorbar(sc, ax=ax, label="trial")
            ax.set(xlabel="x (m, forward)", ylabel="y (m, left)", aspect="equal",
                   title=f"{engine}, {tag}: steps tried")
            ax.legend(fontsize=8)
            out.append(view.save_figure(fig, f"plots/steps_{engine}_{tag}.png"))

            fig = Figure(figsize=(6, 3.5), layout="tight")
            ax = fig.subplots()
            for k in SHOULDERS:
                ax.plot([t["params"][k] for t in shown.trials], label=k.replace("_deg", ""))
            ax.set(xlabel="trial", ylabel="angle (deg)",
                   title=f"{engine}, {tag}: shoulder angles")
            ax.legend(fontsize=7)
            out.append(view.save_figure(fig, f"plots/shoulders_{engine}_{tag}.png"))

            fig = Figure(figsize=(5, 4.5), layout="tight")
            ax = fig.subplots()
            _footprints(ax, view.robot)
            for res in mine:
                g, s = res.trials[0]["info"], res.best["info"]
                ax.plot([g["gfpe_x_m"], s["step_x_m"]], [g["gfpe_y_m"], s["step_y_m"]],
                        color="0.7", lw=0.8)
                ax.plot(g["gfpe_x_m"], g["gfpe_y_m"], "k*", ms=7)
                ax.plot(s["step_x_m"], s["step_y_m"], "o", color="C3", ms=5)
            ax.plot([], [], "k*", label="GFPE")
            ax.plot([], [], "o", color="C3", label="learned step")
            ax.set(xlabel="x (m, forward)", ylabel="y (m, left)", aspect="equal",
                   title=f"{engine}: learned steps of every push")
            ax.legend(fontsize=8)
            out.append(view.save_figure(fig, f"plots/learned_steps_{engine}.png"))
        return out

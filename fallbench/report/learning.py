"""Reports of a learning run: per-push summary, learning curves, step and shoulder plots.

Written to the learning folder (``results/<scenario>/learn_<learner>/``):

- ``learning.csv`` / ``learning.md``: per push, the cost of trial 0 (initial parameters)
  and of the best trial, the trial it came from, and the trials needed to get within 5%
  of the final (best) cost;
- ``plots/learning_curves_<engine>.png``: cost vs trial for every push (Fig. 5a);
- ``plots/steps_<engine>_<push>.png``: the step points tried during learning against the
  GFPE and the initial footprints (Fig. 5b);
- ``plots/shoulders_<engine>_<push>.png``: the four shoulder angles vs trial (Fig. 6b);
- ``plots/learned_steps_<engine>.png``: the learned step of every push with its GFPE
  (Fig. 11).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from fallbench.learn.store import SIX

WITHIN = 0.05  # "within 5% of the final cost"
SHOWN_PUSH = (280.0, 0.0)  # the push of Figs. 5, 6, 9 and 10


def trials_to_within(costs: list[float], fraction: float = WITHIN) -> int:
    """The first trial whose best-so-far cost is within ``fraction`` of the final best."""
    best = np.minimum.accumulate(np.asarray(costs, float))
    return int(np.flatnonzero(best <= best[-1] * (1.0 + fraction))[0])


def summary_rows(results) -> list[dict]:
    rows = []
    for res in results:
        costs = [t["cost"] for t in res.trials]
        first, best = res.trials[0], res.best
        rows.append({
            "engine": res.job.engine, "push_N": res.job.push_N,
            "angle_deg": res.job.angle_deg, "trials": len(costs) - 1,
            "cost_initial_N": first["cost"], "cost_learned_N": best["cost"],
            "ratio": best["cost"] / first["cost"], "best_trial": best["trial"],
            "trials_to_5pct": trials_to_within(costs),
            "peak_10ms_initial_N": first["metrics"]["peak_force_10ms_N"],
            "peak_10ms_learned_N": best["metrics"]["peak_force_10ms_N"],
            "final_com_learned_m": best["metrics"]["final_com_height_m"],
            **{f"learned_{k}": best["params"][k] for k in SIX},
        })
    return rows


def _write_tables(folder: Path, rows: list[dict], spec) -> list[Path]:
    csv_path = folder / "learning.csv"
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    cost = spec.cost
    lines = [
        f"# Learning with `{spec.learner}`, {spec.trials} trials per push", "",
        f"Cost: {cost.alpha:g} F_foot + {cost.beta:g} F_hand + {cost.other_weight:g} F_other "
        f"({cost.peak} peak)"
        + (f" + {cost.ke_weight_N_per_J:g} N/J x peak KE" if cost.ke_weight_N_per_J else "")
        + f" + Gamma = {cost.penalty_N:g} N if the final CoM height < "
        f"{cost.com_threshold_m:g} m"
        + (" or the trunk, pelvis or head touches the ground" if cost.body_contact_penalty
           else "")
        + f". Learner settings: `{json.dumps(spec.learner_params)}`.",
        "",
        "| engine | push N | deg | cost initial N | cost learned N | ratio | best trial "
        "| trials to 5% | 10ms peak initial N | 10ms peak learned N | final CoM m |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['engine']} | {r['push_N']:g} | {r['angle_deg']:g} | {r['cost_initial_N']:.0f}"
            f" | {r['cost_learned_N']:.0f} | {r['ratio']:.2f} | {r['best_trial']} | "
            f"{r['trials_to_5pct']} | {r['peak_10ms_initial_N']:.0f} | "
            f"{r['peak_10ms_learned_N']:.0f} | {r['final_com_learned_m']:.3f} |")
    lines.append("")
    for engine in dict.fromkeys(r["engine"] for r in rows):
        mine = [r for r in rows if r["engine"] == engine]
        ratio = np.mean([r["ratio"] for r in mine])
        lines.append(
            f"- {engine}: mean cost ratio learned/initial {ratio:.3f};"
            f" mean trials to within 5% of the final cost "
            f"{np.mean([r['trials_to_5pct'] for r in mine]):.1f}")
    md_path = folder / "learning.md"
    md_path.write_text("\n".join(lines) + "\n")
    return [csv_path, md_path]


def _grid(n: int):
    import matplotlib.pyplot as plt

    cols = min(n, 7)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.4 * cols, 2.0 * rows), squeeze=False,
                             sharex=True)
    return fig, axes.ravel()


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _footprints(ax, robot) -> None:
    """The standing feet as rectangles (collision boxes of the foot links)."""
    import matplotlib.patches as patches

    from fallbench.core.urdf import parse_urdf
    from fallbench.physics.kinematics import kinematics_for

    kin = kinematics_for(robot)
    pos, _ = kin.link_poses(kin.standing_q())
    links = {link.name: link for link in parse_urdf(robot.urdf_path).links}
    for role in ("left_foot", "right_foot"):
        link = robot.link(role)
        boxes = [c for c in links[link].collisions if c.kind == "box"]
        if not boxes:
            continue
        x, y = pos[robot.link_names.index(link)][:2] + np.array(boxes[0].xyz[:2])
        lx, ly = boxes[0].size[:2]
        ax.add_patch(patches.Rectangle((x - lx / 2, y - ly / 2), lx, ly, fill=False,
                                       ls="--", color="0.4"))


def _plots(folder: Path, results, robot) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    plots = folder / "plots"
    for engine in dict.fromkeys(r.job.engine for r in results):
        mine = [r for r in results if r.job.engine == engine]
        fig, axes = _grid(len(mine))
        for ax, res in zip(axes, mine):
            costs = np.array([t["cost"] for t in res.trials])
            ax.plot(costs, ".", ms=3, color="0.6")
            ax.plot(np.minimum.accumulate(costs), color="C0")
            ax.set_title(f"{res.job.push_N:g} N, {res.job.angle_deg:g} deg", fontsize=8)
            ax.tick_params(labelsize=7)
        for ax in axes[len(mine):]:
            ax.axis("off")
        fig.suptitle(f"{engine}: cost (N) vs trial (dots: trials; line: best so far)")
        out.append(_save(fig, plots / f"learning_curves_{engine}.png"))

        shown = next((r for r in mine if (r.job.push_N, r.job.angle_deg) == SHOWN_PUSH), mine[0])
        tag = f"{shown.job.push_N:g}N_{shown.job.angle_deg:g}deg"
        info = shown.trials[0]["info"]
        steps = np.array([[t["info"].get("step_x_m", np.nan), t["info"].get("step_y_m", np.nan)]
                          for t in shown.trials])
        fig, ax = plt.subplots(figsize=(5, 4.5))
        _footprints(ax, robot)
        sc = ax.scatter(steps[:, 0], steps[:, 1], c=np.arange(len(steps)), cmap="viridis", s=12)
        best = shown.best["info"]
        ax.plot(best["step_x_m"], best["step_y_m"], "o", mfc="none", mec="r", ms=10,
                label="learned")
        ax.plot(info["gfpe_x_m"], info["gfpe_y_m"], "k*", ms=12, label="GFPE")
        fig.colorbar(sc, ax=ax, label="trial")
        ax.set(xlabel="x (m, forward)", ylabel="y (m, left)", aspect="equal",
               title=f"{engine}, {tag}: steps tried")
        ax.legend(fontsize=8)
        out.append(_save(fig, plots / f"steps_{engine}_{tag}.png"))

        fig, ax = plt.subplots(figsize=(6, 3.5))
        for k in SIX[2:]:
            ax.plot([t["params"][k] for t in shown.trials], label=k.replace("_deg", ""))
        ax.set(xlabel="trial", ylabel="angle (deg)", title=f"{engine}, {tag}: shoulder angles")
        ax.legend(fontsize=7)
        out.append(_save(fig, plots / f"shoulders_{engine}_{tag}.png"))

        fig, ax = plt.subplots(figsize=(5, 4.5))
        _footprints(ax, robot)
        for res in mine:
            g = res.trials[0]["info"]
            s = res.best["info"]
            ax.plot([g["gfpe_x_m"], s["step_x_m"]], [g["gfpe_y_m"], s["step_y_m"]], color="0.7",
                    lw=0.8)
            ax.plot(g["gfpe_x_m"], g["gfpe_y_m"], "k*", ms=7)
            ax.plot(s["step_x_m"], s["step_y_m"], "o", color="C3", ms=5)
        ax.plot([], [], "k*", label="GFPE")
        ax.plot([], [], "o", color="C3", label="learned step")
        ax.set(xlabel="x (m, forward)", ylabel="y (m, left)", aspect="equal",
               title=f"{engine}: learned steps of every push")
        ax.legend(fontsize=8)
        out.append(_save(fig, plots / f"learned_steps_{engine}.png"))
    return out


def learning_report(folder: Path, results, spec, robot=None) -> list[Path]:
    rows = summary_rows(results)
    written = _write_tables(Path(folder), rows, spec)
    if robot is not None:
        written += _plots(Path(folder), results, robot)
    written += learners_report(Path(folder).parent)
    return written


def learners_report(root: Path) -> list[Path]:
    """``learners.md``: every learning run in ``root`` (``learn_*/learning.csv``) side by side:
    per engine and push, each learner's final cost and the trials it needed to get within
    5% of it."""
    runs = {}
    for path in sorted(Path(root).glob("learn_*/learning.csv")):
        with path.open(newline="") as f:
            runs[path.parent.name[len("learn_"):]] = list(csv.DictReader(f))
    if len(runs) < 2:
        return []
    names = list(runs)
    keys = list(dict.fromkeys((r["engine"], float(r["push_N"]), float(r["angle_deg"]))
                              for rows in runs.values() for r in rows))
    by = {name: {(r["engine"], float(r["push_N"]), float(r["angle_deg"])): r for r in rows}
          for name, rows in runs.items()}
    head = "| engine | push N | deg | " + " | ".join(
        f"{n} initial cost | {n} final cost | {n} trials to 5%" for n in names) + " |"
    lines = ["# Learners compared", "",
             "Final cost: the best trial's cost (N) after each run's budget; trials to 5%: "
             "the first trial whose best-so-far cost is within 5% of that final cost.", "",
             head, "|" + "---|" * (head.count("|") - 1)]
    for key in keys:
        cells = [key[0], f"{key[1]:g}", f"{key[2]:g}"]
        for n in names:
            r = by[n].get(key)
            cells += ([f"{float(r['cost_initial_N']):.0f}", f"{float(r['cost_learned_N']):.0f}",
                       r["trials_to_5pct"]] if r else ["", "", ""])
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    for n in names:
        rows = runs[n]
        lines.append(
            f"- {n}: {len(rows)} pushes, {rows[0]['trials']} trials each; mean final/initial "
            f"cost {np.mean([float(r['ratio']) for r in rows]):.3f}; mean trials to 5% "
            f"{np.mean([float(r['trials_to_5pct']) for r in rows]):.1f}")
    path = Path(root) / "learners.md"
    path.write_text("\n".join(lines) + "\n")
    return [path]

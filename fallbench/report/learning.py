"""Reports of a learning run, over a :class:`LearnView` of its folder.

:class:`LearningReport` writes to the learning folder (``results/<scenario>/learn_<learner>/``):

- ``learning.csv`` / ``learning.md``: per push, the cost of trial 0 (initial values) and
  of the best trial, the trial it came from, the trials needed to get within 5% of the
  final (best) cost, and the learned value of every learnable parameter;
- ``holdout.csv`` (and a section of ``learning.md``), with ``learning.holdout``: each
  held-out push's cost at the initial values and with the run's new store;
- ``plots/learning_curves_<engine>.png``: cost vs trial for every push (Fig. 5a).

:class:`LearnersReport` writes ``learners.md`` beside the learning folders: every
learning run of the scenario side by side. Controllers add their own learning plots as
``learn`` reports of their plugin (the tripod's steps and shoulder angles, Figs. 5b, 6b
and 11).
"""

from __future__ import annotations

import csv
import json
from functools import cached_property
from pathlib import Path

import numpy as np

from fallbench.core.report import Report
from fallbench.fileio import atomic_write_text
from fallbench.report.folder import ReportFolder

WITHIN = 0.05  # "within 5% of the final cost"


def trials_to_within(costs: list[float], fraction: float = WITHIN,
                     final: float | None = None) -> int:
    """The first trial whose best-so-far cost is within ``fraction`` of the final cost
    (default: the cheapest; the stored trial's, where the robust check chose another)."""
    best = np.minimum.accumulate(np.asarray(costs, float))
    final = best[-1] if final is None else final
    return int(np.flatnonzero(best <= final * (1.0 + fraction))[0])


class LearnView(ReportFolder):
    """One learning run: its folder, its jobs' trials, its settings and its robot."""

    def __init__(self, folder: str | Path, results: list, spec, scenario, robot, manager,
                 holdout: list[dict] | None = None):
        self.root = Path(folder)
        self.results, self.spec, self.scenario = results, spec, scenario
        #: ``learning.holdout``'s rows (:func:`fallbench.learn.holdout.holdout_rows`)
        self.holdout = holdout
        self.robot, self.manager = robot, manager
        self.controller = manager.controller(spec.controller)
        self.contract = self.controller.learnable_for(
            self.controller.resolved_params(robot, spec.controller_params))

    @cached_property
    def standing_com_m(self) -> float:
        from fallbench.physics.kinematics import kinematics_for

        kin = kinematics_for(self.robot)
        return float(kin.com(kin.standing_q())[2])

    @property
    def engines(self) -> list[str]:
        """The engines with at least one learned push."""
        return list(dict.fromkeys(r.job.engine for r in self.results if r.unused is None))

    def of(self, engine: str) -> list:
        """The learned pushes of ``engine`` (those not learned are in ``results``, with
        their reason in ``unused``)."""
        return [r for r in self.results if r.job.engine == engine and r.unused is None]

    def focus(self, engine: str):
        """The learned push of interest on ``engine`` (the first learned one if absent)."""
        focus = self.scenario.focus_push()
        mine = self.of(engine)
        return next((r for r in mine if (r.job.push_N, r.job.angle_deg) == focus), mine[0])


def summary_rows(view: LearnView) -> list[dict]:
    rows = []
    for res in view.results:
        if res.unused is not None:
            continue  # not learned (listed under the table)
        costs = [t["cost"] for t in res.trials]
        first, best = res.trials[0], res.best
        rows.append({
            "engine": res.job.engine, "push_N": res.job.push_N,
            "angle_deg": res.job.angle_deg, "trials": len(costs) - 1,
            "start": f"warm: {res.warm_from}" if res.warm_from else "initial",
            "stopped": bool(res.stopped),
            "cost_initial_N": first["cost"], "cost_learned_N": best["cost"],
            "ratio": best["cost"] / first["cost"], "best_trial": best["trial"],
            "trials_to_5pct": trials_to_within(costs, final=best["cost"]),
            "trials_to_5pct_of_cheapest": trials_to_within(costs),
            "peak_10ms_initial_N": first["metrics"]["peak_force_10ms_N"],
            "peak_10ms_learned_N": best["metrics"]["peak_force_10ms_N"],
            "final_com_learned_m": best["metrics"]["final_com_height_m"],
            **{f"learned_{k}": best["params"][k] for k in view.contract.names},
        })
    return rows


def _gamma(cost, z_m: float) -> str:
    """The cost's Gamma term in words (nothing where no condition adds it)."""
    when = (([f"the final CoM height < {z_m:g} m"] if cost.com_penalty else [])
            + (["the trunk, pelvis or head touches the ground"]
               if cost.body_contact_penalty else [])
            + (["the landing is not as the controller intends"] if cost.intent_penalty
               else []))
    return f" + Gamma = {cost.penalty_N:g} N if {' or '.join(when)}" if when else ""


def _rules(spec) -> str:
    """The stopping rule and the warm start, in one sentence."""
    stop = spec.stop
    rule = (f"A push stops when its best cost improved by less than "
            f"{100 * stop.min_improvement:g} % over its last {stop.patience_trials} trials"
            + (f" (after at least {stop.min_trials})" if stop.min_trials else "")
            + f", at most {spec.trials} trials." if stop else
            f"Every push runs {spec.trials} trials.")
    if spec.cold is not None:
        rule += (f" A push that starts cold runs {spec.cold.trials} trials"
                 + (f", learner settings `{json.dumps(spec.cold.learner_params)}`"
                    if spec.cold.learner_params else "") + ".")
    if spec.warm_start == "first_simulator":
        rule += (" Warm start: each push is learned first on the scenario's first "
                 "simulator; on the others, trial 1 runs the best values found there and "
                 f"the search goes on around them with the scales x {spec.warm_scale:g}.")
    elif spec.warm_start == "neighbours":
        rule += (" Warm start: per engine and angle the middle magnitude is learned first; "
                 "for the other magnitudes trial 1 runs its best values and the search goes "
                 f"on around them with the scales x {spec.warm_scale:g}.")
    elif spec.warm_start == "chain":
        rule += (" Warm start: per engine and angle the middle magnitude is learned first; "
                 "then, outward from it, trial 1 of each magnitude runs the best values of "
                 "the magnitude just inside it and the search goes on around them with the "
                 f"scales x {spec.warm_scale:g}.")
    elif spec.warm_start == "chain_engines":
        rule += (" Warm start: per engine and angle the middle magnitude is learned first; "
                 "then, outward from it, trial 1 of each magnitude runs the best values of "
                 "the magnitude just inside it, the next trials the best values the other "
                 "engines found for that magnitude, and the search goes on around the "
                 f"cheapest of them with the scales x {spec.warm_scale:g}.")
    elif spec.warm_start in ("grid", "grid_engines", "chain_grid"):
        offered = {"grid": "",
                   "grid_engines": ", the next trials the other engines' for that push",
                   "chain_grid": ", the next trials the other engines' for that push and "
                   "(along the magnitude) those of that push's next angle either side"}
        rule += (" Warm start: per engine the middle push (the middle magnitude at the "
                 "middle angle) is learned first, then the middle magnitude's other angles "
                 "outward from it, then every magnitude outward from the one just inside "
                 "it; trial 1 runs the best values (this engine's) of the push it chains "
                 f"from{offered[spec.warm_start]}, and the search goes on around the "
                 f"cheapest of them with the scales x {spec.warm_scale:g}.")
    if spec.neighbour_check:
        rule += (" Neighbour check: after its trials, each push tried the best values of "
                 "the pushes next to it (one trial each, counted in its trials) and kept "
                 "the cheapest.")
    if spec.mirror_check:
        rule += (" Mirror check: after its trials, each push tried its mirror image's best "
                 "values (one trial, counted in its trials) and kept them if cheaper.")
    if spec.engine_check:
        rule += (" Engine check: after its trials, each push tried the best values the "
                 "other engines found for it (one trial each, counted in its trials) and "
                 "kept them if cheaper.")
    if spec.robust_check is not None:
        rule += (" Robust check: each push's cheapest values then ran on the trained "
                 f"pushes next to it ({', '.join(spec.robust_check.along)}"
                 + (f", and on {spec.robust_check.between_pushes} untrained pushes drawn "
                    "at random between it and halfway to them, its values moved with "
                    "each one's key" if spec.robust_check.between_pushes else "")
                 + "; one episode each, not counted in its trials); where "
                 "one paid Gamma, its next cheapest distinct values were tried (up to "
                 f"{spec.robust_check.candidates}), and the first that paid it on none is "
                 "the one stored (the table's cost learned)"
                 + ("; a push none of whose values held then ran its neighbours' stored "
                    "values that hold, on itself and on its checks, and stored the "
                    "cheapest that held"
                    + (f" where it cost at most {spec.robust_check.borrow_max_cost_ratio:g}x "
                       "its cheapest" if spec.robust_check.borrow_max_cost_ratio else "")
                    if spec.robust_check.borrow else "") + ".")
    if spec.mirror:
        rule += (" Mirror: in the stores, each push and its mirror image keep the better "
                 "of their learned values (`provenance.mirrored_from`); this table gives "
                 "each push's own.")
    return rule


def _robust_lines(results: list) -> list[str]:
    """``learning.robust_check``: per engine, how many pushes' cheapest values failed a
    neighbour, and what each of those stored (each push is listed once)."""
    def gamma_paid(res, trial: int) -> bool:
        tried = next(c for c in res.robust if c["trial"] == trial)
        return any(v["gamma"] for v in tried["neighbours"].values())

    def push(res) -> str:
        return f"{res.job.push_N:g} N {res.job.angle_deg:g} deg"

    def listed(rs: list, what) -> str:
        return " (" + ", ".join(what(r) for r in rs) + ")" if rs else ""

    def stored(r) -> str:
        return (f"{push(r)}: trial {r.best['trial']}, {r.best['cost']:.0f} N against "
                f"{r.cheapest['cost']:.0f} N")

    lines = []
    for engine in dict.fromkeys(r.job.engine for r in results):
        checked = [r for r in results if r.job.engine == engine and r.robust]
        failed = [r for r in checked if gamma_paid(r, r.robust[0]["trial"])]
        moved = [r for r in failed if r.best["trial"] != r.cheapest["trial"]]
        held = [r for r in moved if not gamma_paid(r, r.best["trial"])]
        fewer = [r for r in moved if gamma_paid(r, r.best["trial"])]
        kept = [r for r in failed if r.best["trial"] == r.cheapest["trial"]]
        lines.append(
            f"- {engine}, robust check: the cheapest values of {len(failed)} of "
            f"{len(checked)} pushes paid Gamma on a neighbouring push; {len(held)} stored "
            f"other values that pay it on none{listed(held, stored)}; {len(fewer)} stored "
            f"the values that pay it on the fewest neighbours{listed(fewer, stored)}; "
            f"{len(kept)} kept the cheapest, none of the others paying it on fewer"
            f"{listed(kept, push)}")
    return lines


def _holdout_lines(rows: list[dict]) -> list[str]:
    """``learning.md``'s section on the held-out pushes (``learning.holdout``)."""
    lines = ["## Held-out pushes", "",
             "Pushes not trained on, run after learning with this run's stores (the values "
             "looked up by the push's key) and with the initial values; Gamma: the cost's "
             "penalty was paid (a low final CoM, or a contact the cost rules out).", "",
             "| engine | push N | deg | cost initial N | cost learned N | ratio | Gamma "
             "initial / learned | 10ms peak learned N | final CoM m | as intended "
             "| values from |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]

    def yes(paid: bool) -> str:
        return "yes" if paid else "no"

    for r in rows:
        lines.append(
            f"| {r['engine']} | {r['push_N']:g} | {r['angle_deg']:g} | "
            f"{r['cost_initial_N']:.0f} | {r['cost_learned_N']:.0f} | {r['ratio']:.2f} | "
            f"{yes(r['penalty_initial'])} / {yes(r['penalty_learned'])} | "
            f"{float(r['peak_10ms_learned_N'] or 0):.0f} | "
            f"{float(r['final_com_learned_m'] or 0):.3f} | {r['landing_as_intended']} | "
            f"{r['params_source']} |")
    lines.append("")
    for engine in dict.fromkeys(r["engine"] for r in rows):
        mine = [r for r in rows if r["engine"] == engine]
        worse = [f"{r['push_N']:g} N {r['angle_deg']:g} deg" for r in mine
                 if r["cost_learned_N"] > r["cost_initial_N"]]
        lines.append(
            f"- {engine}, held out: mean cost ratio learned/initial "
            f"{np.mean([r['ratio'] for r in mine]):.3f}; Gamma paid with the learned values "
            f"on {sum(r['penalty_learned'] for r in mine)} of {len(mine)}; learned costlier "
            f"than initial on {len(worse)}" + (f" ({', '.join(worse)})" if worse else ""))
    return lines


def _figure(n: int):
    from matplotlib.figure import Figure

    cols = min(n, 7)
    rows = int(np.ceil(n / cols))
    fig = Figure(figsize=(2.4 * cols, 2.0 * rows), layout="tight")
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True)
    return fig, axes.ravel()


class LearningReport(Report):
    name = "learning"
    kind = "learn"

    def applies(self, view: LearnView) -> bool:
        return bool(view.results)

    def write(self, view: LearnView) -> list[Path]:
        from fallbench.learn.cost import com_threshold_m

        rows = summary_rows(view)
        text = _dicts_csv(rows)
        csv_path = view.write_text("learning.csv", text)
        spec, cost = view.spec, view.spec.cost
        z = com_threshold_m(cost, view.standing_com_m)
        lines = [
            f"# Learning with `{spec.learner}`, {spec.trials} trials per push", "",
            f"Cost: {cost.alpha:g} F_foot + {cost.beta:g} F_hand + {cost.other_weight:g} "
            f"F_other ({cost.peak} peak)"
            + (f" + {cost.ke_weight_N_per_J:g} N/J x peak KE" if cost.ke_weight_N_per_J
               else "")
            + (f" + {cost.effort_limit_weight_N_per_s:g} N/s x the longest time a joint "
               "spends at its effort limit" if cost.effort_limit_weight_N_per_s else "")
            + _gamma(cost, z)
            + f". Learner settings: `{json.dumps(spec.learner_params)}`.",
            "",
            _rules(spec),
            "",
            "| engine | push N | deg | start | trials | cost initial N | cost learned N | ratio "
            "| best trial | trials to 5% | 10ms peak initial N | 10ms peak learned N "
            "| final CoM m |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            lines.append(
                f"| {r['engine']} | {r['push_N']:g} | {r['angle_deg']:g} | {r['start']} | "
                f"{r['trials']}{' (stopped)' if r['stopped'] else ''} | "
                f"{r['cost_initial_N']:.0f} | {r['cost_learned_N']:.0f} | {r['ratio']:.2f} | "
                f"{r['best_trial']} | {r['trials_to_5pct']} | {r['peak_10ms_initial_N']:.0f} | "
                f"{r['peak_10ms_learned_N']:.0f} | {r['final_com_learned_m']:.3f} |")
        lines.append("")
        spec = view.spec
        if spec.neighbour_check or spec.mirror_check or spec.engine_check:
            taken = [r for r in view.results if r.unused is None and r.best.get("neighbour")]
            which = ", ".join(f"{r.job.key} <- {r.best['neighbour']}" for r in taken)
            lines.append(f"- checks: {len(taken)} of "
                         f"{sum(r.unused is None for r in view.results)} pushes kept "
                         "another push's values" + (f" ({which})" if taken else ""))
        if spec.robust_check is not None:
            lines += _robust_lines(view.results)
        for res in view.results:
            if res.unused is not None:
                lines.append(f"- not learned: {res.job.key} {res.unused}")
        for engine in dict.fromkeys(r["engine"] for r in rows):
            mine = [r for r in rows if r["engine"] == engine]
            ratio = np.mean([r["ratio"] for r in mine])
            lines.append(
                f"- {engine}: mean cost ratio learned/initial {ratio:.3f};"
                f" mean trials to within 5% of the final cost "
                f"{np.mean([r['trials_to_5pct'] for r in mine]):.1f}"
                + (" (of the cheapest trial's: "
                   f"{np.mean([r['trials_to_5pct_of_cheapest'] for r in mine]):.1f})"
                   if spec.robust_check is not None else "") + "; trials run "
                f"{sum(r['trials'] for r in mine)} ({np.mean([r['trials'] for r in mine]):.1f} "
                "a push)")
        extra = []
        if view.holdout:
            lines += ["", *_holdout_lines(view.holdout)]
            extra.append(view.write_text("holdout.csv", _dicts_csv(view.holdout)))
        md_path = view.write_text("learning.md", "\n".join(lines) + "\n")
        return [csv_path, md_path, *extra, *self._curves(view)]

    @staticmethod
    def _curves(view: LearnView) -> list[Path]:
        out = []
        for engine in view.engines:
            mine = view.of(engine)
            fig, axes = _figure(len(mine))
            for ax, res in zip(axes, mine):
                costs = np.array([t["cost"] for t in res.trials])
                ax.plot(costs, ".", ms=3, color="0.6")
                ax.plot(np.minimum.accumulate(costs), color="C0")
                ax.set_title(f"{res.job.push_N:g} N, {res.job.angle_deg:g} deg", fontsize=8)
                ax.tick_params(labelsize=7)
            for ax in axes[len(mine):]:
                ax.axis("off")
            fig.suptitle(f"{engine}: cost (N) vs trial (dots: trials; line: best so far)")
            out.append(view.save_figure(fig, f"plots/learning_curves_{engine}.png"))
        return out


def _dicts_csv(rows: list[dict]) -> str:
    import io

    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


class LearnersReport(Report):
    """``learners.md``: every learning run in the scenario's folder
    (``learn_*/learning.csv``) side by side: per engine and push, each learner's final
    cost and the trials it needed to get within 5% of it."""

    name = "learners"
    kind = "learn"

    def applies(self, view: LearnView) -> bool:
        return len(list(view.root.parent.glob("learn_*/learning.csv"))) > 1

    def write(self, view: LearnView) -> list[Path]:
        root = view.root.parent
        runs = {}
        for path in sorted(root.glob("learn_*/learning.csv")):
            with path.open(newline="") as f:
                runs[path.parent.name[len("learn_"):]] = list(csv.DictReader(f))
        names = list(runs)
        keys = list(dict.fromkeys((r["engine"], float(r["push_N"]), float(r["angle_deg"]))
                                  for rows in runs.values() for r in rows))
        by = {name: {(r["engine"], float(r["push_N"]), float(r["angle_deg"])): r
                     for r in rows} for name, rows in runs.items()}
        head = "| engine | push N | deg | " + " | ".join(
            f"{n} initial cost | {n} final cost | {n} trials to 5%" for n in names) + " |"
        lines = ["# Learners compared", "",
                 "Final cost: the best trial's cost (N) after each run's budget; trials to "
                 "5%: the first trial whose best-so-far cost is within 5% of that final "
                 "cost.", "", head, "|" + "---|" * (head.count("|") - 1)]
        for key in keys:
            cells = [key[0], f"{key[1]:g}", f"{key[2]:g}"]
            for n in names:
                r = by[n].get(key)
                cells += ([f"{float(r['cost_initial_N']):.0f}",
                           f"{float(r['cost_learned_N']):.0f}", r["trials_to_5pct"]]
                          if r else ["", "", ""])
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        for n in names:
            rows = runs[n]
            lines.append(
                f"- {n}: {len(rows)} pushes, {rows[0]['trials']} trials each; mean "
                f"final/initial cost {np.mean([float(r['ratio']) for r in rows]):.3f}; mean "
                f"trials to 5% {np.mean([float(r['trials_to_5pct']) for r in rows]):.1f}")
        path = root / "learners.md"
        atomic_write_text(path, "\n".join(lines) + "\n")
        return [path]

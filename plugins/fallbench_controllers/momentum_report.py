"""The momentum controller's report (a ``run`` report of this plugin), per engine:

- ``plots/momentum_regimes_<engine>.png``: the paper's Fig. 3 as measured: the outcome
  (balanced, stepped and recovered, tripod, fell) of every push for each controller
  label, and the regime ``auto`` chose (the letter beside each mark);
- ``momentum.md``: the outcome counts, ``auto``'s checks (the largest push up to which
  every push is recovered by balance, and with a step; the real tripods among the
  paper's pushes, 240-360 N, and their 10 ms peak against ``none``), the largest
  joint torque over its effort limit (applied, and as the QP commanded it, per joint),
  and the Gamma11 trade-off (CoM travel against trunk lean for each ``balance`` label
  at the same push) where the folder has several;
- ``momentum_outcomes.csv``: one row per episode of a momentum label.

Outcomes: **balanced** / **stepped**: no link but the feet touched and the CoM ends at
least ``STANDING_FRACTION`` of its height at the push start (stepped: the controller
took a step); **tripod**: both hands touched, the landing as the controller intended
and the CoM stopped high (``report.min_final_com_fraction``); **fell**: anything else.
``none`` is classified by the same rule (its rows have no regimes).
"""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np

from fallbench.core.report import Report

STANDING_FRACTION = 0.9  # of the CoM height at the push start: still standing
PAPER_PUSHES_N = (240.0, 360.0)  # the Tripod Fall paper's training pushes, inclusive
OUTCOMES = ("balanced", "stepped", "tripod", "fell")
MARKS = {"balanced": ("o", "tab:green"), "stepped": ("s", "tab:blue"),
         "tripod": ("^", "tab:orange"), "fell": ("x", "tab:red")}


def _num(row, key) -> float:
    try:
        return float(row.get(key, "nan") or "nan")
    except (TypeError, ValueError):
        return math.nan


def info_of(row: dict) -> dict:
    text = row.get("controller_info") or ""
    try:
        return json.loads(text) if text else {}
    except ValueError:
        return {}


def regimes(row: dict) -> list[str]:
    """The regimes the controller went through, in order (``[]`` for other controllers)."""
    return [m for m, _ in info_of(row).get("modes", [])]


def outcome(view, row: dict) -> str:
    """balanced, stepped, tripod or fell (module docstring)."""
    standing = _num(row, "final_com_height_m") >= STANDING_FRACTION * _num(
        row, "initial_com_height_m")
    if not row.get("first_contact_body") and standing:
        return "stepped" if "step" in regimes(row) else "balanced"
    touched = set((row.get("contact_order") or "").split(";"))
    robot = view.robot
    hands = all(touched & set(robot.role_links(f"{side}_hand")) for side in ("left", "right"))
    if hands and view.real_tripod(row):
        return "tripod"
    return "fell"


def _sources(rows: list[dict]) -> str:
    """Where the episodes' parameters came from, counted: 'store file (17), initial (4)'
    (a store entry's own push after '#' is left out)."""
    counts = Counter((r.get("params_source") or "none").split("#")[0] for r in rows)
    return ", ".join(f"{k} ({n})" for k, n in sorted(counts.items()))


def _up_to(push_N: float, smallest_N: float, what: str, n_done: int, n: int) -> str:
    """'every push up to X N <what>'; where the smallest push was not <what> at every
    angle, how many pushes of all were: '<what> 0 of 21 pushes (...)'."""
    return (f"every push up to {push_N:g} N {what}" if push_N else
            f"{what} {n_done} of {n} pushes (the smallest, {smallest_N:g} N, not at every "
            "angle)")


def chosen(row: dict) -> str:
    """The letter of the regime auto ended in: B(alance), S(tep), T(ripod), H(old)."""
    modes = [m for m in regimes(row) if m != "tripod_lock"]
    return {"balance": "B", "step": "S", "tripod": "T", "brace": "T", "hold": "H"}.get(
        modes[-1] if modes else "", "")


class MomentumReport(Report):
    name = "momentum"
    kind = "run"

    def applies(self, view) -> bool:
        return any(r.get("controller_name") == "momentum" for r in view.ok)

    def labels(self, view) -> list[str]:
        names = {r["controller"]: r.get("controller_name") for r in view.ok}
        return [x for x in view.labels if names.get(x) == "momentum"]

    def write(self, view) -> list[Path]:
        out = [self._figure(view, engine) for engine in view.engines]
        rows = []
        for engine in view.engines:
            for label in self.labels(view):
                for row in view.of(engine, label):
                    info = info_of(row)
                    rows.append({"simulator": engine, "controller": label,
                                 "push_N": row["push_N"], "angle_deg": row["angle_deg"],
                                 "outcome": outcome(view, row), "regime": chosen(row),
                                 "modes": json.dumps(info.get("modes", [])),
                                 "peak_joint_torque_fraction": row.get(
                                     "peak_joint_torque_fraction", ""),
                                 "max_command_torque_fraction": info.get(
                                     "max_command_torque_fraction", ""),
                                 "control_step_ms": info.get("control_step_ms", ""),
                                 "control_step_cpu_ms": info.get("control_step_cpu_ms", "")})
        if rows:
            out.append(view.write_dicts("momentum_outcomes.csv", rows))
        out.append(view.write_text("momentum.md", self._markdown(view)))
        return out

    # The figure ------------------------------------------------------------------------
    def _figure(self, view, engine: str) -> Path:
        from matplotlib.figure import Figure

        labels = [x for x in ([view.baseline_label] if view.has_baseline() else [])
                  + self.labels(view)]
        angles = sorted({p[1] for p in view.pushes})
        fig = Figure(figsize=(9, 1.0 + 0.9 * len(labels)), layout="tight")
        ax = fig.subplots()
        for i, label in enumerate(labels):
            for row in view.of(engine, label):
                k = angles.index(float(row["angle_deg"]))
                y = i + (k - (len(angles) - 1) / 2) * 0.22
                mark, color = MARKS[outcome(view, row)]
                x = float(row["push_N"])
                ax.plot(x, y, mark, color=color, ms=6, mfc="none" if mark != "x" else color)
                if label.endswith("auto") or "auto" in label:
                    ax.text(x + 3, y, chosen(row), fontsize=5, va="center")
        for name, (mark, color) in MARKS.items():
            ax.plot([], [], mark, color=color, mfc="none" if mark != "x" else color,
                    label=name)
        ax.set_yticks(range(len(labels)), labels)
        ax.set_xlabel("push (N, 0.1 s); rows: angles " + ", ".join(f"{a:g}" for a in angles)
                      + " deg top to bottom; letters: the regime auto ended in")
        ax.set_title(f"{engine}: outcome against push (cf. Yun & Goswami 2011, Fig. 3)",
                     fontsize=10)
        ax.legend(fontsize=7, ncol=4, loc="upper left", bbox_to_anchor=(0, -0.25))
        ax.invert_yaxis()
        return view.save_figure(fig, f"plots/momentum_regimes_{engine}.png")

    # The tables ------------------------------------------------------------------------
    def _markdown(self, view) -> str:
        lines = ["# The momentum controller", "",
                 "Outcomes as in `fallbench_controllers.momentum_report` (balanced, stepped "
                 "and recovered, tripod, fell).", ""]
        for engine in view.engines:
            lines += [f"## {engine}", "", f"![regimes](plots/momentum_regimes_{engine}.png)",
                      "", "| controller | " + " | ".join(OUTCOMES) + " | peak torque / "
                      "effort (applied) | commanded | control step ms (wall / CPU) |",
                      "|---|" + "---|" * (len(OUTCOMES) + 3)]
            for label in ([view.baseline_label] if view.has_baseline() else []) + \
                    self.labels(view):
                rows = view.of(engine, label)
                counts = {o: sum(outcome(view, r) == o for r in rows) for o in OUTCOMES}
                applied = max((_num(r, "peak_joint_torque_fraction") for r in rows),
                              default=math.nan)
                infos = [info_of(r) for r in rows]
                cmd = max((i.get("max_command_torque_fraction", math.nan) for i in infos),
                          default=math.nan)
                wall = [i["control_step_ms"] for i in infos if "control_step_ms" in i]
                cpu = [i["control_step_cpu_ms"] for i in infos if "control_step_cpu_ms" in i]
                step = (f"{np.mean(wall):.3f} / {np.mean(cpu):.3f}" if wall and cpu else "")
                lines.append(f"| {label} | " + " | ".join(str(counts[o]) for o in OUTCOMES)
                             + f" | {applied:.3f} | {cmd:.3f} | {step} |")
            lines += [""] + self._auto_checks(view, engine) + [""]
            lines += self._joint_table(view, engine) + [""]
            lines += self._tradeoff(view, engine) + [""]
        return "\n".join(lines) + "\n"

    def _auto_checks(self, view, engine: str) -> list[str]:
        out = []
        for label in self.labels(view):
            rows = view.of(engine, label)
            if not rows or not any("switch" in info_of(r) or info_of(r).get("mode") == "auto"
                                   for r in rows):
                continue
            by_push: dict[float, list[str]] = {}
            for r in rows:
                by_push.setdefault(float(r["push_N"]), []).append(outcome(view, r))
            balance_to = recover_to = 0.0
            for push in sorted(by_push):
                if not all(o == "balanced" for o in by_push[push]):
                    break
                balance_to = push
            for push in sorted(by_push):
                if not all(o in ("balanced", "stepped") for o in by_push[push]):
                    break
                recover_to = push
            paper = [r for r in rows if PAPER_PUSHES_N[0] <= float(r["push_N"])
                     <= PAPER_PUSHES_N[1]]
            tripods = [r for r in paper if outcome(view, r) == "tripod"]
            ratios = [view.ratio(r, "peak_force_10ms_N") for r in tripods]
            ratios = [x for x in ratios if math.isfinite(x)]
            mean = f"{np.mean(ratios):.3f}" if ratios else "-"
            smallest = min(by_push)
            outcomes = [o for push in by_push.values() for o in push]
            n_bal = outcomes.count("balanced")
            n_rec, n = n_bal + outcomes.count("stepped"), len(outcomes)
            out += [f"**{label}**: {_up_to(balance_to, smallest, 'balanced', n_bal, n)}; "
                    f"{_up_to(recover_to, smallest, 'recovered (balance or step)', n_rec, n)}; "
                    f"among the {len(paper)} "
                    f"pushes of {PAPER_PUSHES_N[0]:g}-{PAPER_PUSHES_N[1]:g} N, "
                    f"{len(tripods)} real tripods, 10 ms peak / none's {mean} on average "
                    f"(parameters: {_sources(paper)})."]
        return out

    def _joint_table(self, view, engine: str) -> list[str]:
        joints: dict[str, float] = {}
        for label in self.labels(view):
            for r in view.of(engine, label):
                for j, f in info_of(r).get("peak_command_torque_fraction", {}).items():
                    joints[j] = max(joints.get(j, 0.0), f)
        if not joints:
            return []
        return ["Largest commanded torque over its effort limit, per joint (every momentum "
                "episode):", "", "| " + " | ".join(joints) + " |",
                "|" + "---|" * len(joints), "| " + " | ".join(f"{f:.2f}" for f in
                                                            joints.values()) + " |"]

    def _tradeoff(self, view, engine: str) -> list[str]:
        """CoM travel and trunk lean of each balance label at each push where the folder
        has two or more balance labels with different gains."""
        from fallbench_controllers.momentum import Momentum

        specs = {c.display: c for c in view.scenario.controller_specs()
                 if c.name == "momentum"}
        gains = {}
        for label, spec in specs.items():
            p = Momentum.resolved_params(view.robot, spec.params)
            if p.mode == "balance":
                gains[label] = (p.balance_gamma11_per_s, p.balance_gamma21_per_s,
                                p.balance_gamma22_per_s2)
        if len(set(gains.values())) < 2:
            return []
        out = ["Gamma11 trade-off (balance; CoM travel: the largest horizontal distance "
               "from the CoM at the push start; trunk lean: the IMU's largest tilt):", "",
               "| push (N) | angle (deg) | controller | Gamma11 (1/s) | Gamma21 (1/s) | "
               "Gamma22 (1/s^2) | outcome | CoM travel (cm) | trunk lean (deg) |",
               "|---|---|---|---|---|---|---|---|---|"]
        for push in view.pushes:
            for label, (g11, g21, g22) in gains.items():
                row = view.get(engine, label, push)
                rec = view.record(row)
                if rec is None:
                    continue
                t = rec.time_s
                k0 = int(np.searchsorted(t, rec.meta["push_start_s"] - 1e-9))
                com = rec["com_pos_W"][k0:, :2]
                travel = float(np.linalg.norm(com - com[0], axis=1).max()) if len(com) else 0
                lean = float(np.nanmax(rec["imu_tilt_deg"][k0:])) if "imu_tilt_deg" in \
                    rec.arrays else math.nan
                out.append(f"| {push[0]:g} | {push[1]:g} | {label} | {g11:g} | {g21:g} | "
                           f"{g22:g} | {outcome(view, row)} | {100 * travel:.1f} | "
                           f"{lean:.1f} |")
        return out

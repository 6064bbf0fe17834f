"""How much each fall strategy reduces the damage against no control, per engine.

``strategy_report(rows, out_dir)`` writes ``strategies.md`` and ``strategies.csv``:
for every engine and push, each controller's 10 ms windowed peak as a ratio to
``none``, its contact order checked against the strategy's intent, the peak kinetic
energy and the final CoM height; and ``strategies.png``, the mean windowed and raw
peaks per controller and engine (like the paper's Fig. 7).
"""

from __future__ import annotations

import csv
import math
import statistics
from collections import defaultdict
from functools import cache
from pathlib import Path

from fallbench.core.robot import BODY_ROLES
from fallbench.run.results import ratio_or_nan, row_float

#: The full-size robot's link for each role, used when a row's robot cannot be loaded.
DEFAULT_LINKS = {"trunk": "torso", "pelvis": "pelvis", "head": "head",
                 "left_foot": "l_foot", "right_foot": "r_foot", "left_hand": "l_hand",
                 "right_hand": "r_hand", "left_knee": "l_shank", "right_knee": "r_shank"}


@cache
def robot_links(robot_name: str | None) -> dict[str, str]:
    """Role -> link name of the robot a summary row names (its plugin's ``robot.yaml``
    roles), so that the contact checks work for any robot; :data:`DEFAULT_LINKS` if the
    robot is not installed here."""
    from fallbench.core.plugins import get_plugin_manager
    from fallbench.errors import InputError

    if not robot_name:
        return dict(DEFAULT_LINKS)
    try:
        robot = get_plugin_manager().robot(robot_name)()
    except InputError:
        return dict(DEFAULT_LINKS)
    return {role: robot.link(role) for role in DEFAULT_LINKS}


def trunk_links(robot_name: str | None = None) -> set[str]:
    """The trunk, pelvis and head links: a real tripod touches none of them."""
    links = robot_links(robot_name)
    return {links[role] for role in BODY_ROLES}


def tripod_order_ok(order: str, robot_name: str | None = None) -> bool:
    """Swing (right) foot, then the hands, before any trunk, pelvis or head contact."""
    roles = robot_links(robot_name)
    swing_foot, hands = roles["right_foot"], (roles["left_hand"], roles["right_hand"])
    trunk = trunk_links(robot_name)
    links = order.split(";") if order else []
    if swing_foot not in links:
        return False
    hand_idx = [i for i, x in enumerate(links) if x in hands]
    trunk_idx = [i for i, x in enumerate(links) if x in trunk]
    return bool(hand_idx) and links.index(swing_foot) < hand_idx[0] and (
        not trunk_idx or trunk_idx[0] > max(hand_idx))


def knee_order_ok(first_contact_body: str, robot_name: str | None = None) -> bool:
    roles = robot_links(robot_name)
    return first_contact_body in (roles["left_knee"], roles["right_knee"])


_f = row_float  # a summary value as a float, NaN if missing


def strategy_report(rows: list[dict], out_dir: Path) -> list[Path]:
    by = {(r["simulator"], r["controller"], float(r["push_N"]), float(r["angle_deg"])): r
          for r in rows if r.get("status") == "ok"}
    engines = sorted({k[0] for k in by})
    controllers = [c for c in dict.fromkeys(k[1] for k in by) if c != "none"]
    pushes = sorted({(k[2], k[3]) for k in by})
    if "none" not in {k[1] for k in by} or not controllers:
        return []
    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path, md_path = out_dir / "strategies.csv", out_dir / "strategies.md"
    lines = ["# Fall strategies against no control", "",
             "Ratios are the controller's 10 ms windowed peak impact force over `none`'s on the "
             "same push and engine. *order ok*: for `tripod`, the swing foot, then both hands, "
             "before any trunk, pelvis or head contact; for `knee`, a knee first.", ""]
    summary = ["| engine | controller | mean ratio | worst ratio | order ok | "
               "KE ratio at 280 N, 0 deg | mean final CoM m | min final CoM m |",
               "|---|---|---|---|---|---|---|---|"]
    detail = []
    means: dict = defaultdict(dict)
    with csv_path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["simulator", "controller", "push_N", "angle_deg", "peak_10ms_N",
                    "none_peak_10ms_N", "ratio_10ms", "peak_N", "ratio_raw",
                    "max_kinetic_energy_J", "final_com_height_m", "contact_order", "order_ok"])
        for e in engines:
            for c in ["none", *controllers]:
                ratios, oks, finals, raws, wins = [], [], [], [], []
                for push in pushes:
                    r, n = by.get((e, c, *push)), by.get((e, "none", *push))
                    if r is None or n is None:
                        continue
                    ratio = ratio_or_nan(_f(r, "peak_force_10ms_N"), _f(n, "peak_force_10ms_N"))
                    robot = r.get("robot")
                    ok = (tripod_order_ok(r["contact_order"], robot) if c == "tripod" else
                          knee_order_ok(r["first_contact_body"], robot) if c == "knee"
                          else True)
                    ratios.append(ratio)
                    oks.append(ok)
                    finals.append(_f(r, "final_com_height_m"))
                    raws.append(_f(r, "peak_force_N"))
                    wins.append(_f(r, "peak_force_10ms_N"))
                    w.writerow([e, c, push[0], push[1], r["peak_force_10ms_N"],
                                n["peak_force_10ms_N"], f"{ratio:.4f}", r["peak_force_N"],
                                f"{ratio_or_nan(_f(r, 'peak_force_N'), _f(n, 'peak_force_N')):.4f}",
                                r["max_kinetic_energy_J"], r["final_com_height_m"],
                                r["contact_order"], ok])
                    if c != "none" and not ok:
                        detail.append(f"- {e}, {c}, {push[0]:g} N at {push[1]:g} deg: "
                                      f"order `{r['contact_order']}`")
                if not ratios:
                    continue
                means[e][c] = (statistics.mean(wins), statistics.mean(raws))
                if c == "none":
                    continue
                r280, n280 = by.get((e, c, 280.0, 0.0)), by.get((e, "none", 280.0, 0.0))
                ke_key = "max_kinetic_energy_J"
                ke = (f"{ratio_or_nan(_f(r280, ke_key), _f(n280, ke_key)):.2f}"
                      if r280 and n280 else "-")
                summary.append(f"| {e} | {c} | {statistics.mean(ratios):.2f} | "
                               f"{max(ratios):.2f} | {sum(oks)}/{len(oks)} | {ke} | "
                               f"{statistics.mean(finals):.2f} | {min(finals):.2f} |")
    lines += summary + ["", "Episodes whose contact order misses the strategy's intent:", ""]
    lines += detail or ["- none"]
    md_path.write_text("\n".join(lines) + "\n")
    return [csv_path, md_path, _plot(out_dir / "strategies.png", engines, means)]


def _plot(path: Path, engines, means) -> Path:
    import numpy as np
    from matplotlib.figure import Figure

    controllers = list(dict.fromkeys(c for e in engines for c in means[e]))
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
    fig.suptitle("Maximum impact force by strategy (mean over the pushes)", fontsize=10)
    fig.savefig(path, dpi=110)
    return path

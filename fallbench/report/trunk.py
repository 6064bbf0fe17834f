"""The paper's NAO experiment report (section IV, Figs. 12-13): the trunk IMU's peak
acceleration and the peak impact force of each controller against ``none``, per engine.

:func:`trunk_reports` writes, when a run has controllers labelled ``none`` and
``tripod``:

- ``<robot>.md`` and ``<robot>_trunk.csv``: per engine and push, each controller's peak
  IMU acceleration (the accelerometer's norm, ``peak_imu_accel_mps2``), the peak
  gravity-free trunk acceleration (``peak_trunk_accel_mps2``), the 10 ms windowed and raw
  peak impact forces, the trigger time and the lean at the trigger, the contact order,
  and the ratios to ``none``; then one line per engine saying whether the tripod lowers
  both the peak IMU acceleration and the 10 ms peak impact force;
- for a single push, ``plots/fig13_<engine>_trunk_accel.png`` (the trunk acceleration vs
  time of ``none`` and ``tripod``, Fig. 13) and ``plots/fig12_<engine>_filmstrip.png``
  (the fall without and with the tripod, Fig. 12).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from fallbench.run.results import ratio_or_nan, row_float

NONE, TRIPOD = "none", "tripod"
#: (summary column, Markdown title, digits); the first two get ratios to `none`.
RATIO_KEYS = ("peak_imu_accel_mps2", "peak_force_10ms_N", "peak_trunk_accel_mps2",
              "peak_force_N")
COLUMNS = (
    ("peak_imu_accel_mps2", "IMU peak m/s2", 0),
    ("peak_trunk_accel_mps2", "trunk peak (no g) m/s2", 0),
    ("peak_force_10ms_N", "10 ms peak N", 0),
    ("peak_force_N", "raw peak N", 0),
    ("peak_force_body", "at", None),
    ("trigger_s", "trigger s", 3),
    ("trigger_lean_deg", "lean deg", 2),
    ("first_contact_body", "first contact", None),
    ("contact_order", "contacts", None),
    ("max_kinetic_energy_J", "max KE J", 2),
    ("final_com_height_m", "final CoM m", 3),
)


_f = row_float  # a summary value as a float, NaN if missing


def _cell(row: dict, key: str, digits: int | None) -> str:
    if digits is None:
        return str(row.get(key, ""))
    x = _f(row, key)
    return "" if not math.isfinite(x) else f"{x:.{digits}f}"


def trunk_table(rows: list[dict]) -> list[dict]:
    """One record per (engine, push, controller) with its ratios to ``none``."""
    ok = [r for r in rows if r.get("status") == "ok"]
    base = {(r["simulator"], float(r["push_N"]), float(r["angle_deg"])): r
            for r in ok if r["controller"] == NONE}
    out = []
    for r in ok:
        key = (r["simulator"], float(r["push_N"]), float(r["angle_deg"]))
        none = base.get(key)
        rec = dict(r)
        fell = _f(none, "peak_force_10ms_N") > 0  # no ratio where `none` does not fall
        for k in RATIO_KEYS:
            b = _f(none, k) if fell else math.nan
            rec[f"{k}_ratio"] = ratio_or_nan(_f(r, k), b)
        out.append(rec)
    return out


def verdicts(recs: list[dict]) -> list[str]:
    """Per engine: does the tripod lower the peak IMU acceleration and the 10 ms peak?"""
    lines = []
    for engine in dict.fromkeys(r["simulator"] for r in recs):
        tri = [r for r in recs if r["simulator"] == engine and r["controller"] == TRIPOD]
        if not tri:
            continue
        imu = [r["peak_imu_accel_mps2_ratio"] for r in tri]
        win = [r["peak_force_10ms_N_ratio"] for r in tri]
        fell = [(a, b) for a, b in zip(imu, win) if math.isfinite(a) and math.isfinite(b)]
        both = sum(1 for a, b in fell if a < 1.0 and b < 1.0)
        still = len(tri) - len(fell)
        lines.append(
            f"- {engine}: tripod/none, peak IMU acceleration {_span(imu)}, 10 ms peak impact "
            f"force {_span(win)}; both lower on {both} of {len(fell)} push(es)"
            + (f" ({still} more where `none` does not fall)" if still else "")
            + (" - **yes**" if fell and both == len(fell) else " - **no**"))
    return lines


def _span(values: list[float]) -> str:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return "n/a"
    if len(finite) == 1:
        return f"{finite[0]:.2f}"
    return f"mean {sum(finite) / len(finite):.2f} (worst {max(finite):.2f})"


def _markdown(robot: str, scenario, recs: list[dict]) -> str:
    push = scenario.push
    how = (f"{push.kind} push" + (f" ramping at {push.rate_Nps:g} N/s" if push.rate_Nps else "")
           + (f" for {push.duration_s:g} s" if push.duration_s else ""))
    trig = scenario.trigger
    when = (f"the trunk IMU's lean passes {trig.lean_deg:g} deg" if trig.kind == "lean"
            else "the push ends")
    lines = [
        f"# {robot}: trunk acceleration and impact ({scenario.name})", "",
        f"{how}; the controller starts when {when}. *IMU peak*: the largest 10 ms average "
        "of the accelerometer's norm |a - g| at the IMU link (g at rest); *trunk peak*: "
        "the same without gravity, |a|; both from the recorded joint state with one "
        "pinocchio model (`fallbench.metrics.episode.derive_imu`). *10 ms peak*: the largest 10 ms "
        "windowed impact force on any impact link; *raw*: per step (engine-specific). "
        "Trigger time from the push start. Ratios are to `none` on the same engine and "
        "push.", "",
    ]
    head = (["engine", "push N", "deg", "controller"] + [t for _, t, _ in COLUMNS]
            + ["IMU / none", "10 ms / none", "trunk / none", "raw / none"])
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in recs:
        cells = [r["simulator"], f"{float(r['push_N']):g}", f"{float(r['angle_deg']):g}",
                 r["controller"]] + [_cell(r, k, d) for k, _, d in COLUMNS]
        cells += [_cell(r, f"{k}_ratio", 2) if r["controller"] != NONE else ""
                  for k in RATIO_KEYS]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Does the tripod lower the peak trunk (IMU) acceleration and the 10 ms "
              "peak impact force against `none`?", "", *verdicts(recs)]
    return "\n".join(lines) + "\n"


def trunk_reports(results, scenario) -> list[Path]:
    """Write the report and, for a single push, Figs. 12-13 (see the module docstring)."""
    from fallbench.report.pictures import plot_filmstrip
    from fallbench.report.plots import plot_trunk_accel
    from fallbench.run.recording import EpisodeRecord
    from fallbench.run.results import read_summary

    root = Path(results.root)
    rows = read_summary(root / "summary.csv")
    labels = {r["controller"] for r in rows}
    if not {NONE, TRIPOD} <= labels:
        return []
    recs = trunk_table(rows)
    if not recs:
        return []
    robot = scenario.robot
    md = root / f"{robot}.md"
    md.write_text(_markdown(robot, scenario, recs))
    path = root / f"{robot}_trunk.csv"
    keys = list(dict.fromkeys(["simulator", "push_N", "angle_deg", "controller"]
                              + [k for k, _, _ in COLUMNS]
                              + [f"{k}_ratio" for k in RATIO_KEYS]))
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        writer.writeheader()
        for r in recs:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v)
                             for k, v in r.items() if k in keys})
    written = [md, path]
    if len(scenario.push.magnitudes_N) != 1 or len(scenario.push.angles_deg) != 1:
        return written
    for sim in scenario.simulators:
        episodes = {}
        for spec in scenario.episodes():
            npz = results.path(spec, ".npz")
            if spec.simulator == sim and spec.controller.display in (NONE, TRIPOD) \
                    and npz.is_file():
                episodes[spec.controller.display] = EpisodeRecord.load(npz)
        if set(episodes) != {NONE, TRIPOD} or any(
                "imu_specific_force_B" not in rec for rec in episodes.values()):
            continue
        episodes = {label: episodes[label] for label in (NONE, TRIPOD)}
        plots = root / "plots"
        written.append(plot_trunk_accel(episodes, plots / f"fig13_{sim}_trunk_accel.png",
                                        title=f"Trunk IMU acceleration, {robot} on {sim} "
                                        "(thin: along the IMU z axis)"))
        written.append(plot_filmstrip(
            episodes, results.urdf_path, plots / f"fig12_{sim}_filmstrip.png",
            start="trigger", span_s=1.05, n_frames=8,
            title=f"{robot} on {sim}: without (top) and with (bottom) the tripod "
                  "controller; side view, time from the trigger, red: on the ground"))
    return written

"""The paper's NAO experiment report (section IV, Figs. 12-13): the trunk IMU's peak
acceleration and the peak impact force of each controller against the baseline, per
engine.

:class:`TrunkReport` (off by default: a scenario asks for it with ``report: {write:
[trunk]}``) writes:

- ``<robot>.md`` and ``<robot>_trunk.csv``: per engine and push, each controller's peak
  IMU acceleration (the accelerometer's norm, ``peak_imu_accel_mps2``), the peak
  gravity-free trunk acceleration (``peak_trunk_accel_mps2``), the 10 ms windowed and raw
  peak impact forces, the trigger time and the lean at the trigger, the contact order,
  and the ratios to the baseline; then one line per engine and controller saying
  whether it lowers both the peak IMU acceleration and the 10 ms peak impact force;
- for a single push, ``plots/fig13_<engine>_trunk_accel.png`` (the trunk acceleration vs
  time of the baseline and the controller of interest, Fig. 13) and
  ``plots/fig12_<engine>_filmstrip.png`` (the fall without and with it, Fig. 12). The
  controller of interest is the one whose parameters were learned for this robot and
  engine, else the last one listed.
"""

from __future__ import annotations

import math
from pathlib import Path

from fallbench.core.report import Report
from fallbench.report.view import RunView, num

#: (summary column, Markdown title, digits); the first two get ratios to the baseline.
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


def _cell(row: dict, key: str, digits: int | None) -> str:
    if digits is None:
        return str(row.get(key, ""))
    x = num(row, key)
    return "" if not math.isfinite(x) else f"{x:.{digits}f}"


def trunk_table(view: RunView) -> list[dict]:
    """One record per (engine, push, controller) with its ratios to the baseline."""
    out = []
    for r in view.ok:
        rec = dict(r)
        for k in RATIO_KEYS:
            rec[f"{k}_ratio"] = view.ratio(r, k)
        out.append(rec)
    return out


def verdicts(recs: list[dict], baseline: str) -> list[str]:
    """Per engine and controller: does it lower the peak IMU acceleration and the 10 ms
    peak?"""
    lines = []
    for engine in dict.fromkeys(r["simulator"] for r in recs):
        for label in dict.fromkeys(r["controller"] for r in recs):
            if label == baseline:
                continue
            tri = [r for r in recs if r["simulator"] == engine and r["controller"] == label]
            if not tri:
                continue
            imu = [r["peak_imu_accel_mps2_ratio"] for r in tri]
            win = [r["peak_force_10ms_N_ratio"] for r in tri]
            fell = [(a, b) for a, b in zip(imu, win) if math.isfinite(a) and math.isfinite(b)]
            both = sum(1 for a, b in fell if a < 1.0 and b < 1.0)
            still = len(tri) - len(fell)
            lines.append(
                f"- {engine}: {label}/{baseline}, peak IMU acceleration {_span(imu)}, 10 ms "
                f"peak impact force {_span(win)}; both lower on {both} of {len(fell)} push(es)"
                + (f" ({still} more where `{baseline}` does not fall)" if still else "")
                + (" - **yes**" if fell and both == len(fell) else " - **no**"))
    return lines


def _span(values: list[float]) -> str:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return "n/a"
    if len(finite) == 1:
        return f"{finite[0]:.2f}"
    return f"mean {sum(finite) / len(finite):.2f} (worst {max(finite):.2f})"


def _markdown(view: RunView, recs: list[dict]) -> str:
    scenario, robot, base = view.scenario, view.robot.name, view.baseline_label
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
        "pinocchio model (`fallbench.metrics.imu.derive_imu`). *10 ms peak*: the largest "
        "10 ms windowed impact force on any impact link; *raw*: per step (engine-specific). "
        f"Trigger time from the push start. Ratios are to `{base}` on the same engine and "
        "push.", "",
    ]
    head = (["engine", "push N", "deg", "controller"] + [t for _, t, _ in COLUMNS]
            + [f"IMU / {base}", f"10 ms / {base}", f"trunk / {base}", f"raw / {base}"])
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in recs:
        cells = [r["simulator"], f"{float(r['push_N']):g}", f"{float(r['angle_deg']):g}",
                 r["controller"]] + [_cell(r, k, d) for k, _, d in COLUMNS]
        cells += [_cell(r, f"{k}_ratio", 2) if r["controller"] != base else ""
                  for k in RATIO_KEYS]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Does each controller lower the peak trunk (IMU) acceleration and the "
              f"10 ms peak impact force against `{base}`?", "", *verdicts(recs, base)]
    return "\n".join(lines) + "\n"


class TrunkReport(Report):
    name = "trunk"
    default = False  # the NAO experiment's report: asked for with `report: {write: [trunk]}`

    def applies(self, view: RunView) -> bool:
        return view.has_baseline() and len(view.labels) > 1

    def write(self, view: RunView) -> list[Path]:
        from fallbench.report.pictures import plot_filmstrip
        from fallbench.report.plots import plot_trunk_accel

        recs = trunk_table(view)
        robot = view.robot.name
        keys = list(dict.fromkeys(["simulator", "push_N", "angle_deg", "controller"]
                                  + [k for k, _, _ in COLUMNS]
                                  + [f"{k}_ratio" for k in RATIO_KEYS]))
        written = [view.write_text(f"{robot}.md", _markdown(view, recs)),
                   view.write_dicts(f"{robot}_trunk.csv", [
                       {k: (f"{v:.6g}" if isinstance(v, float) else v)
                        for k, v in r.items() if k in keys} for r in recs], keys)]
        if len(view.pushes) != 1:
            return written
        push, base = view.pushes[0], view.baseline_label
        for sim in view.engines:
            others = [view.get(sim, label, push) for label in view.labels if label != base]
            others = [r for r in others if r is not None]
            chosen = next((r for r in others if view.learned_here(r)), others[-1] if others
                          else None)
            pair = {base: view.record(view.get(sim, base, push)), "?": view.record(chosen)}
            if any(rec is None or "imu_specific_force_B" not in rec for rec in pair.values()):
                continue
            label = chosen["controller"]
            episodes = {base: pair[base], label: pair["?"]}
            written.append(plot_trunk_accel(
                episodes, view.path(f"plots/fig13_{sim}_trunk_accel.png"),
                title=f"Trunk IMU acceleration, {robot} on {sim} (thin: along the IMU z axis)"))
            written.append(plot_filmstrip(
                episodes, view.robot.urdf_path, view.path(f"plots/fig12_{sim}_filmstrip.png"),
                start="trigger", span_s=1.05, n_frames=8,
                title=f"{robot} on {sim}: without (top) and with (bottom) the {label} "
                      "controller; side view, time from the trigger, red: on the ground"))
        return written

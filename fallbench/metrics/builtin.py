"""The built-in metrics: impacts, energy, CoM, trunk IMU, joint loads, push and trigger.

Registered through the ``fallbench`` entry points like any plugin's metrics; every
column is declared once (:class:`~fallbench.core.metric.Metric`), and ``summary.csv``,
``fallbench show`` and the comparison reports derive their columns from these.
Definitions: :mod:`fallbench.metrics.impacts` (impact links, peaks, impulse, impact
velocity) and :mod:`fallbench.metrics.imu` (trunk acceleration).
"""

from __future__ import annotations

import functools

import numpy as np

import fallbench
from fallbench.core.metric import Metric
from fallbench.metrics.context import EpisodeData
from fallbench.metrics.damage import damage_score, protected_hits
from fallbench.metrics.impacts import WINDOW_S, moving_average

M = Metric
IMPACT_COLUMNS = (
    M("peak_force_N", "N", "the largest per-step normal force on an impact link",
      engine_agnostic="no", show="peak N", compare=True, trial=True,
      label="raw peak force (N)"),
    M("peak_force_body", "", "the link that took the largest per-step force", kind="link",
      show="at"),
    M("peak_force_10ms_N", "N", "the largest 10 ms moving average of an impact link's force",
      engine_agnostic="roughly", show="10ms peak N", compare=True, trial=True,
      label="10 ms windowed peak force (N)"),
    M("impulse_Ns", "N s", "impulse of every impact link over the 50 ms after its first "
      "contact, summed", show="impulse Ns", compare=True, trial=True,
      label="impact impulse (N s)"),
    M("impulse_non_foot_Ns", "N s", "the same, links other than the feet", compare=True,
      label="impact impulse on non-foot links (N s)"),
    M("max_impact_velocity_mps", "m/s", "the largest downward speed of a link's lowest "
      "collision point one step before its first impact", show="v_imp m/s", compare=True,
      trial=True, label="max impact velocity (m/s)"),
    M("first_contact_body", "", "the first link other than a foot to touch", kind="link",
      show="first contact", compare=True, label="first non-foot contact link"),
    M("first_contact_time_s", "s", "when it touched, from the push start", compare=True,
      label="first non-foot contact time after the push (s)"),
    M("contact_order", "", "every impact link by first contact, ';'-separated", kind="text",
      trial=True),
)
LIMB_COLUMNS = (
    M("peak_hand_force_N", "N", "the largest per-step force on a hand", engine_agnostic="no"),
    M("peak_hand_force_10ms_N", "N", "the largest 10 ms average force on a hand",
      engine_agnostic="roughly"),
    M("peak_swing_foot_force_N", "N", "the largest per-step force on the controller's swing "
      "foot (blank: it does not step)", engine_agnostic="no"),
    M("peak_swing_foot_force_10ms_N", "N", "the same, 10 ms average", engine_agnostic="roughly"),
)
ENERGY_COLUMNS = (
    M("max_kinetic_energy_J", "J", "the largest 0.5 m |v_CoM|^2 (as the paper plots it)",
      show="max KE J", compare=True, trial=True, label="max kinetic energy (J)"),
    M("max_kinetic_energy_full_J", "J", "the largest full-body kinetic energy"),
    M("initial_com_height_m", "m", "the CoM height at the push start"),
    M("min_com_height_m", "m", "the lowest CoM height", compare=True, trial=True,
      label="min CoM height (m)"),
    M("final_com_height_m", "m", "the CoM height at the end", show="final CoM m", trial=True),
    M("min_potential_energy_J", "J", "the lowest m g z_CoM"),
    M("final_kinetic_energy_J", "J", "the full-body kinetic energy at the end (well above 0: "
      "the robot was still moving when the episode ended)"),
)
TRUNK_COLUMNS = (
    M("peak_trunk_accel_mps2", "m/s^2", "the largest 10 ms average of the IMU link's "
      "acceleration (gravity excluded)", engine_agnostic="roughly", compare=True,
      label="peak trunk acceleration (m/s^2)"),
    M("peak_imu_accel_mps2", "m/s^2", "the largest 10 ms average of the accelerometer's norm "
      "|a - g| at the IMU link", engine_agnostic="roughly"),
    M("peak_imu_accel_time_s", "s", "when, from the push start"),
)
JOINT_COLUMNS = (
    M("peak_joint_torque_fraction", "", "the largest actuator torque over its effort limit, "
      "any joint (1: at the limit; the PD output clipped to the effort)",
      engine_agnostic="roughly", show="torque/limit", compare=True, trial=True,
      label="peak joint torque / effort limit"),
    M("peak_joint_torque_joint", "", "the joint of that torque", kind="text"),
    M("peak_joint_torque_Nm", "N m", "that torque"),
    M("time_at_effort_limit_s", "s", "the longest time one joint's actuator spends at its "
      f"effort limit (at least {100 * 0.99:g} % of it)", compare=True,
      label="longest time at a joint's effort limit (s)"),
)
DAMAGE_COLUMNS = (
    M("protected_part_hits", "", "how many protected parts (robot.yaml protected_parts) a "
      "contact force above their hit force touched", show="hits", compare=True, trial=True,
      label="protected parts hit"),
    M("protected_parts_hit", "", "which, ';'-separated", kind="text"),
    M("protected_part_peak_N", "N", "the largest per-step contact force on a protected part",
      engine_agnostic="no"),
    M("protected_part_forces", "", "part:peak N of every protected part, ';'-separated",
      kind="text"),
    M("damage_score", "", "the weighted sum of robot-relative damage terms (docs/damage.md; "
      "weights: the scenario's damage section)", engine_agnostic="roughly", show="damage",
      compare=True, trial=True, label="damage score"),
    M("damage_terms", "", "its weighted terms, ';'-separated", kind="text"),
)
LIMIT_FRACTION = 0.99  # a torque at least this fraction of the effort counts as "at the limit"
PUSH_COLUMNS = (
    M("trigger_s", "s", "when the controller was triggered, from the push start (blank: "
      "never)"),
    M("trigger_lean_deg", "deg", "the IMU's lean at a lean trigger"),
    M("push_duration_s", "s", "how long the push acted"),
    M("push_impulse_Ns", "N s", "the push's impulse"),
    M("push_peak_N", "N", "the push's largest force"),
)


def impacts(ep: EpisodeData) -> dict:
    non_foot = [imp for imp in ep.order if imp.link not in ep.feet]
    peak = max(ep.impacts, key=lambda imp: imp.peak_N, default=None)
    push_start_s = ep.record.meta["push_start_s"]
    return {
        "peak_force_N": peak.peak_N if peak else 0.0,
        "peak_force_body": peak.link if peak else "",
        "peak_force_10ms_N": max((imp.peak_10ms_N for imp in ep.impacts), default=0.0),
        "impulse_Ns": sum(imp.impulse_Ns for imp in ep.impacts),
        "impulse_non_foot_Ns": sum(imp.impulse_Ns for imp in non_foot),
        "max_impact_velocity_mps": max((imp.impact_velocity_mps for imp in ep.impacts),
                                       default=0.0),
        "first_contact_body": non_foot[0].link if non_foot else "",
        "first_contact_time_s": (non_foot[0].first_contact_s - push_start_s
                                 if non_foot else float("nan")),
        "contact_order": ";".join(imp.link for imp in ep.order),
    }


def limbs(ep: EpisodeData) -> dict:
    hands = [*ep.robot.role_links("left_hand"), *ep.robot.role_links("right_hand")]
    out = {"peak_hand_force_N": ep.peak_of(hands),
           "peak_hand_force_10ms_N": ep.peak_of(hands, "peak_10ms_N")}
    if ep.swing_foot is not None:
        out["peak_swing_foot_force_N"] = ep.peak_of([ep.swing_foot])
        out["peak_swing_foot_force_10ms_N"] = ep.peak_of([ep.swing_foot], "peak_10ms_N")
    return out


def energy(ep: EpisodeData) -> dict:
    rec, start = ep.record, ep.start
    com = rec["com_pos_W"][start:]
    ke = rec["ke_com_J"][start:]
    return {
        "max_kinetic_energy_J": float(ke.max()) if len(ke) else 0.0,
        "max_kinetic_energy_full_J": float(rec["ke_full_J"][start:].max()) if len(ke) else 0.0,
        "initial_com_height_m": float(rec["com_pos_W"][start, 2]),
        "min_com_height_m": float(com[:, 2].min()),
        "final_com_height_m": float(com[-1, 2]),
        "min_potential_energy_J": float(rec["pe_J"][start:].min()),
        "final_kinetic_energy_J": float(rec["ke_full_J"][-1]),
    }


def trunk(ep: EpisodeData) -> dict:
    rec, start, dt = ep.record, ep.start, ep.dt
    imu_vel = rec["imu_vel_W"][start:]
    acc = np.gradient(imu_vel, dt, axis=0) if len(imu_vel) > 1 else np.zeros_like(imu_vel)
    acc = moving_average(acc, int(round(WINDOW_S / dt)))
    out = {"peak_trunk_accel_mps2": float(np.linalg.norm(acc, axis=1).max()) if len(acc)
           else 0.0}
    if "imu_specific_force_B" in rec:
        f = rec["imu_specific_force_B"][start:]
        if not len(f):
            out.update(peak_imu_accel_mps2=0.0, peak_imu_accel_time_s=float("nan"))
        else:
            norm = np.linalg.norm(f, axis=1)
            k = int(np.argmax(norm))
            out.update(peak_imu_accel_mps2=float(norm[k]), peak_imu_accel_time_s=float(
                rec.time_s[start + k] - rec.meta["push_start_s"]))
    return out


def joints(ep: EpisodeData) -> dict:
    """Actuator loads from the push start on: the largest torque over its effort limit,
    which joint, and the longest time a joint spends at its limit (NaN where the engine's
    backend records no torques)."""
    rec, start = ep.record, ep.start
    if "joint_torque_Nm" not in rec:
        return {}
    tau = np.abs(rec["joint_torque_Nm"][start:])
    effort = np.array([ep.robot.urdf.joint(j).effort_Nm for j in rec.joint_names])
    if not len(tau) or not np.isfinite(tau).any():
        return {"peak_joint_torque_fraction": float("nan"), "peak_joint_torque_joint": "",
                "peak_joint_torque_Nm": float("nan"), "time_at_effort_limit_s": float("nan")}
    fraction = tau / effort
    k, j = np.unravel_index(int(np.nanargmax(fraction)), fraction.shape)
    at_limit = (fraction >= LIMIT_FRACTION).sum(axis=0) * ep.dt
    return {"peak_joint_torque_fraction": float(fraction[k, j]),
            "peak_joint_torque_joint": rec.joint_names[j],
            "peak_joint_torque_Nm": float(tau[k, j]),
            "time_at_effort_limit_s": float(at_limit.max())}


def push(ep: EpisodeData) -> dict:
    """When the push ended and the trigger fired (s from the push start), the push's
    impulse and its largest force."""
    rec = ep.record
    meta = rec.meta
    t0 = meta["push_start_s"]
    trigger = meta.get("trigger_s")
    force = np.linalg.norm(rec["push_force_W"], axis=1)
    return {
        "trigger_s": float(trigger - t0) if trigger is not None else float("nan"),
        "trigger_lean_deg": float(meta.get("trigger_lean_deg", float("nan"))),
        "push_duration_s": float(meta.get("push_end_s", t0) - t0),
        "push_impulse_Ns": float(force.sum() * rec.timestep_s),
        "push_peak_N": float(force.max()) if len(force) else 0.0,
    }


def damage(ep: EpisodeData) -> dict:
    """Protected-part hits and the damage score (:mod:`fallbench.metrics.damage`); the
    score's terms are recomputed here from the same functions as their own columns."""
    hits = protected_hits(ep)
    values = {**ep.once(impacts), **ep.once(joints), **ep.once(energy), **hits}
    return {**hits, **damage_score(ep, values)}


@fallbench.hookimpl
def register_metrics(register) -> None:
    def cached(compute):  # the damage score reads these providers' values again
        return functools.wraps(compute)(lambda ep: ep.once(compute))

    register("impacts", cached(impacts), columns=IMPACT_COLUMNS,
             description="peak, 10 ms and impulse of the impact links; contact order")
    register("limbs", limbs, columns=LIMB_COLUMNS,
             description="peak forces on the hands and the controller's swing foot")
    register("energy", cached(energy), columns=ENERGY_COLUMNS,
             description="kinetic and potential energy, CoM height")
    register("trunk", trunk, columns=TRUNK_COLUMNS,
             description="trunk (IMU link) acceleration and accelerometer")
    register("joints", cached(joints), columns=JOINT_COLUMNS,
             description="actuator torque against the effort limits, and time at them")
    register("push", push, columns=PUSH_COLUMNS, description="the push and the trigger")
    register("damage", damage, columns=DAMAGE_COLUMNS,
             description="protected-part hits and the damage score")

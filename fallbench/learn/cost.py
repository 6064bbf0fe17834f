"""The cost of a learning trial: the paper's eq. (3)-(4) on fallbench's impact links.

::

    cost = alpha F_foot + beta F_hand + other_weight F_other
           + Gamma [final CoM height < Z_thresh] + ke_weight max KE
           + effort_limit_weight (longest time a joint spends at its effort limit)
           + protected_hit_penalty (protected parts hit)

``F_foot`` is the largest impact force on either foot (the swing foot's landing, or the
stance foot's if it lifts and lands again), ``F_hand`` on either hand and ``F_other``
on any other link (knees, forearms, trunk, ...): landing on the forearms or the knees
is not a tripod, and costs what it hits. ``F`` is the 10 ms windowed peak by default
(``peak: raw`` uses the per-step peak, as the paper does); ``combine: max`` takes the
largest of the three weighted peaks instead of their sum (the peak impact force the
benchmark reports: a sum prefers 490 N on the foot and 1590 N on the hands to 1090 N on
each). ``Z_thresh`` is ``com_threshold_m``, or by default half the CoM height at the
push start (the robot standing, settled on its engine; ``com_threshold_fraction``);
``com_penalty: false`` drops that term (a landing that ends on the floor by design). A
diverged or failed trial costs ``diverged_cost_N``.

With ``body_contact_penalty`` (off by default), Gamma is also added when the trunk,
pelvis or head touches the ground: the other half of the tripod check, for robots whose
impact forces are small beside Gamma's job of ruling such landings out. With
``intent_penalty``, Gamma is added when the landing is not what the controller declares
it aims for (``landing_as_intended`` is ``no``). Gamma is added once, whatever the
reasons; ``protected_hit_penalty_N`` (off by default) is added for each protected part
hit (``protected_part_hits``), on top of it.
"""

from __future__ import annotations

import math

from fallbench.config.learning import CostSpec
from fallbench.core.robot import BODY_ROLES
from fallbench.run.results import count


def com_threshold_m(cost: CostSpec, standing_com_m: float) -> float:
    """Z_thresh: ``com_threshold_m``, or its fraction of the standing CoM height."""
    if cost.com_threshold_m is not None:
        return cost.com_threshold_m
    return cost.com_threshold_fraction * standing_com_m


def _standing(row: dict, standing_com_m: float) -> float:
    """The CoM height at the push start (the robot settled on its engine), else the
    kinematic standing CoM height."""
    try:
        value = float(row["initial_com_height_m"])
    except (KeyError, TypeError, ValueError):
        return standing_com_m
    return value if value == value else standing_com_m


def trial_cost(row: dict, per_link: list, robot, cost: CostSpec, standing_com_m: float
               ) -> tuple[float, dict]:
    """The cost of one episode and its parts."""
    if row.get("status") != "ok":
        return cost.diverged_cost_N, {"status": row.get("status")}
    attr = "peak_10ms_N" if cost.peak == "10ms" else "peak_N"
    feet = {*robot.role_links("left_foot"), *robot.role_links("right_foot")}
    hands = {*robot.role_links("left_hand"), *robot.role_links("right_hand")}
    parts = {"foot_N": 0.0, "hand_N": 0.0, "other_N": 0.0}
    other_links = []
    body = {link for role in BODY_ROLES for link in robot.role_links(role)}
    for imp in per_link:
        key = "foot_N" if imp.link in feet else "hand_N" if imp.link in hands else "other_N"
        parts[key] = max(parts[key], float(getattr(imp, attr)))
        if key == "other_N":
            other_links.append(imp.link)
    low = cost.com_penalty and float(row["final_com_height_m"]) < com_threshold_m(
        cost, _standing(row, standing_com_m))
    touched = cost.body_contact_penalty and bool(body & set(other_links))
    unintended = cost.intent_penalty and row.get("landing_as_intended") == "no"
    parts["penalty_N"] = cost.penalty_N if low or touched or unintended else 0.0
    parts["other_links"] = ";".join(other_links)
    parts["ke_N"] = cost.ke_weight_N_per_J * float(row.get("max_kinetic_energy_J") or 0.0)
    at_limit_s = float(row.get("time_at_effort_limit_s") or 0.0)
    parts["effort_limit_N"] = cost.effort_limit_weight_N_per_s * (
        at_limit_s if math.isfinite(at_limit_s) else 0.0)
    parts["protected_hits_N"] = (cost.protected_hit_penalty_N
                                 * count(row, "protected_part_hits"))
    peaks = (cost.alpha * parts["foot_N"], cost.beta * parts["hand_N"],
             cost.other_weight * parts["other_N"])
    total = ((sum(peaks) if cost.combine == "sum" else max(peaks))
             + parts["penalty_N"] + parts["ke_N"]
             + parts["effort_limit_N"] + parts["protected_hits_N"])
    return float(total), parts


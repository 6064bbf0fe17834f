"""Damage beyond the impact forces: hits on protected parts, and one damage score.

**Protected parts** come from the robot's ``robot.yaml`` (``protected_parts``: a role or a
link -> the force that counts as a hit; the head at 5 % of the robot's weight when the
file names none). A part is *hit* when the summed normal contact force on its links
exceeds its hit force in any step from the push start on. Raw per-step forces are used:
a hit is "did it touch hard enough", and a touch of one step counts.

**The damage score** (docs/damage.md) is one number per episode, a weighted sum of
robot-relative, dimensionless terms; the scenario's ``damage:`` section sets the
weights:

    damage_score = w_F  peak_force_10ms_N / (m g)
                 + w_tau peak_joint_torque_fraction
                 + w_hit protected_part_hits
                 + w_KE  max_kinetic_energy_J / (m g z_CoM,standing)
                 + w_low [final CoM < min_final_com_fraction z_CoM,standing]

A term whose metric the engine does not give (no joint torques) counts 0, and says so
in ``damage_terms``. The separate metrics stay in the summary beside it.
"""

from __future__ import annotations

import math

import numpy as np

from fallbench.config.learning import DamageSpec
from fallbench.metrics.context import EpisodeData


def protected_hits(ep: EpisodeData) -> dict:
    """Hits on the robot's protected parts from the push start on."""
    rec, start = ep.record, ep.start
    forces = rec["contact_force_N"][start:]
    worst: dict[str, float] = {}
    hit: list[str] = []
    for part, (links, hit_N) in ep.robot.protected_parts.items():
        cols = [rec.link_index(x) for x in links if x in rec.link_names]
        peak = float(forces[:, cols].sum(axis=1).max()) if cols and len(forces) else 0.0
        worst[part] = peak
        if peak > hit_N:
            hit.append(part)
    return {
        "protected_part_hits": len(hit),
        "protected_parts_hit": ";".join(hit),
        "protected_part_peak_N": max(worst.values(), default=0.0),
        "protected_part_forces": ";".join(f"{p}:{f:.1f}" for p, f in worst.items()),
    }


def damage_terms(ep: EpisodeData, values: dict) -> dict[str, float]:
    """The weighted terms of the damage score (see the module docstring) from the
    episode's metric ``values``; a term whose metric is missing or NaN is 0."""
    w = ep.damage or DamageSpec()
    weight_N = ep.robot.total_mass_kg * ep.gravity_mps2
    z_com = ep.standing_com_m or float(ep.record["com_pos_W"][ep.start, 2])

    def value(column: str) -> float:
        x = values.get(column, float("nan"))
        return float(x) if x is not None and math.isfinite(float(x)) else 0.0

    fallen = value("final_com_height_m") < ep.min_final_com_fraction * z_com
    return {
        "peak_force": w.peak_force_weight * value("peak_force_10ms_N") / weight_N,
        "joint_torque": w.joint_torque_weight * value("peak_joint_torque_fraction"),
        "protected_hits": w.protected_hit_weight * value("protected_part_hits"),
        "kinetic_energy": w.kinetic_energy_weight * value("max_kinetic_energy_J")
        / (weight_N * z_com),
        "low_com": w.low_com_weight * float(fallen),
    }


def damage_score(ep: EpisodeData, values: dict) -> dict:
    terms = damage_terms(ep, values)
    return {"damage_score": float(np.sum(list(terms.values()))),
            "damage_terms": ";".join(f"{k}:{v:.3f}" for k, v in terms.items())}

"""The damage cost of one environment episode: ``fallbench learn``'s trial cost, plus
weighted metric columns, in units of the robot's weight.

::

    cost = trial_cost(row) / (m g)  +  sum_c metric_weights[c] * row[c]

- ``trial_cost`` is :func:`fallbench.learn.cost.trial_cost` with the scenario's
  ``learning.cost`` settings (or ``cost`` given to the environment): the foot, hand and
  other-link impact forces (10 ms peaks), the fallen-CoM penalty Gamma, the kinetic-
  energy term; a diverged episode costs ``diverged_cost_N``. Dividing by the robot's
  weight ``m g`` (N) makes it dimensionless and robot-relative (``cost_unit_N`` sets
  another unit).
- ``metric_weights`` weighs any registered metric column (the summary's columns,
  :mod:`fallbench.metrics`): by default the peak joint torque over its effort limit
  (``peak_joint_torque_fraction``, weight 1) and, where a ``protected_part_hits``
  metric is registered, the protected parts hit (weight 5). A column a backend leaves
  NaN (no torques) counts 0 and is named in the parts.

With ``learn_cost: false`` only the weighted columns count: ``metric_weights:
{damage_score: 1}`` makes the reward the negative of the damage score, where that
metric is registered.
"""

from __future__ import annotations

import math

from pydantic import Field

from fallbench.config.learning import CostSpec
from fallbench.core.params import StrictModel
from fallbench.learn.cost import trial_cost

#: The default weights of the metric terms; each applies only where its column is registered.
DEFAULT_METRIC_WEIGHTS = {"peak_joint_torque_fraction": 1.0, "protected_part_hits": 5.0}


class EnvCostSpec(StrictModel):
    """How the environment's episode cost is made (see the module docstring)."""

    learn_cost: bool = Field(True, description="include fallbench learn's trial cost "
                             "(impact forces, fallen CoM, kinetic energy)")
    cost: CostSpec | None = Field(None, description="its settings (default: the scenario's "
                                  "learning.cost, else the defaults)")
    cost_unit_N: float | None = Field(None, gt=0, description="the trial cost is divided by "
                                      "this (N; default: the robot's weight m g)")
    metric_weights: dict[str, float] | None = Field(
        None, description="weight per metric column (default: peak_joint_torque_fraction 1, "
        "protected_part_hits 5 where registered)")


def resolve_weights(spec: EnvCostSpec, columns: list[str]) -> dict[str, float]:
    """The metric weights to use: the given ones (each must be a registered numeric
    column, else ValueError naming it), or the defaults whose columns are registered."""
    if spec.metric_weights is None:
        return {c: w for c, w in DEFAULT_METRIC_WEIGHTS.items() if c in columns}
    unknown = [c for c in spec.metric_weights if c not in columns]
    if unknown:
        raise ValueError(f"'{unknown[0]}' is not a registered metric column "
                         "(`fallbench plugins` lists the metrics)")
    bad = [c for c, w in spec.metric_weights.items() if not (math.isfinite(w) and w >= 0)]
    if bad:
        raise ValueError(f"the weight of '{bad[0]}' must be a finite number >= 0")
    return dict(spec.metric_weights)


def episode_cost(row: dict, per_link: list, robot, cost: CostSpec, standing_com_m: float,
                 unit_N: float, weights: dict[str, float], learn_cost: bool = True
                 ) -> tuple[float, dict]:
    """The cost of one episode (see the module docstring) and its parts."""
    parts: dict = {}
    total = 0.0
    if learn_cost or row.get("status") != "ok":
        raw, learn_parts = trial_cost(row, per_link, robot, cost, standing_com_m)
        parts.update({f"learn_{k}": v for k, v in learn_parts.items()})
        parts["learn_cost_N"] = raw
        total += raw / unit_N
        if row.get("status") != "ok":
            return total, parts
    missing = []
    for column, weight in weights.items():
        try:
            value = float(row.get(column))
        except (TypeError, ValueError):
            value = float("nan")
        if not math.isfinite(value):
            missing.append(column)
            value = 0.0
        parts[column] = weight * value
        total += weight * value
    if missing:
        parts["missing"] = ";".join(missing)
    return float(total), parts

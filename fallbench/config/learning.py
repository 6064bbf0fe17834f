"""The ``learning:``, ``report:`` and ``damage:`` sections of a scenario (schemas only)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, ValidationInfo, field_validator, model_validator

from fallbench.core.params import StrictModel

#: A plugin name or label: letters, digits, ``_``, ``-``, ``.`` (not ``.`` or ``..`` alone).
IDENTIFIER = r"^(?!\.{1,2}$)[A-Za-z0-9_.-]+$"


class CostSpec(StrictModel):
    """The trial cost of ``fallbench learn`` (see :mod:`fallbench.learn.cost`); forces in N."""

    alpha: float = Field(1.0, ge=0, description="weight of the foot impact force")
    beta: float = Field(1.0, ge=0, description="weight of the hand impact force")
    other_weight: float = Field(1.0, ge=0, description="weight of any other link's impact")
    peak: Literal["10ms", "raw"] = Field("10ms", description="windowed (10 ms) or raw peak")
    combine: Literal["sum", "max"] = Field(
        "sum", description="how the weighted foot, hand and other-link peaks add up: sum "
        "(the paper's eq. 3) or max (the largest of them: the peak impact force the "
        "benchmark reports, which a sum can trade for a lower other peak)")
    penalty_N: float = Field(5000.0, ge=0, description="Gamma: added if the CoM drops too low")
    com_threshold_m: float | None = Field(
        None, gt=0, description="Z_thresh on the final CoM height, m (default: "
        "com_threshold_fraction of the robot's standing CoM height)")
    com_threshold_fraction: float = Field(
        0.5, gt=0, lt=1, description="Z_thresh as a fraction of the standing CoM height, when "
        "com_threshold_m is not given")
    com_penalty: bool = Field(
        True, description="add Gamma when the final CoM is below Z_thresh (false: a landing "
        "that ends on the floor by design, such as a sideways or a sit-down fall)")
    body_contact_penalty: bool = Field(
        False, description="add Gamma also when the trunk, pelvis or head touches the ground")
    intent_penalty: bool = Field(
        False, description="add Gamma also when the landing is not what the controller "
        "declares it aims for (landing_as_intended = no)")
    ke_weight_N_per_J: float = Field(
        0.0, ge=0, description="weight of the peak kinetic energy (0: the paper's cost)")
    effort_limit_weight_N_per_s: float = Field(
        0.0, ge=0, description="weight of the longest time a joint spends at its effort "
        "limit (time_at_effort_limit_s): a posture held against a saturated motor costs "
        "this per second (0: not counted)")
    protected_hit_penalty_N: float = Field(
        0.0, ge=0, description="added for each protected part hit (protected_part_hits: "
        "robot.yaml's protected_parts), on top of Gamma, so that among landings that "
        "already pay Gamma (a low CoM) the search still prefers one that spares the head "
        "(0: not counted)")
    diverged_cost_N: float = Field(1.0e5, gt=0, description="cost of a diverged trial")


class StopSpec(StrictModel):
    """A stopping rule per push: stop learning a push when its best cost has improved by
    less than ``min_improvement`` (a fraction) over its last ``patience_trials`` trials,
    after at least ``min_trials`` (the budget ``trials`` still caps it)."""

    patience_trials: int = Field(ge=1, le=100_000, description="trials without enough "
                                 "improvement before the push stops")
    min_improvement: float = Field(0.01, ge=0, lt=1, description="the improvement that counts "
                                   "(a fraction of the best cost)")
    min_trials: int = Field(0, ge=0, le=100_000, description="trials run in any case")


class RestSpec(StrictModel):
    """When a trial counts as over: the robot at rest after the landing. From the trigger
    (or the push's end) on, the whole body's kinetic energy is read every ``check_s``;
    once it has stayed under ``kinetic_energy_J_per_kg`` times the robot's mass for
    ``window_s``, the trial ends there. What the cost reads is then final: the impact
    peaks are behind, the CoM stays where it is (``final_com_height_m`` is read at the
    stop). Energy, not joint speeds: on the rigid engines light links (wrists, ankle
    rolls) chatter at several rad/s with the robot at rest. Low energy is not stability:
    a robot passing slowly over the edge of its support stays under the threshold for a
    while and tips over after it (docs/learning.md), so the CoM must also stay within
    ``com_travel_m`` of where the stretch began."""

    window_s: float = Field(0.25, gt=0, le=10, description="how long the robot must stay "
                            "under the threshold, s")
    kinetic_energy_J_per_kg: float = Field(
        0.001, gt=0, description="the threshold, J per kg of robot (0.001: the whole "
        "robot moving at 4.5 cm/s)")
    check_s: float = Field(0.01, gt=0, le=1, description="how often it is read, s")
    com_travel_m: float = Field(
        0.002, gt=0, description="how far the CoM may move over the window, m (a robot "
        "tipping slowly over its support's edge moves its CoM 6 mm in 0.25 s under the "
        "energy threshold; one at rest under 1.2 mm, median)")


def distinct_push_values(values: list[float], field_name: str) -> list[float]:
    """Push magnitudes or angles, each once: episode files are named with ``:g`` (two
    values that print alike would share one), and angles 360 deg apart are one push."""
    shown = [f"{v:g}" for v in values]
    dup = sorted({x for x in shown if shown.count(x) > 1})
    if dup:
        raise ValueError(f"values repeat (as episode names print them): {', '.join(dup)}")
    if field_name == "angles_deg":
        turned = [round(v % 360.0, 9) for v in values]
        same = sorted({f"{v:g}" for v, t in zip(values, turned) if turned.count(t) > 1})
        if same:
            raise ValueError(f"angles push the same way ({', '.join(same)} deg are one "
                             "direction, 360 deg apart): give each direction once")
    return values


class HoldoutSpec(StrictModel):
    """Pushes the learning run does not train on: after learning, each engine's new
    store runs on them (the controller looks its values up, as for any untrained push)
    beside the controller's initial values, and ``learning.md`` gives both costs.
    The push's body and duration are the scenario's."""

    magnitudes_N: list[Annotated[float, Field(gt=0)]] = Field(
        min_length=1, description="push magnitudes, N")
    angles_deg: list[Annotated[float, Field(ge=-360, le=360)]] = Field(
        min_length=1, description="push angles, deg (0: from behind, as the scenario's)")

    @field_validator("magnitudes_N", "angles_deg")
    @classmethod
    def _distinct(cls, values: list[float], info: ValidationInfo) -> list[float]:
        return distinct_push_values(values, info.field_name)


class RobustCheckSpec(StrictModel):
    """``learning.robust_check``: after learning (and the other checks), each push's
    cheapest values run on the trained pushes around it, and the cheapest that pays the
    cost's Gamma on none of them is the one stored."""

    candidates: int = Field(
        3, ge=1, le=20, description="how many of a push's cheapest distinct values may be "
        "tried, cheapest first, until one pays Gamma on none of its neighbours (if all "
        "do: the one that pays it on the fewest, then the cheapest)")
    along: list[Literal["magnitude", "angle", "diagonal"]] = Field(
        ["magnitude", "angle"], min_length=1, description="which neighbours: the next "
        "magnitude either side at the push's angle, the next angle either side at its "
        "magnitude, the diagonal ones (the next magnitude and the next angle either side, "
        "the four corners around the push, which a look-up between pushes blends too), "
        "or any of these together")
    between_pushes: int = Field(
        0, ge=0, le=50, description="also run each candidate on this many untrained "
        "pushes drawn at random (seeded by the scenario's seed and the push) between the "
        "push and halfway to its trained neighbours, its values moved with each one's "
        "own key (a value can hold on every trained neighbour and fail halfway to one)")
    borrow: bool = Field(
        False, description="a push none of whose candidates holds then tries the values "
        "stored for its trained neighbours that hold on all of theirs (moved with its "
        "key; each also run on the push itself, appended to its trials): the cheapest "
        "that holds is stored")
    borrow_max_cost_ratio: float | None = Field(
        None, gt=1, description="a borrowed value may be stored only where it costs the "
        "push at most this times its cheapest trial (else the push keeps its own; "
        "default: at any cost)")


class ColdSpec(StrictModel):
    """``learning.cold``: the budget and learner settings of a push that starts cold
    (with a warm start: the pushes the others start from, such as the chain's middle
    magnitudes; without one: every push)."""

    trials: int = Field(ge=1, le=100_000, description="its trials after trial 0")
    learner_params: dict[str, Any] = Field(
        default_factory=dict, description="on top of learning.learner_params (a wider "
        "search: CMA-ES's popsize)")


class LearningSpec(StrictModel):
    """The ``learning:`` section of a scenario: what ``fallbench learn`` learns per push."""

    controller: str | None = Field(
        None, pattern=IDENTIFIER, description="the controller whose learnable parameters are "
        "learned (default: the scenario's first controller that declares any)")
    controller_params: dict[str, Any] = Field(
        default_factory=dict, description="its fixed (not learned) parameters, on top of the "
        "robot's defaults; saved with the store")
    learner: str = Field("pg", pattern=IDENTIFIER, description="a registered learner (pg, cma)")
    learner_params: dict[str, Any] = Field(default_factory=dict)
    trials: int = Field(60, ge=1, le=100_000, description="learner trials per push (after "
                        "trial 0)")
    cold: ColdSpec | None = Field(
        None, description="a push that starts cold gets these trials and learner settings "
        "(default: the others')")
    cost: CostSpec = Field(default_factory=CostSpec)
    scales: dict[str, float] = Field(
        default_factory=dict, description="normalisation of a learnable parameter, in its unit "
        "(default: the controller's own)")
    stop: StopSpec | None = Field(None, description="a stopping rule per push (default: "
                                  "every push runs all its trials)")
    warm_start: Literal["none", "first_simulator", "neighbours", "chain",
                        "chain_engines", "grid", "grid_engines", "chain_grid"] = Field(
        "none", description="first_simulator: each push is learned first on the scenario's "
        "first simulator; on the others it starts from the best values found there. "
        "neighbours: per engine and push angle, the middle magnitude is learned first and the "
        "other magnitudes start from its best values. chain: the same middle magnitude first, "
        "then each next magnitude outward starts from the best values of the one inside it "
        "(a continuation along the magnitudes); chain_engines: the same, and trials 2, "
        "3, ... run the best values the run's other engines found for that inner magnitude "
        "(each chain level waits for every engine's), the search starting from the "
        "cheapest; grid: the chain over the grid of pushes: of the middle magnitudes "
        "only the middle angle's starts cold, the others chaining outward along the angle "
        "(each push starting from its own engine's values only); grid_engines: the same, "
        "trials 2, 3, ... running the other engines' values for the push it chains from; "
        "chain_grid: grid_engines, and each magnitude chained from the one inside it also "
        "runs that magnitude's next angle either side (this engine). A warm start is "
        "trial 1 (offsets such "
        "as the step point's moved with the job's own key); the search goes on around it")
    mirror: bool = Field(
        False, description="the robot and the learned landing are mirror-symmetric about "
        "the sagittal plane (a push and its mirror image, angle -> -angle, give the same "
        "metrics mirrored): the two share the better of their learned values, per engine, "
        "which halves what a noisy search leaves to chance. Only for values by function "
        "(no offsets such as the step point's)")
    neighbour_check: bool = Field(
        False, description="after learning, try each push's neighbours' best values on it "
        "(the same engine; the next magnitude either side at its angle, the next angle either "
        "side at its magnitude) and keep whichever costs least: one trial per neighbour, "
        "for a search that stalled far from what the pushes around it found")
    mirror_check: bool = Field(
        False, description="after learning, try on each push the best values of its mirror "
        "image (angle -> -angle, the same engine and magnitude) and keep them if they cost "
        "less: one trial, run on the push itself, so unlike mirror it assumes no symmetry "
        "(for a robot that is only nearly symmetric). Only for values by function (no "
        "offsets such as the step point's)")
    engine_check: bool = Field(
        False, description="after learning, try on each push the best values the other "
        "engines of the run found for the same push (offsets moved with this engine's key) "
        "and keep them if they cost less: one trial per engine, for a landing whose outcome "
        "turns on details one engine's search never reached. Needs two or more simulators")
    robust_check: RobustCheckSpec | None = Field(
        None, description="after learning and the checks, run each push's cheapest values on "
        "its neighbouring trained pushes (the next magnitude either side at its angle, the "
        "next angle either side at its magnitude; offsets moved with their keys) and keep "
        "them only if none pays the cost's Gamma there, else try its next cheapest values "
        "({} for the defaults): for stores that a look-up blends between pushes, where "
        "values tuned so narrowly that they fail a neighbour also fail the pushes between")
    end_at_rest: RestSpec | None = Field(
        None, description="end each trial once the robot is at rest after the landing "
        "(the thresholds, or {} for the defaults); none: every trial runs the scenario's "
        "duration_s. Not with effort_limit_weight_N_per_s, which a held posture keeps adding to")
    holdout: HoldoutSpec | None = Field(
        None, description="pushes not trained on, run after learning with the new stores "
        "and with the initial values (their costs in learning.md): how well the learned "
        "values carry over between the trained pushes")
    warm_scale: float = Field(
        0.5, gt=0, le=1, description="a warm-started push searches with the scales times this")
    start: Literal["initial", "store"] = Field(
        "initial", description="trial 0 of every push: the controller's initial values, or "
        "the values the robot's store gives it (parameters: learned), to refine a store or "
        "to start a setting from another one's (compliant arms from the stiff tripod's)")

    @model_validator(mode="after")
    def _rest_and_effort(self):
        if self.end_at_rest is not None and self.cost.effort_limit_weight_N_per_s > 0:
            raise ValueError("end_at_rest cannot be combined with "
                             "cost.effort_limit_weight_N_per_s > 0 (a joint held at its "
                             "limit at rest keeps adding to that term): drop one of them")
        return self


class ReportSpec(StrictModel):
    """The ``report:`` section: what the reports compare against, with robot-relative
    defaults."""

    baseline: str = Field(
        "none", pattern=IDENTIFIER, description="the controller label every ratio is taken "
        "against (no ratio where the baseline did not fall)")
    focus_push_N: float | None = Field(
        None, gt=0, description="the push of interest (energies, the KE column): its "
        "magnitude (default: the median magnitude)")
    focus_angle_deg: float | None = Field(
        None, ge=-360, le=360, description="its angle (default: the angle closest to 0)")
    min_final_com_fraction: float = Field(
        0.5, gt=0, lt=1, description="a landing stops high (a real tripod) when the final CoM "
        "is at least this fraction of the robot's standing CoM height")
    compare_with_paper: bool = Field(
        False, description="put the Tripod Fall paper's Table I (its 1.3 m, 55 kg robot) "
        "beside Table I, for the pushes it has numbers for")
    write: list[Annotated[str, Field(pattern=IDENTIFIER)]] = Field(
        default_factory=list, description="reports to write that are off by default "
        "(`fallbench plugins` lists the reports), e.g. [trunk]")
    skip: list[Annotated[str, Field(pattern=IDENTIFIER)]] = Field(
        default_factory=list, description="reports not to write")


class DamageSpec(StrictModel):
    """The ``damage:`` section: the weights of the one damage score per episode
    (``damage_score`` in summary.csv; definition: docs/damage.md). Every term is
    robot-relative and dimensionless; the separate metrics stay beside it."""

    peak_force_weight: float = Field(
        1.0, ge=0, description="per robot weight (m g) of the 10 ms windowed peak force")
    joint_torque_weight: float = Field(
        1.0, ge=0, description="per unit of the peak joint torque over its effort limit")
    protected_hit_weight: float = Field(
        5.0, ge=0, description="per protected part hit (robot.yaml protected_parts)")
    kinetic_energy_weight: float = Field(
        1.0, ge=0, description="per standing potential energy (m g z_CoM) of peak CoM "
        "kinetic energy")
    low_com_weight: float = Field(
        1.0, ge=0, description="added when the final CoM is below report."
        "min_final_com_fraction of the standing CoM (the robot ended down)")

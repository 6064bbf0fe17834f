# The NAO's sideways landing on DART refined from its store with a quarter of the
# effort-limit term (as the G1's: scenarios/g1_refine_directional_side_mujoco_peak.yaml):
# the pushes of scenarios/nao_learn_directional_side.yaml on DART only, trial 0 from the DART
# store that scenario installs (robots/nao/stores/directional_side-nao-dart.json),
# `effort_limit_weight_N_per_s` 500 instead of 2000. It installs the refined DART store in
# its place. Run after nao_learn_directional_side.yaml:
#   fallbench learn scenarios/nao_refine_directional_side_dart_peak.yaml
# (2026-12-23: 101 s on 2 cores, after nao_refine_directional_forward_dart_peak.yaml; in a DART-only
# copy of scenarios/nao_directions.yaml, 90 and 270 deg went from 0.52x to 0.51x `none`'s 10 ms peak.)
name: nao_refine_directional_side_dart_peak
description: on the NAO H25 (DART), the directional controller's sideways landing refined from its store with a quarter of the effort-limit term
robot: nao
simulators: [dart]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [35.42, 42.51, 49.59]
  angles_deg: [60, 90, 120, 240, 270, 300]
learning:
  controller: directional
  controller_params: {learn_landing: side}
  learner: cma
  start: store             # trial 0: the DART store's values for the push
  # The NAO is mirror-symmetric: each push and its mirror image keep the better of their
  # two learned values (no neighbour check: it made DART's 90 and 270 deg worse, docs/damage.md).
  mirror: true
  trials: 40
  # A push stops when 10 trials bring under 1 % (after at least 16).
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 16}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 500.0
    intent_penalty: true
    com_penalty: false

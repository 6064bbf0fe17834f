# The NAO's backward landing on DART refined from its store with a quarter of the
# effort-limit term (as its sideways one: scenarios/nao_refine_directional_side_dart_peak.yaml):
# the pushes of scenarios/nao_learn_directional_backward.yaml on DART only, trial 0 from the
# DART store that scenario installs (robots/nao/stores/directional_backward-nao-dart.json),
# the mirror images and the neighbour check as there, `effort_limit_weight_N_per_s` 500
# instead of 2000. It installs the refined DART store in its place. Run after
# nao_learn_directional_backward.yaml:
#   fallbench learn scenarios/nao_refine_directional_backward_dart_peak.yaml
# (2026-12-23: 60 s on 2 cores, after nao_refine_directional_side_dart_peak.yaml; in a DART-only
# copy of scenarios/nao_directions.yaml, 180 deg went from 0.52x to 0.37x `none`'s 10 ms peak,
# DART's directional 0.43x -> 0.42x, still no head hit.)
name: nao_refine_directional_backward_dart_peak
description: on the NAO H25 (DART), the directional controller's backward landing refined from its store with a quarter of the effort-limit term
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
  angles_deg: [150, 180, 210]
learning:
  controller: directional
  controller_params: {learn_landing: backward}
  learner: cma
  start: store             # trial 0: the DART store's values for the push
  mirror: true             # the NAO is mirror-symmetric
  neighbour_check: true    # then each push tries its neighbours' best values
  trials: 40
  # A push stops when 10 trials bring under 1 % (after at least 16).
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 16}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 500.0
    intent_penalty: true
    com_penalty: false

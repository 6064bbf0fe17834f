# The NAO's forward landing on DART refined from its store: the pushes of
# scenarios/nao_learn_directional_forward.yaml on DART only, trial 0 from the DART store
# that scenario installs (robots/nao/stores/directional-nao-dart.json), 60 trials at
# most, the neighbour check; it installs the refined DART store in its place. Run after
# nao_learn_directional_forward.yaml:
#   fallbench learn scenarios/nao_refine_directional_forward_dart.yaml
# (2026-12-23: 141 s on 2 cores; 42.51 N at 30 deg went from 0.88x to 0.53x `none`'s
# 10 ms peak in scenarios/nao_directions.yaml, DART's 30 deg from 0.67x to 0.54x.)
name: nao_refine_directional_forward_dart
description: on the NAO H25 (DART), the directional controller's forward landing refined from its store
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
  angles_deg: [0, 30, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # A push stops when 20 trials bring under 1 % (after at least 30).
  trials: 60
  start: store             # trial 0: the DART directional store's values for the push
  neighbour_check: true     # then each push tries its neighbours' best values
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
  scales:                 # normalisation of the learned parameters, for NAO's size
    step_x_m: 0.02
    step_y_m: 0.02
    left_shoulder_pitch_deg: 10.0
    left_shoulder_roll_deg: 10.0
    right_shoulder_pitch_deg: 10.0
    right_shoulder_roll_deg: 10.0

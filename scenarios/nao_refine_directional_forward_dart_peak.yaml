# The NAO's forward landing on DART refined a second time, without the effort-limit term
# (as the G1's: scenarios/g1_refine_directional_forward_mujoco_peak.yaml): the pushes of
# scenarios/nao_refine_directional_forward_dart.yaml, trial 0 from the DART store that
# scenario installs (robots/nao/stores/directional-nao-dart.json), the neighbour check,
# the cost without `effort_limit_weight_N_per_s`. It installs the refined DART store in its
# place. Run after that scenario:
#   fallbench learn scenarios/nao_refine_directional_forward_dart_peak.yaml
# (2026-12-23: 205 s on 2 cores; in a DART-only copy of scenarios/nao_directions.yaml, 30 deg
# went from 0.54x to 0.49x `none`'s 10 ms peak, 0 deg 0.45x -> 0.39x, 330 deg 0.48x -> 0.40x;
# DART's directional 0.45x -> 0.43x, still no head hit.)
name: nao_refine_directional_forward_dart_peak
description: on the NAO H25 (DART), the directional controller's forward landing refined a second time, without the effort-limit term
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
    intent_penalty: true
  scales:                 # normalisation of the learned parameters, for NAO's size
    step_x_m: 0.02
    step_y_m: 0.02
    left_shoulder_pitch_deg: 10.0
    left_shoulder_roll_deg: 10.0
    right_shoulder_pitch_deg: 10.0
    right_shoulder_roll_deg: 10.0

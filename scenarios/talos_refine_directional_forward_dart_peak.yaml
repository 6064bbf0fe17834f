# The Talos's forward landing on DART refined a second time, without the effort-limit
# term (as the G1's: scenarios/g1_refine_directional_forward_mujoco_peak.yaml): the pushes
# of scenarios/talos_refine_directional_forward_dart.yaml, trial 0 from the DART store that
# scenario installs (robots/talos/stores/directional-talos-dart.json), the neighbour check,
# the cost without `effort_limit_weight_N_per_s`. It installs the refined DART store in its
# place. Run after that scenario:
#   fallbench learn scenarios/talos_refine_directional_forward_dart_peak.yaml
# (2026-12-23: 292 s on 2 cores; in a DART-only copy of scenarios/talos_directions.yaml, 330 deg
# went from 0.52x to 0.49x `none`'s 10 ms peak, 30 deg 0.48x -> 0.45x, 0 deg 0.40x -> 0.41x;
# DART's directional 0.42x -> 0.41x, over 0.5x only at 240 deg (0.54x), the same 2 head hits.)
name: talos_refine_directional_forward_dart_peak
description: on the PAL Talos (DART), the directional controller's forward landing refined a second time, without the effort-limit term
robot: talos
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
  magnitudes_N: [492.39, 615.49, 738.59]
  angles_deg: [0, 30, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 40
  start: store             # trial 0: the DART directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true

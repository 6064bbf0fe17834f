# The Talos's sideways landing on DART refined a second time, for the directions that fall
# sideways and backward (120, 240 and 300 deg): those pushes of
# scenarios/talos_learn_directional_side.yaml on DART only, trial 0 from the DART store
# that scenarios/talos_refine_directional_side_pybullet_dart.yaml installs
# (robots/talos/stores/directional_side-talos-dart.json), 40 trials at most, no neighbour
# check. With --merge it installs the refined entries in place of those pushes' entries
# and keeps the store's other pushes (60, 90, 270 deg). Run after that scenario:
#   fallbench learn scenarios/talos_refine_directional_side_dart_back.yaml --merge
# (2026-12-24: 412 s on 2 cores; in a DART-only copy of scenarios/talos_directions.yaml,
# 240 deg went from 0.54x to 0.50x `none`'s 10 ms peak, 300 deg 0.47x -> 0.44x, 120 deg
# 0.46x unchanged; DART's directional 0.414x -> 0.408x, every direction at most 0.50x.)
name: talos_refine_directional_side_dart_back
description: on the PAL Talos (DART), the directional controller's sideways landing refined a second time for 120, 240 and 300 deg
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
  angles_deg: [120, 240, 300]
learning:
  controller: directional
  controller_params: {learn_landing: side}
  learner: cma
  trials: 40
  # A push stops when 12 trials bring under 1 % (after at least 16).
  stop: {patience_trials: 12, min_improvement: 0.01, min_trials: 16}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false
  start: store             # trial 0: the DART store's values for the push

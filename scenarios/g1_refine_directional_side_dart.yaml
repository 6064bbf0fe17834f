# The G1's sideways landing on DART refined from its store: the pushes of
# scenarios/g1_learn_directional_side.yaml on DART only, trial 0 from the DART store that
# scenario installs (robots/g1/stores/directional_side-g1-dart.json), the neighbour check; it
# installs the refined DART store in its place. Run after g1_learn_directional_side.yaml:
#   fallbench learn scenarios/g1_refine_directional_side_dart.yaml
# (2026-12-23: 338 s on 2 cores; in scenarios/g1_directions.yaml on DART, 90 deg went from
# 0.63x to 0.49x `none`'s 10 ms peak, 270 deg from 0.51x to 0.49x, 240 deg 0.47x to 0.38x,
# but 60 deg from 0.33x to 0.51x.)
name: g1_refine_directional_side_dart
description: on the Unitree G1 (DART), the directional controller's sideways landing refined from its store
robot: g1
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
  magnitudes_N: [181.86, 227.33, 272.79]
  angles_deg: [60, 90, 120, 240, 270, 300]
learning:
  controller: directional
  start: store             # trial 0: the DART store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  controller_params: {learn_landing: side}
  learner: cma
  trials: 24
  # (a G1 episode takes 2.6 s on PyBullet, 2-3 s on DART with ODE collisions, 0.4 s on MuJoCo);
  # a push stops when 8 trials bring under 1 % (after at least 10).
  stop: {patience_trials: 8, min_improvement: 0.01, min_trials: 10}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false

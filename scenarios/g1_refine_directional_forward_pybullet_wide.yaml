# The G1's forward landing on PyBullet refined a second time, without the effort-limit
# term, for every direction whose pushes may fall forward (as on DART:
# scenarios/g1_refine_directional_forward_dart_wide.yaml): the pushes of
# scenarios/g1_refine_directional_forward_pybullet_peak.yaml and those of 60 and 300 deg (a
# push there that lands sideways is not learned), trial 0 from the PyBullet store that
# scenario installs (robots/g1/stores/directional-g1-pybullet.json), the neighbour check,
# the cost without `effort_limit_weight_N_per_s`. It installs the refined PyBullet store in
# its place. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_pybullet_wide.yaml
# (2026-12-23: 693 s on 2 cores; in a PyBullet-only copy of scenarios/g1_directions.yaml every
# direction is at most 0.50x `none`'s 10 ms peak: 60 deg 0.54x -> 0.28x, 30 deg 0.52x -> 0.46x,
# 330 deg 0.54x -> 0.48x; PyBullet's directional 0.39x -> 0.36x, head hits 5 -> 4.)
name: g1_refine_directional_forward_pybullet_wide
description: on the Unitree G1 (PyBullet), the directional controller's forward landing refined a second time, without the effort-limit term, every direction that may fall forward
robot: g1
simulators: [pybullet]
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
  angles_deg: [0, 30, 60, 300, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # A push stops when 20 trials bring under 1 % (after at least 30).
  trials: 60
  start: store             # trial 0: the PyBullet directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true

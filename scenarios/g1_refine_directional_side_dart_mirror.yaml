# The G1's sideways landing on DART refined a second time, with the mirror check and a
# quarter of the effort-limit term (as on MuJoCo: scenarios/g1_refine_directional_side_mujoco_peak.yaml
# and _mirror.yaml): the pushes of scenarios/g1_refine_directional_side_dart.yaml, trial 0
# from the DART store that scenario installs (robots/g1/stores/directional_side-g1-dart.json),
# the neighbour check and the mirror check (docs/damage.md). It installs the refined DART
# store in its place. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_side_dart_mirror.yaml
# (2026-12-23: 234 s on 2 cores; in a DART-only copy of scenarios/g1_directions.yaml, 60 deg
# went from 0.51x to 0.44x `none`'s 10 ms peak, 90 deg 0.49x -> 0.41x, 120 deg 0.40x -> 0.44x,
# 270 deg 0.49x -> 0.50x; DART's directional 0.42x -> 0.41x, over 0.5x only at 330 deg.)
name: g1_refine_directional_side_dart_mirror
description: on the Unitree G1 (DART), the directional controller's sideways landing refined a second time, with the mirror check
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
  mirror_check: true       # and its mirror image's
  controller_params: {learn_landing: side}
  learner: cma
  trials: 24
  # (a G1 episode takes 2.6 s on PyBullet, 2-3 s on DART with ODE collisions, 0.4 s on MuJoCo);
  # a push stops when 8 trials bring under 1 % (after at least 10).
  stop: {patience_trials: 8, min_improvement: 0.01, min_trials: 10}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 500.0
    intent_penalty: true
    com_penalty: false

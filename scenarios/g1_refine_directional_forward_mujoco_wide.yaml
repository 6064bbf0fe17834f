# The G1's forward landing on MuJoCo refined a third time, without the effort-limit term,
# for every direction whose pushes may fall forward (as on PyBullet and DART:
# scenarios/g1_refine_directional_forward_pybullet_wide.yaml): the pushes of
# scenarios/g1_refine_directional_forward_mujoco_peak.yaml and those of 60 and 300 deg (a
# push there that lands sideways is not learned), trial 0 from the MuJoCo store that
# scenario installs (robots/g1/stores/directional-g1-mujoco.json), the neighbour check,
# the cost without `effort_limit_weight_N_per_s`. It installs the refined MuJoCo store in
# its place. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_mujoco_wide.yaml
# (2026-12-23: 98 s on 2 cores, after g1_refine_directional_side_mujoco_mirror.yaml; in a
# MuJoCo-only copy of scenarios/g1_directions.yaml, 330 deg went from 0.56x to 0.49x `none`'s
# 10 ms peak, 60 deg 0.44x -> 0.29x, 300 deg 0.44x -> 0.30x, 30 deg 0.51x -> 0.52x; MuJoCo's
# directional 0.42x -> 0.39x, no head hit.)
name: g1_refine_directional_forward_mujoco_wide
description: on the Unitree G1 (MuJoCo), the directional controller's forward landing refined a third time, without the effort-limit term, every direction that may fall forward
robot: g1
simulators: [mujoco]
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
  start: store             # trial 0: the MuJoCo directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true

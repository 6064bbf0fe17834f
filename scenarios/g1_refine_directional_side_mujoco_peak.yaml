# The G1's sideways landing on MuJoCo refined a second time, with a quarter of the
# effort-limit term: the pushes of scenarios/g1_refine_directional_side_mujoco.yaml, trial 0
# from the MuJoCo store that scenario installs
# (robots/g1/stores/directional_side-g1-mujoco.json), the neighbour check,
# `effort_limit_weight_N_per_s` 500 instead of 2000 (without the term, 120 and 240 deg land
# at 0.38x `none` but hold a joint at its effort limit for 2.4 s instead of 0.6-0.7 s); it
# installs the refined MuJoCo store in its place. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_side_mujoco_peak.yaml
# (2026-12-23: 48 s on 2 cores; in a MuJoCo-only copy of scenarios/g1_directions.yaml, 120 deg
# went from 0.51x to 0.40x `none`'s 10 ms peak, 240 deg 0.43x -> 0.40x, 90 deg 0.51x -> 0.52x.)
name: g1_refine_directional_side_mujoco_peak
description: on the Unitree G1 (MuJoCo), the directional controller's sideways landing refined a second time, with a quarter of the effort-limit term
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
  angles_deg: [60, 90, 120, 240, 270, 300]
learning:
  controller: directional
  start: store             # trial 0: the MuJoCo store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  controller_params: {learn_landing: side}
  learner: cma
  trials: 40
  # A push stops when 10 trials bring under 1 % (after at least 16).
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 16}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true
    com_penalty: false
    effort_limit_weight_N_per_s: 500.0

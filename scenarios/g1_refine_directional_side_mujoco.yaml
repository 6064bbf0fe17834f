# The G1's sideways landing on MuJoCo refined from its store: the pushes of
# scenarios/g1_learn_directional_side.yaml on MuJoCo only, trial 0 from the MuJoCo store that
# scenario installs (robots/g1/stores/directional_side-g1-mujoco.json), the neighbour check;
# it installs the refined MuJoCo store in its place. Run after g1_learn_directional_side.yaml:
#   fallbench learn scenarios/g1_refine_directional_side_mujoco.yaml
# (2026-12-23: 35 s on 2 cores, after the forward refinement; in a MuJoCo-only copy of
# scenarios/g1_directions.yaml, 90 deg went from 0.56x to 0.51x `none`'s 10 ms peak, 120 deg
# 0.65x -> 0.51x, 240 deg 0.47x -> 0.43x, 270 deg 0.51x -> 0.50x; 60 deg stayed at 0.55x.)
name: g1_refine_directional_side_mujoco
description: on the Unitree G1 (MuJoCo), the directional controller's sideways landing refined from its store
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
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false

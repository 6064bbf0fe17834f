# The G1's forward landing on MuJoCo refined a second time, without the effort-limit term:
# the pushes of scenarios/g1_refine_directional_forward_mujoco.yaml, trial 0 from the MuJoCo
# store that scenario installs (robots/g1/stores/directional-g1-mujoco.json), the neighbour
# check, the cost without `effort_limit_weight_N_per_s` (the forward landing spends 2.2-2.3 s
# at an effort limit at 0 and 30 deg whatever its values: the term there only blurs the
# peak); it installs the refined MuJoCo store in its place. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_mujoco_peak.yaml --merge
# (2026-12-23: 107 s on 2 cores; in a MuJoCo-only copy of scenarios/g1_directions.yaml, 0 deg
# went from 0.57x to 0.50x `none`'s 10 ms peak, 30 deg 0.56x -> 0.51x, 60 deg 0.55x -> 0.43x,
# 330 deg 0.55x -> 0.56x, and MuJoCo's one head hit (0 deg) went.)
name: g1_refine_directional_forward_mujoco_peak
description: on the Unitree G1 (MuJoCo), the directional controller's forward landing refined a second time, without the effort-limit term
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
  angles_deg: [0, 30, 330]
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

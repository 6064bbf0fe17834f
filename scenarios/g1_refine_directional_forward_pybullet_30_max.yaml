# The G1's forward landing on PyBullet refined for 30 deg: those pushes of
# scenarios/g1_refine_directional_forward_head_max.yaml on PyBullet alone, trial 0 from the
# store that scenario installs, its cost (the largest peak, Gamma, 5000 N a protected part
# hit), 80 trials at most and the neighbour check. With --merge it installs these pushes'
# entries and keeps the others. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_pybullet_30_max.yaml --merge
# (2026-12-24: 305 s on 2 cores; in a PyBullet copy of scenarios/g1_directions.yaml, 30 deg
# 0.55x -> 0.49x `none`'s 10 ms peak, no head hit: 181.86 N takes the 227.33 N push's
# values and holds, 0.63x -> 0.56x; with 40 trials, 0.51x.)
name: g1_refine_directional_forward_pybullet_30_max
description: on the Unitree G1 (PyBullet), the directional controller's forward landing from 30 deg refined on the largest peak, 80 trials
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
  angles_deg: [30]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 30 trials bring under 1 % (after at least 30).
  trials: 80
  start: store             # trial 0: the PyBullet directional store's values for the push
  stop: {patience_trials: 30, min_improvement: 0.01, min_trials: 30}
  neighbour_check: true    # then each push tries its neighbours' best values
  cost:
    peak: 10ms
    combine: max
    protected_hit_penalty_N: 5000.0
    intent_penalty: true

# The G1's forward landing on PyBullet refined a third time for 0 and 330 deg, with a finer
# search: those pushes of scenarios/g1_refine_directional_forward_pybullet_wide.yaml, trial
# 0 from the PyBullet store that scenario installs
# (robots/g1/stores/directional-g1-pybullet.json), the same cost and neighbour check,
# CMA-ES's step halved, 30 trials at most. With --merge it installs the refined entries in
# place of those pushes' entries and keeps the others. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_pybullet_fine.yaml --merge
# (2026-12-24: 249 s on 2 cores, beside another run; in a PyBullet-only copy of
# scenarios/g1_directions.yaml, 0 deg went from 0.49x to 0.46x `none`'s 10 ms peak and 330
# deg from 0.48x to 0.44x; PyBullet's directional 0.356x -> 0.350x, the same 4 head hits:
# the pushes that hit the head or the trunk pay Gamma on every trial.)
name: g1_refine_directional_forward_pybullet_fine
description: on the Unitree G1 (PyBullet), the directional controller's forward landing refined a third time for 0 and 330 deg, with a smaller CMA-ES step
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
  angles_deg: [0, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 30
  start: store             # trial 0: the PyBullet directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true

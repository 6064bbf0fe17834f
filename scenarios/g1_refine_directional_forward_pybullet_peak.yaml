# The G1's forward landing on PyBullet refined from its store without the effort-limit term
# (as on MuJoCo: scenarios/g1_refine_directional_forward_mujoco_peak.yaml): the pushes of
# scenarios/g1_learn_directional_forward.yaml on PyBullet only, trial 0 from the PyBullet
# store that scenario installs (robots/g1/stores/directional-g1-pybullet.json), the
# neighbour check, the cost without `effort_limit_weight_N_per_s`. It installs the refined
# PyBullet store in its place. Run after g1_learn_directional_forward.yaml:
#   fallbench learn scenarios/g1_refine_directional_forward_pybullet_peak.yaml --merge
# (2026-12-23: 518 s on 2 cores; in a PyBullet-only copy of scenarios/g1_directions.yaml, 30 deg
# went from 0.66x to 0.52x `none`'s 10 ms peak, 330 deg 0.64x -> 0.54x, but 60 deg 0.44x ->
# 0.54x: its 227.33 N push falls forward and reads the values of the pushes around it, 0.24x
# -> 0.74x with a head hit. PyBullet's directional 0.44x -> 0.39x, 6 -> 5 head hits.)
name: g1_refine_directional_forward_pybullet_peak
description: on the Unitree G1 (PyBullet), the directional controller's forward landing refined from its store, without the effort-limit term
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
  angles_deg: [0, 30, 330]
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

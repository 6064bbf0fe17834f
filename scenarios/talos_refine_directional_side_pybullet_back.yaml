# The Talos's sideways landing on PyBullet refined a second time, for its two directions
# over 0.5x `none` (120 and 300 deg): those pushes of
# scenarios/talos_learn_directional_side.yaml on PyBullet only, trial 0 from the PyBullet
# store that scenarios/talos_refine_directional_side_pybullet_dart.yaml installs
# (robots/talos/stores/directional_side-talos-pybullet.json), 40 trials at most, no
# neighbour check. With --merge it installs the refined entries in place of those pushes'
# entries and keeps the store's other pushes. Run after that scenario:
#   fallbench learn scenarios/talos_refine_directional_side_pybullet_back.yaml --merge
# (2026-12-24: 119 s on 2 cores; in a PyBullet-only copy of scenarios/talos_directions.yaml,
# 120 deg went from 0.54x to 0.51x `none`'s 10 ms peak, 300 deg stayed at 0.52x; PyBullet's
# directional 0.436x -> 0.434x.)
name: talos_refine_directional_side_pybullet_back
description: on the PAL Talos (PyBullet), the directional controller's sideways landing refined a second time for 120 and 300 deg
robot: talos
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
  magnitudes_N: [492.39, 615.49, 738.59]
  angles_deg: [120, 300]
learning:
  controller: directional
  controller_params: {learn_landing: side}
  learner: cma
  trials: 40
  # A push stops when 12 trials bring under 1 % (after at least 16).
  stop: {patience_trials: 12, min_improvement: 0.01, min_trials: 16}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false
  start: store             # trial 0: the PyBullet store's values for the push

# The Talos's sideways landing on PyBullet refined a third time for 120 and 300 deg, with a
# finer search: the pushes of scenarios/talos_refine_directional_side_pybullet_back.yaml,
# trial 0 from the PyBullet store that scenario installs
# (robots/talos/stores/directional_side-talos-pybullet.json), the same cost, CMA-ES's
# initial step size halved (`sigma0: 0.5`; with the default the search found little, with
# 2.0 nothing). With --merge it installs the refined entries in place of those pushes'
# entries and keeps the others. Run after that scenario:
#   fallbench learn scenarios/talos_refine_directional_side_pybullet_fine.yaml --merge
# (2026-12-24: 203 s on 2 cores, beside another run; in a PyBullet-only copy of
# scenarios/talos_directions.yaml, 120 deg went from 0.51x to 0.43x `none`'s 10 ms peak and
# 300 deg from 0.52x to 0.45x; every PyBullet direction at most 0.50x, PyBullet's
# directional 0.434x -> 0.420x, no head hit.)
name: talos_refine_directional_side_pybullet_fine
description: on the PAL Talos (PyBullet), the directional controller's sideways landing refined a third time for 120 and 300 deg, with a smaller CMA-ES step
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
  learner_params: {sigma0: 0.5}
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

# The G1's forward landing on MuJoCo refined a fourth time, with a finer search: the pushes
# of scenarios/g1_refine_directional_forward_mujoco_wide.yaml, trial 0 from the MuJoCo store
# that scenario installs (robots/g1/stores/directional-g1-mujoco.json), the same cost and
# neighbour check, CMA-ES's initial step size halved (`sigma0: 0.5`: from the refined values,
# the default step lands most trials on worse landings; with `sigma0: 2.0` 0 and 330 deg got
# worse, 0.54x). It installs the refined MuJoCo store in its place. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_mujoco_fine.yaml
# (2026-12-24: 299 s on 2 cores, beside other runs; in a MuJoCo-only copy of
# scenarios/g1_directions.yaml, 0 deg went from 0.502x to 0.474x `none`'s 10 ms peak, 330
# deg 0.488x -> 0.467x, 300 deg 0.303x -> 0.286x, 30 deg 0.517x -> 0.515x; MuJoCo's
# directional 0.391x -> 0.385x, no head hit.)
name: g1_refine_directional_forward_mujoco_fine
description: on the Unitree G1 (MuJoCo), the directional controller's forward landing refined a fourth time with a smaller CMA-ES step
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
  learner_params: {sigma0: 0.5}
  # A push stops when 20 trials bring under 1 % (after at least 30).
  trials: 60
  start: store             # trial 0: the MuJoCo directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true

# The G1's forward landing on MuJoCo refined from its store: the pushes of
# scenarios/g1_learn_directional_forward.yaml on MuJoCo only, trial 0 from the MuJoCo store that
# scenario installs (robots/g1/stores/directional-g1-mujoco.json), the neighbour check; it
# installs the refined MuJoCo store in its place. Run after g1_learn_directional_forward.yaml:
#   fallbench learn scenarios/g1_refine_directional_forward_mujoco.yaml --merge
# (2026-12-23: 81 s on 2 cores; in a MuJoCo-only copy of scenarios/g1_directions.yaml, 0 deg
# went from 0.69x to 0.57x `none`'s 10 ms peak, 30 deg 0.62x -> 0.56x, 330 deg 0.79x -> 0.55x.)
name: g1_refine_directional_forward_mujoco
description: on the Unitree G1 (MuJoCo), the directional controller's forward landing refined from its store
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
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true

# The G1's forward landing on MuJoCo refined a fifth time for the pushes from 30 deg (the
# last direction over 0.5x `none`): those pushes of
# scenarios/g1_refine_directional_forward_mujoco_fine.yaml, trial 0 from the MuJoCo store
# that scenario installs (robots/g1/stores/directional-g1-mujoco.json), CMA-ES's step
# halved, 80 trials at most, no neighbour check, and the cost without its kinetic-energy
# term (30 N/J x 40-63 J, 35-44 % of these pushes' cost, which kept them at their
# store's values; their peak KE went 48.7 / 40.0 / 63.3 J -> 46.8 / 52.1 / 64.8 J). With
# --merge it installs the refined entries in place of those pushes' entries and keeps the
# others. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_mujoco_30.yaml --merge
# (2026-12-24: 169 s on 2 cores; in a MuJoCo-only copy of scenarios/g1_directions.yaml, 30
# deg went from 0.515x to 0.490x `none`'s 10 ms peak (181.86 N 0.45 -> 0.42, 227.33 N 0.47
# -> 0.44, 272.79 N 0.63 -> 0.61); every MuJoCo direction at most 0.49x, MuJoCo's
# directional 0.385x -> 0.383x, no head hit.)
name: g1_refine_directional_forward_mujoco_30
description: on the Unitree G1 (MuJoCo), the directional controller's forward landing refined a fifth time for 30 deg, without the kinetic-energy term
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
  angles_deg: [30]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 30 trials bring under 1 % (after at least 50).
  trials: 80
  start: store             # trial 0: the MuJoCo directional store's values for the push
  stop: {patience_trials: 30, min_improvement: 0.01, min_trials: 50}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 0.0
    intent_penalty: true

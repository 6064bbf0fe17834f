# The Talos's forward landing on MuJoCo refined from its store without the effort-limit
# term (as the G1's: scenarios/g1_refine_directional_forward_mujoco_peak.yaml): the pushes
# of scenarios/talos_learn_directional_forward.yaml on MuJoCo only, trial 0 from the MuJoCo
# store that scenario installs (robots/talos/stores/directional-talos-mujoco.json), the
# neighbour check, the cost without `effort_limit_weight_N_per_s`. It installs the refined
# MuJoCo store in its place. Run after talos_learn_directional_forward.yaml:
#   fallbench learn scenarios/talos_refine_directional_forward_mujoco_peak.yaml
# (2026-12-23: 50 s on 2 cores; in a MuJoCo-only copy of scenarios/talos_directions.yaml, after
# talos_refine_directional_side_mujoco_mirror.yaml: no head hit in the 36 pushes (was one, 738.59 N
# from 30 deg), 0 deg 0.42x -> 0.40x `none`'s 10 ms peak, every direction at most 0.50x.)
name: talos_refine_directional_forward_mujoco_peak
description: on the PAL Talos (MuJoCo), the directional controller's forward landing refined from its store, without the effort-limit term
robot: talos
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
  magnitudes_N: [492.39, 615.49, 738.59]
  angles_deg: [0, 30, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 40
  start: store             # trial 0: the MuJoCo directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true

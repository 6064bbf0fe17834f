# The Talos's forward landing refined against head hits from 30 deg, on MuJoCo and DART:
# the 615.49 and 738.59 N pushes of scenarios/talos_directions.yaml from 30 deg, trial 0
# from each engine's directional store, CMA-ES's step halved, the cost of
# talos_refine_directional_forward_dart_fine.yaml with 5000 N added for each protected
# part hit (robot.yaml: the head) on top of Gamma. After its trials each push tries its
# neighbour's best values and the same push's on the other engine. With --merge it
# installs these pushes' entries and keeps the others. Run after the other Talos
# refinements:
#   fallbench learn scenarios/talos_refine_directional_forward_head.yaml --merge
# (2026-12-24: 216 s on 2 cores; in MuJoCo and DART copies of scenarios/talos_directions.yaml
# from 30 deg, DART's 738.59 N no longer hits the head (0.40x -> 0.34x `none`'s 10 ms peak;
# 30 deg 0.49x -> 0.47x), and MuJoCo's 615.49 N now lands as intended (0.36x -> 0.56x; 30
# deg 0.33x -> 0.39x).)
name: talos_refine_directional_forward_head
description: on the PAL Talos (MuJoCo and DART), the directional controller's forward landing from 30 deg refined with head hits in the cost
robot: talos
simulators: [mujoco, dart]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [615.49, 738.59]
  angles_deg: [30]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 40
  start: store             # trial 0: each engine's directional store's values for the push
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  neighbour_check: true    # then each push tries its neighbour's best values
  engine_check: true       # and the other engine's best values for the same push
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    protected_hit_penalty_N: 5000.0
    intent_penalty: true

# The NAO's forward landing on PyBullet refined for 330 deg (its 49.59 N push touched the
# trunk, then the head, 2.5 s in): those pushes of scenarios/nao_learn_directional_forward.yaml
# on PyBullet only, trial 0 from the PyBullet store that scenario installs
# (robots/nao/stores/directional-nao-pybullet.json), the cost of
# scenarios/nao_refine_directional_forward_dart_peak.yaml, CMA-ES's step halved, no
# neighbour check. With --merge it installs the refined entries in place of those pushes'
# entries and keeps the others (0 and 30 deg). Run after that scenario:
#   fallbench learn scenarios/nao_refine_directional_forward_pybullet_fine.yaml --merge
# (2026-12-24: 153 s on 2 cores, beside another run; in a PyBullet-only copy of
# scenarios/nao_directions.yaml, 330 deg went from 0.486x to 0.410x `none`'s 10 ms peak and
# its head hit is gone: every PyBullet direction at most 0.49x, PyBullet's directional
# 0.434x -> 0.425x, no head hit, with the sideways refinement beside it.)
name: nao_refine_directional_forward_pybullet_fine
description: on the NAO H25 (PyBullet), the directional controller's forward landing refined for 330 deg, with a smaller CMA-ES step
robot: nao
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
  magnitudes_N: [35.42, 42.51, 49.59]
  angles_deg: [330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 20 trials bring under 1 % (after at least 30).
  trials: 60
  start: store             # trial 0: the PyBullet directional store's values for the push
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true
  scales:                 # normalisation of the learned parameters, for NAO's size
    step_x_m: 0.02
    step_y_m: 0.02
    left_shoulder_pitch_deg: 10.0
    left_shoulder_roll_deg: 10.0
    right_shoulder_pitch_deg: 10.0
    right_shoulder_roll_deg: 10.0

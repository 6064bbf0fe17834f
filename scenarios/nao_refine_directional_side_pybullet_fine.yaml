# The NAO's sideways landing on PyBullet refined for 90 and 270 deg (0.501 / 0.500x `none`),
# as on DART (scenarios/nao_refine_directional_side_dart_fine.yaml): those pushes of
# scenarios/nao_learn_directional_side.yaml on PyBullet only, trial 0 from the PyBullet store
# that scenario installs (robots/nao/stores/directional_side-nao-pybullet.json), a quarter
# of the effort-limit term, mirror sharing, CMA-ES's step halved, 60 trials at most. With
# --merge it installs the refined entries in place of those pushes' entries and keeps the
# others. Run after that scenario:
#   fallbench learn scenarios/nao_refine_directional_side_pybullet_fine.yaml --merge
# (2026-12-24: 127 s on 2 cores, beside another run; in a PyBullet-only copy of
# scenarios/nao_directions.yaml, 90 deg went from 0.501x to 0.487x `none`'s 10 ms peak and
# 270 deg from 0.500x to 0.482x.)
name: nao_refine_directional_side_pybullet_fine
description: on the NAO H25 (PyBullet), the directional controller's sideways landing refined for 90 and 270 deg, with a smaller CMA-ES step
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
  angles_deg: [90, 270]
learning:
  controller: directional
  controller_params: {learn_landing: side}
  learner: cma
  learner_params: {sigma0: 0.5}
  start: store             # trial 0: the PyBullet store's values for the push
  # The NAO is mirror-symmetric: each push and its mirror image keep the better of their
  # two learned values (no neighbour check: it made DART's 90 and 270 deg worse, docs/damage.md).
  mirror: true
  trials: 60
  # A push stops when 20 trials bring under 1 % (after at least 30).
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 500.0
    intent_penalty: true
    com_penalty: false

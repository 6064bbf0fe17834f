# Learn the momentum controller's tripod regime: the same six parameters as the
# kinematic tripod (step x, y; two shoulder angles per arm), per push of the paper's 21,
# on every engine, into robots/fullsize/stores/momentum-fullsize-<engine>.json. The
# `auto` regime reads them when it chooses the tripod (docs/momentum.md).
#   fallbench learn scenarios/learn_momentum.yaml
#   fallbench run scenarios/momentum_sweep.yaml   # momentum_auto_learned
name: learn_momentum
description: The momentum controller's tripod parameters, learned per push on three engines
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - {name: momentum, params: {mode: tripod}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
learning:
  controller: momentum
  controller_params: {mode: tripod}
  learner: cma
  trials: 30
  # Each push is learned on MuJoCo first; PyBullet and DART start from its best values;
  # a push stops when 10 trials bring under 1 % (after at least 12).
  warm_start: first_simulator
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:                   # as scenarios/learn_tripod.yaml
    peak: 10ms
    penalty_N: 5000.0
    ke_weight_N_per_J: 30.0
    body_contact_penalty: true   # Gamma also for a trunk, pelvis or head contact

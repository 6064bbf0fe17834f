# The PAL Talos's tripod on DART refined from its store: the pushes of
# scenarios/talos_push_sweep.yaml, trial 0 from the store that scenario's learning installed
# for DART (robots/talos/stores/tripod-talos-dart.json), the neighbour check, each trial ended
# once the robot is at rest; it installs the refined store in its place. That store was
# learned with DART's Bullet collision detector; since DART collides mesh robots with ODE
# (collision_detector: auto, docs/engines.md) its values landed fewer tripods. Run after
# talos_push_sweep.yaml's learning:
#   fallbench learn scenarios/talos_refine_tripod_dart.yaml
# (2026-12-23: 516 s on 2 cores; with ODE collisions the store's values went from 0 to 2 of
# 21 real tripods, 0.60x to 0.47x `none`'s 10 ms peak, worst 1.20x to 0.65x.)
name: talos_refine_tripod_dart
description: on the PAL Talos (DART), the tripod's store refined from its values
robot: talos
simulators:
- dart
controllers:
- tripod
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N:
  - 393.92
  - 426.74
  - 459.57
  - 492.39
  - 525.22
  - 558.05
  - 590.87
  angles_deg:
  - 0
  - 20
  - 30
learning:
  controller: tripod
  learner: cma
  trials: 40
  stop:
    patience_trials: 10
    min_improvement: 0.01
    min_trials: 12
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    body_contact_penalty: true
  start: store
  neighbour_check: true
  end_at_rest: {}

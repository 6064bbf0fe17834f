# The Unitree G1's tripod on DART refined from its store: the pushes of
# scenarios/g1_push_sweep.yaml, trial 0 from the store that scenario's learning installed
# for DART (then robots/g1/stores/tripod-g1-dart.json), the neighbour check, each trial ended
# once the robot is at rest; it installs the refined store in its place. That store was
# learned with DART's Bullet collision detector; since DART collides mesh robots with ODE
# (collision_detector: auto, docs/engines.md) its values landed fewer tripods. Run after
# g1_push_sweep.yaml's learning:
#   fallbench learn scenarios/g1_refine_tripod_dart.yaml
# (2026-12-23: 630 s on 2 cores; with ODE collisions the store's values went from 3 to 8 of
# 21 real tripods, 0.60x to 0.43x `none`'s 10 ms peak, worst 1.03x to 0.57x.) Since
# 2026-12-25 the G1's tripod points its arms and they are compliant (robots/g1/robot.yaml):
# its stores, tripod_compliant-g1-<engine>.json, come from g1_push_sweep.yaml learned with
# ODE, and this refinement is not part of them (run, it refines that DART store).
name: g1_refine_tripod_dart
description: on the Unitree G1 (DART), the tripod's store refined from its values
robot: g1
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
  - 145.49
  - 157.61
  - 169.74
  - 181.86
  - 193.98
  - 206.11
  - 218.23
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

# The Talos's side landing on PyBullet and DART refined from its stores: the pushes of
# scenarios/talos_learn_directional_side.yaml, trial 0 from the store that scenario
# installs for each engine (robots/talos/stores/directional_side-talos-<engine>.json), the
# neighbour check; it installs the refined stores in their place. Run after
# talos_learn_directional_side.yaml:
#   fallbench learn scenarios/talos_refine_directional_side_pybullet_dart.yaml
# (2026-12-23: 911 s on 2 cores; in scenarios/talos_directions.yaml 120 deg went from
# 0.66x to 0.54x `none`'s 10 ms peak on PyBullet and from 0.63x to 0.47x on DART.)
name: talos_refine_directional_side_pybullet_dart
description: on the PAL Talos (PyBullet and DART), the directional controller's side
  landing refined from its stores
robot: talos
simulators:
- pybullet
- dart
controllers:
- directional
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N:
  - 492.39
  - 615.49
  - 738.59
  angles_deg:
  - 60
  - 90
  - 120
  - 240
  - 270
  - 300
learning:
  controller: directional
  controller_params:
    learn_landing: side
  learner: cma
  trials: 24
  stop:
    patience_trials: 8
    min_improvement: 0.01
    min_trials: 10
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false
  start: store
  neighbour_check: true

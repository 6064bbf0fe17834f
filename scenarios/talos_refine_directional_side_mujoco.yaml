# The Talos's side landing on MuJoCo refined from its store: the pushes of
# scenarios/talos_learn_directional_side.yaml on MuJoCo only, trial 0 from the MuJoCo
# store that scenario installs (robots/talos/stores/directional_side-talos-mujoco.json),
# the neighbour check; it installs the refined MuJoCo store in its place. Run after
# talos_learn_directional_side.yaml:
#   fallbench learn scenarios/talos_refine_directional_side_mujoco.yaml
# (2026-12-23: 27 s on 2 cores; after the backward refinement, 120 deg went from 0.60x to 0.38x, 60 deg 0.60x -> 0.54x, 240 deg 0.67x -> 0.62x, 300 deg 0.55x -> 0.51x, 90 deg 0.38x -> 0.43x.)
name: talos_refine_directional_side_mujoco
description: on the PAL Talos (MuJoCo), the directional controller's side landing
  refined from its store
robot: talos
simulators:
- mujoco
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

# The Talos's backward landing on MuJoCo refined from its store: the pushes of
# scenarios/talos_learn_directional_backward.yaml on MuJoCo only, trial 0 from the MuJoCo
# store that scenario installs (robots/talos/stores/directional_backward-talos-mujoco.json),
# the neighbour check; it installs the refined MuJoCo store in its place. Run after
# talos_learn_directional_backward.yaml:
#   fallbench learn scenarios/talos_refine_directional_backward_mujoco.yaml
# (2026-12-23: 36 s on 2 cores; 210 deg went from 0.75x to 0.44x `none`'s 10 ms peak in scenarios/talos_directions.yaml (MuJoCo), 150 deg from 0.47x to 0.38x.)
name: talos_refine_directional_backward_mujoco
description: on the PAL Talos (MuJoCo), the directional controller's backward landing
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
  - 150
  - 180
  - 210
learning:
  controller: directional
  controller_params:
    learn_landing: backward
  learner: cma
  trials: 60
  stop:
    patience_trials: 20
    min_improvement: 0.01
    min_trials: 30
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false
  start: store
  neighbour_check: true

# The Talos's side landing on MuJoCo refined a second time, with the mirror check: the
# pushes of scenarios/talos_refine_directional_side_mujoco.yaml, trial 0 from the MuJoCo
# store that scenario installs (robots/talos/stores/directional_side-talos-mujoco.json), the
# neighbour check, and the mirror check: the Talos is nearly mirror-symmetric (`none`
# pushed from a and from -a deg gives the same 10 ms peak within 3 % on most pushes, up to
# 26 % apart on a few), so each push also tries its mirror image's values on itself, one
# trial, and keeps them if they cost less. It installs the refined MuJoCo store in its
# place. Run after that scenario:
#   fallbench learn scenarios/talos_refine_directional_side_mujoco_mirror.yaml
# (2026-12-23: 29 s on 2 cores; 8 of 18 pushes took a neighbour's or the mirror image's
# values; in a MuJoCo-only copy of scenarios/talos_directions.yaml every direction is at
# most 0.50x `none`'s 10 ms peak: 60 deg 0.54x -> 0.49x, 240 deg 0.62x -> 0.50x, 300 deg
# 0.51x -> 0.48x; MuJoCo's directional 0.45x -> 0.43x.)
name: talos_refine_directional_side_mujoco_mirror
description: on the PAL Talos (MuJoCo), the directional controller's side landing
  refined a second time, with the mirror check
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
  mirror_check: true

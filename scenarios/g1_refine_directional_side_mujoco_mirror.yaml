# The G1's sideways landing on MuJoCo refined a third time, with the mirror check: the
# pushes of scenarios/g1_refine_directional_side_mujoco_peak.yaml, trial 0 from the MuJoCo
# store that scenario installs (robots/g1/stores/directional_side-g1-mujoco.json), the
# neighbour check and the mirror check (the G1 is nearly mirror-symmetric: `none` pushed
# from a and from -a deg gives the same 10 ms peak within 1 % on most pushes, up to 13 %
# apart on a few; docs/damage.md). It installs the refined MuJoCo store in its place. Run
# after that scenario:
#   fallbench learn scenarios/g1_refine_directional_side_mujoco_mirror.yaml
# (2026-12-23: 30 s on 2 cores; in a MuJoCo-only copy of scenarios/g1_directions.yaml, 90 deg
# went from 0.52x to 0.43x `none`'s 10 ms peak, 270 deg 0.50x -> 0.46x, 60 deg 0.42x -> 0.44x;
# MuJoCo's directional 0.42x `none`, no head hit.)
name: g1_refine_directional_side_mujoco_mirror
description: on the Unitree G1 (MuJoCo), the directional controller's sideways landing refined a third time, with the mirror check
robot: g1
simulators: [mujoco]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [181.86, 227.33, 272.79]
  angles_deg: [60, 90, 120, 240, 270, 300]
learning:
  controller: directional
  start: store             # trial 0: the MuJoCo store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  mirror_check: true       # and its mirror image's
  controller_params: {learn_landing: side}
  learner: cma
  trials: 40
  # A push stops when 10 trials bring under 1 % (after at least 16).
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 16}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    intent_penalty: true
    com_penalty: false
    effort_limit_weight_N_per_s: 500.0

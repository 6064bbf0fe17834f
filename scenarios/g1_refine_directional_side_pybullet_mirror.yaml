# The G1's sideways landing on PyBullet refined from its store, with the mirror check and a
# quarter of the effort-limit term (as on MuJoCo and DART: scenarios/g1_refine_directional_side_mujoco_mirror.yaml,
# _dart_mirror.yaml): the pushes of scenarios/g1_learn_directional_side.yaml on PyBullet
# only, trial 0 from the PyBullet store that scenario installs
# (robots/g1/stores/directional_side-g1-pybullet.json), the neighbour check and the mirror
# check (docs/damage.md). It installs the refined PyBullet store in its place. Run after
# g1_learn_directional_side.yaml:
#   fallbench learn scenarios/g1_refine_directional_side_pybullet_mirror.yaml
# (2026-12-23: 288 s on 2 cores; with the forward refinement below, in a PyBullet-only copy of
# scenarios/g1_directions.yaml, 240 deg went from 0.59x to 0.36x `none`'s 10 ms peak, 120 deg
# 0.45x -> 0.39x, 300 deg 0.46x -> 0.32x.)
name: g1_refine_directional_side_pybullet_mirror
description: on the Unitree G1 (PyBullet), the directional controller's sideways landing refined from its store, with the mirror check
robot: g1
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
  magnitudes_N: [181.86, 227.33, 272.79]
  angles_deg: [60, 90, 120, 240, 270, 300]
learning:
  controller: directional
  start: store             # trial 0: the PyBullet store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  mirror_check: true       # and its mirror image's
  controller_params: {learn_landing: side}
  learner: cma
  trials: 24
  # (a G1 episode takes 2.6 s on PyBullet, 2-3 s on DART with ODE collisions, 0.4 s on MuJoCo);
  # a push stops when 8 trials bring under 1 % (after at least 10).
  stop: {patience_trials: 8, min_improvement: 0.01, min_trials: 10}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 500.0
    intent_penalty: true
    com_penalty: false

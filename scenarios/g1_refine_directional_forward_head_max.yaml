# The G1's forward landing from 0 and 30 deg refined a second time against head hits, on
# the three engines: those pushes of scenarios/g1_refine_directional_forward_head.yaml,
# trial 0 from the stores that scenario installs, its settings, and a cost without its
# kinetic-energy and effort-limit terms (which had traded these pushes' peaks for less
# energy and time at the limit) and with the largest of the foot, hand and other-link
# peaks in place of their sum (`combine: max`: the peak the benchmark reports; tried with
# the sum, it took 490 N on the foot and 1590 N on the hands over 1090 N on each). Gamma
# and 5000 N a protected part hit stay. With --merge it installs these pushes' entries
# and keeps the others. Run after that scenario:
#   fallbench learn scenarios/g1_refine_directional_forward_head_max.yaml --merge
# (2026-12-24: 479 s on 2 cores; in one-engine copies of scenarios/g1_directions.yaml, no
# head hit; 0 deg 0.50 / 0.48 / 0.49x -> 0.47 / 0.45 / 0.45x `none`'s 10 ms peak, 30 deg
# 0.50 / 0.56 / 0.56x -> 0.49 / 0.55 / 0.49x (MuJoCo / PyBullet / DART); PyBullet's 30 deg
# is refined once more by g1_refine_directional_forward_pybullet_30_max.yaml.)
name: g1_refine_directional_forward_head_max
description: on the Unitree G1 (three engines), the directional controller's forward landing from 0 and 30 deg refined again, on the largest peak, without the energy and effort terms
robot: g1
simulators: [mujoco, pybullet, dart]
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
  angles_deg: [0, 30]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  learner_params: {sigma0: 0.5}
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 30
  start: store             # trial 0: each engine's directional store's values for the push
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  neighbour_check: true    # then each push tries its neighbours' best values
  engine_check: true       # and the other engines' best values for the same push
  cost:
    peak: 10ms
    combine: max
    protected_hit_penalty_N: 5000.0
    intent_penalty: true

# The G1's forward landing refined against head hits, on the three engines: the pushes of
# scenarios/g1_directions.yaml that fall forward (0, 30, 60, 300 and 330 deg), trial 0
# from each engine's directional store, CMA-ES's step halved, and a cost that adds 5000 N
# for each protected part hit (robot.yaml: the head) on top of Gamma: the G1's forward
# landings that collapse over the hands pay Gamma for the low CoM whether or not the head
# hits, so with Gamma alone the search cannot tell them apart. After its trials each push
# tries its neighbours' best values and the same push's on the other engines. With
# --merge it installs these pushes' entries and keeps the others. Run after the other G1
# refinements:
#   fallbench learn scenarios/g1_refine_directional_forward_head.yaml --merge
# (2026-12-24: 958 s on 2 cores; in one-engine copies of scenarios/g1_directions.yaml over
# the forward directions, head hits 0 / 4 / 4 -> 0 / 0 / 0 (MuJoCo / PyBullet / DART), but
# 30 deg 0.49 / 0.46 / 0.46x -> 0.50 / 0.56 / 0.56x `none`'s 10 ms peak and MuJoCo's 0 deg
# 0.47x -> 0.50x: the kinetic-energy and effort terms trade peaks for energy and time at
# the limit; the _max scenario refines 0 and 30 deg without them.)
name: g1_refine_directional_forward_head
description: on the Unitree G1 (three engines), the directional controller's forward landing refined with head hits in the cost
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
  angles_deg: [0, 30, 60, 300, 330]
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
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    protected_hit_penalty_N: 5000.0
    intent_penalty: true

# The directional controller's forward landing (the tripod) on the Unitree G1, learned for
# the pushes of scenarios/g1_directions.yaml that fall forward (0, 30 and 330 deg, 182-273
# N: above the G1 push sweep's 145-218 N, whose pushes the tripod's own stores hold). The
# six tripod parameters go into the directional controller's own store
# (robots/g1/stores/directional-g1-<engine>.json), which its forward landing reads before
# the tripod's; the tripod keeps its stores. Three engines, as the G1's other landings.
#   fallbench learn scenarios/g1_learn_directional_forward.yaml --replace
# (--replace: it starts the stores afresh; later refinements add the 60 and 300 deg pushes)
# The cost: the 10 ms windowed peak of every link's impact force, 30 N per J of peak
# kinetic energy, 2000 N per second that a joint is held at its effort limit, and Gamma
# when the landing is not the declared tripod (the head, trunk, pelvis, a knee or an arm
# above the hand touched) or the CoM ends under half its standing height.
name: g1_learn_directional_forward
description: on the Unitree G1 (MuJoCo, PyBullet and DART), the directional controller's forward landing learned for the direction pushes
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
  angles_deg: [0, 30, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # A push stops when 20 trials bring under 1 % (after at least 30).
  trials: 60
  start: store             # trial 0: the G1 tripod store's values for the push
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true

# The directional controller's sideways landing on the Unitree G1, learned per push
# direction: the pushes of scenarios/g1_directions.yaml that fall sideways, with the
# landing's four joint angles (plugins/fallbench_controllers/directional.py, LANDINGS)
# learned per push by CMA-ES and stored by the push's GFPE, as the tripod's six are.
#   fallbench learn scenarios/g1_learn_directional_side.yaml   # robots/g1/stores/directional_side-g1-<engine>.json
# The cost: the 10 ms windowed peak of every link's impact force (the hand, forearm, hip
# or pelvis landings all count), 30 N per J of peak kinetic energy, and Gamma when the
# landing is not the declared one (the head, or the trunk backward, touched), and 2000 N
# per second that a joint is held at its effort limit (a learned sit-down held the hip
# saturated for 2.9 s without it). No CoM term: these landings end on the floor by design.
name: g1_learn_directional_side
description: on the Unitree G1 (MuJoCo, PyBullet and DART), the directional controller's sideways landing learned per push direction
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
  angles_deg: [60, 90, 120, 240, 270, 300]
learning:
  controller: directional
  controller_params: {learn_landing: side}
  learner: cma
  trials: 24
  # (a G1 episode takes 2.6 s on PyBullet, 2-3 s on DART with ODE collisions, 0.4 s on MuJoCo);
  # a push stops when 8 trials bring under 1 % (after at least 10).
  stop: {patience_trials: 8, min_improvement: 0.01, min_trials: 10}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false

# The directional controller's backward landing on the NAO H25, learned per push
# direction: the pushes of scenarios/nao_directions.yaml that fall backward, with the
# landing's four joint angles (plugins/fallbench_controllers/directional.py, LANDINGS)
# learned per push by CMA-ES and stored by the push's GFPE, as the tripod's six are.
#   fallbench learn scenarios/nao_learn_directional_backward.yaml   # robots/nao/stores/directional_backward-nao-mujoco.json
# The cost: the 10 ms windowed peak of every link's impact force (the hand, forearm, hip
# or pelvis landings all count), 30 N per J of peak kinetic energy, and Gamma when the
# landing is not the declared one (the head, or the trunk backward, touched), and 2000 N
# per second that a joint is held at its effort limit (a learned sit-down held the hip
# saturated for 2.9 s without it). No CoM term: these landings end on the floor by design.
name: nao_learn_directional_backward
description: on the NAO H25, the directional controller's backward landing learned per push direction
robot: nao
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
  magnitudes_N: [35.42, 42.51, 49.59]
  angles_deg: [150, 180, 210]
learning:
  controller: directional
  controller_params: {learn_landing: backward}
  learner: cma
  # The NAO's backward landing is the roll with the arms overhead (its robot.yaml:
  # back_arms: overhead), whose shoulder angle starts far from where the head stays
  # clear: up to 100 trials. Each push is learned on MuJoCo first; PyBullet and DART
  # start from its best values; a push stops when 30 trials bring under 1 % (after at
  # least 30). (With 20, 42.51 N from behind stopped at 48 trials with the head hit.)
  trials: 100
  warm_start: first_simulator
  # The NAO is mirror-symmetric (a push from 90 deg and one from 270 deg with the same
  # angles give the same metrics mirrored): each push and its mirror image keep the
  # better of their two learned values.
  mirror: true
  # 42.51 N from the front stalled with the head hit (cost 6500 against 900 around it),
  # where the values learned at 35.42 and 49.59 N keep the head clear: each push tries
  # its neighbours' values too.
  neighbour_check: true
  stop: {patience_trials: 30, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
    com_penalty: false

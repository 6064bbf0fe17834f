# The directional controller's forward landing (the tripod) on the NAO H25, learned for
# the pushes of scenarios/nao_directions.yaml that fall forward (0, 30 and 330 deg, 35-50
# N: up to twice the NAO push sweep's, whose pushes the tripod's own stores hold). The six
# tripod parameters go into the directional controller's own store
# (robots/nao/stores/directional-nao-<engine>.json), which its forward landing reads
# before the tripod's; the tripod keeps its stores.
#   fallbench learn scenarios/nao_learn_directional_forward.yaml
# The cost: the 10 ms windowed peak of every link's impact force, 30 N per J of peak
# kinetic energy, 2000 N per second that a joint is held at its effort limit, and Gamma
# when the landing is not the declared tripod (the head, trunk, pelvis, a knee or an arm
# above the hand touched) or the CoM ends under half its standing height.
name: nao_learn_directional_forward
description: on the NAO H25, the directional controller's forward landing learned for the direction pushes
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
  angles_deg: [0, 30, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # Each push is learned on MuJoCo first; PyBullet and DART start from its best values;
  # a push stops when 20 trials bring under 1 % (after at least 30).
  trials: 60
  warm_start: first_simulator
  start: store             # trial 0: the NAO tripod store's values for the push
  neighbour_check: true     # then each push tries its neighbours' best values
  stop: {patience_trials: 20, min_improvement: 0.01, min_trials: 30}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true
  scales:                 # normalisation of the learned parameters, for NAO's size
    step_x_m: 0.02
    step_y_m: 0.02
    left_shoulder_pitch_deg: 10.0
    left_shoulder_roll_deg: 10.0
    right_shoulder_pitch_deg: 10.0
    right_shoulder_roll_deg: 10.0

# Learn the six tripod parameters (step x, y; two shoulder angles per arm) for each of
# the paper's 21 training pushes, on every engine, and ship the stores with the robot:
#   fallbench learn scenarios/learn_tripod.yaml              # CMA-ES (the default here)
#   fallbench learn scenarios/learn_tripod.yaml --learner pg # the paper's Algorithm 1
# Then `fallbench run scenarios/table1.yaml` evaluates none / initial / learned.
# 20 trials a push, over a chain of warm starts on the grid of pushes, each push starting
# from its own engine's values only: per engine 300 N at 20 deg starts cold (60 trials,
# population 8, as learn_tripod_60.yaml learns every push), 300 N at 0 and 30 deg start
# from it, every other magnitude from the one inside it (`warm_start: grid`), CMA-ES
# (population 4) searching around them. Then the robust check: each push's cheapest
# values also run on its trained neighbours and on 2 untrained pushes between, and a push
# none of whose three cheapest holds borrows the cheapest of its neighbours' values that
# hold, where they cost it at most 1.1x its cheapest.
# (2026-12-24, from an empty folder: 524 s as `fallbench learn` prints it, 543 s wall, in
# the hour of the 60-trial run's README timing; trials to within 5 % of the stored cost
# 3.9 / 4.2 / 3.0. README "Learning runs" and docs/learning.md give the Table I and the
# untrained pushes of these stores beside the 60-trial ones.)
name: learn_tripod
description: Tripod parameters learned per push on MuJoCo, PyBullet and DART (20 trials a push over a chain of warm starts on the grid of pushes; the robust check with pushes between and borrowing)
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers: [tripod]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
learning:
  controller: tripod
  controller_params: {}   # fixed (not learned) tripod settings; saved with the store
  learner: cma
  learner_params: {popsize: 4}   # 5 generations in 20 trials (8 by default)
  trials: 20
  # 300 N at 20 deg first (cold), then along the angle, then outward along the magnitude
  warm_start: grid
  cold: {trials: 60, learner_params: {popsize: 8}}   # the one cold push per engine
  # then its cheapest values run on the trained pushes next to it and on 2 untrained
  # pushes between; the first of its 3 cheapest that pays Gamma on none of them is
  # stored, else the cheapest of its neighbours' that does (at most 1.1x its cheapest)
  robust_check: {between_pushes: 2, borrow: true, borrow_max_cost_ratio: 1.1}
  end_at_rest: {}         # a trial ends once the robot is at rest after the landing
  # after learning, the new stores on the pushes of scenarios/untrained.yaml, which no
  # run trains on, beside the initial values (learning.md, "Held-out pushes")
  holdout: {magnitudes_N: [250, 310, 350], angles_deg: [10, 25]}
  cost:
    alpha: 1.0            # swing (or re-landing stance) foot
    beta: 1.0             # hands
    other_weight: 1.0     # any other link: knees, forearms, trunk
    peak: 10ms            # or `raw`, as in the paper
    penalty_N: 5000.0     # Gamma
    com_threshold_m: 0.35 # Z_thresh, on the final CoM height (half of standing)
    # Beyond the paper's cost: 30 N per J of peak kinetic energy. Without it the learner
    # lowers the hand force by letting the CoM fall further (280 N, 0 deg on MuJoCo:
    # 2.9 kN but 160 J, 0.59x none). 10 N/J was enough on MuJoCo (115 J, 0.42x) but not
    # on the rigid engines (PyBullet 144 J, 0.53x; DART 0.59x); 30 N/J on that push alone:
    # PyBullet 102 J, 2.7 kN; DART 115 J, 2.9 kN.
    ke_weight_N_per_J: 30.0

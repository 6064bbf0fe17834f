# The tripod's six parameters learned as in learn_tripod.yaml (the same pushes, engines
# and cost) in 20 trials a push, over a chain of warm starts on the grid of pushes, each
# push starting from its own engine's values only: per engine 300 N at 20 deg starts
# cold (with learn_tripod.yaml's 60 trials and population), 300 N at 0 and 30 deg start
# from it, every other magnitude from the one inside it (`warm_start: grid`), CMA-ES
# (population 4) searching around them. Then the robust check: each push's cheapest
# values also run on its trained neighbours and on 2 untrained pushes between, and a push
# none of whose three cheapest holds borrows the cheapest of its neighbours' values that
# hold, where they cost it at most 1.1x its cheapest. It does not replace the shipped
# stores yet; to compare:
#   fallbench learn scenarios/learn_tripod_fast.yaml --no-install
# (2026-12-24, docs/learning.md "Borrowing a neighbour's values": 563 s from an empty
# folder as `fallbench learn` prints it (582 s wall; 603 s with 3 pushes between), 0.52x
# the 60-trial run's 1089 s of an earlier hour; trials to within 5 % of the stored cost
# 3.9 / 4.2 / 3.0; Table I with these stores 0.231 / 0.219 / 0.233, worst 0.310 / 0.271 /
# 0.284; untrained.yaml's six real tripods on every engine (worst 0.284 / 0.271 / 0.273);
# untrained_dense.yaml 41 / 42 / 41 real tripods of 42.)
name: learn_tripod_fast
description: The tripod's stores in 20 trials a push (a chain of warm starts over the grid of pushes, each engine's own; the robust check with pushes between and borrowing)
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

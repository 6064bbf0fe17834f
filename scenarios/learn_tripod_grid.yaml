# The tripod's six parameters learned as in learn_tripod.yaml (the same pushes, engines
# and cost) in 20 trials a push, over a chain of warm starts on the grid of pushes: per
# engine only 300 N at 20 deg starts cold (with learn_tripod_60.yaml's 60 trials and
# population); 300 N at 0 and 30 deg start from it; each magnitude outward then runs the
# best values of the one inside it (this engine, then the other two), then those of that
# magnitude's next angle either side (this engine), and CMA-ES (population 4) searches
# around the cheapest; then the engine check and the robust check, as in
# learn_tripod_chain.yaml. It does not ship the stores (learn_tripod.yaml does); to
# compare:
#   fallbench learn scenarios/learn_tripod_grid.yaml --no-install
# (2026-12-24, from an empty folder: 1194 s on 2 cores, right before learn_tripod_60.yaml
# took 2459 s (0.49x; the machine ran slow that hour); later that day 554 s, right after
# learn_tripod_60.yaml's 1089 s (0.51x); CMA-ES within 5 % of the stored
# cost in 5.9 / 6.7 / 5.2 trials on average (MuJoCo / PyBullet / DART; of the cheapest
# trial's 6.5 / 7.6 / 6.0). Table I's learned/none 10 ms peak with these stores: 0.224 /
# 0.205 / 0.250, worst 0.307 / 0.246 / 0.309, against the 60-trial stores' 0.260 / 0.222 /
# 0.259, worst 0.301 / 0.285 / 0.316; 21 of 21 real tripods on every engine. But on
# PyBullet the held-out 350 N at 10 deg pays Gamma: untrained.yaml with these stores
# lands 6 / 5 / 6 real tripods (PyBullet's 350 N, 10 deg the torso). docs/learning.md.)
name: learn_tripod_grid
description: The tripod's stores in 20 trials a push (a chain of warm starts over the grid of pushes and the engines)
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
  warm_start: chain_grid
  cold: {trials: 60, learner_params: {popsize: 8}}   # the one cold push per engine
  engine_check: true      # after its trials each push tries the other engines' values for it
  # then its cheapest values run on the trained pushes next to it; the first of its 3
  # cheapest that pays Gamma on none of them is stored
  robust_check: {}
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

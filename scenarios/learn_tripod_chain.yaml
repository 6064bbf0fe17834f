# The tripod's six parameters learned as in learn_tripod.yaml (the same pushes, engines
# and cost) in 24 trials a push instead of 60, CMA-ES's population at 4: per engine and
# angle, 300 N is learned first; each magnitude outward from it then runs the best values
# of the magnitude just inside it, found on its own engine and on the other two (trials
# 1-3, step points moved with the GFPE), and CMA-ES searches around the cheapest; after
# its trials each push tries the other engines' best values for itself (two trials, kept
# where cheaper), and its cheapest values run on the trained pushes next to it: where
# they pay Gamma on one, its next cheapest are tried and the first that holds on all is
# stored (the robust check); every trial ends once the robot is at rest. It does not
# ship the stores (learn_tripod.yaml does); to compare, learn without installing and
# run a Table I with these stores:
#   fallbench learn scenarios/learn_tripod_chain.yaml --no-install
# (2026-12-24, from an empty folder: 958 s on 2 cores, where learn_tripod_60.yaml took
# 1919 s the same day: 0.50x; CMA-ES within 5 % of its cheapest cost in 8.8 / 6.0 / 8.3
# trials on average (MuJoCo / PyBullet / DART; of the stored cost, 4.3 / 5.0 / 5.8).
# Table I's learned/none 10 ms peak with these stores: 0.250 / 0.223 / 0.254, worst
# 0.304 / 0.282 / 0.351, against the 60-trial stores' 0.260 / 0.222 / 0.259 and
# 0.301 / 0.285 / 0.316 (DART's worst, 300 N at 0 deg, stores a landing that ends
# 5 cm higher than its cheapest, which skims the CoM threshold); 21 of 21 real tripods
# on every engine; on the held-out pushes no Gamma, and untrained.yaml 6 / 6 / 6 real
# tripods, worst 0.288 / 0.290 / 0.344. Without the robust check the same trials store
# landings that fail between the trained pushes: 350 N at 10 deg lands the trunk on
# MuJoCo and DART. README "Learning runs", docs/learning.md.)
name: learn_tripod_chain
description: The tripod's stores in 24 trials a push (a chain of warm starts over the engines)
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
  learner_params: {popsize: 4}   # 6 generations in 24 trials (8 by default)
  trials: 24
  # 300 N first, then outward: each magnitude starts from the best values of the one
  # inside it, on this engine and then on the other two (trials 1-3), from the cheapest
  warm_start: chain_engines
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

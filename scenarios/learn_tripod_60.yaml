# The tripod's six parameters learned as in learn_tripod.yaml (the same pushes, engines
# and cost), every push cold with 60 trials of CMA-ES at population 8 and no robust
# check: the recipe that shipped the stores until 2026-12-24, kept to compare against
# (README "Learning runs"). It does not replace the shipped stores:
#   fallbench learn scenarios/learn_tripod_60.yaml --no-install
name: learn_tripod_60
description: Tripod parameters learned per push on MuJoCo, PyBullet and DART, 60 cold trials a push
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
  trials: 60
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

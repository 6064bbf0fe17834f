# Pushes that were never trained: the tripod looks its parameters up in the store by the
# push's GFPE (nearest entries, blended; see fallbench.learn.store).
#   fallbench run scenarios/untrained.yaml
name: untrained
description: Learned tripod on pushes between the training pushes, on every engine
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers: [none, tripod]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [250, 310, 350]
  angles_deg: [10, 25]

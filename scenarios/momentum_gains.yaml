# The Gamma11 trade-off of the momentum controller's balance (Lee & Goswami 2010; Yun &
# Goswami 2011, sec. II.A): small Gamma11 respects the linear momentum (the CoM stays,
# the trunk pitches), large Gamma11 the angular momentum (the trunk stays upright, the
# CoM travels). Four gain sets at one push; the momentum report's trade-off table.
# `fallbench run scenarios/momentum_gains.yaml` (docs/momentum.md)
name: momentum_gains
description: momentum balance with four sets of gain matrices at 200 N
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - {name: momentum, label: balance_g11_1, params: {mode: balance, balance_gamma11_per_s: 1.0,
                                                  balance_gamma21_per_s: 20.0,
                                                  balance_gamma22_per_s2: 100.0}}
  - {name: momentum, label: balance_g11_10, params: {mode: balance, balance_gamma11_per_s: 10.0,
                                                   balance_gamma21_per_s: 12.0,
                                                   balance_gamma22_per_s2: 40.0}}
  - {name: momentum, label: balance_g11_50, params: {mode: balance, balance_gamma11_per_s: 50.0,
                                                   balance_gamma21_per_s: 12.0,
                                                   balance_gamma22_per_s2: 40.0}}
  # the prototype's step gains without the step: the CoM is let go and the robot falls
  - {name: momentum, label: balance_g11_50_soft, params: {mode: balance,
                                                        balance_gamma11_per_s: 50.0,
                                                        balance_gamma21_per_s: 6.0,
                                                        balance_gamma22_per_s2: 10.0}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 2.0
seed: 0
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [200]
  angles_deg: [0]

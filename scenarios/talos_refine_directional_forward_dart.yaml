# The Talos's forward landing on DART refined from its store: the pushes of
# scenarios/talos_learn_directional_forward.yaml on DART only, trial 0 from the DART store
# that scenario installs (robots/talos/stores/directional-talos-dart.json), the neighbour
# check; it installs the refined DART store in its place. That store was learned with
# DART's Bullet collision detector; DART now collides mesh robots with ODE
# (docs/engines.md). Run after talos_learn_directional_forward.yaml:
#   fallbench learn scenarios/talos_refine_directional_forward_dart.yaml
# (2026-12-23: 289 s on 2 cores; in scenarios/talos_directions.yaml on DART, 0 deg went from
# 0.59x to 0.40x `none`'s 10 ms peak, 330 deg from 0.57x to 0.52x, 30 deg 0.45x to 0.48x.)
name: talos_refine_directional_forward_dart
description: on the PAL Talos (DART), the directional controller's forward landing refined from its store
robot: talos
simulators: [dart]
controllers: [directional]
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [492.39, 615.49, 738.59]
  angles_deg: [0, 30, 330]
learning:
  controller: directional
  controller_params: {learn_landing: forward}
  learner: cma
  # A push stops when 10 trials bring under 1 % (after at least 12).
  trials: 40
  start: store             # trial 0: the DART directional store's values for the push
  neighbour_check: true    # then each push tries its neighbours' best values
  stop: {patience_trials: 10, min_improvement: 0.01, min_trials: 12}
  cost:
    peak: 10ms
    ke_weight_N_per_J: 30.0
    effort_limit_weight_N_per_s: 2000.0
    intent_penalty: true

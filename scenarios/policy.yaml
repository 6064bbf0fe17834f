# A learned fall policy (examples/train_ppo.py: PPO with Stable-Baselines3 on MuJoCo,
# exported to ONNX) against no control, the knee fall and the learned tripod, on the
# paper's 21 training pushes and all three engines (docs/policies.md).
#   python examples/train_ppo.py            # writes results/ppo_fall/policy.onnx (+ layout)
#   fallbench run scenarios/policy.yaml     # compare/strategies.md: each controller vs none
# The policy's layout is read from results/ppo_fall/policy.layout.json beside the model.
name: policy
description: a PPO fall policy (ONNX) vs none, knee and the tripod, 21 pushes, three engines
robot: fullsize
simulators: [mujoco, pybullet, dart]
controllers:
  - none
  - knee
  - tripod                 # learned parameters (robots/fullsize/stores/tripod-fullsize-<engine>.json)
  - {name: policy, label: ppo, params: {model_path: ../results/ppo_fall/policy.onnx}}
timestep_s: 0.001
settle_s: 0.5
duration_s: 3.0
seed: 0
mcap: false
push:
  body: trunk
  duration_s: 0.1
  magnitudes_N: [240, 260, 280, 300, 320, 340, 360]
  angles_deg: [0, 20, 30]
report:
  focus_push_N: 280
  focus_angle_deg: 0

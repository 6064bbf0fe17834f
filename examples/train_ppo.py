"""Train a PPO fall policy for the full-size robot on MuJoCo with Stable-Baselines3, export
it to ONNX, and benchmark it with ``fallbench run`` on every engine.

::

    pip install -e '.[all,rl]'                       # stable-baselines3 and torch
    python examples/train_ppo.py                     # about 30 minutes on 2 cores
    fallbench run scenarios/policy.yaml              # vs none, knee, tripod; three engines

The environment is ``fallbench/Fall-v0`` (:class:`fallbench.envs.FallEnv`) with its
defaults: the paper's 21 pushes (a random one per episode), the default layout
(joint positions and velocities, the IMU, the foot contacts; 52 values), 50 Hz joint
position offsets from the standing posture, the reward the negative of the episode's
damage cost (docs/policies.md). One environment process per core
(``SubprocVecEnv``); observations are normalised while training (``VecNormalize``) and
the normalisation is part of the exported model, so the ONNX file takes the raw
observation.

Written to ``--out`` (default ``results/ppo_fall``): ``policy.onnx`` and
``policy.layout.json`` (what the ``policy`` controller reads), ``learning_curve.csv``
(every episode: environment steps, wall time, push, cost) and ``learning_curve.png``,
``train.json`` (settings, time, and the cost of the deterministic policy and of holding
the standing posture on each of the 21 pushes, in the environment), and the SB3 model.
Stops at ``--minutes`` of wall time or ``--timesteps`` environment steps, whichever
comes first; ``--timesteps 4000`` is a smoke run of the whole path.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import time
from pathlib import Path

import numpy as np


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("results/ppo_fall"))
    p.add_argument("--minutes", type=float, default=28.0, help="wall-time budget of training")
    p.add_argument("--timesteps", type=int, default=10_000_000,
                   help="most environment steps (control periods) to train")
    p.add_argument("--envs", type=int, default=os.cpu_count() or 2,
                   help="environment processes (default: one per core)")
    p.add_argument("--simulator", default="mujoco")
    p.add_argument("--scenario", default=None, help="a scenario file (default: the paper's "
                   "21 pushes, as scenarios/push_sweep.yaml)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-eval", action="store_true", help="skip the 21-push evaluation")
    return p.parse_args(argv)


def make_env(args, rank: int):
    def thunk():
        from fallbench.envs.fall_env import FallEnv

        env = FallEnv(args.scenario, args.simulator)
        env.reset(seed=args.seed + rank)
        return env
    return thunk


class Curve:
    """Records every finished episode's cost (an SB3 callback), stops at the time budget."""

    def __init__(self, deadline_s: float):
        from stable_baselines3.common.callbacks import BaseCallback

        curve = self

        class _Callback(BaseCallback):
            def _on_step(self) -> bool:
                for done, info in zip(self.locals["dones"], self.locals["infos"]):
                    if done and "cost" in info:
                        curve.rows.append({
                            "env_steps": self.num_timesteps,
                            "wall_s": round(time.perf_counter() - curve.t0, 2),
                            "push_N": info["push_N"], "angle_deg": info["angle_deg"],
                            "cost": info["cost"], "status": info["status"]})
                return time.perf_counter() - curve.t0 < deadline_s

        self.rows: list[dict] = []
        self.t0 = time.perf_counter()
        self.callback = _Callback()

    def save(self, folder: Path) -> None:
        with (folder / "learning_curve.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, ["env_steps", "wall_s", "push_N", "angle_deg", "cost",
                                        "status"])
            writer.writeheader()
            writer.writerows(self.rows)
        if not self.rows:
            return
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        steps = np.array([r["env_steps"] for r in self.rows])
        cost = np.array([r["cost"] for r in self.rows])
        k = max(1, min(100, len(cost) // 10))
        smooth = np.convolve(cost, np.ones(k) / k, mode="valid")
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=120)
        ax.plot(steps, cost, ".", ms=2, alpha=0.3, label="episode cost")
        ax.plot(steps[k - 1:], smooth, "-", lw=2, label=f"mean of {k}")
        ax.set_xlabel("environment steps (50 Hz control periods)")
        ax.set_ylabel("damage cost (robot weights)")
        ax.set_title("PPO fall policy, full-size robot, MuJoCo", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(folder / "learning_curve.png")
        plt.close(fig)


def export_onnx(model, vecnorm, path: Path, n_obs: int) -> float:
    """The deterministic policy (normalisation, actor, clip to [-1, 1]) as ONNX; returns the
    largest difference from SB3's own prediction on random observations."""
    import onnxruntime as ort
    import torch

    policy = model.policy.cpu().eval()
    mean = torch.tensor(vecnorm.obs_rms.mean, dtype=torch.float32)
    std = torch.tensor(np.sqrt(vecnorm.obs_rms.var + vecnorm.epsilon), dtype=torch.float32)
    clip = float(vecnorm.clip_obs)

    class Exported(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.policy = policy
            self.register_buffer("mean", mean)
            self.register_buffer("std", std)

        def forward(self, obs):
            x = torch.clamp((obs - self.mean) / self.std, -clip, clip)
            features = self.policy.extract_features(x, self.policy.pi_features_extractor)
            latent = self.policy.mlp_extractor.forward_actor(features)
            return torch.clamp(self.policy.action_net(latent), -1.0, 1.0)

    module = Exported().eval()
    dummy = torch.zeros(1, n_obs)
    kwargs = dict(input_names=["obs"], output_names=["action"], opset_version=17,
                  dynamic_axes={"obs": {0: "batch"}, "action": {0: "batch"}})
    try:
        torch.onnx.export(module, (dummy,), str(path), dynamo=False, **kwargs)
    except TypeError:  # an older torch without the dynamo switch
        torch.onnx.export(module, (dummy,), str(path), **kwargs)
    rng = np.random.default_rng(0)
    obs = (vecnorm.obs_rms.mean + rng.normal(size=(64, n_obs)) * np.sqrt(vecnorm.obs_rms.var)
           ).astype(np.float32)
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    ours = session.run(["action"], {"obs": obs})[0]
    theirs, _ = model.predict(vecnorm.normalize_obs(obs), deterministic=True)
    return float(np.max(np.abs(ours - theirs)))


def evaluate(args, onnx_path: Path) -> dict:
    """The deterministic policy and zero actions (the standing posture held: the `none`
    controller) on each of the scenario's pushes, in the environment."""
    import itertools

    from fallbench.envs.fall_env import FallEnv
    from fallbench_controllers.policy import OnnxPolicy

    policy = OnnxPolicy(onnx_path)
    env = FallEnv(args.scenario, args.simulator)
    out = {"policy": [], "zero_actions": []}
    push = env.scenario.push
    for mag, ang in itertools.product(push.magnitudes_N, push.angles_deg):
        for name in out:
            obs, _ = env.reset(options={"push_N": mag, "angle_deg": ang})
            done = False
            while not done:
                action = (policy(obs) if name == "policy" else np.zeros(env.action_space.shape))
                obs, _, done, _, info = env.step(action.astype(np.float32))
            out[name].append({"push_N": mag, "angle_deg": ang, "cost": info["cost"],
                              "peak_force_10ms_N": info["metrics"].get("peak_force_10ms_N"),
                              "final_com_height_m": info["metrics"].get("final_com_height_m")})
    env.close()
    return {**out, "mean_cost": {k: float(np.mean([r["cost"] for r in v]))
                                 for k, v in out.items()}}


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        import torch
        from stable_baselines3 import PPO
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize
    except ImportError as exc:
        print(f"examples/train_ppo.py needs the rl extra ({exc.name} is missing): "
              "pip install -e '.[all,rl]'")
        return 2
    from fallbench.envs.layout import sidecar_path

    torch.set_num_threads(1)  # the cores go to the environment processes
    args.out.mkdir(parents=True, exist_ok=True)
    fns = [make_env(args, i) for i in range(args.envs)]
    venv = SubprocVecEnv(fns) if args.envs > 1 else DummyVecEnv(fns)
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=0.99)
    model = PPO("MlpPolicy", venv, seed=args.seed, verbose=0, n_steps=512, batch_size=256,
                n_epochs=5, learning_rate=3e-4, gamma=0.99, gae_lambda=0.95,
                policy_kwargs=dict(net_arch=[128, 128], log_std_init=-1.0), device="cpu")
    curve = Curve(args.minutes * 60.0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, callback=curve.callback)
    train_s = time.perf_counter() - t0
    venv.training = False
    model.save(args.out / "ppo_sb3")
    venv.save(str(args.out / "vecnormalize.pkl"))
    curve.save(args.out)
    onnx_path = args.out / "policy.onnx"
    n_obs = venv.observation_space.shape[0]
    diff = export_onnx(model, venv, onnx_path, n_obs)
    layout = venv.get_attr("layout", indices=[0])[0]
    layout.save(sidecar_path(onnx_path))
    venv.close()
    summary = {"simulator": args.simulator, "scenario": args.scenario or "default (21 pushes)",
               "envs": args.envs, "seed": args.seed, "env_steps": int(model.num_timesteps),
               "train_s": round(train_s, 1), "episodes": len(curve.rows),
               "env_steps_per_s": round(model.num_timesteps / train_s, 1),
               "onnx_max_abs_diff_vs_sb3": diff, "onnx": str(onnx_path),
               "layout": str(sidecar_path(onnx_path))}
    if curve.rows:
        last = [r["cost"] for r in curve.rows[-100:]]
        first = [r["cost"] for r in curve.rows[:100]]
        summary["mean_cost_first_100_episodes"] = float(np.mean(first))
        summary["mean_cost_last_100_episodes"] = float(np.mean(last))
    if not args.no_eval:
        summary["evaluation"] = evaluate(args, onnx_path)
    (args.out / "train.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps({k: v for k, v in summary.items() if k != "evaluation"}, indent=1))
    if "evaluation" in summary:
        print("mean cost on the 21 pushes (robot weights):",
              json.dumps(summary["evaluation"]["mean_cost"]))
    print(f"wrote {onnx_path} and {sidecar_path(onnx_path)}; next: "
          "fallbench run scenarios/policy.yaml")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

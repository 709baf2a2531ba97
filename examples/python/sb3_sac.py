"""Stable-Baselines3 SAC on a skillchain stage env, then a deterministic evaluation.

Not part of the test suite: it needs stable-baselines3 and torch, which install only when you run it:

    .venv/bin/pip install stable-baselines3
    .venv/bin/python examples/python/sb3_sac.py --task door --stage reach --steps 20000

It prints one JSON line: training env steps/s, and the success rate of the final actor over held-out
episodes (seeds 10 000 and up; training used the env's own stream from seed 0).
"""
from __future__ import annotations

import argparse
import json
import time

import skillchain


def main():
    ap = argparse.ArgumentParser(description="SB3 SAC on a skillchain stage env")
    ap.add_argument("--task", default="door")
    ap.add_argument("--stage", default="reach")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--eval-episodes", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    import torch
    from stable_baselines3 import SAC

    torch.set_num_threads(1)
    env = skillchain.make(args.task, stage=args.stage, seed=args.seed)
    model = SAC("MlpPolicy", env, policy_kwargs={"net_arch": [256, 256]}, batch_size=256, learning_starts=1000, seed=args.seed, verbose=0)
    t = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    train_s = time.perf_counter() - t

    test = skillchain.make(args.task, stage=args.stage)
    successes = 0
    for episode in range(args.eval_episodes):
        obs, _ = test.reset(seed=10_000 + episode)
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = test.step(action)
            if terminated or truncated:
                break
        successes += bool(info["success"])
    print(json.dumps({"task": args.task, "stage": args.stage, "env_steps": args.steps, "train_s": round(train_s, 1),
                      "train_env_steps_per_s": round(args.steps / train_s, 1),
                      "eval_success": successes / args.eval_episodes, "eval_episodes": args.eval_episodes}))


if __name__ == "__main__":
    main()

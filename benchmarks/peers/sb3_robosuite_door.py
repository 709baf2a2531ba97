"""Training throughput side by side: `skillchain bench train` on door reach against Stable-Baselines3 SAC on
robosuite's Door, both at 256 x 256, batch 256, one gradient update per env step, one CPU thread, timed
after the warm-up. Rounds alternate the two so that drift of the host hits both alike; each round's ratio
comes from the two measurements next to each other.

Needs its own Python environment (not part of the tests):

    python3 -m venv /tmp/peers && /tmp/peers/bin/pip install stable-baselines3==2.9.2 robosuite==1.5.2 torch
    /tmp/peers/bin/python benchmarks/peers/sb3_robosuite_door.py --json benchmarks/peers/sb3_robosuite_door.json
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def skillchain_rate(steps: int) -> float:
    cmd = [os.path.join(ROOT, "skillchain"), "bench", "train", "--task", "door", "--stage", "reach",
           "--steps", str(steps), "--threads", "1", "--json"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return float(json.loads(out.strip().splitlines()[-1])["train_env_steps_per_s"])


def sb3_rate(steps: int, warmup: int) -> float:
    import robosuite
    import torch
    from robosuite.wrappers import GymWrapper
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(1)
    env = GymWrapper(robosuite.make("Door", robots="Panda", has_renderer=False, has_offscreen_renderer=False,
                                    use_camera_obs=False, reward_shaping=True, control_freq=20, horizon=500))

    class Clock(BaseCallback):
        def __init__(self):
            super().__init__()
            self.t0 = None

        def _on_step(self) -> bool:
            if self.num_timesteps == warmup:
                self.t0 = time.perf_counter()
            return True

    clock = Clock()
    model = SAC("MlpPolicy", env, policy_kwargs={"net_arch": [256, 256]}, batch_size=256, learning_starts=warmup,
                train_freq=1, gradient_steps=1, buffer_size=100_000, device="cpu", seed=0, verbose=0)
    model.learn(total_timesteps=warmup + steps, callback=clock)
    elapsed = time.perf_counter() - clock.t0
    env.close()
    return steps / elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=600, help="timed env steps after the warm-up, each side")
    ap.add_argument("--warmup", type=int, default=1000, help="SB3's random steps before updates start")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args()
    rounds = []
    for i in range(args.rounds):
        ours = skillchain_rate(args.steps)
        peer = sb3_rate(args.steps, args.warmup)
        row = {"round": i + 1, "skillchain_env_steps_per_s": round(ours, 1), "sb3_robosuite_env_steps_per_s": round(peer, 1),
               "ratio": round(ours / peer, 2)}
        rounds.append(row)
        print(json.dumps(row), flush=True)
    out = {"machine": platform.processor() or platform.machine(), "steps": args.steps, "rounds": rounds,
           "median_ratio": round(statistics.median(r["ratio"] for r in rounds), 2)}
    print(json.dumps({"median_ratio": out["median_ratio"]}))
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(out, f, indent=2)
        os.replace(args.json + ".tmp", args.json)


if __name__ == "__main__":
    main()

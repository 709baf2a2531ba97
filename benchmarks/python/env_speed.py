"""Speed of the Python bindings, as ratios measured together in one run:

* overhead: the Rust env's own stepping rate (`_native.Env.bench_steps`, no Python in the loop) over the
  rate of `env.step` called from Python, on the same env with the same action (resets at episode ends);
* vector scaling: `VectorEnv(num_envs=2)` env steps/s over `VectorEnv(num_envs=1)` (whose one env does
  other work: its trajectory is sub-env 0's alone), and over the same work done serially: two single envs
  seeded as the vector env seeds its sub-envs, stepped in turn from Python with the same actions and the
  same next-step autoreset;
* robosuite's Gymnasium wrapper on the same task, when robosuite is importable (its own Python env).

Repetitions alternate the measured variants so that drift of the host hits them alike; the medians are
reported.

    .venv/bin/python benchmarks/python/env_speed.py --json benchmarks/python/env_speed.json
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

import skillchain

CASES = [("door", "reach"), ("stack", "reach"), ("nut-round", "reach-above"), ("nut-square", "reach-above")]
ROBOSUITE = {"door": "Door", "stack": "Stack", "nut-round": "NutAssemblyRound", "nut-square": "NutAssemblySquare"}


def python_rate(env, action, steps):
    env.reset(seed=0)
    t = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t)


def rust_rate(env, action, steps):
    env.reset(seed=0)
    return steps / env.unwrapped._env.bench_steps(steps, list(map(float, action)))


def vector_rate(vec, actions):
    vec.reset(seed=0)
    t = time.perf_counter()
    for a in actions:
        vec.step(a)
    return actions.shape[0] * vec.num_envs / (time.perf_counter() - t)


def serial_rate(envs, actions):
    """The vector env's work without its threads: env i reset with seed i, stepped with actions[:, i],
    reset instead of stepped on the call after its episode ended (Gymnasium's next-step autoreset)."""
    for i, env in enumerate(envs):
        env.reset(seed=i)
    done = [False] * len(envs)
    t = time.perf_counter()
    for a in actions:
        for i, env in enumerate(envs):
            if done[i]:
                env.reset()
                done[i] = False
            else:
                _, _, terminated, truncated, _ = env.step(a[i])
                done[i] = terminated or truncated
    return actions.shape[0] * len(envs) / (time.perf_counter() - t)


def robosuite_rate(task, steps):
    try:
        import robosuite
        from robosuite.wrappers import GymWrapper
    except ImportError:
        return None
    env = GymWrapper(robosuite.make(ROBOSUITE[task], robots="Panda", has_renderer=False, has_offscreen_renderer=False, use_camera_obs=False, control_freq=20, horizon=500))
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, np.float32)
    t = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--robosuite-steps", type=int, default=500)
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    action = rng.uniform(-0.3, 0.3, 8).astype(np.float32)
    rows = []
    for task, stage in CASES:
        env = skillchain.make(task, stage=stage)
        vec1 = skillchain.VectorEnv(task, stage, num_envs=1)
        vec2 = skillchain.VectorEnv(task, stage, num_envs=2)
        pair = [skillchain.make(task, stage=stage), skillchain.make(task, stage=stage)]
        runs = {"rust": [], "python": [], "vector1": [], "vector2": [], "serial2": []}
        for _ in range(args.repeats):
            runs["rust"].append(rust_rate(env, action, args.steps))
            runs["python"].append(python_rate(env, action, args.steps))
            runs["vector1"].append(vector_rate(vec1, rng.uniform(-1, 1, (args.steps, 1, 8)).astype(np.float32)))
            actions = rng.uniform(-1, 1, (args.steps // 2, 2, 8)).astype(np.float32)
            runs["vector2"].append(vector_rate(vec2, actions))
            runs["serial2"].append(serial_rate(pair, actions))
        med = {k: statistics.median(v) for k, v in runs.items()}
        robo = robosuite_rate(task, args.robosuite_steps)
        row = {
            "task": task, "stage": stage,
            "rust_steps_per_s": round(med["rust"], 1), "python_steps_per_s": round(med["python"], 1),
            "python_overhead": round(med["rust"] / med["python"] - 1.0, 4),
            "vector1_steps_per_s": round(med["vector1"], 1), "vector2_steps_per_s": round(med["vector2"], 1),
            "vector2_over_vector1": round(med["vector2"] / med["vector1"], 3),
            "serial2_steps_per_s": round(med["serial2"], 1),
            "vector2_over_serial2": round(med["vector2"] / med["serial2"], 3),
            "robosuite_gym_steps_per_s": None if robo is None else round(robo, 1),
            "python_over_robosuite": None if robo is None else round(med["python"] / robo, 2),
        }
        rows.append(row)
        print(json.dumps(row), flush=True)
    out = {"machine": platform.processor() or platform.machine(), "python": platform.python_version(), "steps": args.steps, "repeats": args.repeats, "rows": rows}
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(out, f, indent=2)
        import os
        os.replace(args.json + ".tmp", args.json)


if __name__ == "__main__":
    main()

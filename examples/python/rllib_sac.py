"""Ray RLlib SAC on a skillchain stage env with several env runners: the way from one machine to a cluster.

Not part of the test suite: Ray and torch install only when you run it:

    .venv/bin/pip install "ray[rllib]" torch
    .venv/bin/python examples/python/rllib_sac.py --task door --stage reach --env-runners 2 --iterations 5

On a multi-node Ray cluster the same script runs unchanged against the cluster:

    ray start --head --port=6379                  # on the head node
    ray start --address=<head-ip>:6379            # on every other node (each with this repo set up)
    .venv/bin/python examples/python/rllib_sac.py --address auto --env-runners 32

Every node needs the `skillchain` package (scripts/setup.sh builds it into .venv/); env runners build their
own envs, so a stage env's start states are built once per runner.

It prints one JSON line per training iteration and a final one with the env steps/s over the run.
"""
from __future__ import annotations

import argparse
import json
import time


def make_env(config):
    import skillchain

    return skillchain.make(config["task"], stage=config["stage"], pool_size=config.get("pool_size"))


def main():
    ap = argparse.ArgumentParser(description="RLlib SAC on a skillchain stage env")
    ap.add_argument("--task", default="door")
    ap.add_argument("--stage", default="reach")
    ap.add_argument("--env-runners", type=int, default=2)
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--address", default=None, help="Ray cluster address ('auto' for a running cluster)")
    args = ap.parse_args()

    import ray
    from ray.rllib.algorithms.sac import SACConfig
    from ray.tune.registry import register_env

    ray.init(address=args.address, include_dashboard=False, log_to_driver=False)
    register_env("skillchain-stage", make_env)
    config = (
        SACConfig()
        .environment("skillchain-stage", env_config={"task": args.task, "stage": args.stage})
        .env_runners(num_env_runners=args.env_runners, num_envs_per_env_runner=1, rollout_fragment_length=50)
        .training(train_batch_size_per_learner=256, num_steps_sampled_before_learning_starts=1000,
                  actor_lr=3e-4, critic_lr=3e-4, alpha_lr=3e-4, gamma=0.99)
        .rl_module(model_config={"fcnet_hiddens": [256, 256]})
        .learners(num_learners=0)
    )
    algo = config.build_algo()
    start = time.perf_counter()
    steps = 0
    for i in range(args.iterations):
        result = algo.train()
        steps = result["env_runners"]["num_env_steps_sampled_lifetime"]
        print(json.dumps({"iteration": i + 1, "env_steps": steps, "elapsed_s": round(time.perf_counter() - start, 1),
                          "episode_return_mean": result["env_runners"].get("episode_return_mean")}), flush=True)
    elapsed = time.perf_counter() - start
    print(json.dumps({"task": args.task, "stage": args.stage, "env_runners": args.env_runners, "env_steps": steps,
                      "seconds": round(elapsed, 1), "env_steps_per_s": round(steps / elapsed, 1)}))
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()

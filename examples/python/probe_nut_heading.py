"""Which way the held nut's handle points, and whether the assembly succeeds, by heading (RESULTS.md, square nut).

    .venv/bin/python examples/python/probe_nut_heading.py --task nut-square --policies DIR --actor FILE [--recipe FILE]

Runs the assembly actor (mean actions) on 60 hand-overs of the stage env's start pool (pool seed 5, reset
seeds 3000-3059) and prints per episode the handle's heading at the start and at step 60 (degrees, the
direction from the ring's centre to the handle in the table's plane; 180 = toward the robot's base), the
hand's and the nut's tilt at step 60 (degrees), the nut's distance from the peg's axis and height over its
origin (cm), and success; then the success rate and mean hand tilt by the heading at step 60.
"""
import argparse

import numpy as np
import skillchain

from probe_nut_yaw import HAND, NUT, PEG, QUAT, tilt_deg

# The nut tasks' Table-1 observation: the nut handle's position (the other slices: probe_nut_yaw.py).
HANDLE = slice(45, 48)


def heading_deg(obs):
    h = obs[HANDLE] - obs[NUT]
    return float(np.degrees(np.arctan2(h[1], h[0])))


def episode(env, actor, seed, at=60):
    obs, _ = env.reset(seed=seed)
    start, mark, success = heading_deg(obs), None, False
    for t in range(1, 301):
        obs, _, terminated, truncated, info = env.step(actor.act(obs))
        if mark is None and (t == at or terminated or truncated):
            d = obs[NUT] - obs[PEG]
            mark = (heading_deg(obs), tilt_deg(obs[HAND], down=True), tilt_deg(obs[QUAT]), np.hypot(d[0], d[1]) * 100, d[2] * 100)
        if terminated or truncated:
            success = bool(info.get("success"))
            break
    return (start,) + mark + (float(success),)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="nut-square")
    ap.add_argument("--policies", required=True, help="a run or policies directory holding the stages before the assembly")
    ap.add_argument("--recipe", default="paper", help="recipe name or file (its env and assembly reward)")
    ap.add_argument("--actor", required=True, help="the assembly's policy.safetensors")
    args = ap.parse_args()
    env = skillchain.make(args.task, stage="assemble", recipe=args.recipe, policies=args.policies, pool_size=60, pool_seed=5)
    actor = skillchain.load_policy(args.actor)
    rows = np.array([episode(env, actor, seed) for seed in range(3000, 3060)])
    for r in rows:
        print("heading %6.0f -> %6.0f  hand %3.0f  nut %3.0f  xy %5.1f  z %5.1f  success %d" % tuple(r))
    away, toward = np.abs(rows[:, 1]) < 45, np.abs(rows[:, 1]) > 135
    for name, m in [("toward the robot (|heading| > 135)", toward), ("along +-y", ~away & ~toward), ("away (|heading| < 45)", away)]:
        if m.any():
            print(f"{name}: {m.sum()} episodes, success {rows[m, 6].mean():.2f}, mean hand tilt {rows[m, 2].mean():.0f} deg")


if __name__ == "__main__":
    main()

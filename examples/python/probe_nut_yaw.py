"""Whether the wrist can turn a grasped square nut to its peg's yaw: a proportional law on joint 7 alone,
from the assembly's hand-overs; and where a trained assembly actor takes the nut (RESULTS.md, square nut).

    .venv/bin/python examples/python/probe_nut_yaw.py --policies DIR [--recipe FILE] [--gains 0 0.5 1 2]
    .venv/bin/python examples/python/probe_nut_yaw.py --policies DIR [--recipe FILE] --actor FILE

For each gain K it runs 20 assembly episodes from the stage env's start pool (pool seed 99) for 60 steps,
with every torque 0 except joint 7's, K * dyaw (clipped to [-1, 1]), where dyaw is the nut's yaw relative to
the peg modulo a quarter turn, read from the observation's nut quaternion. It prints the rms dyaw at the
start and after the 60 steps, and the mean return under the recipe's assembly reward. With `--actor` it
instead runs that actor (mean actions) for 12 episodes (pool seed 99, reset seeds 2000-2011) and prints,
every 50 steps (every 15 with `--every 15`), the nut's distance from the peg's axis (xy) and height over the
peg's origin (z), cm, its yaw relative to the peg modulo a quarter turn and its tilt, and the hand's tilt
(the grip site's z axis from straight down), degrees.
"""
import argparse

import numpy as np
import skillchain

# The nut tasks' Table-1 observation: the grip site's quaternion (w, x, y, z), the nut's position, its
# quaternion, the peg's position.
HAND, NUT, QUAT, PEG = slice(3, 7), slice(32, 35), slice(35, 39), slice(51, 54)


def yaw(q):
    w, x, y, z = q
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def tilt_deg(q, down=False):
    """The angle of the body's z axis from straight up (from straight down with `down`), degrees."""
    w, x, y, z = q
    cos = 1 - 2 * (x * x + y * y)
    return float(np.degrees(np.arccos(np.clip(-cos if down else cos, -1.0, 1.0))))


def modulo_quarter_turn(a):
    return (a + np.pi / 4) % (np.pi / 2) - np.pi / 4


def run(env, gain, episodes=20, steps=60):
    start, end, returns = [], [], []
    for seed in range(1000, 1000 + episodes):
        obs, _ = env.reset(seed=seed)
        start.append(modulo_quarter_turn(yaw(obs[QUAT])))
        total = 0.0
        for _ in range(steps):
            action = np.zeros(8, dtype=np.float32)
            action[6] = np.clip(gain * modulo_quarter_turn(yaw(obs[QUAT])), -1.0, 1.0)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            if terminated or truncated:
                break
        end.append(modulo_quarter_turn(yaw(obs[QUAT])))
        returns.append(total)
    rms = lambda v: float(np.degrees(np.sqrt(np.mean(np.square(v)))))
    return rms(start), rms(end), float(np.mean(returns))


def trace(env, actor, episodes=12, every=50):
    for seed in range(2000, 2000 + episodes):
        obs, _ = env.reset(seed=seed)
        marks = []
        for t in range(1, 301):
            obs, _, terminated, truncated, info = env.step(actor.act(obs))
            if t % every == 0 or terminated or truncated:
                d = obs[NUT] - obs[PEG]
                marks.append(f"t{t}: xy {np.hypot(d[0], d[1]) * 100:4.1f} z {d[2] * 100:5.1f} "
                             f"yaw {np.degrees(modulo_quarter_turn(yaw(obs[QUAT]))):5.1f} tilt {tilt_deg(obs[QUAT]):3.0f} "
                             f"hand {tilt_deg(obs[HAND], down=True):3.0f}")
            if terminated or truncated:
                break
        end = next((k for k in ("success", "object_lost", "unstable") if info.get(k)), "end" if terminated else "")
        print(f"reset seed {seed}{f' ({end})' if end else ''}: " + " | ".join(marks))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policies", required=True, help="a run or policies directory holding the stages before the assembly")
    ap.add_argument("--recipe", default="paper", help="recipe name or file (its env and assembly reward)")
    ap.add_argument("--gains", type=float, nargs="+", default=[0.0, 0.5, 1.0, 2.0])
    ap.add_argument("--actor", help="an assembly policy.safetensors to trace instead of the joint-7 law")
    ap.add_argument("--every", type=int, default=50, help="with --actor: steps between printed states")
    ap.add_argument("--task", default="nut-square", help="nut-square, or nut-round to trace its actor (its yaw column then means nothing)")
    args = ap.parse_args()
    pool = 30 if args.actor else 20
    env = skillchain.make(args.task, stage="assemble", recipe=args.recipe, policies=args.policies, pool_size=pool, pool_seed=99)
    if args.actor:
        return trace(env, skillchain.load_policy(args.actor), every=args.every)
    for gain in args.gains:
        s, e, r = run(env, gain)
        print(f"K = {gain}: rms dyaw {s:.1f} deg at the start, {e:.1f} deg after 60 steps; mean return {r:.1f}")


if __name__ == "__main__":
    main()

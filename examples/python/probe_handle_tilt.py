"""How much the shipped square-nut reach-handle tips the nut, and how much less it does when steered further
out along the handle (RESULTS.md, square nut).

    .venv/bin/python examples/python/probe_handle_tilt.py [--task nut-square] [--states 60] [--policies DIR]

For each distinct start state of the reach-handle's pool (the shipped earlier stages' hand-overs, pool seed
11) it runs the reach-handle actor (mean actions) until the stage's own success or its horizon, and reads the
nut's tilt from the observation. With `shift` > 0 the actor sees the handle `shift` metres further out along
the line from the nut's centre through the handle site, so it goes there; an episode then ends when the
grip site is inside Eq. 19's box around that point.
"""
import argparse

import numpy as np
import skillchain

# Table-1 observation layout of the nut tasks.
EE, NUT, QUAT, HANDLE, EE_HANDLE = slice(0, 3), slice(32, 35), slice(35, 39), slice(45, 48), slice(48, 51)
SUCCESS_SQ = np.array([1.25e-4, 1.25e-4, 1.75e-4])
PAD_CLEAR_X = 0.04375 + 0.009  # ring's outer face + half a pad's width, in the nut frame, m


def rotation(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def tilt_deg(q):
    return float(np.degrees(np.arccos(np.clip(rotation(q)[2, 2], -1.0, 1.0))))


def shifted(obs, shift, scale=10.0):
    o = obs.copy()
    u = o[HANDLE][:2] - o[NUT][:2]
    o[HANDLE.start:HANDLE.start + 2] += shift * u / np.linalg.norm(u)
    o[EE_HANDLE] = (o[EE] - o[HANDLE]) * scale
    return o


def episode(env, actor, seed, shift):
    obs, _ = env.reset(seed=seed)
    start, min_x = tilt_deg(obs[QUAT]), 1.0
    for _ in range(300):
        obs, _, terminated, truncated, _ = env.step(actor.act(shifted(obs, shift)))
        local = rotation(obs[QUAT]).T @ (obs[EE] - obs[NUT])
        if local[2] < 0.025 and abs(local[1]) < 0.05:
            min_x = min(min_x, local[0])
        arrived = terminated if shift == 0.0 else np.all((obs[EE] - shifted(obs, shift)[HANDLE]) ** 2 < SUCCESS_SQ)
        if arrived or truncated:
            break
    return obs[NUT].round(5).tobytes(), tilt_deg(obs[QUAT]) - start, min_x


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="nut-square")
    ap.add_argument("--states", type=int, default=60)
    ap.add_argument("--shifts", type=float, nargs="+", default=[0.0, 0.0075, 0.012])
    ap.add_argument("--policies", help="a run or policies directory (default policies/<task>/paper)")
    args = ap.parse_args()
    policies = args.policies or f"policies/{args.task}/paper"
    actor = skillchain.load_policy(f"{policies}/reach-handle/policy.safetensors")
    env = skillchain.make(args.task, stage="reach-handle", policies=policies, pool_size=args.states, pool_seed=11)
    for shift in args.shifts:
        seen, rows = set(), []
        for seed in range(1000, 1000 + 4 * args.states):
            key, tilt, min_x = episode(env, actor, seed, shift)
            if key not in seen:
                seen.add(key)
                rows.append((tilt, min_x))
        tilt, min_x = np.array(rows).T
        over = min_x < PAD_CLEAR_X
        print(f"shift {shift * 1000:4.1f} mm: {len(rows)} states, tilted > 5 deg {np.mean(tilt > 5):.2f}, "
              f"> 10 deg {np.mean(tilt > 10):.2f}; a pad over the ring in {over.sum()}: mean tilt "
              f"{tilt[over].mean() if over.any() else 0:.1f} deg, else {tilt[~over].mean() if (~over).any() else 0:.1f} deg")


if __name__ == "__main__":
    main()

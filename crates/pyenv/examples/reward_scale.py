"""The size of the rewards a learner sees, for choosing a reward scale.

    python crates/pyenv/examples/reward_scale.py [--envs 32] [--episodes 1]

Plays ``--episodes`` episodes in each of ``--envs`` seeded environments twice, with the
heuristic's teams: once with the heuristic's own flight (a zero residual on the prior) and once
with uniformly random raw actions. Prints, for each, the selected AUVs' per-slice reward (mean
and the 5th and 95th percentiles), their reward summed over a slot, and the central AUV's
R_global per slot.
"""

import argparse

import numpy as np

import hmappo_env


def play(policy: str, envs: int, episodes: int, seed: int) -> dict:
    prior = "heuristic" if policy == "heuristic" else "none"
    vec = hmappo_env.VecEnv(num_envs=envs, seed=seed, central="heuristic", prior=prior)
    _, _, active = vec.reset()
    rng = np.random.default_rng(seed)
    team = np.zeros((envs, vec.num_auvs), bool)
    slice_rewards, slot_sums, high = [], [], []
    running = np.zeros((envs, vec.num_auvs))
    finished = np.zeros(envs, int)
    while finished.min() < episodes:
        if policy == "heuristic":
            actions = np.zeros((envs, vec.num_auvs, 4), np.float32)
        else:
            actions = rng.uniform(-1, 1, (envs, vec.num_auvs, 4)).astype(np.float32)
        out = vec.step(team, actions)
        counting = finished < episodes
        flying = active[:, 1:] & counting[:, None]
        slice_rewards.extend(out.rewards[:, 1:][flying].tolist())
        running += np.where(flying, out.rewards[:, 1:], 0.0)
        ended = (out.slot_end > 0) & counting
        for k in np.flatnonzero(ended):
            slot_sums.extend(running[k][running[k] != 0.0].tolist())
            high.append(float(out.rewards[k, 0]))
        running[ended] = 0.0
        finished += out.done
        active = out.active
    return {"slice": np.array(slice_rewards), "slot": np.array(slot_sums), "high": np.array(high)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--episodes", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"{'AUV flight':<10} {'per slice: mean':>16} {'p5':>8} {'p95':>8} {'per slot: mean':>15} {'R_global: mean':>15} {'p5':>8} {'p95':>8}")
    for policy in ("heuristic", "random"):
        r = play(policy, args.envs, args.episodes, args.seed)
        s, h = r["slice"], r["high"]
        print(
            f"{policy:<10} {s.mean():>16.2f} {np.percentile(s, 5):>8.2f} {np.percentile(s, 95):>8.2f} "
            f"{r['slot'].mean():>15.1f} {h.mean():>15.2f} {np.percentile(h, 5):>8.2f} {np.percentile(h, 95):>8.2f}"
        )


if __name__ == "__main__":
    main()

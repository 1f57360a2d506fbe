"""Random teams against the whole fleet and the heuristic, through the PettingZoo API.

Run from the repository's root after `pip install ./crates/pyenv`:

    python crates/pyenv/examples/random_teams.py --episodes 5

The AUVs fly straight at their sub-targets at 1.5 m/s over the ground (thrust compensates the
observed current), whisper (P_min) while moving and scanning, and upload at a fixed raw power; the central AUV either sends a random team or everyone.
The third row is the simulator's own heuristic (`env.heuristic_actions()`: its teams, the same
flight, and uploads sharing the covert budget at Eve), the baseline of `hmappo eval`.
Prints the mean cooperation efficiency eta = coverage / T_task per slot, the completion ratio and
the covert fraction, over the same seeded episodes for each.
"""

import argparse

import numpy as np

import hmappo_env

# Columns of an AUV's observation, by name (hmappo_env.layout).
_COL = {name: i for i, name in enumerate(hmappo_env.OBS_FEATURES["auv"])}
DIST_TO_SUBTARGET = _COL["dist_to_subtarget"]  # / 100 m
CURRENT = [_COL["current_x"], _COL["current_y"], _COL["current_z"]]  # / 1 m/s
DIR_TO_SUBTARGET = [_COL["dir_to_subtarget_x"], _COL["dir_to_subtarget_y"], _COL["dir_to_subtarget_z"]]  # unit vector
MOVING, UPLOADING = _COL["phase_moving"], _COL["phase_uploading"]
SLICE_S, V_MAX_MPS, CRUISE_MPS = 2.0, 5.0, 1.5  # the paper config's slice and top speed


def auv_action(obs: np.ndarray, upload_power: float) -> np.ndarray:
    """Cruise at the sub-target (slowing for the last slice); raw power -1 (P_min) until
    uploading, then `upload_power`."""
    direction = obs[DIR_TO_SUBTARGET].astype(np.float64)
    dist_m = 100.0 * float(obs[DIST_TO_SUBTARGET])
    ground = np.zeros(3)
    norm = np.linalg.norm(direction)
    if obs[MOVING] > 0.5 and norm > 1e-6:
        ground = direction / norm * min(CRUISE_MPS, dist_m / SLICE_S)
    thrust = np.clip((ground - obs[CURRENT]) / V_MAX_MPS, -1.0, 1.0)
    power = upload_power if obs[UPLOADING] > 0.5 else -1.0
    return np.array([power, *thrust], dtype=np.float32)


def scripted(choose_team, upload_power: float):
    """The policy that sends `choose_team()` and flies every AUV by `auv_action`."""

    def policy(env, obs) -> dict:
        actions = {"central": choose_team()}
        for agent in env.agents[1:]:
            actions[agent] = auv_action(obs[agent], upload_power)
        return actions

    return policy


def play(env, seed: int, policy) -> list[dict]:
    """One episode with `policy(env, obs)` giving each step's actions; returns every slot's outcome."""
    obs, infos = env.reset(seed=seed)
    slots = []
    while env.agents:
        obs, _, _, _, infos = env.step(policy(env, obs))
        info = infos["central"]
        if info["slot_end"]:
            slots.append({f: info[f"slot_{f}"] for f in hmappo_env.SLOT_FIELDS})
    return slots


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="a TOML config (default: the built-in paper config)")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--upload-power", type=float, default=0.5, help="raw power in [-1, 1] while uploading")
    args = parser.parse_args()
    env = hmappo_env.parallel_env(config=args.config)
    n = env.num_auvs
    rng = np.random.default_rng(args.seed)

    def random_team():
        team = np.zeros(n, dtype=np.int8)
        while not team.any():
            team = (rng.random(n) < 0.5).astype(np.int8)
        return team

    policies = {
        "random teams": scripted(random_team, args.upload_power),
        "whole fleet": scripted(lambda: np.ones(n, dtype=np.int8), args.upload_power),
        "heuristic": lambda env, _obs: env.heuristic_actions(),
    }
    print(f"{'central AUV':<14} {'eta (1/s)':>10} {'completion':>11} {'covert':>7} {'team':>5}")
    for name, policy in policies.items():
        slots = [s for e in range(args.episodes) for s in play(env, args.seed + e, policy)]
        mean = {k: np.mean([s[k] for s in slots]) for k in ("efficiency_per_s", "completion_ratio", "covert_fraction", "selected")}
        print(
            f"{name:<14} {mean['efficiency_per_s']:>10.3e} {mean['completion_ratio']:>11.3f} "
            f"{mean['covert_fraction']:>7.3f} {mean['selected']:>5.2f}"
        )


if __name__ == "__main__":
    main()

"""Shared helpers of the Python tests."""

from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[3]
PAPER = REPO / "configs" / "paper.toml"


def random_rollout(env, seed, steps=None, action_seed=0, p_select=0.5):
    """Plays `env` (a ParallelEnv) from `seed` with seeded random actions for every live agent;
    each AUV joins a team with probability `p_select`. Returns the list of
    (obs, rewards, terminations, infos) and the actions it sent."""
    rng = np.random.default_rng(action_seed)
    obs, infos = env.reset(seed=seed)
    record, sent = [(obs, None, None, infos)], []
    n = env.num_auvs
    while env.agents and (steps is None or len(sent) < steps):
        actions = {"central": (rng.random(n) < p_select).astype(np.int8)}
        for i in range(n):
            actions[f"auv_{i}"] = rng.uniform(-1, 1, 4).astype(np.float32)
        sent.append(actions)
        obs, rew, term, trunc, infos = env.step(actions)
        record.append((obs, rew, term, infos))
    return record, sent


def slot_of(info):
    """The slot outcome in an agent's info as a dict of SLOT_FIELDS, or None if no slot ended."""
    if info["slot_end"] == 0:
        return None
    return {k[len("slot_"):]: v for k, v in info.items() if k.startswith("slot_") and k != "slot_end"}

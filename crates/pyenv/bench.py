"""VecEnv throughput from Python against the Rust env's, measured in the same run.

    python crates/pyenv/bench.py [--hmappo target/release/hmappo] [--envs 64] [--json]

Runs `hmappo bench --json` (the one-core figure of the Rust slice loop: 5 AUVs, all selected,
no policy) and then drives a VecEnv of `--envs` environments from Python on one core, with random
raw actions drawn by numpy every step and every AUV selected, so both count the same work:
agent-slices, one per selected AUV per slice step (selection steps count none but take their
time). Each figure is the median of `--repetitions` timed runs after a warm-up. A second Python
line uses random teams (each AUV with probability 1/2) for scale.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import hmappo_env

REPO = Path(__file__).resolve().parents[2]


def rust_rate(hmappo: Path) -> float:
    """The one-core environment throughput that `hmappo bench` reports, agent-slices/s."""
    if not hmappo.exists():
        sys.exit(f"{hmappo}: not found; build it with `cargo build --release` or pass --hmappo")
    out = subprocess.run([str(hmappo), "bench", "--json"], check=True, capture_output=True, text=True)
    return float(json.loads(out.stdout)["env_agent_slices_per_s"])


def python_rate(num_envs: int, seconds: float, repetitions: int, p_select: float) -> float:
    """Agent-slices/s of a VecEnv driven from Python with random actions."""
    vec = hmappo_env.VecEnv(num_envs=num_envs, seed=0)
    _, _, active = vec.reset()
    rng = np.random.default_rng(0)
    n = vec.num_auvs
    everyone = np.ones((num_envs, n), dtype=bool)

    def run(duration: float) -> float:
        nonlocal active
        slices = 0
        start = time.perf_counter()
        while (elapsed := time.perf_counter() - start) < duration:
            for _ in range(100):
                sel = everyone if p_select >= 1.0 else rng.random((num_envs, n), dtype=np.float32) < p_select
                actions = rng.random((num_envs, n, 4), dtype=np.float32) * 2.0 - 1.0
                slices += int(np.count_nonzero(active[:, 1:]))
                active = vec.step(sel, actions).active
        return slices / elapsed

    run(seconds / 2)  # warm-up
    return float(np.median([run(seconds) for _ in range(repetitions)]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmappo", type=Path, default=REPO / "target" / "release" / "hmappo")
    parser.add_argument("--envs", type=int, default=64)
    parser.add_argument("--seconds", type=float, default=2.0, help="per timed repetition")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, inherited by hmappo
    rust = rust_rate(args.hmappo)
    full = python_rate(args.envs, args.seconds, args.repetitions, 1.0)
    random_teams = python_rate(args.envs, args.seconds, args.repetitions, 0.5)
    doc = {
        "rust_env_agent_slices_per_s": rust,
        "vecenv_agent_slices_per_s": full,
        "vecenv_share_of_rust": full / rust,
        "vecenv_random_teams_agent_slices_per_s": random_teams,
        "num_envs": args.envs,
    }
    if args.json:
        print(json.dumps(doc))
        return
    print(f"Rust env, one core (hmappo bench):          {rust:.3e} agent-slices/s")
    print(f"VecEnv x{args.envs} from Python, one core, all AUVs: {full:.3e} agent-slices/s ({full / rust:.0%} of Rust)")
    print(f"VecEnv x{args.envs} from Python, random teams:       {random_teams:.3e} agent-slices/s")


if __name__ == "__main__":
    main()

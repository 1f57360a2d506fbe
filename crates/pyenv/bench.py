"""VecEnv throughput from Python against the Rust env's, measured in the same run.

    python crates/pyenv/bench.py [--hmappo target/release/hmappo] [--envs 64] [--json]

Takes the one-core figure of the Rust slice loop from `hmappo bench --json` (5 AUVs, all
selected, no policy) and drives a VecEnv of `--envs` environments from Python on one core, with
random raw actions drawn by numpy every step and every AUV selected, so both count the same work:
agent-slices, one per selected AUV per slice step (selection steps count none but take their
time). The two alternate, `--repetitions` rounds of one Rust and one Python measurement each, so
that a machine whose speed drifts (a shared VM) affects both alike; the share printed is the
median of the rounds' ratios. Each Python measurement is, like `hmappo bench`'s, the median of 7 timed batches
of `--seconds`. A last line uses random teams (each AUV with probability 1/2).

    python crates/pyenv/bench.py --torchrl [--envs 32]

measures `hmappo_env.torchrl` instead (needs the torchrl extra): its env of `--envs`
environments driven by `step_and_maybe_reset` with random actions drawn by torch (random teams,
each AUV with probability 1/2, and random raw actions), against the VecEnv of as many
environments driven by numpy with the same random workload, alternating as above; both count
the selected AUVs' slices. It also times one step of the TorchRL env, and of the same env whose
`_step` returns a prepared output without stepping anything: TorchRL's own work per step.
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
    cmd = [str(hmappo), "bench", "--json", "--repetitions", "1", "--threads", "1"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return float(json.loads(out.stdout)["env_agent_slices_per_s"])


class TimedLoop:
    """A workload timed as `hmappo bench` times its own: `step()` runs one step and returns the
    agent-slices it counted; `rate` is the median of timed batches."""

    steps = 0

    def step(self) -> int:
        raise NotImplementedError

    def rate(self, seconds: float, batches: int = 7) -> float:
        """Agent-slices per second: the median of `batches` timed batches of about `seconds`
        each."""
        return float(np.median([self.batch(seconds) for _ in range(batches)]))

    def batch(self, seconds: float) -> float:
        """Agent-slices per second over about `seconds`."""
        slices = 0
        start = time.perf_counter()
        while (elapsed := time.perf_counter() - start) < seconds:
            for _ in range(20):
                slices += self.step()
                self.steps += 1
        return slices / elapsed

    def step_us(self, seconds: float) -> float:
        """Microseconds per step over about `seconds`."""
        before, start = self.steps, time.perf_counter()
        self.batch(seconds)
        return (time.perf_counter() - start) / (self.steps - before) * 1e6


class PythonLoop(TimedLoop):
    """A VecEnv driven from Python with random actions drawn by numpy."""

    def __init__(self, num_envs: int, p_select: float):
        self.vec = hmappo_env.VecEnv(num_envs=num_envs, seed=0)
        _, _, self.active = self.vec.reset()
        self.rng = np.random.default_rng(0)
        self.shape = (num_envs, self.vec.num_auvs)
        self.p_select = p_select
        self.everyone = np.ones(self.shape, dtype=bool)

    def step(self) -> int:
        if self.p_select >= 1.0:
            sel = self.everyone
        else:
            sel = self.rng.random(self.shape, dtype=np.float32) < self.p_select
        actions = self.rng.random((*self.shape, 4), dtype=np.float32) * 2.0 - 1.0
        slices = int(np.count_nonzero(self.active[:, 1:]))
        self.active = self.vec.step(sel, actions).active
        return slices


class TorchRLLoop(TimedLoop):
    """`hmappo_env.torchrl`'s env driven as TorchRL drives it, with random actions from torch.
    With `null`, the env's `_step` returns one prepared step's outputs without stepping
    anything: what is left is TorchRL's own work per step."""

    def __init__(self, num_envs: int, null: bool = False):
        import torch
        from hmappo_env.torchrl import HmappoTorchEnv

        self.torch = torch
        torch.manual_seed(0)
        self.env = HmappoTorchEnv(num_envs=num_envs, seed=0)
        self.td = self.env.reset()
        self.shape = (num_envs, self.env.num_auvs)
        if null:
            prepared = self.env._step(self.env.rand_action(self.td.clone()))
            self.env._step = lambda _td: prepared.clone(False)

    def step(self) -> int:
        torch, (k, n) = self.torch, self.shape
        self.td.set(("auv", "action"), torch.rand(k, n, 4) * 2.0 - 1.0)
        self.td.set(("central", "action"), (torch.rand(k, 1, n) < 0.5).to(torch.int8))
        slices = int(self.td["auv", "mask"].sum())
        _, self.td = self.env.step_and_maybe_reset(self.td)
        return slices


def torchrl_main(args) -> None:
    """The `--torchrl` comparison (see the module documentation)."""
    import torch

    torch.set_num_threads(1)
    vec, trl, null = PythonLoop(args.envs, 0.5), TorchRLLoop(args.envs), TorchRLLoop(args.envs, null=True)
    vec.batch(0.5), trl.batch(0.5), null.batch(0.5)  # warm-up
    vec_rates, trl_rates, shares, vec_us, trl_us, null_us = [], [], [], [], [], []
    for _ in range(args.repetitions):
        vec_rates.append(vec.rate(args.seconds))
        trl_rates.append(trl.rate(args.seconds))
        shares.append(trl_rates[-1] / vec_rates[-1])
        vec_us.append(vec.step_us(args.seconds))
        trl_us.append(trl.step_us(args.seconds))
        null_us.append(null.step_us(args.seconds))
    doc = {
        "vecenv_agent_slices_per_s": float(np.median(vec_rates)),
        "torchrl_agent_slices_per_s": float(np.median(trl_rates)),
        "torchrl_share_of_vecenv": float(np.median(shares)),
        "torchrl_share_of_vecenv_per_round": shares,
        "vecenv_step_us": float(np.median(vec_us)),
        "torchrl_step_us": float(np.median(trl_us)),
        "torchrl_null_step_us": float(np.median(null_us)),
        "num_envs": args.envs,
    }
    if args.json:
        print(json.dumps(doc))
        return
    print(f"VecEnv x{args.envs}, random teams and actions (numpy), median: {doc['vecenv_agent_slices_per_s']:.3e} agent-slices/s")
    print(f"hmappo_env.torchrl x{args.envs}, the same (torch), median:    {doc['torchrl_agent_slices_per_s']:.3e} agent-slices/s")
    print(f"torchrl share of VecEnv, median of the rounds: {doc['torchrl_share_of_vecenv']:.0%} "
          f"(rounds: {', '.join(f'{x:.0%}' for x in shares)})")
    print(f"one step of the VecEnv: {doc['vecenv_step_us']:.0f} us; of the torchrl env: {doc['torchrl_step_us']:.0f} us; "
          f"of the same env with a _step that "
          f"steps nothing (TorchRL's own work): {doc['torchrl_null_step_us']:.0f} us")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hmappo", type=Path, default=REPO / "target" / "release" / "hmappo")
    parser.add_argument("--envs", type=int, default=None, help="environments K (64; 32 with --torchrl)")
    parser.add_argument("--seconds", type=float, default=0.3, help="per timed batch (7 per measurement)")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.add_argument("--torchrl", action="store_true", help="hmappo_env.torchrl against the VecEnv")
    parser.add_argument("--core", type=int, default=None, help="the core to pin to (default: the lowest allowed)")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        core = min(os.sched_getaffinity(0)) if args.core is None else args.core
        os.sched_setaffinity(0, {core})  # one core, inherited by hmappo
    if args.torchrl:
        args.envs = args.envs or 32
        torchrl_main(args)
        return
    args.envs = args.envs or 64
    full, teams = PythonLoop(args.envs, 1.0), PythonLoop(args.envs, 0.5)
    full.batch(1.0)  # warm-up
    rust, python, shares = [], [], []
    for _ in range(args.repetitions):
        rust.append(rust_rate(args.hmappo))
        python.append(full.rate(args.seconds))
        shares.append(python[-1] / rust[-1])
    random_teams = float(np.median([teams.rate(args.seconds) for _ in range(args.repetitions)]))
    doc = {
        "rust_env_agent_slices_per_s": float(np.median(rust)),
        "vecenv_agent_slices_per_s": float(np.median(python)),
        "vecenv_share_of_rust": float(np.median(shares)),
        "vecenv_share_of_rust_per_round": shares,
        "vecenv_random_teams_agent_slices_per_s": random_teams,
        "num_envs": args.envs,
    }
    if args.json:
        print(json.dumps(doc))
        return
    print(f"Rust env, one core (hmappo bench), median:   {doc['rust_env_agent_slices_per_s']:.3e} agent-slices/s")
    print(f"VecEnv x{args.envs} from Python, all AUVs, median: {doc['vecenv_agent_slices_per_s']:.3e} agent-slices/s")
    print(f"VecEnv share of Rust, median of the rounds: {doc['vecenv_share_of_rust']:.0%} "
          f"(rounds: {', '.join(f'{x:.0%}' for x in shares)})")
    print(f"VecEnv x{args.envs} from Python, random teams:  {random_teams:.3e} agent-slices/s")


if __name__ == "__main__":
    main()

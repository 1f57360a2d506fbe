#!/usr/bin/env python3
"""Summaries over seeds for the README, from files that hmappo writes.

    scripts/seeds.py eval runs/paper-seeds/eval.json
        per learner (hmappo_1..k, maddpg_1..m) the mean over seeds of each metric's per-seed
        mean, with a Student-t 95 % interval over seeds; the baselines as they are.
    scripts/seeds.py convergence runs/paper-seed1 [runs/paper-seed2 ...]
        per run and level (high_reward, low_reward): the change of the 200-episode moving
        average over the last 400 episodes (its value at the end minus its value 400 episodes
        earlier), as a share of its rise since the first 200 episodes (its value at the end
        minus that of episodes 0-199). Also the check's noise floor: the spread of the
        per-episode rewards over the last 400 episodes, and the probability that a learner
        which no longer changed, with that spread, would pass the 10 % check (the normal
        approximation of the difference of two independent 200-episode means); the last
        line is the product over every check printed, the chance of passing them all.

Only the standard library is used.
"""

import csv
import json
import math
import re
import statistics
import sys
from pathlib import Path

# t quantile 0.975 for 1..10 degrees of freedom.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228]
METRICS = ["efficiency", "completion_ratio", "covertness", "task_efficiency", "selected_mean",
           "arrival_ratio", "task_time_s"]


def mean_ci(xs):
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return m, float("nan")
    t = T975[min(len(xs) - 1, len(T975)) - 1]
    return m, t * statistics.stdev(xs) / len(xs) ** 0.5


def eval_summary(path):
    methods = json.loads(Path(path).read_text())["methods"]
    groups = {}
    for name, metrics in methods.items():
        base = re.sub(r"_\d+$", "", name)
        groups.setdefault(base, []).append(metrics)
    print("method seeds " + " ".join(METRICS))
    for base, runs in sorted(groups.items()):
        cells = []
        for m in METRICS:
            mean, ci = mean_ci([r[m]["mean"] for r in runs])
            cells.append(f"{mean:.4g}" if len(runs) < 2 else f"{mean:.4g}±{ci:.2g}")
        per_seed = " ".join(f"{r['efficiency']['mean']:.4g}" for r in runs)
        print(f"{base} {len(runs)} " + " ".join(cells) + f"  (η per seed: {per_seed})")


def moving_average(xs, window):
    return [statistics.fmean(xs[i - window:i]) for i in range(window, len(xs) + 1)]


def noise_floor(xs, rise, window, tail):
    """The check's noise floor: the spread of the last `tail` per-episode rewards, and
    P(|A - B| < 0.1 |rise|) for two independent means of `window` episodes with that spread,
    the chance that a learner which no longer changed passes."""
    spread = statistics.pstdev(xs[-tail:])
    sd_diff = spread * math.sqrt(2.0 / window)
    if sd_diff == 0.0:
        # Noiseless: a stopped learner changes by exactly 0, which passes unless nothing rose.
        return spread, 1.0 if rise != 0 else 0.0
    return spread, math.erf(0.1 * abs(rise) / (sd_diff * math.sqrt(2.0)))


def convergence(runs, window=200, tail=400):
    print("run level first_200 change_last_400 rise_since_first_200 share spread_last_400 "
          "p_pass_if_stopped")
    p_all = 1.0
    for run in runs:
        rows = list(csv.DictReader(open(Path(run) / "metrics.csv")))
        for level in ["high_reward", "low_reward"]:
            xs = [float(r[level]) for r in rows]
            ma = moving_average(xs, window)
            change = ma[-1] - ma[-1 - tail]
            rise = ma[-1] - ma[0]
            share = abs(change) / abs(rise) if rise != 0 else float("inf")
            spread, p_pass = noise_floor(xs, rise, window, tail)
            p_all *= p_pass
            print(f"{run} {level} {ma[0]:.4g} {change:.4g} {rise:.4g} {share:.3f} "
                  f"{spread:.3f} {p_pass:.3f}")
    print(f"all checks: p_pass_if_stopped {p_all:.3g}")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("eval", "convergence"):
        sys.exit(__doc__)
    if sys.argv[1] == "eval":
        eval_summary(sys.argv[2])
    else:
        convergence(sys.argv[2:])

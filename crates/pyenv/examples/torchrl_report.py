"""Writes the TorchRL example's results into the package README, from the committed JSON files.

    python crates/pyenv/examples/torchrl_report.py [--check]

Reads every ``crates/pyenv/results/torchrl/*.json`` (the ``--json`` output of ``torchrl_mappo.py``, one
run each) and replaces the table between the README's ``<!-- torchrl-example:begin -->`` and
``<!-- torchrl-example:end -->`` markers. With ``--check`` it only says whether the README is up
to date (exit 1 if not).
"""

import argparse
import json
import sys
from pathlib import Path

from readme_section import replace_section

REPO = Path(__file__).resolve().parents[3]
RESULTS = REPO / "crates" / "pyenv" / "results" / "torchrl"


def scenario(run: dict) -> str:
    parts = [run.get("config") or "paper"] + [f"{k}={v}" for k, v in sorted(run.get("overrides", {}).items())]
    return ", ".join(f"`{p}`" for p in parts)


def command(run: dict) -> str:
    price = run.get("energy_price_per_kj")
    price_flag = "" if price is None else f" --energy-price {price}"
    sets = "".join(f" --set {k}={json.dumps(v).replace(' ', '')}" for k, v in sorted(run.get("overrides", {}).items()))
    return f"taskset -c 0 python crates/pyenv/examples/torchrl_mappo.py --seed {run['seed']}{price_flag}{sets} --json"


def table(runs: list[dict]) -> str:
    rows = [
        "| scenario | seed | heuristic η | untrained, greedy | trained, greedy | ratio | training | best validation at |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        best = max(r["validations"], key=lambda v: v["eta"])
        rows.append(
            f"| {scenario(r)} | {r['seed']} | {r['heuristic_eta']:.3e} | {r['untrained_eta']:.3e} "
            f"| {r['learned_eta']:.3e} | **{r['ratio_to_heuristic']:.3f}** | {r['train_seconds'] / 60:.1f} min, "
            f"{r['iterations']} iterations | {best['seconds'] / 60:.1f} min |"
        )
    commands = list(dict.fromkeys(command(r) for r in runs))
    ratios = [r["ratio_to_heuristic"] for r in runs]
    lines = [
        "Each row is one run of `torchrl_mappo.py` with its defaults (500 iterations, on one core;",
        "its command names the envs' energy price), η in 1/s over the 32 evaluation episodes, the",
        "ratio the trained greedy policy's η over the heuristic's, the training time that of this",
        "machine (2 vCPUs; a rerun here gives the same numbers, not the same duration);",
        "`python crates/pyenv/examples/torchrl_report.py` writes this table from",
        "`crates/pyenv/results/torchrl/`. The runs:",
        "",
        "```sh",
        *commands,
        "```",
        "",
        *rows,
        "",
        f"The trained greedy policy's η is {min(ratios):.3f} to {max(ratios):.3f} times the heuristic's "
        f"over these {len(runs)} runs, after at most {max(r['train_seconds'] for r in runs) / 60:.1f} "
        "minutes of training.",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    runs = [json.loads(p.read_text()) for p in sorted(RESULTS.glob("*.json"))]
    runs.sort(key=lambda r: (bool(r.get("overrides")), scenario(r), r["seed"]))
    if not runs:
        sys.exit(f"{RESULTS}: no results")
    replace_section("torchrl-example", table(runs), args.check)

if __name__ == "__main__":
    main()

"""Writes the BenchMARL results into the package README, from the committed JSON files.

    python crates/pyenv/examples/benchmarl_report.py [--check]

Reads every ``crates/pyenv/results/benchmarl/*.json`` (the ``--out`` of ``benchmarl_run.py``, one
run each) and replaces the table between the README's ``<!-- benchmarl:begin -->`` and
``<!-- benchmarl:end -->`` markers. With ``--check`` it only says whether the README is up to
date (exit 1 if not).
"""

import argparse
import json
import shlex
import textwrap
import sys
from pathlib import Path

from readme_section import replace_section

REPO = Path(__file__).resolve().parents[3]
RESULTS = REPO / "crates" / "pyenv" / "results" / "benchmarl"
WIDTH = 96  # the README's prose lines
MIXED = sorted((REPO / "docs" / "results").glob("paper-mixed-seed*-eval.json"))  # hmappo eval's levels swapped


def command(run: dict) -> str:
    """The ``benchmarl_run.py`` command line of a run, from its JSON."""
    task = run["task"].split("/", 1)[1]
    flags = [f"--algorithm {run['algorithm']}", f"--task {task}", f"--seed {run['seed']}", f"--frames {run['frames']}"]
    flags += [f"--{key.replace('_', '-')} {run[key]}" for key in ("val_every", "val_episodes") if key in run]
    flags.append(f"--threads {run['threads']}")
    for option in ("set", "algo_set", "model_set", "task_set"):
        flag = "--" + option.replace("_", "-")
        flags += [f"{flag} " + shlex.quote(f"{k}={_literal(v)}") for k, v in sorted(run.get(option, {}).items())]
    out = f"--out crates/pyenv/results/benchmarl/{run['algorithm']}-{task}-s{run['seed']}.json"
    return " ".join(["python crates/pyenv/examples/benchmarl_run.py", *flags, out])


def _fill(text: str) -> str:
    return textwrap.fill(text, WIDTH, break_on_hyphens=False, break_long_words=False)


def _literal(value) -> str:
    """A value as ``--set KEY=VALUE`` takes it (a string as it is, anything else as a literal)."""
    return value if isinstance(value, str) else json.dumps(value).replace(" ", "")


def hmappo_low_level() -> str:
    """The sentence on hmappo's own AUVs flying the heuristic's teams, from the committed
    evaluations of the paper runs (``hmappo eval --baselines heuristic-teams``)."""
    shares, episodes = [], set()
    for path in MIXED:
        doc = json.loads(path.read_text())
        methods = doc["methods"]
        shares.append(methods["heuristic-teams"]["efficiency"]["mean"] / methods["heuristic"]["efficiency"]["mean"])
        episodes.add((doc["episodes"], doc["seed"]))
    if not shares:
        return ""
    (n, seed), = episodes
    return (
        f"Beside them, hmappo's own H-MAPPO (the Rust learner, `configs/paper.toml`, the heuristic as "
        f"prior), its AUVs flying the heuristic's teams as here: {min(shares):.3f} to {max(shares):.3f} "
        f"of the heuristic's η over its {len(shares)} paper seeds ({n} evaluation episodes from seed "
        f"{seed}, `hmappo eval --baselines heuristic-teams`, `docs/results/paper-mixed-seed*-eval.json`; "
        "other episodes than these, the same ratio)."
    )


def summary(runs: list[dict]) -> str:
    """One sentence per task: each algorithm's share of the heuristic's η over its seeds and its
    longest training time."""
    sentences = []
    for task in dict.fromkeys(r["task"] for r in runs):
        parts = []
        for algorithm in dict.fromkeys(r["algorithm"] for r in runs if r["task"] == task):
            mine = [r for r in runs if r["task"] == task and r["algorithm"] == algorithm]
            shares = [r["share_of_heuristic"] for r in mine]
            span = f"{shares[0]:.3f}" if len(shares) == 1 else f"{min(shares):.3f} to {max(shares):.3f}"
            seeds = "1 seed" if len(mine) == 1 else f"{len(mine)} seeds"
            minutes = max(r["train_minutes"] for r in mine)
            parts.append(f"{algorithm.upper()} {span} ({seeds}, at most {minutes:.1f} min)")
        prior = runs[[r["task"] for r in runs].index(task)]["task_config"]["prior"]
        sentences.append(f"`{task}` (prior: {prior}): " + ", ".join(parts) + ".")
    return "The trained policies' share of the heuristic's η, by task: " + " ".join(sentences)


def table(runs: list[dict]) -> str:
    rows = [
        "| algorithm | task (prior) | seed | frames | training | heuristic η | η | share of the heuristic |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        prior = r["task_config"]["prior"]
        rows.append(
            f"| {r['algorithm'].upper()} | `{r['task']}` ({prior}) | {r['seed']} | {r['frames']:,} "
            f"| {r['train_minutes']:.1f} min, {r['threads']} thread | {r['heuristic_eta_per_s']:.3e} "
            f"| {r['eta_per_s']:.3e} | **{r['share_of_heuristic']:.3f}** |"
        )
    episodes = sorted({(r["eval_episodes"], r["eval_seed"]) for r in runs})
    intro = (
        "Each row is one run of `benchmarl_run.py`: BenchMARL's own defaults for the experiment, the "
        "algorithm and the MLPs but what its command sets, the task's yaml from this package, the "
        "budget in frames (AUV-steps collected); η in 1/s of the trained policy's deterministic "
        "actions and of the heuristic on the same "
        + " and ".join(f"{n} evaluation episodes from seed {s}" for n, s in episodes)
        + "; training time on this machine (2 vCPUs). `python crates/pyenv/examples/benchmarl_report.py` "
        "writes this table from `crates/pyenv/results/benchmarl/`. The runs:"
    )
    lines = [
        _fill(intro),
        "",
        "```sh",
        *dict.fromkeys(command(r) for r in runs),
        "```",
        "",
        *rows,
        "",
        _fill(summary(runs)),
        "",
        _fill(hmappo_low_level()),
    ]
    return "\n".join(lines).rstrip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    runs = [json.loads(p.read_text()) for p in sorted(RESULTS.glob("*.json"))]
    if not runs:
        sys.exit(f"{RESULTS}: no results")
    runs.sort(key=lambda r: (r["task"], r["algorithm"], r["seed"]))
    replace_section("benchmarl", table(runs), args.check)


if __name__ == "__main__":
    main()

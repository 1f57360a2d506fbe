#!/usr/bin/env python3
"""Hyper-parameter search for hmappo on Optuna (docs/TUNING.md).

    scripts/tune.py run --space scripts/tune/space-scratch.toml \\
        --storage sqlite:///runs/tune/scratch.db --study scratch \\
        --scenario configs/paper.toml --scenario configs/scenarios/n7-eve-corner-eps0.02.toml \\
        --overlay configs/paper-scratch.toml --seeds 1,2 --trials 40 [--set KEY=VALUE ...] \\
        [--eval-episodes 100] [--eval-seed 777] [--min-covert 0.99]
    scripts/tune.py report --storage sqlite:///runs/tune/scratch.db --study scratch [--out FILE]

Each trial draws one value per parameter of the space file, then for every scenario and seed
trains `hmappo train --config SCENARIO --overlay ... --seed S --set ...` in a run folder of its own and
evaluates it with `hmappo eval --baselines heuristic --json` on fixed episodes. Its value is the
mean over those runs of H-MAPPO's cooperation efficiency as a share of the heuristic's on the
same episodes (1.0: the heuristic's level; --baseline names another, e.g. rationed). While a run trains, each new row of its evals.csv
(the greedy policy against the heuristic on the run's own evaluation episodes) is reported to
Optuna, whose median pruner stops a trial that trails the others at the same point.

The study lives in the storage (an SQLite file, or any RDB URL Optuna takes, which several
machines or Slurm array tasks can share): `run` again with the same --study continues it until
--trials trials have finished. `report` lists the best trials, the parameters' importances and
the --set line that reproduces each trial.

With --min-covert X, a trial is feasible only when every run's covert share is at least X: the
sampler (Optuna's constrained TPE) learns where the feasible region lies, and the report ranks
the feasible trials first. Without it the objective alone decides, and a learner may buy η with
breaches.

Needs Optuna (scripts/requirements-tune.txt) and a built hmappo binary; nothing else of the
project needs Python.
"""

import argparse
import csv
import json
import math
import subprocess
import sys
import time
import tomllib
import warnings
from pathlib import Path

import optuna

ROOT = Path(__file__).resolve().parent.parent
INPUT_ERROR = 2  # hmappo's exit code for bad input


class InputError(Exception):
    """Bad input to the tuner or to hmappo: the study stops, naming it."""


# ---------------------------------------------------------------------------------------------
# The search space


def load_space(path):
    """The space file's parameters: {dotted key: spec}, each spec checked."""
    try:
        doc = tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise InputError(f"--space {path}: {e}") from e
    params = doc.get("params")
    if not isinstance(params, dict) or not params:
        raise InputError(f"--space {path}: no [params.\"KEY\"] table")
    for key, spec in params.items():
        check_spec(path, key, spec)
    return params


def check_spec(path, key, spec):
    """Refuses a parameter spec that Optuna cannot sample, naming the key and the reason."""
    where = f"--space {path}: params.\"{key}\""
    kind = spec.get("type")
    if kind in ("float", "int"):
        low, high = spec.get("low"), spec.get("high")
        if not isinstance(low, (int, float)) or not isinstance(high, (int, float)):
            raise InputError(f"{where}: a {kind} needs numbers low and high")
        if not low < high:
            raise InputError(f"{where}: low ({low}) must be below high ({high})")
        if spec.get("log") and low <= 0:
            raise InputError(f"{where}: a log scale needs low > 0")
    elif kind == "categorical":
        choices = spec.get("choices")
        if not isinstance(choices, list) or len(choices) < 2:
            raise InputError(f"{where}: a categorical needs at least two choices")
    else:
        raise InputError(f"{where}: type must be float, int or categorical, got {kind!r}")


def suggest(trial, params):
    """One value per parameter, drawn by the trial: {dotted key: value}."""
    drawn = {}
    for key, spec in params.items():
        kind = spec["type"]
        if kind == "float":
            drawn[key] = trial.suggest_float(key, spec["low"], spec["high"], log=spec.get("log", False))
        elif kind == "int":
            drawn[key] = trial.suggest_int(key, int(spec["low"]), int(spec["high"]), log=spec.get("log", False))
        else:
            drawn[key] = trial.suggest_categorical(key, spec["choices"])
    return drawn


def set_value(value):
    """A value as `hmappo --set` reads it (a TOML value; strings quoted)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def set_line(params):
    """The --set flags that reproduce `params`, as one shell line."""
    return " ".join(f"--set {k}='{set_value(v)}'" for k, v in sorted(params.items()))


# ---------------------------------------------------------------------------------------------
# One trial


def hmappo(args, *argv, capture=True):
    """Runs the hmappo binary; an InputError on exit code 2, a RuntimeError on any other failure."""
    done = subprocess.run([args.hmappo, *argv], capture_output=capture, text=True)
    if done.returncode == INPUT_ERROR:
        raise InputError(f"hmappo {argv[0]}: {done.stderr.strip()}")
    if done.returncode != 0:
        raise RuntimeError(f"hmappo {argv[0]} exited {done.returncode}: {done.stderr.strip()[-2000:]}")
    return done.stdout


def eval_points(run):
    """H-MAPPO's η as a share of the heuristic's at each row of the run's evals.csv so far."""
    path = Path(run) / "evals.csv"
    if not path.exists():
        return []
    with path.open() as f:
        rows = list(csv.DictReader(f))
    shares = []
    for row in rows:
        try:
            eta, heur = float(row["efficiency"]), float(row["heuristic_efficiency"])
        except (KeyError, ValueError):
            continue  # a row being written
        if heur > 0 and math.isfinite(eta):
            shares.append(eta / heur)
    return shares


def train(args, trial, run, scenario, seed, sets, reported, curve_ends):
    """Trains one run, reporting its evaluation points as they appear; prunes the trial when the
    pruner says so (the training is stopped). `reported` counts the trial's points so far (the
    pruner's step); `curve_ends` holds the last evals.csv share of each of the trial's earlier
    runs, to which this run's last one is appended. Each point reported is their running mean
    (shares of the heuristic's η on the runs' own evaluation episodes, whatever --baseline)."""
    cmd = [args.hmappo, "train", "--config", scenario, "--seed", str(seed), "--out", str(run),
           "--threads", str(args.threads)]
    for f in args.overlay:
        cmd += ["--overlay", f]
    for s in args.set + sets:
        cmd += ["--set", s]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seen = 0
    while True:
        code = proc.poll()
        points = eval_points(run)
        for share in points[seen:]:
            trial.report(sum(curve_ends + [share]) / (len(curve_ends) + 1), reported[0])
            reported[0] += 1
            if trial.should_prune():
                proc.terminate()
                proc.wait()
                raise optuna.TrialPruned()
        seen = len(points)
        if code is not None:
            break
        time.sleep(0.5)
    err = proc.stderr.read()
    if code == INPUT_ERROR:
        raise InputError(f"hmappo train: {err.strip()}")
    if code != 0:
        raise RuntimeError(f"hmappo train exited {code}: {err.strip()[-2000:]}")
    if points:
        curve_ends.append(points[-1])


def evaluate(args, run):
    """H-MAPPO's η over the --baseline's (the heuristic's by default) on the study's fixed
    evaluation episodes, with H-MAPPO's completion and covert share."""
    out = hmappo(args, "eval", "--checkpoint", str(run), "--baselines", args.baseline,
                 "--episodes", str(args.eval_episodes), "--seed", str(args.eval_seed), "--json",
                 "--out", str(Path(run) / "tune-eval"))
    methods = json.loads(out)["methods"]
    mean = lambda m, k: methods[m][k]["mean"]
    return {
        "share": mean("hmappo", "efficiency") / mean(args.baseline, "efficiency"),
        "completion": mean("hmappo", "completion_ratio"),
        "covertness": mean("hmappo", "covertness"),
    }


CONSTRAINT = "constraint"


def covert_violation(args, results):
    """Optuna's constraint value (feasible when ≤ 0): how far the least covert run falls below
    --min-covert; 0 without it."""
    if args.min_covert is None:
        return [0.0]
    return [args.min_covert - min(r["covertness"] for r in results)]


def constraint_of(trial):
    """A trial's constraint for the sampler (a trial of a study without --min-covert has none:
    feasible)."""
    return trial.user_attrs.get(CONSTRAINT, [0.0])


def feasible(trial):
    return all(c <= 0 for c in constraint_of(trial))


def objective(args, params):
    """The trial's value: the mean share of the --baseline's η over every scenario and seed."""

    def run_trial(trial):
        drawn = suggest(trial, params)
        sets = [f"{k}={set_value(v)}" for k, v in drawn.items()]
        trial.set_user_attr("set_line", set_line(drawn))
        # Infeasible until measured: a pruned or failed trial never shows its covert share.
        trial.set_user_attr(CONSTRAINT, [0.0] if args.min_covert is None else [1.0])
        folder = Path(args.runs) / args.study / f"trial-{trial.number:04d}"
        reported, curve_ends, results = [0], [], []
        for scenario in args.scenario:
            for seed in args.seeds:
                run = folder / f"{Path(scenario).stem}-seed{seed}"
                train(args, trial, run, scenario, seed, sets, reported, curve_ends)
                results.append({"scenario": scenario, "seed": seed, **evaluate(args, run)})
        trial.set_user_attr("runs", results)
        for k in ("completion", "covertness"):
            trial.set_user_attr(k, sum(r[k] for r in results) / len(results))
        trial.set_user_attr(CONSTRAINT, covert_violation(args, results))
        return sum(r["share"] for r in results) / len(results)

    return run_trial


def run(args):
    params = load_space(args.space)
    first = first_params(params, args.first)
    if args.storage.startswith("sqlite:///"):
        Path(args.storage.removeprefix("sqlite:///")).parent.mkdir(parents=True, exist_ok=True)
    for scenario in args.scenario:
        if not Path(scenario).is_file():
            raise InputError(f"--scenario {scenario}: no such file")
    for overlay in args.overlay:
        if not Path(overlay).is_file():
            raise InputError(f"--overlay {overlay}: no such file")
    with warnings.catch_warnings():
        # Optuna 5 deprecates constraints_func for Trial.set_constraint, which a trial may set only
        # once (here a trial is infeasible until measured); Optuna 4 has only the former.
        warnings.filterwarnings("ignore", message=".*constraints_func.*", category=FutureWarning)
        sampler = optuna.samplers.TPESampler(seed=args.sampler_seed, constraints_func=constraint_of)
    study = optuna.create_study(
        storage=args.storage,
        study_name=args.study,
        direction="maximize",
        load_if_exists=True,
        sampler=sampler,
        pruner=optuna.pruners.MedianPruner(
            n_startup_trials=args.startup_trials, n_warmup_steps=args.warmup_points
        ),
    )
    for key, value, flag in (("baseline", args.baseline, "--baseline"),
                             ("min_covert", args.min_covert, "--min-covert")):
        if key not in study.user_attrs:
            study.set_user_attr(key, value)
        elif study.user_attrs[key] != value:
            raise InputError(f"{flag} {value}: study {args.study} was run with {study.user_attrs[key]}")
    if first:
        # A known setting as the next trial (the rest of the space drawn as usual), once per study.
        study.enqueue_trial(first, skip_if_exists=True)
    done = [t for t in study.trials if t.state in (optuna.trial.TrialState.COMPLETE,
                                                   optuna.trial.TrialState.PRUNED)]
    left = args.trials - len(done)
    if left <= 0:
        print(f"study {args.study}: {len(done)} trials finished already (--trials {args.trials})")
        return
    finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    # Other processes may work on the same study: stop when the study, not this process, has
    # finished --trials trials.
    enough = optuna.study.MaxTrialsCallback(args.trials, states=finished)
    study.optimize(objective(args, params), n_trials=left, catch=(RuntimeError,), callbacks=[enough])
    print(report(study, args.top))


def first_params(params, pairs):
    """--first KEY=VALUE pairs as {key: value}, each key in the space and each value in its range."""
    first = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or key not in params:
            raise InputError(f"--first {pair}: KEY must be one of the space's parameters ({', '.join(params)})")
        spec = params[key]
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        if spec["type"] == "categorical":
            ok = value in spec["choices"]
        else:
            ok = isinstance(value, (int, float)) and spec["low"] <= value <= spec["high"]
        if not ok:
            raise InputError(f"--first {pair}: outside the space's range for {key}")
        first[key] = value
    return first


# ---------------------------------------------------------------------------------------------
# The report


def report(study, top):
    """Markdown: the best trials with their --set lines, the parameters' importances, the counts."""
    states = optuna.trial.TrialState
    complete = [t for t in study.trials if t.state == states.COMPLETE]
    lines = [f"# Study `{study.study_name}`", ""]
    counts = {s.name.lower(): sum(t.state == s for t in study.trials) for s in states}
    lines.append(", ".join(f"{n} {k}" for k, n in counts.items() if n) or "no trials")
    floor = study.user_attrs.get("min_covert")
    lines += ["", "## Best trials", ""]
    if floor is not None:
        lines += [f"Feasible trials (every run's covert share ≥ {floor}) first, then the others.", ""]
    lines += [f"| trial | η / {study.user_attrs.get('baseline', 'heuristic')} | completion | covert share | feasible | --set |",
              "|---|---|---|---|---|---|"]
    for t in sorted(complete, key=lambda t: (feasible(t), t.value), reverse=True)[:top]:
        lines.append(f"| {t.number} | {t.value:.3f} | {t.user_attrs.get('completion', float('nan')):.3f} "
                     f"| {t.user_attrs.get('covertness', float('nan')):.3f} | {'yes' if feasible(t) else 'no'} "
                     f"| `{t.user_attrs.get('set_line', '')}` |")
    lines += ["", "## Parameter importances", ""]
    try:
        importances = optuna.importance.get_param_importances(study)
        lines += [f"- `{k}`: {v:.3f}" for k, v in importances.items()]
    except (ValueError, RuntimeError) as e:
        lines.append(f"not computed: {e}")
    return "\n".join(lines) + "\n"


def report_command(args):
    try:
        study = optuna.load_study(study_name=args.study, storage=args.storage)
    except KeyError as e:
        raise InputError(f"--study {args.study}: not in {args.storage}") from e
    text = report(study, args.top)
    if args.out:
        Path(args.out).write_text(text)
    else:
        print(text, end="")


# ---------------------------------------------------------------------------------------------
# The command line


def seeds(text):
    try:
        out = [int(s) for s in text.split(",") if s]
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of seeds: {text}") from e
    if not out:
        raise argparse.ArgumentTypeError("no seed given")
    return out


def positive(text):
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {n}")
    return n


def parser():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run (or continue) a study")
    r.add_argument("--space", required=True, help="the search space, a TOML file of [params.\"KEY\"] tables")
    r.add_argument("--scenario", action="append", required=True,
                   help="a config file to train on; repeat for several (each trial trains on all)")
    r.add_argument("--seeds", type=seeds, default=[1, 2], help="training seeds per scenario [1,2]")
    r.add_argument("--trials", type=positive, required=True, help="finished trials the study should reach")
    r.add_argument("--overlay", action="append", default=[], metavar="FILE",
                   help="a recipe applied to every scenario, as hmappo's --overlay (e.g. configs/paper-scratch.toml); repeatable")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a setting fixed for every trial (e.g. train.episodes=4000); repeatable")
    r.add_argument("--first", action="append", default=[], metavar="KEY=VALUE",
                   help="a value of the space's KEY for a trial run before the sampler's own, e.g. a "
                        "known good setting; repeatable, enqueued once per study")
    r.add_argument("--eval-episodes", type=positive, default=100, help="evaluation episodes per run [100]")
    r.add_argument("--eval-seed", type=int, default=777, help="seed of the evaluation episodes [777]")
    r.add_argument("--baseline", default="heuristic",
                   help="the hmappo eval baseline the share is of, e.g. rationed [heuristic]; "
                        "pruning compares shares of the heuristic's (evals.csv) either way")
    r.add_argument("--min-covert", type=float, default=None, metavar="X",
                   help="a trial is feasible only when every run's covert share is ≥ X (a constraint of the sampler)")
    r.add_argument("--runs", default="runs/tune", help="where the trials' run folders go [runs/tune]")
    r.add_argument("--threads", type=positive, default=1, help="threads per training [1]")
    r.add_argument("--sampler-seed", type=int, default=0,
                   help="seed of Optuna's TPE sampler; give each process of one study its own [0]")
    r.add_argument("--startup-trials", type=int, default=5, help="trials before the pruner prunes [5]")
    r.add_argument("--warmup-points", type=int, default=10,
                   help="evaluation points of a trial before it may be pruned (its first run's "
                        "early points say little) [10]")
    for q in (r, sub.add_parser("report", help="the best trials and the parameters' importances")):
        q.add_argument("--storage", required=True, help="the study's storage, e.g. sqlite:///runs/tune/study.db")
        q.add_argument("--study", required=True, help="the study's name")
        q.add_argument("--top", type=positive, default=10, help="best trials listed [10]")
    sub.choices["report"].add_argument("--out", help="write the report here instead of stdout")
    r.add_argument("--hmappo", default=str(ROOT / "target" / "release" / "hmappo"),
                   help="the hmappo binary [target/release/hmappo]")
    return p


def main():
    args = parser().parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        if args.command == "run":
            if not Path(args.hmappo).is_file():
                raise InputError(f"--hmappo {args.hmappo}: no such file (cargo build --release)")
            run(args)
        else:
            report_command(args)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(INPUT_ERROR)


if __name__ == "__main__":
    main()

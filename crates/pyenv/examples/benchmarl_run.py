"""One BenchMARL experiment on an hmappo task, then its policy and the heuristic on the same
seeded evaluation episodes; prints (or writes) one JSON document.

Run from the repository's root after ``pip install "./crates/pyenv[benchmarl]"``:

    python crates/pyenv/examples/benchmarl_run.py --algorithm mappo --task paper --frames 600000

The experiment is BenchMARL's, from its own yaml (``ExperimentConfig``, the algorithm's config,
``MlpConfig`` for actor and critic) with the task's yaml from this package and the package's two
callbacks (``EtaLog``, ``StartAtPrior``); ``--frames`` sets its
budget (AUV-steps collected: each environment step is N rows) and ``--set KEY=VALUE`` any other
field of ``ExperimentConfig``. After training, the policy flies ``--eval-episodes`` episodes from
``--eval-seed`` with deterministic actions, and the heuristic flies the same ones.
``--threads`` sets torch's threads (1: the one-core runs of the package README's table).
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
import time
from pathlib import Path

import torch
from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig
from benchmarl.experiment import Experiment, ExperimentConfig
from benchmarl.models import MlpConfig

from hmappo_env.benchmarl import AuvRowsEnv, EtaLog, HmappoTask, StartAtPrior, evaluate

ALGORITHMS = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}


def parse_set(text: str) -> tuple[str, object]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"--set {text!r}: expected KEY=VALUE")
    try:
        return key, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        return key, value


def experiment_config(args) -> ExperimentConfig:
    cfg = ExperimentConfig.get_from_yaml()
    cfg.max_n_frames = args.frames
    cfg.loggers = ["csv"]
    cfg.save_folder = str(args.save_folder)
    cfg.evaluation_episodes = args.val_episodes
    cfg.evaluation_interval = args.val_every
    cfg.checkpoint_at_end = True
    for key, value in args.set:
        if not hasattr(cfg, key):
            sys.exit(f"--set {key}: not a field of BenchMARL's ExperimentConfig")
        setattr(cfg, key, value)
    return cfg


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algorithm", choices=sorted(ALGORITHMS), default="mappo")
    parser.add_argument("--task", choices=[t.name.lower() for t in HmappoTask if t is not HmappoTask.SCENARIO],
                        default="paper")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frames", type=int, default=600_000, help="BenchMARL's max_n_frames (AUV-steps)")
    parser.add_argument("--val-every", type=int, default=120_000, help="BenchMARL's evaluation_interval (frames)")
    parser.add_argument("--val-episodes", type=int, default=8, help="BenchMARL's evaluation_episodes")
    parser.add_argument("--eval-episodes", type=int, default=32)
    parser.add_argument("--eval-seed", type=int, default=777)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--save-folder", type=Path, default=Path("runs/benchmarl"))
    parser.add_argument("--set", type=parse_set, action="append", default=[], metavar="KEY=VALUE",
                        help="a field of BenchMARL's ExperimentConfig")
    parser.add_argument("--algo-set", type=parse_set, action="append", default=[], metavar="KEY=VALUE",
                        help="a field of the algorithm's config (scale_mapping=biased_softplus_0.5, …)")
    parser.add_argument("--model-set", type=parse_set, action="append", default=[], metavar="KEY=VALUE",
                        help="a field of the actor's and the critic's MlpConfig (num_cells=[64,64], …)")
    parser.add_argument("--task-set", type=parse_set, action="append", default=[], metavar="KEY=VALUE",
                        help="a field of the task's config, or overrides.FIELD for a scenario field")
    parser.add_argument("--out", type=Path, help="write the JSON document here (default: print it)")
    args = parser.parse_args()
    if args.frames <= 0 or args.eval_episodes <= 0 or args.threads <= 0:
        sys.exit("--frames, --eval-episodes and --threads must be > 0")
    torch.set_num_threads(args.threads)
    args.save_folder.mkdir(parents=True, exist_ok=True)

    task = HmappoTask[args.task.upper()].get_from_yaml()
    for key, value in args.task_set:
        scope, _, field = key.rpartition(".")
        if scope == "overrides":
            task.config["overrides"] = {**task.config.get("overrides", {}), field: value}
        elif not scope and key in task.config:
            task.config[key] = value
        else:
            sys.exit(f"--task-set {key}: not a field of the task's config ({', '.join(task.config)}) nor overrides.FIELD")
    algorithm = ALGORITHMS[args.algorithm].get_from_yaml()
    for key, value in args.algo_set:
        if not hasattr(algorithm, key):
            sys.exit(f"--algo-set {key}: not a field of {type(algorithm).__name__}")
        setattr(algorithm, key, value)
    models = [MlpConfig.get_from_yaml(), MlpConfig.get_from_yaml()]  # the actor's, the critic's
    for key, value in args.model_set:
        if not hasattr(models[0], key):
            sys.exit(f"--model-set {key}: not a field of MlpConfig")
        for model in models:
            setattr(model, key, value)
    experiment = Experiment(
        task=task,
        algorithm_config=algorithm,
        model_config=models[0],
        critic_model_config=models[1],
        seed=args.seed,
        config=experiment_config(args),
        callbacks=[EtaLog(), StartAtPrior()],
    )
    start = time.perf_counter()
    experiment.run()
    minutes = (time.perf_counter() - start) / 60

    def episodes() -> AuvRowsEnv:
        return task.get_env_fun(args.eval_episodes, True, args.eval_seed, "cpu")()

    learned, heuristic = evaluate(episodes(), experiment.policy), evaluate(episodes())
    doc = {
        "algorithm": args.algorithm,
        "task": f"hmappo/{args.task}",
        "task_config": task.config,
        "seed": args.seed,
        "frames": args.frames,
        "val_every": args.val_every,
        "val_episodes": args.val_episodes,
        "train_minutes": round(minutes, 2),
        "threads": args.threads,
        "eval_episodes": args.eval_episodes,
        "eval_seed": args.eval_seed,
        "eta_per_s": learned,
        "heuristic_eta_per_s": heuristic,
        "share_of_heuristic": learned / heuristic,
        "folder": str(experiment.folder_name),
        "benchmarl_defaults": "ExperimentConfig, algorithm config and MlpConfig from BenchMARL's yaml",
        "set": dict(args.set),
        "algo_set": dict(args.algo_set),
        "task_set": dict(args.task_set),
        "model_set": dict(args.model_set),
    }
    text = json.dumps(doc, indent=2)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()

"""The ``python -m hmappo_env.benchmarl`` command line: BenchMARL's hydra CLI with the hmappo
tasks registered (:mod:`hmappo_env.benchmarl.register`), their yaml on hydra's search path, and
two callbacks: :class:`~hmappo_env.benchmarl.eta.EtaLog` and
:class:`~hmappo_env.benchmarl.prior.StartAtPrior`."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from typing import List

import benchmarl

from hmappo_env.benchmarl.eta import EtaLog
from hmappo_env.benchmarl.prior import StartAtPrior
from hmappo_env.benchmarl.register import register
from hmappo_env.benchmarl.task import CONF_DIR

__all__ = ["main"]

BENCHMARL_CONF = Path(benchmarl.__file__).parent / "conf"


def default_overrides(argv: List[str]) -> List[str]:
    """Overrides added before the user's ``argv``: BenchMARL's experiment yaml logs to csv and
    wandb, and wandb is not among its requirements, so without wandb installed (and no
    ``experiment.loggers`` given) the run logs to csv alone rather than failing at setup."""
    if any(arg.startswith("experiment.loggers=") for arg in argv):
        return []
    if importlib.util.find_spec("wandb") is not None:
        return []
    print("hmappo_env.benchmarl: wandb is not installed; logging to csv (experiment.loggers=[csv])", file=sys.stderr)
    return ["experiment.loggers=[csv]"]


def main(argv: List[str]) -> int:
    """Runs the experiment hydra's overrides ``argv`` describe; returns the exit status."""
    import hydra
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import DictConfig, OmegaConf

    from benchmarl.hydra_config import load_experiment_from_hydra

    register()

    @hydra.main(version_base=None, config_path=str(BENCHMARL_CONF), config_name="config")
    def run(cfg: DictConfig) -> None:
        choices = HydraConfig.get().runtime.choices
        print(f"\nAlgorithm: {choices.algorithm}, Task: {choices.task}\n")
        print(OmegaConf.to_yaml(cfg))
        experiment = load_experiment_from_hydra(cfg, task_name=choices.task, callbacks=[EtaLog(), StartAtPrior()])
        experiment.run()

    sys.argv = [sys.argv[0], *default_overrides(argv), *argv, f"hydra.searchpath=[file://{CONF_DIR}]"]
    run()
    return 0

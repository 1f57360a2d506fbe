"""hmappo as a BenchMARL task (the ``benchmarl`` extra: ``pip install "./crates/pyenv[benchmarl]"``).

- ``python -m hmappo_env.benchmarl algorithm=mappo task=hmappo/paper`` -- BenchMARL's command
  line with the hmappo tasks (``hmappo/paper``, ``hmappo/scenario task.config=FILE``);
- :class:`HmappoTask` -- the task enum for BenchMARL's ``Experiment``
  (``HmappoTask.PAPER.get_from_yaml()``); importing this package registers it with BenchMARL;
- :class:`AuvRowsEnv` -- the env BenchMARL trains on, one row per AUV, and :class:`ActiveRows`,
  the replay-buffer transform that keeps the AUV-steps that act;
- :func:`evaluate`, :class:`EtaLog` -- eta on seeded episodes, and at BenchMARL's evaluations;
- :class:`StartAtPrior` -- the callback that makes an untrained policy fly the heuristic.
"""

try:
    import benchmarl  # noqa: F401
except ImportError as missing:
    raise ImportError(
        "hmappo_env.benchmarl needs the benchmarl extra: pip install './crates/pyenv[benchmarl]'"
    ) from missing

from hmappo_env.benchmarl.active import ActiveRows
from hmappo_env.benchmarl.eta import EtaLog, evaluate, rollout_eta
from hmappo_env.benchmarl.prior import StartAtPrior
from hmappo_env.benchmarl.register import register
from hmappo_env.benchmarl.rows import AuvRowsEnv
from hmappo_env.benchmarl.task import HmappoTask, HmappoTaskClass, TaskConfig

register()

__all__ = [
    "ActiveRows",
    "AuvRowsEnv",
    "EtaLog",
    "HmappoTask",
    "HmappoTaskClass",
    "StartAtPrior",
    "TaskConfig",
    "evaluate",
    "register",
    "rollout_eta",
]

"""Covert cooperative AUV target detection (the hmappo simulator) for Python.

- :func:`parallel_env` -- a PettingZoo ``ParallelEnv`` with agents ``"central"`` and
  ``"auv_0"`` ... ``"auv_{N-1}"``.
- :class:`VecEnv` -- K environments stepped in Rust, numpy arrays in and out.
- :mod:`hmappo_env.torchrl` -- a batched TorchRL ``EnvBase`` (needs the ``torchrl`` extra:
  ``pip install "./crates/pyenv[torchrl]"``; imported on its own, not by this package).
- :mod:`hmappo_env.layout` -- the names of every observation column, the action layout.

Both run the simulator that ``hmappo train`` runs (the ``uwsim`` crate), from the same config
files. How the slot/slice timescales map onto steps is explained in :mod:`hmappo_env.parallel`.
"""

from hmappo_env._core import ACTION_DIM, LOW_OBS_DIM, SLOT_FIELDS
from hmappo_env.layout import (
    ACTION_FEATURES,
    AUV_FEATURES,
    OBS_FEATURES,
    SLOT_END_CODES,
    central_features,
)
from hmappo_env.parallel import HmappoParallelEnv, parallel_env
from hmappo_env.vector import VecEnv, VecStep

__all__ = [
    "ACTION_DIM",
    "ACTION_FEATURES",
    "AUV_FEATURES",
    "LOW_OBS_DIM",
    "OBS_FEATURES",
    "SLOT_END_CODES",
    "SLOT_FIELDS",
    "central_features",
    "HmappoParallelEnv",
    "VecEnv",
    "VecStep",
    "parallel_env",
]

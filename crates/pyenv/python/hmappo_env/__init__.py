"""Covert cooperative AUV target detection (the hmappo simulator) for Python.

- :func:`parallel_env` -- a PettingZoo ``ParallelEnv`` with agents ``"central"`` and
  ``"auv_0"`` ... ``"auv_{N-1}"``.
- :class:`VecEnv` -- K environments stepped in Rust, numpy arrays in and out.

Both run the simulator that ``hmappo train`` runs (the ``uwsim`` crate), from the same config
files. How the slot/slice timescales map onto steps is explained in :mod:`hmappo_env.parallel`.
"""

from hmappo_env._core import ACTION_DIM, LOW_OBS_DIM, SLOT_FIELDS
from hmappo_env.parallel import HmappoParallelEnv, parallel_env
from hmappo_env.vector import VecEnv, VecStep

__all__ = [
    "ACTION_DIM",
    "LOW_OBS_DIM",
    "SLOT_FIELDS",
    "HmappoParallelEnv",
    "VecEnv",
    "VecStep",
    "parallel_env",
]

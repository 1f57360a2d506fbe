"""K environments stepped together in Rust, numpy arrays in and out.

The step timeline is that of :mod:`hmappo_env.parallel` (a selection step at each slot's start,
then one step per slice), for all K environments at once; each environment reads only the
actions of the agents that ``active`` marks for it, so the environments of a batch may be in
different slots or kinds of step. An episode that ends is reset at once (``done`` is set for it
and the observations returned are the next episode's first): environment k runs the seeds
``seed + k``, ``seed + k + K``, ``seed + k + 2K``, ...
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hmappo_env._core import Core
from hmappo_env._seeding import fresh_seed


class VecStep(NamedTuple):
    """What :meth:`VecEnv.step` returns (K environments, N AUVs)."""

    central_obs: np.ndarray
    """float32 [K, 6N+6]: the central AUV's observations."""
    auv_obs: np.ndarray
    """float32 [K, N, LOW_OBS_DIM]: the AUVs' observations (zeros for AUVs not selected)."""
    rewards: np.ndarray
    """float64 [K, 1+N]: column 0 the central AUV's reward, then each AUV's."""
    done: np.ndarray
    """bool [K]: the episode ended in this step (and the environment was reset)."""
    active: np.ndarray
    """bool [K, 1+N]: whose action the next step reads (column 0 the central AUV)."""
    slot_end: np.ndarray
    """int8 [K]: 0 no slot ended, 1 all delivered, 2 time limit, 3 passed (empty team)."""
    slot: np.ndarray
    """float64 [K, len(SLOT_FIELDS)]: the ended slot's outcome, NaN where none ended."""


def _check_seed(seed) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed: expected an int, got {type(seed).__name__}")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed: must be in [0, 2^64), got {seed}")
    return int(seed)


class VecEnv:
    """``VecEnv(config=None, num_envs=64, seed=None, **overrides)``.

    ``config`` is a TOML file as ``hmappo train --config`` reads it (only its ``[scenario]``
    tables are used), None for the built-in paper config; ``overrides`` set scenario fields by
    name (``num_auvs=10``, ``epsilon=0.02``, or ``table__field``), validated as a config file
    is (a bad value raises ``ValueError`` naming the field).
    """

    def __init__(self, config: str | None = None, num_envs: int = 64, seed: int | None = None, **overrides):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs: must be an int >= 1, got {num_envs!r}")
        self._core = Core(None if config is None else str(config), overrides, int(num_envs), True)
        self._seed = None if seed is None else _check_seed(seed)
        self.num_envs = self._core.num_envs
        self.num_auvs = self._core.num_auvs
        self.central_obs_dim = self._core.high_obs_dim
        self.auv_obs_dim = self._core.low_obs_dim
        self.action_dim = self._core.action_dim
        self.slot_fields = tuple(self._core.slot_fields)
        self._selection_shape = (self.num_envs, self.num_auvs)
        self._action_shape = (self.num_envs, self.num_auvs, self.action_dim)

    def reset(self, seed: int | None = None):
        """Starts every environment; returns (central_obs, auv_obs, active).

        Environment k runs seed ``seed + k``. Without a seed: the constructor's on the first
        reset, a fresh one from the OS after it.
        """
        if seed is None:
            seed = self._seed if self._seed is not None else fresh_seed()
            self._seed = None
        base = _check_seed(seed)
        seeds = [(base + k) % 2**64 for k in range(self.num_envs)]
        return self._core.reset(seeds)

    def step(self, selection, actions) -> VecStep:
        """One step: ``selection`` [K, N] (nonzero = selected; read where the central AUV is
        active), ``actions`` [K, N, 4] raw AUV actions in [-1, 1] (read where the AUV is active;
        power on a log scale, then thrust x, y, z as shares of V_max). Every value must be finite."""
        sel = np.asarray(selection)
        if sel.dtype != np.bool_:
            sel = sel != 0
        act = np.asarray(actions, dtype=np.float32)
        if sel.shape != self._selection_shape:
            raise ValueError(f"selection: expected shape {self._selection_shape}, got {sel.shape}")
        if act.shape != self._action_shape:
            raise ValueError(f"actions: expected shape {self._action_shape}, got {act.shape}")
        return VecStep(*self._core.step(np.ascontiguousarray(sel), np.ascontiguousarray(act)))

    def heuristic(self) -> tuple[np.ndarray, np.ndarray]:
        """The heuristic's decisions for the next step, as ``step`` takes them: ``selection``
        bool [K, N], its team where the central AUV is active (every AUV whose battery covers the
        trip to the area at 1.5 m/s), and ``actions`` float32 [K, N, 4], every AUV's action in
        raw units where the AUVs are active (straight flight at 1.5 m/s over the ground, the
        uploaders sharing 90 % of the covert budget at Eve); False and 0 elsewhere.
        ``env.step(*env.heuristic())`` plays the heuristic baseline of ``hmappo eval``, and
        a policy can learn a residual on it as the Rust learners do."""
        return self._core.heuristic()

    @property
    def seeds(self) -> list[int]:
        """The seeds of the episodes running now, one per environment."""
        return self._core.seeds

"""K environments stepped together in Rust, numpy arrays in and out.

The step timeline is that of :mod:`hmappo_env.parallel` (a selection step at each slot's start,
then one step per slice), for all K environments at once; each environment reads only the
actions of the agents that ``active`` marks for it, so the environments of a batch may be in
different slots or kinds of step. An episode that ends is reset at once (``done`` is set for it
and the observations returned are the next episode's first): environment k runs the seeds
``seed + k``, ``seed + k + K``, ``seed + k + 2K``, ...

``central`` chooses who picks the teams: ``"learned"`` (the caller, in selection steps),
``"heuristic"`` or ``"random"`` (the baselines' rules, drawn inside the step that ends a slot,
so that every step is a slice step and the observations returned with a slot end are the next
slot's first). ``prior="heuristic"`` makes the AUVs' actions residuals added (in raw units) to
the heuristic's before the clip to [-1, 1], as the Rust learners' flight prior.

Every output is float32 (observations, rewards, slot outcomes), bool or int8. The batch pickles
to the bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hmappo_env._core import Core
from hmappo_env._episode import set_episode_facts
from hmappo_env._seeding import Seeds
from hmappo_env._team import team_flags


class VecStep(NamedTuple):
    """What :meth:`VecEnv.step` returns (K environments, N AUVs)."""

    central_obs: np.ndarray
    """float32 [K, 6N+6]: the central AUV's observations."""
    auv_obs: np.ndarray
    """float32 [K, N, LOW_OBS_DIM]: the AUVs' observations (zeros for AUVs not selected)."""
    rewards: np.ndarray
    """float32 [K, 1+N]: column 0 the central AUV's reward, then each AUV's."""
    done: np.ndarray
    """bool [K]: the episode ended in this step (and the environment was reset)."""
    active: np.ndarray
    """bool [K, 1+N]: whose action the next step reads (column 0 the central AUV)."""
    slot_end: np.ndarray
    """int8 [K]: 0 no slot ended, 1 all delivered, 2 time limit, 3 passed (empty team)."""
    slot: np.ndarray
    """float32 [K, len(SLOT_FIELDS)]: the ended slot's outcome, NaN where none ended."""


def check_num_envs(num_envs) -> int:
    """``num_envs`` as an int >= 1, or ValueError naming it."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ValueError(f"num_envs: must be an int >= 1, got {num_envs!r}")
    return int(num_envs)


class VecEnv:
    """``VecEnv(config=None, num_envs=64, seed=None, central="learned", prior="none", **overrides)``.

    ``config`` is a TOML file as ``hmappo train --config`` reads it (only its ``[scenario]``
    tables are used), None for the built-in paper config; ``overrides`` set scenario fields by
    name (``num_auvs=10``, ``epsilon=0.02``, or ``table__field``), validated as a config file
    is (a bad value raises ``ValueError`` naming the field). ``central`` and ``prior``: see the
    module documentation.
    """

    def __init__(
        self,
        config: str | None = None,
        num_envs: int = 64,
        seed: int | None = None,
        central: str = "learned",
        prior: str = "none",
        **overrides,
    ):
        num_envs = check_num_envs(num_envs)
        self._core = Core(None if config is None else str(config), overrides, num_envs, True, central, prior)
        self._seeds = Seeds(seed, num_envs)
        self.central, self.prior = central, prior
        self.num_envs = self._core.num_envs
        self.num_auvs = self._core.num_auvs
        self.central_obs_dim = self._core.high_obs_dim
        self.auv_obs_dim = self._core.low_obs_dim
        self.action_dim = self._core.action_dim
        self.slot_fields = tuple(self._core.slot_fields)
        set_episode_facts(self, self._core, central == "learned")
        self._selection_shape = (self.num_envs, self.num_auvs)
        self._action_shape = (self.num_envs, self.num_auvs, self.action_dim)

    def reset(self, seed: int | None = None):
        """Starts every environment; returns (central_obs, auv_obs, active).

        Environment k runs seed ``seed + k``. Without a seed: the constructor's on the first
        reset; after that each environment's next seed (its last plus K), or a fresh one from the
        OS if none was ever given (the rule of :mod:`hmappo_env._seeding`, as in ``parallel_env``).
        """
        return self._core.reset(self._seeds.for_reset(seed, self._core))

    def step(self, selection, actions) -> VecStep:
        """One step: ``selection`` [K, N] (1 or True = selected, 0 or False not; any other value
        raises ``ValueError``; read where the central AUV is active), ``actions`` [K, N, 4] raw AUV actions in [-1, 1] (read where the AUV is active;
        power on a log scale, then thrust x, y, z as shares of V_max; with ``prior="heuristic"``
        residuals on the heuristic's). Every value must be finite; values outside [-1, 1] are
        clipped to it (after the prior is added)."""
        sel = team_flags(selection, "selection")
        act = np.asarray(actions, dtype=np.float32)
        if sel.shape != self._selection_shape:
            raise ValueError(f"selection: expected shape {self._selection_shape}, got {sel.shape}")
        if act.shape != self._action_shape:
            raise ValueError(f"actions: expected shape {self._action_shape}, got {act.shape}")
        return VecStep(*self._core.step(np.ascontiguousarray(sel), np.ascontiguousarray(act)))

    def heuristic(self) -> tuple[np.ndarray, np.ndarray]:
        """The heuristic's decisions for the next step, as ``step`` takes them: ``selection``
        bool [K, N], its team where the central AUV is active (the nearest AUVs whose batteries
        cover the trip to the area at 1.5 m/s, as many as its estimate of the slot's η under the
        shared covert budget asks for), and ``actions`` float32 [K, N, 4], every AUV's action in
        raw units where the AUVs are active (straight flight at 1.5 m/s over the ground, the
        uploaders sharing 90 % of the covert budget at Eve; with ``prior="heuristic"`` that is
        the prior itself, whose residual is 0); False and 0 elsewhere.
        ``env.step(*env.heuristic())`` plays the heuristic baseline of ``hmappo eval``, and
        a policy can learn a residual on it as the Rust learners do."""
        return self._core.heuristic()

    @property
    def seeds(self) -> list[int]:
        """The seeds of the episodes running now, one per environment."""
        return self._core.seeds

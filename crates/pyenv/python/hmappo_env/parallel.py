"""The environment as a PettingZoo ``ParallelEnv``.

Agents: ``"central"`` (the central AUV, one decision per slot) and ``"auv_0"`` ...
``"auv_{N-1}"`` (one decision per slice). The two timescales share one timeline of steps:

- a **selection step** opens each slot: the central AUV's ``MultiBinary(N)`` action is the team
  G(t). The AUVs' actions are ignored. If nobody is selected the slot passes (no coverage,
  reward 0) and the next step is again a selection step;
- then one **slice step** per slice (at most T per slot): each selected AUV's ``Box(-1, 1, (4,))``
  action (raw power on a log scale between P_min and P_max, then thrust x, y, z as shares of
  V_max, the scaling the Rust learners use; values outside [-1, 1] are clipped to it) moves it
  one slice; the central AUV's action is ignored.

Every step passes an action for every live agent (PettingZoo's convention); only those of the
agents marked ``infos[agent]["active"]`` in the previous step are read (inactive agents stay in
``env.agents``: ``active`` is the mask). Rewards: each AUV gets its low-level reward in slice
steps; the central AUV gets R_global in the step that ends a slot, 0 otherwise. The episode (a
fixed number of slots) ends with every agent terminated; nothing is truncated.

Infos have the same numeric keys at every step, from ``reset()`` on, so that libraries can
stack them (TorchRL's ``PettingZooWrapper`` builds its info spec from the reset's): ``active``
(bool), ``slot_end`` (0 no slot ended in this step, 1 every selected AUV delivered: terminal for
the AUVs, 2 the slot's T slices ran out: bootstrap, 3 the slot passed) and ``slot_<field>`` for
each of ``SLOT_FIELDS`` (the ended slot's outcome, NaN in steps where none ended).

Observations (float32): the central AUV sees ``6N + 6`` features, each AUV ``LOW_OBS_DIM``
(zeros while not selected); :mod:`hmappo_env.layout` names every column. ``state()`` is the
AUVs' observations side by side, the centralized critic's input.

``render_mode="ansi"``: ``render()`` returns one line on the current slot, slice and team.
The env pickles (and deep-copies) to the bit, mid-episode included.
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from hmappo_env._core import Core
from hmappo_env._episode import set_episode_facts
from hmappo_env._seeding import Seeds
from hmappo_env._team import team_flags

CENTRAL = "central"

RENDER_MODES = ("ansi",)


def parallel_env(
    config: str | None = None, seed: int | None = None, render_mode: str | None = None, **overrides
) -> "HmappoParallelEnv":
    """The environment of ``config`` (a TOML file as ``hmappo train --config`` reads it, None for
    the built-in paper config) with scenario fields overridden by keyword (``num_auvs=10``,
    ``epsilon=0.02``, or ``table__field``); a bad value raises ``ValueError`` naming the field.
    ``seed`` seeds the first ``reset()`` that is given none; ``render_mode`` is None or
    ``"ansi"``."""
    return HmappoParallelEnv(config=config, seed=seed, render_mode=render_mode, **overrides)


class HmappoParallelEnv(ParallelEnv):
    """See the module documentation."""

    metadata = {"name": "hmappo_v0", "render_modes": list(RENDER_MODES), "is_parallelizable": True}

    def __init__(
        self, config: str | None = None, seed: int | None = None, render_mode: str | None = None, **overrides
    ):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode: expected None or one of {RENDER_MODES}, got {render_mode!r}")
        self._core = Core(None if config is None else str(config), overrides, 1, False)
        n = self._core.num_auvs
        self.num_auvs = n
        self.possible_agents = [CENTRAL] + [f"auv_{i}" for i in range(n)]
        self.agents = []
        self.render_mode = render_mode
        self.slot_fields = tuple(self._core.slot_fields)
        set_episode_facts(self, self._core, True)
        self._info_keys = ("active", "slot_end") + tuple(f"slot_{f}" for f in self.slot_fields)
        self._seeds = Seeds(seed, 1)
        self._active = np.zeros(n + 1, dtype=bool)
        self._auv_obs = np.zeros((n, self._core.low_obs_dim), dtype=np.float32)
        self._selection = np.zeros((1, n), dtype=bool)
        self._actions = np.zeros((1, n, self._core.action_dim), dtype=np.float32)
        low = self._core.low_obs_dim
        self._observation_spaces = {
            agent: spaces.Box(-np.inf, np.inf, (self._core.high_obs_dim if agent == CENTRAL else low,), np.float32)
            for agent in self.possible_agents
        }
        self._action_spaces = {
            agent: spaces.MultiBinary(n)
            if agent == CENTRAL
            else spaces.Box(-1.0, 1.0, (self._core.action_dim,), np.float32)
            for agent in self.possible_agents
        }
        self.state_space = spaces.Box(-np.inf, np.inf, (n * low,), np.float32)

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return self._observation_spaces[agent]

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Starts an episode. Without a seed: the constructor's on the first reset, then the last
        seed plus one, or a fresh one from the OS if none was ever given (the rule of
        :mod:`hmappo_env._seeding`, as in ``VecEnv``). The same seed gives the same episode to
        the bit."""
        (seed,) = self._seeds.for_reset(seed, self._core)
        for i, agent in enumerate(self.possible_agents):
            self._action_spaces[agent].seed((seed + i) % 2**32)
        high, low, active = self._core.reset([seed])
        self.agents = list(self.possible_agents)
        return self._observations(high, low), self._infos(active[0], 0, None)

    def step(self, actions: dict):
        if not self.agents:
            raise ValueError("step: the episode is over (reset first)")
        self._read_actions(actions)
        high, low, rewards, done, active, slot_end, slot = self._core.step(self._selection, self._actions)
        obs = self._observations(high, low)
        rew = {agent: float(rewards[0, i]) for i, agent in enumerate(self.possible_agents)}
        over = bool(done[0])
        terminations = dict.fromkeys(self.possible_agents, over)
        truncations = dict.fromkeys(self.possible_agents, False)
        infos = self._infos(active[0], int(slot_end[0]), slot[0])
        if over:
            self.agents = []
        return obs, rew, terminations, truncations, infos

    def heuristic_actions(self) -> dict:
        """An action for every live agent, the heuristic's for the active ones (the team of
        ``VecEnv.heuristic`` for ``"central"``, its raw flight and power for each AUV), zeros for
        the others: ``env.step(env.heuristic_actions())`` plays the heuristic baseline."""
        if not self.agents:
            raise ValueError("heuristic_actions: the episode is over (reset first)")
        selection, actions = self._core.heuristic()
        out = {CENTRAL: selection[0].astype(np.int8)}
        for i in range(self.num_auvs):
            out[f"auv_{i}"] = actions[0, i]
        return out

    def state(self) -> np.ndarray:
        """The AUVs' observations side by side (the centralized critic's input)."""
        return self._auv_obs.reshape(-1).copy()

    def render(self) -> str | None:
        """With ``render_mode="ansi"``, one line on the episode's state; otherwise None."""
        if self.render_mode != "ansi":
            return None
        return self._core.describe(0)

    def close(self):
        pass

    def _read_actions(self, actions: dict) -> None:
        """Copies the active agents' actions into the arrays the core reads."""
        if self._active[0]:
            team = self._required(actions, CENTRAL)
            team = np.asarray(team).reshape(-1)
            if team.shape != (self.num_auvs,):
                raise ValueError(f"actions[{CENTRAL!r}]: expected {self.num_auvs} flags, got shape {team.shape}")
            self._selection[0] = team_flags(team, f"actions[{CENTRAL!r}]")
        for i in range(self.num_auvs):
            if not self._active[i + 1]:
                continue
            agent = f"auv_{i}"
            a = np.asarray(self._required(actions, agent), dtype=np.float32).reshape(-1)
            if a.shape != (self._core.action_dim,):
                raise ValueError(f"actions[{agent!r}]: expected {self._core.action_dim} values, got shape {a.shape}")
            self._actions[0, i] = a

    @staticmethod
    def _required(actions: dict, agent: str):
        if agent not in actions:
            raise ValueError(f"actions: {agent!r} is active this step and needs an action")
        return actions[agent]

    def _observations(self, high, low) -> dict:
        self._auv_obs = low[0]
        obs = {CENTRAL: high[0]}
        for i in range(self.num_auvs):
            obs[f"auv_{i}"] = low[0, i]
        return obs

    def _infos(self, active, slot_end: int, slot) -> dict:
        """Every agent's info: its ``active`` flag, then the same slot keys for all."""
        self._active = np.array(active, dtype=bool)
        outcome = (float(x) for x in slot) if slot is not None else (float("nan"),) * len(self.slot_fields)
        shared = (slot_end, *outcome)
        return {
            agent: dict(zip(self._info_keys, (bool(active[i]), *shared)))
            for i, agent in enumerate(self.possible_agents)
        }

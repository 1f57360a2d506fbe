"""The environment as a batched TorchRL ``EnvBase``: K environments stepped in Rust, one
tensordict of ``batch_size=[K]`` per step. Needs the ``torchrl`` extra
(``pip install "./crates/pyenv[torchrl]"``).

Groups (TorchRL's multi-agent layout, agents on the dimension after the batch):

- ``"auv"``, ``[K, N]``: ``observation`` ``[K, N, LOW_OBS_DIM]``, ``mask`` ``[K, N]`` (the AUVs
  whose action this step reads: the selected ones during a slot), ``action`` ``[K, N, 4]`` in
  [-1, 1] (raw power, thrust x, y, z; clipped to [-1, 1]; residuals on the heuristic's action
  with ``prior="heuristic"``), ``reward`` ``[K, N, 1]``, and **slot-level** ``done`` /
  ``terminated`` / ``truncated`` ``[K, N, 1]``: the step that ends a slot ends the AUVs'
  sub-episode (terminated when every selected AUV delivered or the episode ended, truncated
  when the slot's T slices ran out), not the environment's episode;
- ``"central"``, ``[K, 1]``, only with ``central="learned"``: ``observation`` ``[K, 1, 6N+6]``,
  ``mask``, ``action`` ``[K, 1, N]`` (binary: the team) and ``reward`` (R_global, in the step
  that ends a slot); the central AUV's episode is the environment's, so its ``done`` is the
  root's.

At the root: ``state`` ``[K, N * LOW_OBS_DIM]`` (the AUVs' observations side by side, a
centralized critic's input), the episode-level ``done`` / ``terminated`` / ``truncated``
``[K, 1]``, ``slot_end`` ``[K]`` (0 none, 1 delivered, 2 time limit, 3 passed) and ``slot``
``[K, len(SLOT_FIELDS)]``, the ended slot's outcome (columns named by ``SLOT_FIELDS``, NaN where
no slot ended).
Everything is float32 but flags (bool) and ``slot_end`` (int64).

Who plays the central AUV: ``central="learned"`` (the caller: the timeline of
:mod:`hmappo_env.parallel`, a selection step opening each slot), ``"heuristic"`` or
``"random"`` (the baselines' rules, run inside the environment: every step is then a slice
step, and the ``"central"`` group is absent).

Slot ends and episode ends: a slot's end does not end the episode (TorchRL resets only on the
root ``done``), so the observations a step returns are always those the next step acts on: at
a slot's end with a built-in central AUV, the next slot's first (its team already drawn); with
a learned one, the ended slot's last (the next step is a selection step, the AUVs masked). As
the slice clock tau/T is part of an AUV's observation, a slot's time limit is a property of the
state, and a learner may treat both ends as terminal for the AUVs' sub-episode (the example,
``examples/torchrl_mappo.py``, does). A root ``done`` restarts that environment with its next
seed (its last plus K; :mod:`hmappo_env._seeding`). ``rollout(..., break_when_any_done=False)``
and TorchRL's collectors run through both.

Pickling: the env pickles (and deep-copies) to the bit, mid-episode included, as the other envs
of the package do; TorchRL's multi-process collectors can also take a factory,
``lambda: HmappoTorchEnv(num_envs=32, central="heuristic")``.
"""

from __future__ import annotations

import numpy as np

try:
    import torch
    from tensordict import TensorDict, TensorDictBase
    from torchrl.data import Binary, Bounded, Categorical, Composite, Unbounded
    from torchrl.envs import EnvBase
except ImportError as missing:
    raise ImportError(
        "hmappo_env.torchrl needs the torchrl extra: pip install './crates/pyenv[torchrl]'"
    ) from missing

from hmappo_env._core import Core
from hmappo_env._episode import set_episode_facts
from hmappo_env._seeding import Seeds
from hmappo_env._team import team_flags
from hmappo_env.vector import check_num_envs

__all__ = ["HmappoTorchEnv", "start_at_the_prior"]

_DELIVERED, _TIME_LIMIT = 1, 2


class HmappoTorchEnv(EnvBase):
    """``HmappoTorchEnv(config=None, num_envs=32, seed=None, central="learned", prior="none",
    device="cpu", **overrides)``: see the module documentation; ``config`` and ``overrides`` as
    for :class:`hmappo_env.VecEnv`."""

    batch_locked = True

    def __init__(
        self,
        config: str | None = None,
        num_envs: int = 32,
        seed: int | None = None,
        central: str = "learned",
        prior: str = "none",
        device: str | torch.device = "cpu",
        **overrides,
    ):
        num_envs = check_num_envs(num_envs)
        core = Core(None if config is None else str(config), overrides, num_envs, False, central, prior)
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        self._core = core
        self._seeds = Seeds(seed, num_envs)
        self.num_envs, self.num_auvs = core.num_envs, core.num_auvs
        self.central, self.prior = central, prior
        self.learned_central = central == "learned"
        self.slot_fields = tuple(core.slot_fields)
        set_episode_facts(self, core, self.learned_central)
        self._no_team = np.zeros((self.num_envs, self.num_auvs), dtype=bool)
        self._no_ends = np.zeros(self.num_envs, dtype=np.int64)
        self._no_over = np.zeros((self.num_envs, 1), dtype=bool)
        self._no_slot = np.full((self.num_envs, len(self.slot_fields)), np.nan, dtype=np.float32)
        self._make_specs()

    # -- specs -------------------------------------------------------------------------------

    def _make_specs(self) -> None:
        k, n, d = self.num_envs, self.num_auvs, self._core.low_obs_dim
        dev = self.device
        obs = {
            "auv": Composite(
                observation=Unbounded((k, n, d), dtype=torch.float32, device=dev),
                mask=Categorical(2, (k, n), dtype=torch.bool, device=dev),
                shape=(k, n),
            ),
            "state": Unbounded((k, n * d), dtype=torch.float32, device=dev),
            "slot_end": Categorical(4, (k,), dtype=torch.int64, device=dev),
            "slot": Unbounded((k, len(self.slot_fields)), dtype=torch.float32, device=dev),
        }
        actions = {"auv": Composite(action=Bounded(-1.0, 1.0, (k, n, 4), dtype=torch.float32, device=dev), shape=(k, n))}
        rewards = {"auv": Composite(reward=Unbounded((k, n, 1), dtype=torch.float32, device=dev), shape=(k, n))}
        dones = {"auv": _done_spec((k, n), dev), **_done_flags((k,), dev)}
        if self.learned_central:
            obs["central"] = Composite(
                observation=Unbounded((k, 1, self._core.high_obs_dim), dtype=torch.float32, device=dev),
                mask=Categorical(2, (k, 1), dtype=torch.bool, device=dev),
                shape=(k, 1),
            )
            actions["central"] = Composite(
                action=Binary(n=n, shape=(k, 1, n), dtype=torch.int8, device=dev), shape=(k, 1)
            )
            rewards["central"] = Composite(reward=Unbounded((k, 1, 1), dtype=torch.float32, device=dev), shape=(k, 1))
        self.observation_spec = Composite(obs, shape=(k,), device=dev)
        self.action_spec = Composite(actions, shape=(k,), device=dev)
        self.reward_spec = Composite(rewards, shape=(k,), device=dev)
        self.done_spec = Composite(dones, shape=(k,), device=dev)

    # -- EnvBase -----------------------------------------------------------------------------

    def _set_seed(self, seed: int | None) -> None:
        """The next full reset runs environment k from ``seed + k``."""
        self._seeds = Seeds(seed, self.num_envs)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        root = None if tensordict is None or not self._core.started else tensordict.get("_reset", None)
        if root is None:
            high, low, active = self._core.reset(self._seeds.for_reset(None, self._core))
            return self._pack((high, low, None, None, active, None, None), step=False)
        which = root.reshape(self.num_envs).cpu().tolist()
        seeds = [(s + self.num_envs) % 2**64 if w else s for s, w in zip(self._core.seeds, which)]
        return self._pack(self._core.reset_where(which, seeds), step=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict.get(("auv", "action")).detach().to("cpu", torch.float32).numpy()
        team = self._no_team
        if self.learned_central:
            chosen = tensordict.get(("central", "action")).detach().cpu().numpy()
            team = team_flags(chosen.reshape(self._no_team.shape), "('central', 'action')")
        return self._pack(self._core.step(team, actions), step=True)

    # -- outputs -----------------------------------------------------------------------------

    def _pack(self, arrays, step: bool) -> TensorDictBase:
        """One tensordict from the core's arrays (their memory is shared, not copied)."""
        high, low, rewards, done, active, slot_end, slot = arrays
        k, n = self.num_envs, self.num_auvs
        t = torch.from_numpy
        if step:
            ends = slot_end.astype(np.int64)
            over = done.reshape(k, 1)
        else:  # fresh copies: every output owns its memory
            ends, over, slot = self._no_ends.copy(), self._no_over, self._no_slot.copy()
        # The AUVs' sub-episode is the slot: it ends in delivery or at the time limit (or with
        # the episode, when its last slot passed).
        truncated = (ends == _TIME_LIMIT).reshape(k, 1)
        terminated = (ends == _DELIVERED).reshape(k, 1) | (over & ~truncated)
        flags = np.concatenate([terminated | truncated, terminated, truncated], axis=1)
        per_auv = t(np.repeat(flags, n, axis=0).reshape(k, n, 3, 1))
        active_t = t(active)
        low_t = t(low)
        auv = {
            "observation": low_t,
            "mask": active_t[:, 1:],
            "done": per_auv[:, :, 0],
            "terminated": per_auv[:, :, 1],
            "truncated": per_auv[:, :, 2],
        }
        root_done = t(over.copy())
        out = {
            "state": low_t.reshape(k, -1),
            "slot_end": t(ends),
            "slot": t(slot),
            "done": root_done,
            "terminated": root_done.clone(),
            "truncated": torch.zeros_like(root_done),
        }
        central = {}
        if self.learned_central:
            central = {"observation": t(high).reshape(k, 1, -1), "mask": active_t[:, :1]}
        if step:
            rewards_t = t(rewards).unsqueeze(-1)
            auv["reward"] = rewards_t[:, 1:]
            central["reward"] = rewards_t[:, :1]
        dev = self.device
        out["auv"] = TensorDict(auv, batch_size=(k, n), device=dev)
        if self.learned_central:
            out["central"] = TensorDict(central, batch_size=(k, 1), device=dev)
        return TensorDict(out, batch_size=(k,), device=dev)

    def heuristic(self) -> TensorDictBase:
        """The heuristic's decisions for the next step, as ``step`` reads them: ``("auv",
        "action")`` [K, N, 4] (its raw flight and power where the AUVs are active, 0 elsewhere;
        with ``prior="heuristic"`` that is the prior itself, so zeros fly it too) and, with
        ``central="learned"``, ``("central", "action")`` [K, 1, N] (its team where the central
        AUV is active). ``env.step(td.update(env.heuristic()))`` plays the heuristic baseline of
        ``hmappo eval``, as ``VecEnv.heuristic`` does."""
        selection, actions = self._core.heuristic()
        k, n = self.num_envs, self.num_auvs
        out = {"auv": TensorDict({"action": torch.from_numpy(actions)}, batch_size=(k, n))}
        if self.learned_central:
            team = torch.from_numpy(selection.astype(np.int8)).reshape(k, 1, n)
            out["central"] = TensorDict({"action": team}, batch_size=(k, 1))
        return TensorDict(out, batch_size=(k,), device=self.device)

    def render(self, env: int = 0) -> str:
        """One line on environment ``env``'s slot, slice and team."""
        return self._core.describe(env)


def start_at_the_prior(net: torch.nn.Module) -> None:
    """Zeroes the output layer of every MLP in ``net`` (TorchRL's ``MultiAgentMLP``, whose layers
    are stacked parameters, and ``MLP``): a policy whose mean and scale come out of it starts
    with every residual's mean at 0, the heuristic's action with ``prior="heuristic"``, and its
    scale at the scale mapping's value at 0, as the Rust learners' actors start."""
    from torchrl.modules import MLP, MultiAgentMLP

    stacked = [m for m in net.modules() if isinstance(m, MultiAgentMLP)]
    inside = {id(sub) for m in stacked for sub in m.modules()}  # a MultiAgentMLP's template MLP
    plain = [m for m in net.modules() if isinstance(m, MLP) and id(m) not in inside]
    with torch.no_grad():
        for module in stacked:
            layers = sorted({key[0] for key in module.params.keys(True, True)}, key=int)
            for name in ("weight", "bias"):
                module.params[layers[-1], name].zero_()
        for module in plain:
            last = [m for m in module.modules() if isinstance(m, torch.nn.Linear)][-1]
            last.weight.zero_()
            last.bias.zero_()


def _done_flags(shape, device) -> dict:
    return {
        key: Categorical(2, (*shape, 1), dtype=torch.bool, device=device)
        for key in ("done", "terminated", "truncated")
    }


def _done_spec(shape, device) -> Composite:
    return Composite(_done_flags(shape, device), shape=shape)

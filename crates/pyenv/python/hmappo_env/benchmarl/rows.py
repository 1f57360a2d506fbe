"""The AUVs as rows: a TorchRL env in which each AUV of each environment is one row of the batch,
so that a learner can drop the AUV-steps that do not act (:mod:`hmappo_env.benchmarl.active`).

:class:`hmappo_env.torchrl.HmappoTorchEnv` lays K environments of N AUVs out as ``[K, N]``: an
AUV outside the slot's team still fills its row (zero observation, zero reward, ``mask``
false). BenchMARL's losses cannot mask agents, and their agent dimension is fixed, so
:class:`AuvRowsEnv` turns the same K environments into a batch of K*N rows with a group of one
agent each (row ``k * N + i`` is AUV ``i`` of environment ``k``):

- ``("auv", "observation")`` ``[K*N, 1, LOW_OBS_DIM]``, ``("auv", "mask")`` ``[K*N, 1]`` (the
  AUV's action is read this step), ``("auv", "action")`` ``[K*N, 1, 4]`` in [-1, 1],
  ``("auv", "reward")`` and the slot-level ``done`` / ``terminated`` / ``truncated``
  ``[K*N, 1, 1]``, as in the batched env;
- ``state`` ``[K*N, (N + 1) * LOW_OBS_DIM]``: the row's own observation, then all N
  observations side by side (the agent-specific global state of the MAPPO paper, Yu et al.
  2022: a centralized critic that still knows whose value it gives);
- the root's ``done`` / ``terminated`` / ``truncated`` ``[K*N, 1]``, ``slot_end`` ``[K*N]`` and
  ``slot`` ``[K*N, len(SLOT_FIELDS)]``: the environment's, repeated on its N rows.

One policy acts for every row, so the actor's parameters are shared across AUVs, as in the Rust
learner. The central AUV is a built-in rule (``central="heuristic"`` or ``"random"``): BenchMARL's
algorithms step every group every step, while a learned central AUV acts once per slot.

Two settings shape what the learner sees, both off (1) by default:

- ``residual_scale``: the env reads ``residual_scale`` x the policy's action (then clipped to
  [-1, 1]), one number or one per action column (power, thrust x, y, z). With
  ``prior="heuristic"`` the action is a residual on the heuristic's, so a small scale makes an
  untrained policy (mean near 0, spread near 1) fly close to the heuristic; with
  ``prior="none"`` it is the raw action, and a scale above 1 widens one column's exploration
  against the others' (BenchMARL's spread is one number for every column);
- ``reward_scale``: multiplies the AUVs' reward (whose terms are the scenario's
  ``scenario.reward`` fields, reachable as keyword overrides: ``team_efficiency_bonus`` pays
  the slot's eta to its team at the slot's end, ``docs/MODEL.md``).
"""

from __future__ import annotations

import math
from typing import Sequence

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from hmappo_env._core import SLOT_FIELDS
from hmappo_env.torchrl import HmappoTorchEnv

__all__ = ["AuvRowsEnv", "unwrap"]

EFFICIENCY = SLOT_FIELDS.index("efficiency_per_s")
BUILT_IN_CENTRAL = ("heuristic", "random")


class AuvRowsEnv(EnvBase):
    """``AuvRowsEnv(config=None, num_envs=8, seed=None, central="heuristic",
    prior="heuristic", residual_scale=1.0, reward_scale=1.0, device="cpu", **overrides)``: ``num_envs`` environments (``config``, ``seed`` and ``overrides`` as for
    :class:`hmappo_env.torchrl.HmappoTorchEnv`) as ``num_envs * N`` rows; see the module
    documentation."""

    batch_locked = True

    def __init__(
        self,
        config: str | None = None,
        num_envs: int = 8,
        seed: int | None = None,
        central: str = "heuristic",
        prior: str = "heuristic",
        residual_scale: float | Sequence[float] = 1.0,
        reward_scale: float = 1.0,
        device: str | torch.device = "cpu",
        **overrides,
    ):
        if central not in BUILT_IN_CENTRAL:
            raise ValueError(
                f"central: {central!r} is not a built-in rule; the AUVs-as-rows env takes "
                f"{' or '.join(map(repr, BUILT_IN_CENTRAL))} (a learned central AUV acts once "
                "per slot, outside the AUVs' steps: use hmappo_env.torchrl.HmappoTorchEnv)"
            )
        scales = _columns("residual_scale", residual_scale), _positive("reward_scale", reward_scale)
        inner = HmappoTorchEnv(config, num_envs, seed, central, prior, "cpu", **overrides)
        super().__init__(device=device, batch_size=torch.Size([inner.num_envs * inner.num_auvs]))
        self.inner = inner
        self.num_envs, self.num_auvs = inner.num_envs, inner.num_auvs
        self.central, self.prior = central, prior
        self.slices_per_slot = inner.slices_per_slot
        self.slots_per_episode = inner.slots_per_episode
        self.max_steps = inner.max_steps
        self.obs_dim = inner._core.low_obs_dim
        self.residual_scale, self.reward_scale = scales
        self._set_specs()

    # -- specs -------------------------------------------------------------------------------

    def row_specs(self, rows: tuple) -> dict:
        """The observation, state, action, reward and done specs with leading shape ``rows``:
        ``(K*N,)`` for the env, ``()`` for one row (BenchMARL's unbatched specs)."""
        d, n, dev = self.obs_dim, self.num_auvs, self.device
        one = (*rows, 1)
        flags = lambda shape: {  # noqa: E731
            key: Categorical(2, (*shape, 1), dtype=torch.bool, device=dev)
            for key in ("done", "terminated", "truncated")
        }
        auv_obs = Composite(
            observation=Unbounded((*one, d), dtype=torch.float32, device=dev),
            mask=Categorical(2, one, dtype=torch.bool, device=dev),
            shape=one,
        )
        return {
            "auv": auv_obs,
            "state": Unbounded((*rows, (n + 1) * d), dtype=torch.float32, device=dev),
            "slot_end": Categorical(4, rows, dtype=torch.int64, device=dev),
            "slot": Unbounded((*rows, len(SLOT_FIELDS)), dtype=torch.float32, device=dev),
            "action": Composite(
                action=Bounded(-1.0, 1.0, (*one, 4), dtype=torch.float32, device=dev), shape=one
            ),
            "reward": Composite(reward=Unbounded((*one, 1), dtype=torch.float32, device=dev), shape=one),
            "done": {"auv": Composite(flags(one), shape=one), **flags(rows)},
        }

    def _set_specs(self) -> None:
        rows = tuple(self.batch_size)
        s, dev = self.row_specs(rows), self.device
        obs = {key: s[key] for key in ("auv", "state", "slot_end", "slot")}
        self.observation_spec = Composite(obs, shape=rows, device=dev)
        self.action_spec = Composite({"auv": s["action"]}, shape=rows, device=dev)
        self.reward_spec = Composite({"auv": s["reward"]}, shape=rows, device=dev)
        self.done_spec = Composite(s["done"], shape=rows, device=dev)

    # -- EnvBase -----------------------------------------------------------------------------

    def _set_seed(self, seed: int | None) -> None:
        self.inner._set_seed(seed)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        inner_td = None
        if tensordict is not None and "_reset" in tensordict.keys():
            # The N rows of an environment end together; an environment restarts when its rows do.
            which = tensordict.get("_reset").reshape(self.num_envs, self.num_auvs).any(-1, keepdim=True)
            inner_td = TensorDict({"_reset": which}, batch_size=(self.num_envs,))
        return self._as_rows(self.inner._reset(inner_td), step=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        k, n = self.num_envs, self.num_auvs
        action = tensordict.get(("auv", "action")).detach().to("cpu", torch.float32)
        action = (self.residual_scale * action).reshape(k, n, 4)
        inner_td = TensorDict({"auv": TensorDict({"action": action}, batch_size=(k, n))}, batch_size=(k,))
        return self._as_rows(self.inner._step(inner_td), step=True)

    # -- outputs -----------------------------------------------------------------------------

    def _as_rows(self, td: TensorDictBase, step: bool) -> TensorDictBase:
        """The batched env's ``[K]`` tensordict as ``[K*N]`` rows (a step's carries rewards)."""
        n, rows = self.num_auvs, self.num_envs * self.num_auvs
        auv = td.get("auv").reshape(rows).unsqueeze(1)  # [K*N, 1]
        own = auv.get("observation").reshape(rows, self.obs_dim)
        out = {
            key: td.get(key).repeat_interleave(n, dim=0)
            for key in ("slot_end", "slot", "done", "terminated", "truncated")
        }
        out["state"] = torch.cat([own, td.get("state").repeat_interleave(n, dim=0)], dim=-1)
        if step:
            auv.set("reward", self.reward_scale * auv.get("reward"))
        out["auv"] = auv
        return TensorDict(out, batch_size=(rows,), device=self.device)

    def heuristic(self) -> TensorDictBase:
        """The heuristic's actions as this env reads them (``("auv", "action")`` ``[K*N, 1, 4]``;
        zeros with ``prior="heuristic"``), divided by ``residual_scale``: ``env.step(
        td.update(env.heuristic()))`` flies the heuristic (exactly where the quotient stays
        within [-1, 1], the action spec's bounds)."""
        action = self.inner.heuristic().get(("auv", "action"))
        rows = self.num_envs * self.num_auvs
        action = (action / self.residual_scale).reshape(rows, 1, 4)
        return TensorDict({"auv": TensorDict({"action": action}, batch_size=(rows, 1))}, batch_size=(rows,))


def unwrap(env: EnvBase) -> AuvRowsEnv:
    """The :class:`AuvRowsEnv` under ``env``'s transforms (BenchMARL wraps its envs)."""
    while not isinstance(env, AuvRowsEnv):
        env = env.base_env
    return env


def _columns(name: str, value) -> torch.Tensor:
    """float32 ``[4]``: one scale per action column from a number or four, each refused (naming
    ``name``) unless finite and > 0."""
    values = list(value) if isinstance(value, (list, tuple)) else [value]
    if len(values) not in (1, 4):
        raise ValueError(f"{name}: {value!r} must be one number or four (power, thrust x, y, z)")
    columns = [_positive(name, v) for v in values]
    return torch.tensor(columns * (4 // len(columns)), dtype=torch.float32)


def _positive(name: str, value) -> float:
    """``value`` as a float, refused (naming ``name``) unless finite and > 0."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: {value!r} is not a number") from None
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{name}: {value!r} must be finite and > 0")
    return x

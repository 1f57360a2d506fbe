"""The slot efficiency eta of evaluation episodes, as ``hmappo eval`` scores them: an episode's
eta is the mean over its slots of each slot's eta (1/s), a slot that passed (no team could
afford the trip) counting 0. :func:`rollout_eta` reads it from rollouts of
:class:`~hmappo_env.benchmarl.rows.AuvRowsEnv`, :class:`EtaLog` logs it at each BenchMARL
evaluation, and :func:`evaluate` flies a policy (or the heuristic) on seeded episodes."""

from __future__ import annotations

from typing import Callable, List, Optional

import torch
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from hmappo_env.benchmarl.rows import EFFICIENCY, AuvRowsEnv, unwrap

__all__ = ["EtaLog", "evaluate", "rollout_eta"]


def rollout_eta(steps: TensorDictBase, slots_per_episode: int) -> torch.Tensor:
    """float64 ``[...]``: the eta of the first episode in rollouts ``[..., T]`` of one row each
    (the steps up to its first root ``done``; a rollout may run into a next episode)."""
    done = steps.get(("next", "done")).reshape(steps.shape).long()
    before = (done.cumsum(-1) - done) == 0  # up to and including the first done
    ended = (steps.get(("next", "slot_end")) > 0) & before
    eta = steps.get(("next", "slot"))[..., EFFICIENCY].double().nan_to_num(0.0)
    return (eta * ended).sum(-1) / slots_per_episode


class EtaLog(Callback):
    """Logs ``eval/hmappo/eta_per_s``, the evaluation episodes' mean eta, after each of
    BenchMARL's evaluations."""

    def on_evaluation_end(self, rollouts: List[TensorDictBase]):
        env = unwrap(self.experiment.test_env)
        # An environment's facts sit on each of its N rows (row k * N + i): take AUV 0's.
        eta = [float(rollout_eta(r, env.slots_per_episode)) for r in rollouts[:: env.num_auvs]]
        self.experiment.logger.log(
            {"eval/hmappo/eta_per_s": sum(eta) / len(eta)}, step=self.experiment.n_iters_performed
        )


def evaluate(env: AuvRowsEnv, policy: Optional[Callable] = None) -> float:
    """The mean eta of one episode in each of ``env``'s environments (from its next reset, so
    a fresh ``AuvRowsEnv(…, seed=s)`` flies the episodes of seeds s, s+1, …), flown by ``policy``
    (a tensordict module, such as BenchMARL's ``experiment.policy``) with deterministic actions,
    or by the heuristic when ``policy`` is None."""
    td, steps = env.reset(), []
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in range(env.max_steps):
            td = td.update(env.heuristic()) if policy is None else policy(td)
            out, td = env.step_and_maybe_reset(td)
            steps.append(out)
    first = torch.stack(steps, dim=1)[:: env.num_auvs]  # AUV 0's row of each environment
    return float(rollout_eta(first, env.slots_per_episode).mean())

"""Iteration 0 flies the heuristic: :class:`StartAtPrior`, a BenchMARL callback that zeroes the
output layer of the policy's networks when the task's prior is the heuristic, so that every
residual's mean starts at 0 (the heuristic's action) and its spread at the algorithm's scale
mapping at 0 (1 for ``biased_softplus_1.0``), times the task's ``residual_scale``."""

from __future__ import annotations

from benchmarl.experiment.callback import Callback

from hmappo_env.torchrl import start_at_the_prior

__all__ = ["StartAtPrior"]


class StartAtPrior(Callback):
    """Zeroes the policy's output layers at setup with ``prior: heuristic``; nothing otherwise
    (and nothing to a restored experiment, whose weights are loaded after setup)."""

    def on_setup(self):
        if self.experiment.task.config.get("prior") == "heuristic":
            start_at_the_prior(self.experiment.policy)

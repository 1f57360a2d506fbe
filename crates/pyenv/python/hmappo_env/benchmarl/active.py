"""Only the AUVs that act reach the loss: a replay-buffer transform for the rows of
:class:`hmappo_env.benchmarl.rows.AuvRowsEnv`.

BenchMARL flattens each collected batch to rows (one AUV-step each) before it fills a group's
replay buffer, and every loss reads its minibatches from that buffer. :class:`ActiveRows`, the
task's replay-buffer transform, keeps on the way in (``extend``, the transform's inverse) the rows
whose ``("auv", "mask")`` is true, the AUV-steps whose action the env read: an AUV outside the
slot's team (zero observation, zero reward) enters no policy, value or entropy term. On-policy
algorithms compute advantages and value targets before the buffer, over whole trajectories, so
dropping rows there changes none of them.

What it changes: the buffer holds about the team's share of the collected rows, and BenchMARL
draws as many minibatches per epoch as for the full batch (``frames_per_batch /
minibatch_size``), so one of its epochs passes over the acting rows about 1 / share times."""

from __future__ import annotations

from tensordict import TensorDictBase
from torchrl.envs import Transform

__all__ = ["ActiveRows"]

MASK = ("auv", "mask")


class ActiveRows(Transform):
    """``ActiveRows()``: a replay buffer's ``extend(td)`` stores ``td[td["auv", "mask"]]``;
    samples pass unchanged."""

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        mask = tensordict.get(MASK)
        keep = mask.reshape(mask.shape[0], -1).all(-1)
        if not bool(keep.any()):
            raise ValueError(
                f"a batch of {mask.shape[0]} AUV-steps holds none that acts: "
                "collect more frames per batch"
            )
        return tensordict[keep]

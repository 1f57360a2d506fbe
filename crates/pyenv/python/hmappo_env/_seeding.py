"""Seeds of the episodes that a reset starts, one rule for every env of the package.

``reset(seed=s)`` runs environment k of a K-environment batch from ``s + k``. ``reset()`` takes
the constructor's ``seed`` on the first reset; after that each environment goes on with the next
seed of its sequence, its last seed plus K (what an automatic reset would run next); with no seed
ever given, a fresh one from the operating system's entropy.
"""

from __future__ import annotations

import numpy as np


def check_seed(seed) -> int:
    """``seed`` as an int in [0, 2^64), or ValueError naming it."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed: expected an int, got {type(seed).__name__}")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed: must be in [0, 2^64), got {seed}")
    return int(seed)


def fresh_seed() -> int:
    """A 64-bit seed from the operating system's entropy."""
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])


class Seeds:
    """The rule above for one env of ``num_envs`` environments; the seeds running now are read
    from the env's core (automatic and partial resets move them on there)."""

    def __init__(self, seed: int | None, num_envs: int):
        self._first = None if seed is None else check_seed(seed)
        self._num_envs = num_envs

    def for_reset(self, seed: int | None, core) -> list[int]:
        """The seeds of the episodes that ``reset(seed)`` starts, one per environment, given the
        ``core`` (``hmappo_env._core.Core``) whose episodes run now."""
        if seed is None and self._first is not None:
            seed, self._first = self._first, None
        if seed is not None:
            base = check_seed(seed)
            return [(base + k) % 2**64 for k in range(self._num_envs)]
        if core.started:
            return [(s + self._num_envs) % 2**64 for s in core.seeds]
        base = fresh_seed()
        return [(base + k) % 2**64 for k in range(self._num_envs)]

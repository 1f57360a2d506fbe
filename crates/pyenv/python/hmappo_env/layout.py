"""What every column of the package's arrays means: observation features, actions, slot fields.

The names come from the simulator itself (``uwsim``'s observation writer carries the same
table), so they cannot drift from the data.

- :data:`AUV_FEATURES` -- ``(name, scaling)`` of each of an AUV's ``LOW_OBS_DIM`` features;
- :func:`central_features` -- the names of the central AUV's ``6N + 6`` features:
  ``auv{i}_<name>`` for each AUV's block (:data:`CENTRAL_FEATURES_PER_AUV`), then the task's
  (:data:`CENTRAL_FEATURES_TASK`);
- :data:`ACTION_FEATURES` -- ``(name, meaning)`` of the 4 raw action values of an AUV;
- :data:`OBS_FEATURES` -- all of it in one dict;
- :data:`SLOT_END_CODES` -- the ``slot_end`` codes.
"""

from __future__ import annotations

from hmappo_env._core import (
    ACTION_DIM,
    HIGH_FEATURES_PER_AUV,
    HIGH_FEATURES_TASK,
    LOW_FEATURES,
    LOW_OBS_DIM,
    SLOT_FIELDS,
)

AUV_FEATURES: tuple[tuple[str, str], ...] = tuple(LOW_FEATURES)
CENTRAL_FEATURES_PER_AUV: tuple[tuple[str, str], ...] = tuple(HIGH_FEATURES_PER_AUV)
CENTRAL_FEATURES_TASK: tuple[tuple[str, str], ...] = tuple(HIGH_FEATURES_TASK)

ACTION_FEATURES: tuple[tuple[str, str], ...] = (
    ("power", "log scale: -1 is P_min, +1 is P_max, P = P_min (P_max/P_min)^((u+1)/2)"),
    ("thrust_x", "share of V_max along x (the thrust's norm is then limited to V_max)"),
    ("thrust_y", "share of V_max along y"),
    ("thrust_z", "share of V_max along z"),
)
"""Raw action values outside [-1, 1] are clipped to it (after the prior is added, if any)."""

SLOT_END_CODES: dict[int, str] = {0: "none", 1: "delivered", 2: "time_limit", 3: "passed"}


def central_features(num_auvs: int) -> list[str]:
    """Names of the central AUV's observation columns for ``num_auvs`` AUVs."""
    per_auv = [f"auv{i}_{name}" for i in range(num_auvs) for name, _ in CENTRAL_FEATURES_PER_AUV]
    return per_auv + [name for name, _ in CENTRAL_FEATURES_TASK]


OBS_FEATURES: dict[str, tuple] = {
    "auv": tuple(name for name, _ in AUV_FEATURES),
    "central_per_auv": tuple(name for name, _ in CENTRAL_FEATURES_PER_AUV),
    "central_task": tuple(name for name, _ in CENTRAL_FEATURES_TASK),
    "action": tuple(name for name, _ in ACTION_FEATURES),
    "slot": tuple(SLOT_FIELDS),
}

assert len(AUV_FEATURES) == LOW_OBS_DIM and len(ACTION_FEATURES) == ACTION_DIM

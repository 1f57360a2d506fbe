"""The central AUV's team as every env of the package reads it: one flag per AUV, 0 or 1 (or
bool). Anything else -- a NaN, -1, 0.3, 7 -- is refused, as a non-finite AUV action is, rather
than read as "send"."""

from __future__ import annotations

import numpy as np


def team_flags(values, name: str) -> np.ndarray:
    """``values`` as a bool array (1 = send), or ``ValueError`` naming ``name``, the first bad
    value and where it is."""
    flags = np.asarray(values)
    if flags.dtype == np.bool_:
        return flags
    if not (np.issubdtype(flags.dtype, np.integer) or np.issubdtype(flags.dtype, np.floating)):
        raise ValueError(f"{name}: a team is 0/1 flags, got dtype {flags.dtype}")
    bad = ~((flags == 0) | (flags == 1))
    if bad.any():
        at = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{name}: a team flag must be 0 or 1, got {flags[at]!r} at index {at}")
    return flags == 1

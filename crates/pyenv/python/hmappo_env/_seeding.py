"""Seeds for episodes started without one."""

import numpy as np


def fresh_seed() -> int:
    """A 64-bit seed from the operating system's entropy."""
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])

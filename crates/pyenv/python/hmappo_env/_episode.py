"""How long an episode is in steps, the same facts on every env of the package: T slices per
slot, the slots of an episode, and the most steps an episode can take (a slot ends early when
its team has delivered): one selection step and T slice steps per slot when the caller plays
the central AUV, T slice steps per slot when a built-in rule does (its selection runs inside
the step that ends the previous slot)."""

from __future__ import annotations


def set_episode_facts(env, core, learned_central: bool) -> None:
    """Sets ``env.slices_per_slot``, ``env.slots_per_episode`` and ``env.max_steps``."""
    env.slices_per_slot = core.slices_per_slot
    env.slots_per_episode = core.slots_per_episode
    env.max_steps = core.slots_per_episode * (core.slices_per_slot + int(learned_central))

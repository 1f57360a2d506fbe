"""TorchRL: the PettingZoo wrapper over ``parallel_env`` and the batched ``hmappo_env.torchrl``
env, through TorchRL's own spec check and rollouts of two whole episodes."""

import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="the torchrl extra is not installed (pip install './crates/pyenv[torchrl]')")
pytest.importorskip("torchrl", reason="the torchrl extra is not installed (pip install './crates/pyenv[torchrl]')")

from torchrl.envs.libs.pettingzoo import PettingZooWrapper  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import hmappo_env  # noqa: E402
from conftest import PAPER  # noqa: E402
from hmappo_env.torchrl import HmappoTorchEnv  # noqa: E402

SCENARIOS = [{"config": str(PAPER)}, {"num_auvs": 7, "epsilon": 0.02}]


def _steps_per_episode_at_most(env_kwargs):
    """Slots x (the selection step + T slices): the longest episode."""
    return hmappo_env.VecEnv(num_envs=1, **env_kwargs).max_steps


@pytest.mark.parametrize("kwargs", SCENARIOS, ids=["paper", "7auvs-eps0.02"])
def test_pettingzoo_wrapper_rolls_out_two_episodes(kwargs):
    env = PettingZooWrapper(env=hmappo_env.parallel_env(seed=0, **kwargs), use_mask=True)
    check_env_specs(env)
    assert set(env.group_map) == {"central", "auv"}
    longest = _steps_per_episode_at_most(kwargs)
    td = env.rollout(2 * longest, break_when_any_done=False)
    done = td["next", "done"].reshape(-1)
    assert int(done.sum()) >= 2, "two episodes ended, with the reset between them"
    ends = td["next", "auv", "info", "slot_end"]
    assert int((ends[..., 0] > 0).sum()) >= 20, "every slot end of two episodes went through"


@pytest.mark.parametrize("central", ["learned", "heuristic"])
@pytest.mark.parametrize("kwargs", SCENARIOS, ids=["paper", "7auvs-eps0.02"])
def test_the_batched_env_rolls_out_two_episodes(kwargs, central):
    env = HmappoTorchEnv(num_envs=3, seed=1, central=central, prior="heuristic", **kwargs)
    check_env_specs(env)
    n = env.num_auvs
    assert env.full_action_spec["auv", "action"].shape == (3, n, 4)
    assert (("central", "action") in env.full_action_spec.keys(True)) == (central == "learned")
    longest = _steps_per_episode_at_most(kwargs)
    td = env.rollout(2 * longest + 5, break_when_any_done=False)
    ends = td["next", "done"].squeeze(-1).sum(dim=1)
    assert bool((ends >= 2).all()), f"two episodes in every environment, got {ends.tolist()}"
    slot_ends = td["next", "slot_end"]
    auv_done = td["next", "auv", "done"].squeeze(-1).all(-1)
    assert torch.equal(auv_done, (slot_ends == 1) | (slot_ends == 2) | td["next", "done"].squeeze(-1))
    # A slot end does not end the episode; the step after it acts in the next slot.
    assert int(((slot_ends > 0) & ~td["next", "done"].squeeze(-1)).sum()) > 0
    mask = td["auv", "mask"]
    assert mask.dtype == torch.bool and mask.any() and not mask.all()
    for key in [("auv", "observation"), ("next", "auv", "reward"), "state", ("next", "slot")]:
        assert td.get(key).dtype == torch.float32, key


def test_after_a_slot_end_the_next_step_acts_in_the_next_slot():
    env = HmappoTorchEnv(num_envs=2, seed=3, central="heuristic", prior="heuristic")
    clock = hmappo_env.OBS_FEATURES["auv"].index("slice_clock")
    td = env.reset()
    zero = torch.zeros(2, env.num_auvs, 4)
    for _ in range(500):
        td.set(("auv", "action"), zero)
        out, td = env.step_and_maybe_reset(td)
        ended = (out["next", "slot_end"] > 0) & ~out["next", "done"].squeeze(-1)
        if ended.any():
            k = int(ended.nonzero()[0])
            mask = td["auv", "mask"][k]
            assert mask.any() and out["next", "auv", "done"][k].all()
            assert torch.all(td["auv", "observation"][k][mask][:, clock] == 0.0), "a fresh slot"
            return
    pytest.fail("no slot ended in 500 steps")


def test_a_pickled_env_goes_on_to_the_bit():
    import pickle

    env = HmappoTorchEnv(num_envs=2, seed=1, central="random", prior="heuristic")
    td = env.reset()
    for _ in range(150):
        _, td = env.step_and_maybe_reset(env.rand_action(td))
    twin = pickle.loads(pickle.dumps(env))
    twin_td = td.clone()
    for _ in range(200):
        action = torch.rand(2, env.num_auvs, 4) * 2 - 1
        td.set(("auv", "action"), action)
        twin_td.set(("auv", "action"), action.clone())
        out, td = env.step_and_maybe_reset(td)
        twin_out, twin_td = twin.step_and_maybe_reset(twin_td)
        a, b = out["next"], twin_out["next"]
        assert (a.exclude("slot") == b.exclude("slot")).all(), "the same step after the copy"
        assert torch.equal(a["slot"].nan_to_num(-1.0), b["slot"].nan_to_num(-1.0))


def test_the_heuristic_plays_the_vec_envs_baseline():
    from torchrl.envs.utils import step_mdp

    env = HmappoTorchEnv(num_envs=2, seed=3, central="learned")
    vec = hmappo_env.VecEnv(num_envs=2, seed=3)
    assert env.max_steps == vec.max_steps == 10 * 101
    td = env.reset()
    vec.reset()
    slots = 0
    for _ in range(env.max_steps):
        out = env.step(td.update(env.heuristic()))
        step = vec.step(*vec.heuristic())
        ended = step.slot_end > 0
        assert np.array_equal(out["next", "slot_end"].numpy(), step.slot_end.astype(np.int64))
        assert np.array_equal(out["next", "slot"].numpy()[ended], step.slot[ended])
        slots += int(ended.sum())
        if bool(out["next", "done"].any()):
            break  # the TorchRL env waits for a reset there, the VecEnv has reset itself
        td = step_mdp(out)
    assert slots >= 10 + 1, "one environment's whole episode and the other's first slots"


def test_a_team_outside_zero_and_one_is_refused():
    env = HmappoTorchEnv(num_envs=2, seed=0, central="learned")
    td = env.reset()
    td.update(env.heuristic())
    td["central", "action"][1, 0, 2] = 7
    with pytest.raises(ValueError, match=r"\('central', 'action'\): a team flag must be 0 or 1"):
        env.step(td)


def test_bad_arguments_are_value_errors():
    with pytest.raises(ValueError, match="central"):
        HmappoTorchEnv(central="oracle")
    with pytest.raises(ValueError, match="num_envs"):
        HmappoTorchEnv(num_envs=0)
    with pytest.raises(ValueError, match=r"scenario\.covert\.epsilon"):
        HmappoTorchEnv(epsilon=2.0)

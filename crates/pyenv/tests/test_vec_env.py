"""VecEnv: batched stepping, autoreset, and agreement to the bit with the ParallelEnv and with
the simulator driven directly (`_core.reference_episode`)."""

import numpy as np
import pytest

import hmappo_env
from hmappo_env import _core
from conftest import random_rollout


def _as_arrays(sent, n):
    """The actions a ParallelEnv rollout sent, as the per-step arrays of a one-env VecEnv."""
    sel = np.array([a["central"] != 0 for a in sent], dtype=bool)
    act = np.array([[a[f"auv_{i}"] for i in range(n)] for a in sent], dtype=np.float32)
    return sel, act


def test_parallel_env_vec_env_and_the_simulator_agree_to_the_bit():
    env = hmappo_env.parallel_env()
    record, sent = random_rollout(env, seed=11, action_seed=4, p_select=0.25)
    sel, act = _as_arrays(sent, 5)
    vec = hmappo_env.VecEnv(num_envs=1)
    vec.reset(seed=11)
    # The simulator itself: teams for selection steps, actions for slice steps, as they came.
    steps_sel = [sel[t] for t, r in enumerate(record[:-1]) if r[3]["central"]["active"]]
    steps_act = [act[t] for t, r in enumerate(record[:-1]) if not r[3]["central"]["active"]]
    ref_high, ref_low, ref_low_rew, ref_high_rew = _core.reference_episode(
        None, {}, 11, np.array(steps_sel), np.array(steps_act)
    )
    assert len(ref_high_rew) == len(sent)
    passed = 0
    last = len(sent) - 1
    for t, (obs, rew, term, infos) in enumerate(record[1:]):
        out = vec.step(sel[t : t + 1], act[t : t + 1])
        # At the episode's end the VecEnv has reset itself: its observations are the next
        # episode's (seed 11 + K); the ParallelEnv's are the last ones, as are the simulator's.
        assert obs["central"].tobytes() == ref_high[t].tobytes()
        if t < last:
            assert out.central_obs[0].tobytes() == obs["central"].tobytes()
        for i in range(5):
            assert obs[f"auv_{i}"].tobytes() == ref_low[t, i].tobytes()
            if t < last:
                assert out.auv_obs[0, i].tobytes() == obs[f"auv_{i}"].tobytes()
            assert out.rewards[0, 1 + i] == rew[f"auv_{i}"] == np.float32(ref_low_rew[t, i])
        assert out.rewards[0, 0] == rew["central"] == np.float32(ref_high_rew[t])
        passed += int(out.slot_end[0] == 3)
    assert out.done[0] and all(term.values())
    assert out.central_obs[0].tobytes() == hmappo_env.parallel_env().reset(seed=12)[0]["central"].tobytes()
    assert passed > 0, "the rollout covered a passed slot"


def test_environments_of_a_batch_are_their_own_seeds():
    vec = hmappo_env.VecEnv(num_envs=3, seed=20)
    central, auv, active = vec.reset()
    assert vec.seeds == [20, 21, 22]
    for k in range(3):
        single = hmappo_env.parallel_env()
        obs, _ = single.reset(seed=20 + k)
        assert central[k].tobytes() == obs["central"].tobytes()
    assert active[:, 0].all() and not active[:, 1:].any()


def test_autoreset_runs_the_next_seeds():
    vec = hmappo_env.VecEnv(num_envs=2, seed=0)
    vec.reset()
    sel = np.zeros((2, 5), bool)  # every slot passes: an episode is 10 steps
    act = np.zeros((2, 5, 4), np.float32)
    for _ in range(9):
        assert not vec.step(sel, act).done.any()
    out = vec.step(sel, act)
    assert out.done.all() and vec.seeds == [2, 3]
    fresh = hmappo_env.parallel_env()
    obs, _ = fresh.reset(seed=2)
    assert out.central_obs[0].tobytes() == obs["central"].tobytes()
    assert out.active[:, 0].all()


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="num_envs"):
        hmappo_env.VecEnv(num_envs=0)
    with pytest.raises(ValueError, match=r"scenario\.covert\.epsilon"):
        hmappo_env.VecEnv(num_envs=2, epsilon=0.0)
    vec = hmappo_env.VecEnv(num_envs=2, seed=0)
    vec.reset()
    with pytest.raises(ValueError, match="selection"):
        vec.step(np.ones((2, 4), bool), np.zeros((2, 5, 4), np.float32))
    with pytest.raises(ValueError, match="actions"):
        vec.step(np.ones((2, 5), bool), np.zeros((2, 5, 3), np.float32))
    with pytest.raises(ValueError, match="seed"):
        vec.reset(seed=-1)


def test_the_heuristic_fills_what_the_next_step_reads():
    env = hmappo_env.VecEnv(num_envs=3, seed=4)
    env.reset()
    selection, actions = env.heuristic()
    assert selection.shape == (3, 5) and selection.dtype == np.bool_ and selection.any(axis=1).all()
    assert actions.shape == (3, 5, 4) and actions.dtype == np.float32 and not actions.any()
    step = env.step(selection, actions)
    selection, actions = env.heuristic()
    assert not selection.any()
    flying = step.active[:, 1:]
    assert np.abs(actions[flying]).sum() > 0.0 and not actions[~flying].any()
    assert np.all(np.abs(actions) <= 1.0 + 1e-6)


@pytest.mark.parametrize("bad", [np.nan, -1.0, 0.3, 7.0])
def test_a_team_flag_is_zero_or_one(bad):
    vec = hmappo_env.VecEnv(num_envs=2, seed=0)
    vec.reset()
    selection = np.zeros((2, 5))
    selection[1, 3] = bad
    with pytest.raises(ValueError, match=r"selection: a team flag must be 0 or 1.*\(1, 3\)"):
        vec.step(selection, np.zeros((2, 5, 4), np.float32))
    # 0/1 of any numeric type, or bools, are a team.
    ones = np.zeros((2, 5), np.int64)
    ones[:, 0] = 1
    step = vec.step(ones, np.zeros((2, 5, 4), np.float32))
    assert step.active[:, 1].all() and not step.active[:, 2:].any()


@pytest.mark.parametrize("central, extra", [("learned", 1), ("heuristic", 0)])
def test_the_episode_facts_are_public(central, extra):
    vec = hmappo_env.VecEnv(num_envs=1, central=central, slices_per_slot=7, slots_per_episode=3)
    assert (vec.slices_per_slot, vec.slots_per_episode) == (7, 3)
    assert vec.max_steps == 3 * (7 + extra)
    par = hmappo_env.parallel_env(slices_per_slot=7, slots_per_episode=3)
    assert (par.slices_per_slot, par.slots_per_episode, par.max_steps) == (7, 3, 24)
    # An episode whose AUVs never deliver (they hover) takes exactly max_steps.
    vec.reset(seed=2)
    team = np.ones((1, 5), bool)
    steps, done = 0, False
    while not done:
        step = vec.step(team, np.full((1, 5, 4), -1.0, np.float32) * [1, 0, 0, 0])
        steps, done = steps + 1, bool(step.done[0])
    assert steps == vec.max_steps

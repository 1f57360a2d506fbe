"""What libraries rely on: infos with fixed numeric keys, rendering, pickling, one seeding rule,
float32 outputs, the built-in central AUV and prior, and the shipped column names."""

import copy
import pickle
import subprocess
import sys

import numpy as np
import pytest

import hmappo_env
from conftest import random_rollout


def test_infos_have_the_same_numeric_keys_at_every_step():
    env = hmappo_env.parallel_env()
    record, _ = random_rollout(env, seed=3)
    keys = {tuple(info) for _, _, _, infos in record for info in infos.values()}
    assert keys == {("active", "slot_end") + tuple(f"slot_{f}" for f in hmappo_env.SLOT_FIELDS)}
    for _, _, _, infos in record:
        for info in infos.values():
            assert all(isinstance(v, (bool, int, float)) for v in info.values())
    ends = {infos["central"]["slot_end"] for _, _, _, infos in record}
    assert ends <= {0, 1, 2, 3} and len(ends) > 1


def test_render_modes():
    assert hmappo_env.parallel_env(render_mode=None).render() is None
    env = hmappo_env.parallel_env(render_mode="ansi")
    env.reset(seed=1)
    assert env.render() == "slot 1/10: choosing a team"
    env.step(env.heuristic_actions())
    assert env.render().startswith("slot 1/10, slice 0/100: team auv_")
    with pytest.raises(ValueError, match="render_mode"):
        hmappo_env.parallel_env(render_mode="human")


def _continue(env, steps, seed=0):
    """`steps` more steps of random actions; the bytes of what they returned."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(steps):
        if not env.agents:
            break
        acts = {"central": (rng.random(env.num_auvs) < 0.5).astype(np.int8)}
        acts.update({a: rng.uniform(-1, 1, 4).astype(np.float32) for a in env.agents[1:]})
        obs, rew, _, _, infos = env.step(acts)
        out.append(b"".join(v.tobytes() for v in obs.values()) + repr((rew, infos)).encode())
    return out


def test_a_copy_mid_episode_goes_on_to_the_bit():
    env = hmappo_env.parallel_env(epsilon=0.02, seed=4)
    random_rollout(env, seed=4, steps=250)
    for clone in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        assert _continue(clone, 400) == _continue(copy.deepcopy(env), 400)
    vec = hmappo_env.VecEnv(num_envs=3, seed=9, central="random", prior="heuristic")
    vec.reset()
    rng = np.random.default_rng(1)
    for _ in range(150):
        vec.step(np.zeros((3, 5), bool), rng.uniform(-1, 1, (3, 5, 4)).astype(np.float32))
    twin = pickle.loads(pickle.dumps(vec))
    acts = rng.uniform(-1, 1, (3, 5, 4)).astype(np.float32)
    for _ in range(300):
        a, b = vec.step(np.zeros((3, 5), bool), acts), twin.step(np.zeros((3, 5), bool), acts)
        assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a, b))
    assert twin.seeds == vec.seeds and twin.central == "random"


def test_one_seeding_rule_for_both_envs():
    par = hmappo_env.parallel_env()
    par.reset(seed=10)
    par.reset()
    vec = hmappo_env.VecEnv(num_envs=1)
    vec.reset(seed=11)
    assert vec.seeds == [11]
    two = hmappo_env.VecEnv(num_envs=2, seed=20)
    two.reset()
    assert two.seeds == [20, 21]
    two.reset()
    assert two.seeds == [22, 23], "each environment's next seed, as an automatic reset"
    assert par.reset()[0]["central"].tobytes() == hmappo_env.parallel_env().reset(seed=12)[0]["central"].tobytes()
    fresh = hmappo_env.VecEnv(num_envs=2)
    fresh.reset()
    again = hmappo_env.VecEnv(num_envs=2)
    again.reset()
    assert fresh.seeds != again.seeds, "no seed given: fresh from the OS"


def test_outputs_are_float32():
    vec = hmappo_env.VecEnv(num_envs=2, seed=0)
    central, auv, _ = vec.reset()
    out = vec.step(np.ones((2, 5), bool), np.zeros((2, 5, 4), np.float32))
    assert {central.dtype, auv.dtype, out.rewards.dtype, out.slot.dtype} == {np.dtype(np.float32)}
    obs, _ = hmappo_env.parallel_env().reset(seed=0)
    assert all(v.dtype == np.float32 for v in obs.values())


def test_a_built_in_central_auv_leaves_only_slice_steps():
    for central in ("heuristic", "random"):
        vec = hmappo_env.VecEnv(num_envs=4, seed=3, central=central)
        _, _, active = vec.reset()
        for _ in range(300):
            assert not active[:, 0].any() and active[:, 1:].any(axis=1).all()
            active = vec.step(np.zeros((4, 5), bool), np.zeros((4, 5, 4), np.float32)).active
    with pytest.raises(ValueError, match="central"):
        hmappo_env.VecEnv(central="oracle")
    with pytest.raises(ValueError, match="prior"):
        hmappo_env.VecEnv(prior="expert")


def test_under_the_prior_a_zero_residual_is_the_heuristic():
    def eta(vec, policy):
        vec.reset(seed=5)
        total = 0.0
        while True:
            out = vec.step(*policy(vec))
            ended = out.slot_end > 0
            total += float(out.slot[ended, 2].sum())
            if out.done[0]:
                return total

    scripted = eta(hmappo_env.VecEnv(num_envs=1), lambda v: v.heuristic())
    zero = (np.zeros((1, 5), bool), np.zeros((1, 5, 4), np.float32))
    built_in = eta(hmappo_env.VecEnv(num_envs=1, central="heuristic", prior="heuristic"), lambda v: zero)
    assert scripted > 0 and built_in == pytest.approx(scripted, rel=1e-6)


def test_feature_names_describe_the_columns():
    assert len(hmappo_env.AUV_FEATURES) == hmappo_env.LOW_OBS_DIM
    names = hmappo_env.OBS_FEATURES["auv"]
    col = {name: i for i, name in enumerate(names)}
    vec = hmappo_env.VecEnv(num_envs=1, seed=2, central="heuristic")
    _, auv, active = vec.reset()
    row = auv[0, np.flatnonzero(active[0, 1:])[0]]
    direction = row[[col["dir_to_subtarget_x"], col["dir_to_subtarget_y"], col["dir_to_subtarget_z"]]]
    dist_m = 100.0 * row[col["dist_to_subtarget"]]
    assert dist_m > 1.0 and np.linalg.norm(direction) == pytest.approx(1.0, rel=1e-5)
    assert row[col["phase_moving"]] == 1.0
    central = hmappo_env.central_features(vec.num_auvs)
    assert len(central) == vec.central_obs_dim and central[-1] == "slot_clock"
    assert [n for n, _ in hmappo_env.ACTION_FEATURES] == ["power", "thrust_x", "thrust_y", "thrust_z"]


def test_the_core_package_needs_no_torch():
    code = (
        "import sys\n"
        "sys.modules['torch'] = sys.modules['torchrl'] = sys.modules['tensordict'] = None\n"
        "import hmappo_env\n"
        "vec = hmappo_env.VecEnv(num_envs=2, seed=0)\n"
        "vec.reset()\n"
        "try:\n"
        "    import hmappo_env.torchrl\n"
        "except ImportError:\n"
        "    print('torchrl absent')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "torchrl absent"

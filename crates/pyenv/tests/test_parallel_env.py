"""The PettingZoo ParallelEnv: the API, seeding, the timescales and bad input."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import hmappo_env
from conftest import PAPER, random_rollout, slot_of


def test_parallel_api_on_the_paper_config():
    parallel_api_test(hmappo_env.parallel_env(config=str(PAPER), seed=0), num_cycles=1000)


def test_parallel_api_with_ten_auvs():
    env = hmappo_env.parallel_env(num_auvs=10, seed=1)
    assert len(env.possible_agents) == 11
    parallel_api_test(env, num_cycles=1000)


def _bits(record):
    out = []
    for obs, rew, _, _ in record:
        out.extend(v.tobytes() for v in obs.values())
        if rew is not None:
            out.append(np.array(list(rew.values())).tobytes())
    return out


def test_same_seed_same_bits_other_seed_other_episode():
    a, _ = random_rollout(hmappo_env.parallel_env(), seed=7, steps=300)
    b, _ = random_rollout(hmappo_env.parallel_env(), seed=7, steps=300)
    c, _ = random_rollout(hmappo_env.parallel_env(), seed=8, steps=300)
    assert _bits(a) == _bits(b)
    assert _bits(a) != _bits(c)


def test_the_built_in_config_is_the_papers_file():
    a, _ = random_rollout(hmappo_env.parallel_env(), seed=3, steps=200)
    b, _ = random_rollout(hmappo_env.parallel_env(config=str(PAPER)), seed=3, steps=200)
    assert _bits(a) == _bits(b)


def test_a_random_episode_ends_with_every_agent_done():
    env = hmappo_env.parallel_env(seed=5)
    record, sent = random_rollout(env, seed=5)
    assert env.agents == []
    _, _, term, infos = record[-1]
    assert set(term) == set(env.possible_agents) and all(term.values())
    slots = [slot_of(r[3]["central"]) for r in record[1:] if slot_of(r[3]["central"])]
    assert len(slots) == 10, "the paper's 10 slots per episode"
    assert all(0.0 <= s["coverage"] <= 1.0 for s in slots)
    with pytest.raises(ValueError, match="reset"):
        env.step(sent[-1])


def test_a_slot_is_a_selection_step_then_slices():
    env = hmappo_env.parallel_env()
    _, infos = env.reset(seed=2)
    assert infos["central"]["active"] and not infos["auv_0"]["active"]
    team = np.array([1, 0, 1, 0, 0], dtype=np.int8)
    idle = {f"auv_{i}": np.zeros(4, np.float32) for i in range(5)}
    obs, rew, _, _, infos = env.step({"central": team, **idle})
    assert [infos[f"auv_{i}"]["active"] for i in range(5)] == [True, False, True, False, False]
    assert not infos["central"]["active"] and all(r == 0.0 for r in rew.values())
    assert np.all(obs["auv_1"] == 0.0) and np.any(obs["auv_0"] != 0.0)
    slices = 0
    while infos["central"]["slot_end"] == 0:
        assert np.isnan(infos["central"]["slot_coverage"])
        obs, rew, _, _, infos = env.step({"central": team, **idle})
        slices += 1
    assert slices == 100 and infos["central"]["slot_end"] == 2, "the time limit"
    slot = slot_of(infos["central"])
    assert rew["central"] == slot["high_reward"] and slot["selected"] == 2.0
    assert slot["efficiency_per_s"] == 0.0 and np.copysign(1.0, slot["efficiency_per_s"]) == 1.0, "+0, not -0"


def _slots(env, seed, policy):
    """Plays one episode of `env` from `seed` with `policy(env)` giving every step's actions;
    returns the slot outcomes."""
    env.reset(seed=seed)
    slots = []
    while env.agents:
        _, _, _, _, infos = env.step(policy(env))
        if slot_of(infos["central"]):
            slots.append(slot_of(infos["central"]))
    return slots


def test_the_heuristic_plays_the_baseline_from_python():
    env = hmappo_env.parallel_env()
    env.reset(seed=7)
    first = env.heuristic_actions()
    assert set(first) == set(env.possible_agents)
    assert first["central"].dtype == np.int8 and first["central"].any()
    assert all(np.all(first[f"auv_{i}"] == 0.0) for i in range(5)), "no flight before a team"
    slots = _slots(env, 7, lambda e: e.heuristic_actions())
    assert len(slots) == 10
    assert all(s["covert_fraction"] == 1.0 for s in slots)
    # Eve's divergence over the transmitting slices: within the bound 2ε² (ε = 0.05) in a covert
    # slot, its mean below its largest, and the detection-error bound read off the largest.
    for s in slots:
        assert 0.0 < s["eve_kl_mean"] <= s["eve_kl_max"] <= 2 * 0.05**2 * (1 + 1e-6)
        assert abs(s["detection_error_lb_min"] - (1 - np.sqrt(s["eve_kl_max"] / 2))) < 1e-6
        assert s["detection_error_lb_min"] >= 0.95 - 1e-6
    eta = np.mean([s["efficiency_per_s"] for s in slots])
    # The heuristic's teams hovering where they start cover nothing: the flight is what pays.
    def hover(e):
        acts = e.heuristic_actions()
        return {a: (v if a == "central" else np.zeros(4, np.float32)) for a, v in acts.items()}

    hovered = np.mean([s["efficiency_per_s"] for s in _slots(env, 7, hover)])
    assert eta > 1e-3 and hovered < 0.2 * eta, (eta, hovered)
    with pytest.raises(ValueError, match="reset"):
        env.heuristic_actions()


def test_an_empty_team_passes_the_slot():
    env = hmappo_env.parallel_env()
    env.reset(seed=2)
    _, rew, _, _, infos = env.step({"central": np.zeros(5, np.int8)})
    assert infos["central"]["slot_end"] == 3 and infos["central"]["active"], "passed"
    assert rew["central"] == 0.0 and infos["central"]["slot_coverage"] == 0.0


@pytest.mark.parametrize(
    "override, field",
    [
        ({"num_auvs": 0}, "scenario.fleet.num_auvs"),
        ({"epsilon": 1.5}, "scenario.covert.epsilon"),
        ({"epsilon": "tight"}, "scenario.covert.epsilon"),
        ({"fleet__p_max_w": -1.0}, "scenario.fleet.p_max_w"),
        ({"no_such_field": 1}, "no_such_field"),
        ({"energy_price": 0.45}, "did you mean energy_price_per_kj"),
    ],
)
def test_a_bad_override_names_the_field(override, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        hmappo_env.parallel_env(**override)


def test_a_bad_config_or_action_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        hmappo_env.parallel_env(config=str(tmp_path / "missing.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("[scenario.fleet]\nnum_auvs = -3\n")
    with pytest.raises(ValueError, match=r"scenario\.fleet\.num_auvs"):
        hmappo_env.parallel_env(config=str(bad))
    env = hmappo_env.parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="central"):
        env.step({})
    with pytest.raises(ValueError, match=r"actions\['central'\]: a team flag must be 0 or 1"):
        env.step({"central": np.array([1, 0, 0.5, 0, 0])})
    env.step({"central": np.ones(5, np.int8)})
    with pytest.raises(ValueError, match="auv_3"):
        env.step({f"auv_{i}": np.zeros(4) for i in range(3)})
    with pytest.raises(ValueError, match="non-finite"):
        env.step({f"auv_{i}": np.full(4, np.nan) for i in range(5)})

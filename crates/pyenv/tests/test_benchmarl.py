"""BenchMARL: the AUVs-as-rows env against the batched env it lays out, the replay-buffer
transform that keeps only acting AUVs out of the losses, the task's registration and yaml, and
the ``python -m hmappo_env.benchmarl`` command line on a tiny experiment."""

import subprocess
import sys

import pytest

pytest.importorskip("benchmarl", reason="the benchmarl extra is not installed (pip install './crates/pyenv[benchmarl]')")

import torch  # noqa: E402
from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.environments import task_config_registry  # noqa: E402
from benchmarl.experiment import Experiment, ExperimentConfig  # noqa: E402
from benchmarl.models import MlpConfig  # noqa: E402
from tensordict import TensorDict  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

from conftest import PAPER  # noqa: E402
from hmappo_env import LOW_OBS_DIM  # noqa: E402
from hmappo_env.benchmarl import ActiveRows, AuvRowsEnv, HmappoTask, StartAtPrior, evaluate  # noqa: E402
from hmappo_env.torchrl import HmappoTorchEnv  # noqa: E402


def _random_actions(env, seed):
    gen = torch.Generator().manual_seed(seed)
    return 2 * torch.rand(env.full_action_spec["auv", "action"].shape, generator=gen) - 1


def test_rows_env_passes_torchrls_spec_check():
    check_env_specs(AuvRowsEnv(num_envs=2, seed=3))


def test_rows_are_the_batched_envs_auvs():
    k, seed = 3, 11
    rows, batched = AuvRowsEnv(num_envs=k, seed=seed, prior="none"), HmappoTorchEnv(num_envs=k, seed=seed, central="heuristic")
    n = batched.num_auvs
    r, b = rows.reset(), batched.reset()
    for step in range(40):
        action = _random_actions(batched, step)
        r["auv", "action"] = action.reshape(k * n, 1, 4)
        b["auv", "action"] = action
        r_out, r = rows.step_and_maybe_reset(r)
        b_out, b = batched.step_and_maybe_reset(b)
        nxt_r, nxt_b = r_out["next"], b_out["next"]
        for key in ("observation", "mask", "reward", "done", "terminated", "truncated"):
            assert torch.equal(nxt_r["auv", key].reshape(k, n, *nxt_b["auv", key].shape[2:]), nxt_b["auv", key]), key
        state = nxt_r["state"].reshape(k, n, (n + 1) * LOW_OBS_DIM)
        assert torch.equal(state[..., :LOW_OBS_DIM], nxt_b["auv", "observation"])  # the row's own
        assert torch.equal(state[..., LOW_OBS_DIM:], nxt_b["state"].unsqueeze(1).expand(k, n, -1))
        for key in ("done", "slot_end"):
            assert torch.equal(nxt_r[key].reshape(k, n, *nxt_b[key].shape[1:])[:, 0], nxt_b[key]), key


def test_residual_scale_and_reward_scale_shape_what_the_env_reads():
    scaled, plain = AuvRowsEnv(num_envs=2, seed=5, residual_scale=0.5, reward_scale=0.1), AuvRowsEnv(num_envs=2, seed=5)
    s, p = scaled.reset(), plain.reset()
    for step in range(plain.slices_per_slot + 1):
        action = _random_actions(plain, step)
        s["auv", "action"], p["auv", "action"] = action, 0.5 * action
        so, s = scaled.step_and_maybe_reset(s)
        po, p = plain.step_and_maybe_reset(p)
        assert torch.equal(so["next", "auv", "observation"], po["next", "auv", "observation"])
        assert torch.allclose(so["next", "auv", "reward"], 0.1 * po["next", "auv", "reward"])


def test_a_scale_per_column_scales_each_column():
    wide, plain = AuvRowsEnv(num_envs=2, seed=8, prior="none", residual_scale=[4.0, 1.0, 1.0, 1.0]), AuvRowsEnv(num_envs=2, seed=8, prior="none")
    w, p = wide.reset(), plain.reset()
    for step in range(30):
        action = 0.2 * _random_actions(plain, step)
        w["auv", "action"] = action
        p["auv", "action"] = action * torch.tensor([4.0, 1.0, 1.0, 1.0])
        wo, w = wide.step_and_maybe_reset(w)
        po, p = plain.step_and_maybe_reset(p)
        assert torch.equal(wo["next", "auv", "observation"], po["next", "auv", "observation"])


def test_rows_env_refuses_what_it_cannot_run():
    with pytest.raises(ValueError, match="central"):
        AuvRowsEnv(num_envs=1, central="learned")
    with pytest.raises(ValueError, match="residual_scale"):
        AuvRowsEnv(num_envs=1, residual_scale=0.0)
    with pytest.raises(ValueError, match="one number or four"):
        AuvRowsEnv(num_envs=1, residual_scale=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="reward_scale"):
        AuvRowsEnv(num_envs=1, reward_scale=float("nan"))
    with pytest.raises(ValueError, match="task.config"):
        HmappoTask.SCENARIO.get_from_yaml().get_env_fun(1, True, 0, "cpu")


def test_the_heuristic_is_what_a_zero_residual_flies():
    assert evaluate(AuvRowsEnv(num_envs=2, seed=9)) == evaluate(
        AuvRowsEnv(num_envs=2, seed=9), lambda td: td.set(("auv", "action"), torch.zeros(td["auv", "mask"].shape + (4,)))
    )


def test_the_tasks_are_registered_with_their_yaml():
    for name in ("paper", "paper_scratch", "scenario"):
        assert task_config_registry[f"hmappo/{name}"] is HmappoTask[name.upper()]
    paper, scratch = HmappoTask.PAPER.get_from_yaml().config, HmappoTask.PAPER_SCRATCH.get_from_yaml().config
    assert (paper["prior"], scratch["prior"], paper["central"]) == ("heuristic", "none", "heuristic")
    assert paper["residual_scale"] < 1.0 == scratch["residual_scale"]


def test_active_rows_keeps_the_acting_auv_steps():
    mask = torch.tensor([[True], [False], [True], [False]])
    td = TensorDict({("auv", "mask"): mask, "x": torch.arange(4)}, batch_size=(4,))
    kept = ActiveRows().inv(td)
    assert kept["x"].tolist() == [0, 2]
    with pytest.raises(ValueError, match="none that acts"):
        ActiveRows().inv(td[[1, 3]])


def _tiny_experiment(tmp_path, task, callbacks=()):
    cfg = ExperimentConfig.get_from_yaml()
    cfg.max_n_frames = 1200
    cfg.on_policy_collected_frames_per_batch = 600
    cfg.on_policy_n_envs_per_worker = 2
    cfg.on_policy_minibatch_size = 100
    cfg.on_policy_n_minibatch_iters = 2
    cfg.evaluation_interval = 600
    cfg.evaluation_episodes = 1
    cfg.loggers = []
    cfg.checkpoint_at_end = False
    cfg.save_folder = str(tmp_path)
    return Experiment(
        task=task, algorithm_config=MappoConfig.get_from_yaml(), model_config=MlpConfig.get_from_yaml(),
        critic_model_config=MlpConfig.get_from_yaml(), seed=0, config=cfg, callbacks=list(callbacks),
    )


def test_inactive_auv_steps_never_reach_benchmarls_loss(tmp_path):
    experiment = _tiny_experiment(tmp_path, HmappoTask.PAPER.get_from_yaml())
    collected, seen = [], []
    experiment.losses["auv"].register_forward_pre_hook(lambda module, args: seen.append(args[0].get(("auv", "mask")).clone()))
    original = experiment.algorithm.process_batch

    def record(group, batch):
        collected.append(batch.get(("auv", "mask")).clone())
        return original(group, batch)

    experiment.algorithm.process_batch = record
    experiment.run()
    assert collected and seen, "the experiment collected or trained nothing"
    inactive = sum(int((~m).sum()) for m in collected)
    assert inactive > 0, "every collected AUV-step acted: the test would prove nothing"
    assert all(bool(m.all()) for m in seen), "an AUV-step outside the team entered the loss"


@pytest.mark.parametrize("task", ["PAPER", "PAPER_SCRATCH"])
def test_an_untrained_policy_flies_the_heuristic_with_the_prior(tmp_path, task):
    experiment = _tiny_experiment(tmp_path, HmappoTask[task].get_from_yaml(), [StartAtPrior()])
    config = experiment.task.config

    def episodes():
        return experiment.task.get_env_fun(3, True, 21, "cpu")()

    untrained, heuristic = evaluate(episodes(), experiment.policy), evaluate(episodes())
    if config["prior"] == "heuristic":
        assert untrained == pytest.approx(heuristic, rel=1e-6)
    else:  # from scratch nothing is zeroed: a random network flies nowhere near the heuristic
        assert untrained < 0.5 * heuristic


def test_the_command_line_trains_and_evaluates(tmp_path):
    overrides = [
        "algorithm=mappo", "task=hmappo/scenario", f"task.config={PAPER}",
        "experiment.max_n_frames=1200", "experiment.on_policy_collected_frames_per_batch=600",
        "experiment.on_policy_n_envs_per_worker=2", "experiment.on_policy_minibatch_size=100",
        "experiment.on_policy_n_minibatch_iters=1", "experiment.evaluation_interval=600",
        "experiment.evaluation_episodes=1", "experiment.loggers=[csv]", f"experiment.save_folder={tmp_path}",
        f"hydra.run.dir={tmp_path / 'hydra'}",
    ]
    done = subprocess.run([sys.executable, "-m", "hmappo_env.benchmarl", *overrides], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    logged = list(tmp_path.rglob("eval_hmappo_eta_per_s.csv"))
    assert logged, "no evaluation eta was logged"
    rows = [float(line.split(",")[1]) for line in logged[0].read_text().split()]
    assert rows and all(eta > 0 for eta in rows)


def test_the_command_line_logs_to_csv_when_wandb_is_missing(monkeypatch):
    from hmappo_env.benchmarl import cli

    real = cli.importlib.util.find_spec
    monkeypatch.setattr(cli.importlib.util, "find_spec", lambda name: None if name == "wandb" else real(name))
    assert cli.default_overrides(["algorithm=mappo"]) == ["experiment.loggers=[csv]"]
    assert cli.default_overrides(["experiment.loggers=[tensorboard]"]) == []
    monkeypatch.setattr(cli.importlib.util, "find_spec", lambda name: object())
    assert cli.default_overrides(["algorithm=mappo"]) == []

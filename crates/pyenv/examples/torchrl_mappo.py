"""MAPPO for the AUVs with TorchRL's own pieces, over ``hmappo_env.torchrl``.

Run from the repository's root after ``pip install "./crates/pyenv[torchrl]"``:

    python crates/pyenv/examples/torchrl_mappo.py --iterations 500

The central AUV plays the heuristic (``central="heuristic"``) and the AUVs learn a residual on
the heuristic's flight and power (``prior="heuristic"``), as the Rust learners' flight prior:
a shared-parameter actor (``MultiAgentMLP`` -> ``NormalParamExtractor`` -> ``TanhNormal`` in a
``ProbabilisticActor``) whose output layer starts at zero (the residual's mean at 0, its scale
at ``--init-scale``), a centralized critic (``MultiAgentMLP(centralised=True)``), GAE and
``ClipPPOLoss``, fed by a ``Collector``. Only the selected AUVs' entries (the ``mask``) enter
the loss; a slot's end is terminal for the AUVs' sub-episode (the slice clock is in their
observation). Rewards are scaled by 1/10, and the step that ends a slot adds ``--eta-bonus``
x the slot's eta to the reward of each AUV that flew it: the low-level reward alone stops
tracking eta once the flight is near the heuristic's (``docs/EXPERIMENTS.md``, entry 15).
The envs charge ``--energy-price`` per kJ spent, 0.45, where the recipe was tuned, rather than
the scenario's default of 0.3: at 0.3 it learned below the heuristic on four of its six runs
(entry 21).

Every ``--validate-every`` iterations the greedy policy (the distribution's mode) flies
``--val-envs`` validation episodes, and the actor of the best validation eta is kept (early
stopping on validation seeds, apart from the evaluation's). Before training and after it, the
greedy policy flies the same seeded evaluation episodes as the heuristic itself (a zero
residual), and the script prints both mean slot efficiencies eta and their ratio. ``--json``
prints them, with the validation curve, as one JSON document.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time

import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule
from torch import nn
try:
    from torchrl.collectors import Collector
except ImportError as old:  # torchrl before 0.15 names it SyncDataCollector
    raise ImportError(
        "examples/torchrl_mappo.py needs torchrl >= 0.15 (its Collector); "
        "the env itself runs on torchrl 0.8.1 and newer"
    ) from old
from torchrl.envs import RewardScaling, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from hmappo_env import SLOT_FIELDS
from hmappo_env.torchrl import HmappoTorchEnv, start_at_the_prior

EFFICIENCY = SLOT_FIELDS.index("efficiency_per_s")  # its column of "slot"


def make_env(args, num_envs: int, seed: int) -> HmappoTorchEnv:
    return HmappoTorchEnv(
        config=args.config, num_envs=num_envs, seed=seed, central="heuristic", prior="heuristic",
        **{"energy_price_per_kj": args.energy_price, **args.overrides},
    )


def parse_override(text: str) -> tuple[str, object]:
    """``key=value``, the value read as JSON (a number, a list: ``eavesdropper_m=[0,0,-60]``) or
    else kept as a string."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def make_actor(env: HmappoTorchEnv, hidden: int, scale: float) -> ProbabilisticActor:
    n, obs_dim = env.num_auvs, env.observation_spec["auv", "observation"].shape[-1]
    mlp = MultiAgentMLP(
        n_agent_inputs=obs_dim, n_agent_outputs=2 * 4, n_agents=n, centralised=False,
        share_params=True, depth=2, num_cells=hidden, activation_class=nn.Tanh,
    )
    start_at_the_prior(mlp)
    net = nn.Sequential(mlp, NormalParamExtractor(scale_mapping=f"biased_softplus_{scale}"))
    module = TensorDictModule(net, in_keys=[("auv", "observation")], out_keys=[("auv", "loc"), ("auv", "scale")])
    return ProbabilisticActor(
        module,
        spec=env.full_action_spec["auv", "action"],
        in_keys=[("auv", "loc"), ("auv", "scale")],
        out_keys=[("auv", "action")],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=True,
        log_prob_key=("auv", "sample_log_prob"),
    )


def make_critic(env: HmappoTorchEnv, hidden: int) -> TensorDictModule:
    n, obs_dim = env.num_auvs, env.observation_spec["auv", "observation"].shape[-1]
    net = MultiAgentMLP(
        n_agent_inputs=obs_dim, n_agent_outputs=1, n_agents=n, centralised=True,
        share_params=True, depth=2, num_cells=hidden, activation_class=nn.Tanh,
    )
    return TensorDictModule(net, in_keys=[("auv", "observation")], out_keys=[("auv", "state_value")])


def evaluate(args, actor=None, episodes: int | None = None, seed: int | None = None) -> float:
    """Mean slot eta of the greedy actor (None: a zero residual, the heuristic itself) over
    ``episodes`` seeded episodes (``args.eval_envs`` from ``args.eval_seed`` by default), one
    per environment."""
    episodes = args.eval_envs if episodes is None else episodes
    env = make_env(args, episodes, args.eval_seed if seed is None else seed)
    td = env.reset()
    slots_per_episode = env._core.slots_per_episode
    done = torch.zeros(env.num_envs, dtype=torch.bool)
    total = torch.zeros(env.num_envs, dtype=torch.float64)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        while not done.all():
            if actor is None:
                td.set(("auv", "action"), torch.zeros(env.full_action_spec["auv", "action"].shape))
            else:
                td = actor(td)
            out, td = env.step_and_maybe_reset(td)
            eta = out["next", "slot"][:, EFFICIENCY].nan_to_num(0.0).double()
            total += torch.where(done, 0.0, eta)
            done |= out["next", "done"].reshape(-1)
    # A slot that passes (nobody can afford the trip) scores 0 and is not reported.
    return float(total.mean() / slots_per_episode)


def add_slot_efficiency(data, weight: float) -> None:
    """Adds ``weight`` x the slot's eta to the reward of every AUV that flew the step ending it:
    the objective itself, beside the low-level reward's shaping terms."""
    if weight == 0.0:
        return
    ended = data["next", "slot_end"] > 0
    eta = data["next", "slot"][..., EFFICIENCY].nan_to_num(0.0) * ended
    flew = data["auv", "mask"].to(eta.dtype)
    bonus = (weight * eta).unsqueeze(-1) * flew
    data.set(("next", "auv", "reward"), data["next", "auv", "reward"] + bonus.unsqueeze(-1))


def masked_mean(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    mask = mask.reshape(*mask.shape, *([1] * (x.dim() - mask.dim()))).expand_as(x).to(x.dtype)
    return (x * mask).sum() / mask.sum().clamp(min=1.0)


def train(args) -> dict:
    torch.manual_seed(args.seed)
    env = TransformedEnv(
        make_env(args, args.envs, args.seed),
        RewardScaling(loc=0.0, scale=args.reward_scale, in_keys=[("auv", "reward")]),
    )
    actor = make_actor(env.base_env, args.hidden, args.init_scale)
    critic = make_critic(env.base_env, args.hidden)
    loss = ClipPPOLoss(
        actor_network=actor, critic_network=critic, clip_epsilon=args.clip, entropy_coeff=args.entropy,
        normalize_advantage=False, reduction="none",
    )
    loss.set_keys(
        reward=("auv", "reward"), action=("auv", "action"), sample_log_prob=("auv", "sample_log_prob"),
        value=("auv", "state_value"), done=("auv", "done"), terminated=("auv", "done"),
        advantage=("auv", "advantage"), value_target=("auv", "value_target"),
    )
    loss.make_value_estimator(ValueEstimators.GAE, gamma=args.gamma, lmbda=args.lmbda)
    optim = torch.optim.Adam(loss.parameters(), lr=args.lr)
    collector = Collector(
        env, actor, frames_per_batch=args.envs * args.steps, total_frames=-1, auto_register_policy_transforms=False
    )
    start = time.monotonic()
    history = []
    best = (-1.0, copy.deepcopy(actor.state_dict()))
    for it, data in enumerate(collector):
        add_slot_efficiency(data, args.eta_bonus)
        with torch.no_grad():
            loss.value_estimator(data, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
        data = data.reshape(-1)
        mask = data["auv", "mask"]
        adv = data["auv", "advantage"]
        m = mask.unsqueeze(-1)
        mean = adv[m].mean()
        std = adv[m].std().clamp(min=1e-6)
        data.set(("auv", "advantage"), (adv - mean) / std)
        for _ in range(args.epochs):
            for idx in torch.randperm(data.shape[0]).split(args.minibatch):
                batch = data[idx]
                terms = loss(batch)
                active = batch["auv", "mask"]
                total = (
                    masked_mean(terms["loss_objective"], active)
                    + masked_mean(terms["loss_critic"], active)
                    + masked_mean(terms["loss_entropy"], active)
                )
                optim.zero_grad()
                total.backward()
                nn.utils.clip_grad_norm_(loss.parameters(), args.max_grad_norm)
                optim.step()
        collector.update_policy_weights_()
        elapsed = time.monotonic() - start
        row = {"iteration": it, "seconds": elapsed,
               "mean_scaled_auv_reward": float(masked_mean(data["next", "auv", "reward"], mask))}
        last = it + 1 >= args.iterations or (args.minutes is not None and elapsed > 60 * args.minutes)
        if (it + 1) % args.validate_every == 0 or last:
            row["validation_eta"] = evaluate(args, actor, args.val_envs, args.val_seed)
            if row["validation_eta"] > best[0]:
                best = (row["validation_eta"], copy.deepcopy(actor.state_dict()))
        history.append(row)
        if args.verbose:
            val = f"  validation eta {row['validation_eta']:.4e}" if "validation_eta" in row else ""
            print(f"iteration {it:4d}  {elapsed:6.0f} s  mean scaled AUV reward per slice "
                  f"{row['mean_scaled_auv_reward']:+.3f}{val}", file=sys.stderr, flush=True)
        if last:
            break
    collector.shutdown()
    actor.load_state_dict(best[1])
    return {"actor": actor, "history": history, "train_seconds": time.monotonic() - start,
            "best_validation_eta": best[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="a TOML config (default: the built-in paper config)")
    parser.add_argument("--set", dest="overrides", type=parse_override, action="append", default=[],
                        metavar="KEY=VALUE", help="a scenario field, as the envs' keywords (num_auvs=7, epsilon=0.02)")
    parser.add_argument("--iterations", type=int, default=500,
                        help="training budget: collections of envs x steps frames, each followed by the PPO epochs")
    parser.add_argument("--minutes", type=float, default=None,
                        help="stop earlier after this much training time (the run then depends on the machine's speed)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--envs", type=int, default=32, help="environments K of the training batch")
    parser.add_argument("--steps", type=int, default=100, help="steps per environment per iteration")
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--minibatch", type=int, default=800)
    parser.add_argument("--lr", type=float, default=3e-4)
    parser.add_argument("--clip", type=float, default=0.2)
    parser.add_argument("--entropy", type=float, default=1e-3)
    parser.add_argument("--gamma", type=float, default=0.99)
    parser.add_argument("--lmbda", type=float, default=0.95)
    parser.add_argument("--reward-scale", type=float, default=0.1)
    parser.add_argument("--energy-price", type=float, default=0.45,
                        help="the envs' price per kJ spent (the scenario's default is 0.3); a --set energy_price_per_kj wins")
    parser.add_argument("--eta-bonus", type=float, default=1000.0,
                        help="adds this x the slot's eta (1/s) to the scaled reward of the AUVs flying its last step")
    parser.add_argument("--max-grad-norm", type=float, default=1.0)
    parser.add_argument("--hidden", type=int, default=64)
    parser.add_argument("--init-scale", type=float, default=0.1,
                        help="the residual's initial scale (its mean starts at 0: the heuristic's action)")
    parser.add_argument("--eval-envs", type=int, default=32, help="evaluation episodes (one per environment)")
    parser.add_argument("--eval-seed", type=int, default=1_000_000)
    parser.add_argument("--validate-every", type=int, default=25, help="iterations between validations")
    parser.add_argument("--val-envs", type=int, default=8, help="validation episodes")
    parser.add_argument("--val-seed", type=int, default=2_000_000, help="validation seeds (apart from evaluation's)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (the budget is for one core)")
    parser.add_argument("--json", action="store_true", help="print one JSON document at the end")
    parser.add_argument("--quiet", dest="verbose", action="store_false",
                        help="no progress lines (they go to standard error)")
    args = parser.parse_args()
    args.overrides = dict(args.overrides)
    torch.set_num_threads(args.threads)
    heuristic = evaluate(args)
    torch.manual_seed(args.seed)
    untrained = evaluate(args, make_actor(make_env(args, 1, 0), args.hidden, args.init_scale))
    result = train(args)
    learned = evaluate(args, result["actor"])
    doc = {
        "heuristic_eta": heuristic,
        "untrained_eta": untrained,
        "learned_eta": learned,
        "ratio_to_heuristic": learned / heuristic,
        "train_seconds": result["train_seconds"],
        "iterations": len(result["history"]),
        "best_validation_eta": result["best_validation_eta"],
        "validations": [
            {"seconds": r["seconds"], "eta": r["validation_eta"]} for r in result["history"] if "validation_eta" in r
        ],
        "eval_episodes": args.eval_envs,
        "seed": args.seed,
        "config": args.config,
        "overrides": args.overrides,
        "energy_price_per_kj": args.energy_price,
    }
    if args.json:
        print(json.dumps(doc))
        return
    print(f"heuristic (zero residual): eta {heuristic:.4e} /s")
    print(f"untrained actor, greedy:   eta {untrained:.4e} /s ({untrained / heuristic:.0%} of the heuristic)")
    print(f"trained actor, greedy:     eta {learned:.4e} /s ({learned / heuristic:.0%} of the heuristic), "
          f"after {result['train_seconds'] / 60:.1f} min, {len(result['history'])} iterations")


if __name__ == "__main__":
    main()

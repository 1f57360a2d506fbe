"""The BenchMARL task: :class:`HmappoTask` (the task enum: ``PAPER`` and ``PAPER_SCRATCH``, the paper's
scenario with and without the heuristic as prior, and ``SCENARIO``, any config file), its :class:`TaskConfig` and :class:`HmappoTaskClass`, which builds
:class:`~hmappo_env.benchmarl.rows.AuvRowsEnv` and hands BenchMARL its unbatched specs.

The group is ``"auv"``, one agent per row (``{"auv": ["auv"]}``); the critic's input is the
row's ``state``; ``mask`` stays in the data but not in the model's inputs, and
:class:`~hmappo_env.benchmarl.active.ActiveRows` keeps only the acting rows in every replay
buffer. The yaml files are in this package (``conf/task/hmappo/``), not BenchMARL's."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

from benchmarl.environments.common import Task, TaskClass
from benchmarl.utils import DEVICE_TYPING
from tensordict import TensorDictBase
from torchrl.data import Composite
from torchrl.envs import EnvBase, Transform

from hmappo_env.benchmarl.active import ActiveRows
from hmappo_env.benchmarl.rows import EFFICIENCY, AuvRowsEnv, unwrap

__all__ = ["CONF_DIR", "ENV_NAME", "HmappoTask", "HmappoTaskClass", "TaskConfig"]

ENV_NAME = "hmappo"
CONF_DIR = Path(__file__).parent / "conf"  # hydra's search path entry: task/hmappo/<name>.yaml


@dataclass
class TaskConfig:
    """A task's fields, as in its yaml and on hydra's command line (``task.<field>=…``).

    ``config``: a scenario file (``configs/…toml``; None, the paper's scenario built into the
    package); ``central``: ``"heuristic"`` or ``"random"``; ``prior``: ``"heuristic"`` (the action is
    a residual on the heuristic's) or ``"none"``; ``residual_scale``, ``reward_scale``:
    :mod:`hmappo_env.benchmarl.rows`; ``overrides``: scenario fields by name, as the envs' keyword
    arguments (``{"energy_price_per_kj": 0.45}``)."""

    config: Optional[str] = None
    central: str = "heuristic"
    prior: str = "heuristic"
    residual_scale: Any = 1.0  # a number, or four (power, thrust x, y, z)
    reward_scale: float = 1.0
    overrides: Dict[str, Any] = field(default_factory=dict)


class HmappoTaskClass(TaskClass):
    """Builds the AUVs-as-rows env from the task's config; see the module documentation."""

    def get_env_fun(
        self, num_envs: int, continuous_actions: bool, seed: Optional[int], device: DEVICE_TYPING
    ) -> Callable[[], EnvBase]:
        if not continuous_actions:
            raise ValueError("hmappo: the AUVs' actions are continuous; pick an algorithm that takes them")
        cfg = dict(self.config)
        if self.name == "SCENARIO" and not cfg.get("config"):
            raise ValueError(
                "task.config: the scenario task needs a scenario file (task.config=configs/scenarios/….toml)"
            )
        overrides = dict(cfg.pop("overrides", None) or {})
        return lambda: AuvRowsEnv(num_envs=num_envs, seed=seed, device=device, **cfg, **overrides)

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def max_steps(self, env: EnvBase) -> int:
        return env.max_steps

    def has_render(self, env: EnvBase) -> bool:
        return False

    def group_map(self, env: EnvBase) -> Dict[str, List[str]]:
        return {"auv": ["auv"]}

    def observation_spec(self, env: EnvBase) -> Composite:
        auv = _specs(env)["auv"]
        return Composite(auv=Composite(observation=auv["observation"], shape=auv.shape))

    def info_spec(self, env: EnvBase) -> Optional[Composite]:
        return None

    def state_spec(self, env: EnvBase) -> Optional[Composite]:
        return Composite(state=_specs(env)["state"])

    def action_spec(self, env: EnvBase) -> Composite:
        return Composite(auv=_specs(env)["action"])

    def action_mask_spec(self, env: EnvBase) -> Optional[Composite]:
        return None

    @staticmethod
    def env_name() -> str:
        return ENV_NAME

    @staticmethod
    def log_info(batch: TensorDictBase) -> Dict[str, float]:
        """The share of the collected AUV-steps that act (the rows the losses see), and the mean
        efficiency eta (1/s) of the slots that ended in the batch."""
        logged = {"collection/hmappo/acting_share": float(batch.get(("auv", "mask")).float().mean())}
        ended = batch.get(("next", "slot_end")) > 0
        if bool(ended.any()):
            eta = batch.get(("next", "slot"))[..., EFFICIENCY][ended]
            logged["collection/hmappo/slot_eta_per_s"] = float(eta.mean())
        return logged

    def get_replay_buffer_transforms(self, env: EnvBase, group: str) -> List[Transform]:
        return [ActiveRows()]


def _specs(env: EnvBase) -> dict:
    """The env's unbatched specs (``env`` may be wrapped in BenchMARL's transforms)."""
    return unwrap(env).row_specs(())


class HmappoTask(Task):
    """The hmappo tasks: ``PAPER`` (the paper's scenario, the AUVs learning a residual on the
    heuristic's flight), ``PAPER_SCRATCH`` (the same, from scratch: ``prior: none``) and
    ``SCENARIO`` (any config file, ``config`` required); their yaml in ``conf/task/hmappo/``."""

    PAPER = None
    PAPER_SCRATCH = None
    SCENARIO = None

    @staticmethod
    def associated_class():
        return HmappoTaskClass

    def get_from_yaml(self, path: Optional[str] = None) -> TaskClass:
        """The task with its yaml's config: this package's ``conf/task/hmappo/<name>.yaml``
        unless ``path`` names another."""
        if path is None:
            path = str(CONF_DIR / "task" / ENV_NAME / f"{self.name.lower()}.yaml")
        return super().get_from_yaml(path)

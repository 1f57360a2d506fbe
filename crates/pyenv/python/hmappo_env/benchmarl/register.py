"""Registering the hmappo tasks with BenchMARL, which lists its tasks in module-level
registries filled at import: :func:`register` adds ``hmappo/paper`` and ``hmappo/scenario`` to
them, makes :class:`~hmappo_env.benchmarl.task.TaskConfig` the schema BenchMARL type-checks
their configs with, and stores that schema where hydra finds it (``hmappo_<task>_config``, the
name the yaml files' ``defaults`` name). Idempotent."""

from __future__ import annotations

import sys
import types

import benchmarl.environments as environments

from hmappo_env.benchmarl.task import ENV_NAME, HmappoTask, TaskConfig

__all__ = ["register"]


def register() -> None:
    """Adds the hmappo tasks to BenchMARL's registries and hydra's config store."""
    # BenchMARL finds a task's schema as benchmarl.environments.<env>.<task>.TaskConfig.
    package = f"{environments.__name__}.{ENV_NAME}"
    if package not in sys.modules:
        sys.modules[package] = types.ModuleType(package)
    for task in HmappoTask:
        name = task.name.lower()
        module = types.ModuleType(f"{package}.{name}")
        module.TaskConfig = TaskConfig
        sys.modules[module.__name__] = module
        environments.task_config_registry[f"{ENV_NAME}/{name}"] = task
        environments._task_class_registry[f"{ENV_NAME}_{name}"] = TaskConfig
    if HmappoTask not in environments.tasks:
        environments.tasks.append(HmappoTask)
    _store_schemas()


def _store_schemas() -> None:
    try:
        from hydra.core.config_store import ConfigStore
    except ImportError:  # hydra is only needed by the command line
        return
    store = ConfigStore.instance()
    for task in HmappoTask:
        store.store(name=f"{ENV_NAME}_{task.name.lower()}_config", group="task", node=TaskConfig)

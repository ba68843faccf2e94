"""``NavzooRayLauncher``: each job of a hydra multirun is a ``ray.remote`` task.

    navzoo train -m experiment=demo seed=0,1 hydra/launcher=navzoo_ray

``init`` holds the keyword arguments of ``ray.init()`` (``address: null`` starts a local cluster
with this machine's cores; ``address: auto`` or ``ray://host:10001`` joins an existing one) and
``remote`` the ``ray.remote()`` options of every job (``num_cpus: 1``: one core per job).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from hydra.core.utils import JobReturn
from hydra.plugins.launcher import Launcher
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

__all__ = ["NavzooRayLauncher"]


class NavzooRayLauncher(Launcher):
    def __init__(self, init: Any = None, remote: Any = None) -> None:
        self.init = _plain(init)
        self.remote = _plain(remote)
        self.config: DictConfig | None = None
        self.task_function: TaskFunction | None = None
        self.hydra_context: HydraContext | None = None

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        self.config = config
        self.task_function = task_function
        self.hydra_context = hydra_context

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        from ._core import launch  # imports ray

        return launch(self, job_overrides, initial_job_idx)


def _plain(node: Any) -> dict:
    """A launcher config section as a plain dict (``None`` entries are left to ray's defaults)."""
    if node is None:
        return {}
    if isinstance(node, DictConfig):
        node = OmegaConf.to_container(node, resolve=True)
    return {k: v for k, v in dict(node).items() if v is not None}

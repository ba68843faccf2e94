"""The Ray side of ``NavzooRayLauncher`` (imported only when a sweep launches)."""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import ray
from hydra.core.hydra_config import HydraConfig
from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, configure_log, filter_overrides, run_job, setup_globals
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, open_dict

log = logging.getLogger(__name__)

# printed by every job from inside its Ray worker (and logged by the driver once it returns)
MARKER = "navzoo_ray"


def _run_job(idx: int, overrides: Sequence[str], hydra_context: HydraContext, config: DictConfig,
             task_function: TaskFunction, singleton_state: dict[Any, Any], driver_cwd: str) -> tuple[JobReturn, dict]:
    """One hydra job inside a Ray worker: the body of hydra's own launchers' ``execute_job``."""
    setup_globals()
    Singleton.set_state(singleton_state)
    ctx = ray.get_runtime_context()
    where = {"pid": os.getpid(), "node_id": ctx.get_node_id(), "task_id": ctx.get_task_id(),
             "worker_id": ctx.get_worker_id()}
    print(f"{MARKER}: job #{idx} running in ray worker pid={where['pid']} node={where['node_id']}", flush=True)
    previous_cwd = os.getcwd()
    if os.path.isdir(driver_cwd):  # a local cluster: relative run folders resolve as in the driver
        os.chdir(driver_cwd)
    try:
        sweep_config = hydra_context.config_loader.load_sweep_config(config, list(overrides))
        with open_dict(sweep_config):
            sweep_config.hydra.job.id = f"{sweep_config.hydra.job.name}_{idx}"
            sweep_config.hydra.job.num = idx
        HydraConfig.instance().set_config(sweep_config)
        ret = run_job(hydra_context=hydra_context, config=sweep_config, task_function=task_function,
                      job_dir_key="hydra.sweep.dir", job_subdir_key="hydra.sweep.subdir")
    finally:
        os.chdir(previous_cwd)
    return ret, where


def launch(launcher: Any, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
    setup_globals()
    assert launcher.config is not None and launcher.task_function is not None and launcher.hydra_context is not None
    configure_log(launcher.config.hydra.hydra_logging, launcher.config.hydra.verbose)
    sweep_dir = Path(str(launcher.config.hydra.sweep.dir))
    sweep_dir.mkdir(parents=True, exist_ok=True)

    if not ray.is_initialized():
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage reports unless asked for
        init = {"include_dashboard": False, **launcher.init}
        if init.get("address"):  # joining a cluster: its resources are its own
            init.pop("num_cpus", None)
            init.pop("num_gpus", None)
        ray.init(**init)
    log.info(f"{MARKER}: Ray {ray.__version__} (driver pid={os.getpid()}, cluster CPUs="
             f"{ray.cluster_resources().get('CPU', 0):g}) is launching {len(job_overrides)} jobs, "
             f"ray.remote({', '.join(f'{k}={v}' for k, v in launcher.remote.items())})")
    log.info(f"Launching jobs, sweep output dir : {sweep_dir}")
    for idx, overrides in enumerate(job_overrides):
        log.info(f"\t#{initial_job_idx + idx} : {' '.join(filter_overrides(overrides))}")

    remote_job = ray.remote(**launcher.remote)(_run_job) if launcher.remote else ray.remote(_run_job)
    singleton_state = Singleton.get_state()
    refs = [remote_job.remote(initial_job_idx + idx, list(overrides), launcher.hydra_context, launcher.config,
                              launcher.task_function, singleton_state, os.getcwd())
            for idx, overrides in enumerate(job_overrides)]
    runs = []
    for idx, (ret, where) in enumerate(ray.get(refs)):
        log.info(f"{MARKER}: job #{initial_job_idx + idx} {ret.status.name} in ray worker pid={where['pid']} "
                 f"node={where['node_id']}")
        runs.append(ret)
    return runs

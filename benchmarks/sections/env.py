"""Section ``env``: env steps per second, each headline beside a peer env measured in the same run.

* ``gym.make("DynamicObstacleNav-v0")`` with its defaults (gym.make's wrappers, 500-step limit),
  random actions drawn with numpy before the timed loop, resets counted in the time;
  peer: highway-env's ``gym.make("highway-fast-v0")`` the same way (actions pre-sampled from its
  space), in this process;
* the native vector env ``gym.make_vec("DynamicObstacleNav-v0", num_envs=B,
  vectorization_mode="vector_entry_point")`` for each B in ``sizes`` (env-steps/s = B * steps / s);
  peer of the B = ``peer_vector_size`` row: ``gym.make_vec("highway-fast-v0", num_envs=B,
  vectorization_mode="sync")`` (highway-env has no batched env; sync is the one-process vector env);
* the resident memory added by creating and stepping a 64-env vector env (``VmRSS``);
* ``gym.make("QuadDepthAvoid-v1")`` (84 x 84 depth, level 1) in a fresh child process (its peak RSS
  is one env process's); peer: gym-pybullet-drones' vision ``HoverAviary`` in its own child
  process (how it is installed and run: ``sections/drones_peer.py``);
* ``GravityFromImage-v0``: static mode labelled frames/s (64 x 64 RGB, town building included) and
  flight mode IMU samples/s, each in a fresh child process, wall-clock and CPU time.

Every configuration is warmed up first (numba compiles on the first call); warm-up is untimed.
Design targets: single env >= 5,000 steps/s, 64-env vector >= 50,000 env-steps/s,
quad >= 400 steps/s per process, gravity static >= 150 frames/s, every env process < 300 MB.
"""

from __future__ import annotations

import importlib.util
import time
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from . import drones_peer
from .common import ChildError, current_rss_mb, peak_rss_mb, peer_figure, peer_skipped, row, run_child

TITLE = "Env throughput"
ENV_ID = "DynamicObstacleNav-v0"
PEER_ID = "highway-fast-v0"
QUAD_ID = "QuadDepthAvoid-v1"
TARGETS = {"single": 5000.0, "vector64": 50000.0, "quad": 400.0, "gravity_static": 150.0, "rss_mb": 300.0}
VECTOR_TARGET_SIZE = 64
DEFAULTS = {"runs": 5, "steps": 20000, "vector_steps": 2000, "sizes": "8,64,256", "warmup": 200,
            "peer_steps": 300, "peer_vector_size": 64, "peer_vector_steps": 5, "quad_steps": 2000,
            "drones_steps": 500, "gravity_frames": 1000, "gravity_samples": 3000}
QUICK = {"runs": 2, "steps": 300, "vector_steps": 50, "sizes": "8", "warmup": 50,
         "peer_steps": 20, "peer_vector_size": 8, "peer_vector_steps": 2, "quad_steps": 30,
         "drones_steps": 20, "gravity_frames": 20, "gravity_samples": 50}
PEER_WARMUP = 10  # highway-env needs no compilation; a few steps load its modules
MIN_SCALED_VECTOR_STEPS = 200


def vector_steps_for(num_envs: int, vector_steps: int) -> int:
    """B <= 64 use ``vector_steps``; larger B use ``vector_steps * 64 / B`` (at least 200, at most ``vector_steps``)."""
    if num_envs <= 64:
        return vector_steps
    return min(vector_steps, max(MIN_SCALED_VECTOR_STEPS, vector_steps * 64 // num_envs))


# --------------------------------------------------------------------------- timing
def time_single(env: gym.Env, actions) -> tuple[float, int]:
    """Step ``env`` once per pre-generated action, resetting on termination/truncation; (seconds, resets)."""
    resets = 0
    step, reset = env.step, env.reset
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
            resets += 1
    return time.perf_counter() - t0, resets


def navzoo_actions(env: gym.Env, n: int, seed: int) -> np.ndarray:
    """``n`` uniform random actions in [-1, 1]^2 for the navzoo env, drawn with numpy."""
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (n, 2)).astype(np.float32)


def space_actions(env: gym.Env, n: int, seed: int) -> list:
    """``n`` actions pre-sampled from ``env.action_space`` (seeded)."""
    env.action_space.seed(seed)
    return [env.action_space.sample() for _ in range(n)]


def bench_single(env_id: str, steps: int, runs: int, warmup: int, seed: int, make_actions,
                 desc: str | None = None) -> dict[str, Any]:
    """``runs`` timed runs of ``steps`` steps of ``gym.make(env_id)`` after ``warmup`` untimed ones."""
    env = gym.make(env_id)
    try:
        env.reset(seed=seed)
        if warmup:
            time_single(env, make_actions(env, warmup, seed + 10_000))
        rates, resets = [], []
        for run in tqdm(range(runs), desc=desc, unit="run", leave=False, disable=desc is None):
            sec, n_resets = time_single(env, make_actions(env, steps, seed + 1 + run))
            rates.append(steps / sec)
            resets.append(n_resets)
    finally:
        env.close()
    return {"steps_per_s": rates, "resets": resets}


def bench_vector(env_id: str, num_envs: int, steps: int, runs: int, warmup: int, seed: int, *,
                 mode: str = "vector_entry_point", desc: str | None = None) -> list[float]:
    """``runs`` timed runs of ``steps`` vector steps (env-steps/s); the vector env resets finished worlds itself."""
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode)
    try:
        env.reset(seed=seed)
        if mode == "vector_entry_point":
            rng = np.random.default_rng(seed + num_envs)
            sample = lambda n: rng.uniform(-1.0, 1.0, (n, num_envs, 2)).astype(np.float32)
        else:
            env.action_space.seed(seed)
            sample = lambda n: [env.action_space.sample() for _ in range(n)]
        for a in sample(warmup):
            env.step(a)
        rates = []
        step = env.step
        for _ in tqdm(range(runs), desc=desc, unit="run", leave=False, disable=desc is None):
            actions = sample(steps)
            t0 = time.perf_counter()
            for a in actions:
                step(a)
            rates.append(num_envs * steps / (time.perf_counter() - t0))
    finally:
        env.close()
    return rates


def measure_vector_rss(num_envs: int, steps: int, seed: int) -> dict[str, Any]:
    """RSS (MB) before and after creating a ``num_envs`` vector env, resetting it and stepping it ``steps`` times."""
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, num_envs, 2)).astype(np.float32)
    before = current_rss_mb()
    env = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point")
    env.reset(seed=seed)
    for a in actions:
        env.step(a)
    after = current_rss_mb()
    env.close()
    delta = None if before is None or after is None else after - before
    return {"num_envs": num_envs, "steps": steps, "rss_before_mb": before, "rss_after_mb": after, "rss_delta_mb": delta}


def highway_version() -> tuple[str | None, str | None]:
    """(version, None) when highway-env imports (importing it registers its ids), else (None, why not)."""
    if importlib.util.find_spec("highway_env") is None:
        return None, 'not installed (pip install -c constraints.txt -e ".[bench]")'
    try:
        import highway_env
    except ImportError as exc:
        return None, f"not importable: {exc}"
    from importlib.metadata import version

    return getattr(highway_env, "__version__", None) or version("highway-env"), None


# --------------------------------------------------------------------------- children
def child_quad(params: dict[str, Any]) -> dict[str, Any]:
    """QuadDepthAvoid-v1 with its defaults in this (fresh) process: steps/s and the peak RSS."""
    import navzoo  # noqa: F401

    out = bench_single(QUAD_ID, params["steps"], params["runs"], params["warmup"], params["seed"], space_actions)
    return {**out, "peak_rss_mb": peak_rss_mb()}


def child_gravity(params: dict[str, Any]) -> dict[str, Any]:
    """GravityFromImage-v0 in this (fresh) process: static frames/s or flight IMU samples/s, wall and CPU."""
    from navzoo.envs.gravity.env import GravityFromImageEnv

    n, flight = params["n"], params["mode"] == "flight"
    env = (GravityFromImageEnv(mode="flight", flight_duration=(params["warmup"] + n * params["runs"]) / 100.0 + 2.0)
           if flight else GravityFromImageEnv())
    env.reset(seed=params["seed"])
    action = np.array([0, 0, -1], np.float32)
    for _ in range(params["warmup"]):
        env.step(action)
    wall, cpu = [], []
    for _ in range(params["runs"]):
        w, c = time.perf_counter(), time.process_time()
        for _ in range(n):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        wall.append(n / (time.perf_counter() - w))
        cpu.append(n / max(time.process_time() - c, 1e-9))
    return {"wall": wall, "cpu": cpu, "peak_rss_mb": peak_rss_mb()}


CHILDREN = {"quad": child_quad, "gravity": child_gravity, "drones_peer": drones_peer.child}


# --------------------------------------------------------------------------- section
def tasks(s: dict[str, Any]) -> list[str]:
    """The measurements of this section in order (the progress bar's steps)."""
    return ["single env + highway-fast-v0 peer", "vector envs + highway-fast-v0 sync peer",
            "QuadDepthAvoid-v1 + gym-pybullet-drones peer", "GravityFromImage-v0"]


def run(s: dict[str, Any], bar: tqdm) -> tuple[list[dict[str, Any]], dict[str, Any], list[str]]:
    """Measure the section; returns (rows, extra JSON, notes)."""
    import navzoo  # noqa: F401  (registers the ids)

    runs, seed, warmup = s["runs"], s["seed"], s["warmup"]
    rows: list[dict[str, Any]] = []
    notes: list[str] = []
    extra: dict[str, Any] = {}
    hw_version, hw_reason = (None, "skipped (--no-peer)") if s["no_peer"] else highway_version()
    extra["highway_env"] = hw_version

    # single env and its peer
    bar.set_postfix_str("single")
    single = bench_single(ENV_ID, s["steps"], runs, warmup, seed, navzoo_actions, desc="single")
    peak_single = peak_rss_mb()
    peer_desc = f"highway-env {PEER_ID}, single env"
    if hw_version:
        bar.set_postfix_str(PEER_ID)
        p = bench_single(PEER_ID, s["peer_steps"], runs, min(warmup, PEER_WARMUP), seed, space_actions, desc=PEER_ID)
        peer = peer_figure(peer_desc, p["steps_per_s"], steps_per_run=s["peer_steps"], resets=p["resets"],
                           version=hw_version)
    else:
        peer = peer_skipped(peer_desc, hw_reason)
    rows.append(row("nav_single", f"{ENV_ID}, single env (gym.make defaults)", "steps/s", single["steps_per_s"],
                    target=(">=", TARGETS["single"]), peer=peer, steps_per_run=s["steps"], resets=single["resets"]))
    bar.update()

    # vector envs; memory of a 64-env vector env first, before the timed runs allocate anything
    vector64_rss = measure_vector_rss(64, max(warmup, 1), seed)
    for b in s["sizes"]:
        bar.set_postfix_str(f"vector B={b}")
        steps = vector_steps_for(b, s["vector_steps"])
        rates = bench_vector(ENV_ID, b, steps, runs, warmup, seed, desc=f"vector B={b}")
        peer = None
        if b == s["peer_vector_size"]:
            peer_desc = f"highway-env {PEER_ID}, {b} envs, sync vector env"
            if hw_version:
                bar.set_postfix_str(f"{PEER_ID} x{b}")
                p_rates = bench_vector(PEER_ID, b, s["peer_vector_steps"], runs, min(warmup, 2), seed, mode="sync",
                                       desc=f"{PEER_ID} x{b}")
                peer = peer_figure(peer_desc, p_rates, steps_per_run=s["peer_vector_steps"], version=hw_version)
            else:
                peer = peer_skipped(peer_desc, hw_reason)
        target = (">=", TARGETS["vector64"]) if b == VECTOR_TARGET_SIZE else None
        rows.append(row(f"nav_vector_{b}", f"{ENV_ID}, native vector env, {b} worlds", "env-steps/s", rates,
                        target=target, peer=peer, num_envs=b, steps_per_run=steps))
    peak_vector = peak_rss_mb()
    bar.update()

    # quad and its peer, each in its own child process
    bar.set_postfix_str("quad")
    quad = run_child("quad", {"steps": s["quad_steps"], "runs": runs, "warmup": min(warmup, 20), "seed": seed})
    peer_desc = drones_peer.FIGURE
    drones, drones_reason = (None, "skipped (--no-peer)") if s["no_peer"] else drones_peer.ensure(not s["no_install"])
    peer = peer_rss = None
    if drones is not None:
        bar.set_postfix_str("gym-pybullet-drones")
        try:
            d = run_child("drones_peer", {"steps": s["drones_steps"], "runs": runs, "warmup": min(warmup, 20),
                                          "seed": seed})
            peer = peer_figure(peer_desc, d["steps_per_s"], steps_per_run=s["drones_steps"], resets=d["resets"],
                               reset_seconds=d["reset_seconds"], obs_shape=d["obs_shape"], versions=d["versions"])
            n_resets, t_reset = sum(d["resets"]), sum(d["reset_seconds"])
            t_total = sum(s["drones_steps"] / r for r in d["steps_per_s"])
            notes.append(f"gym-pybullet-drones peer: random RPM actions tip the drone past HoverAviary's 0.4 rad "
                         f"truncation, {n_resets} resets in {runs * s['drones_steps']} steps "
                         f"({1e3 * t_reset / max(n_resets, 1):.0f} ms each: resetSimulation and URDF reloads), "
                         f"counted as QuadDepthAvoid-v1's resets are; without them it ran "
                         f"{runs * s['drones_steps'] / max(t_total - t_reset, 1e-9):,.0f} steps/s")
            peer_rss = peer_figure(peer_desc + ", process", [d["peak_rss_mb"]])
        except ChildError as exc:
            drones_reason = "failed to run: " + str(exc).splitlines()[-1][:200]
    if peer is None:
        peer = peer_skipped(peer_desc, drones_reason)
        peer_rss = peer_skipped(peer_desc + ", process", drones_reason)
    rows.append(row("quad_single", f"{QUAD_ID}, single env, 84x84 depth (child process)", "steps/s",
                    quad["steps_per_s"], target=(">=", TARGETS["quad"]), peer=peer, steps_per_run=s["quad_steps"],
                    resets=quad["resets"]))
    rows.append(row("quad_rss", f"{QUAD_ID} process peak RSS", "MB", [quad["peak_rss_mb"]], higher_is_better=False,
                    target=("<", TARGETS["rss_mb"]), peer=peer_rss))
    bar.update()

    # gravity env, static and flight, each in its own child process
    bar.set_postfix_str("gravity")
    g_warm = min(warmup, 20)
    static = run_child("gravity", {"mode": "static", "n": s["gravity_frames"], "runs": runs, "warmup": g_warm,
                                   "seed": seed})
    flight = run_child("gravity", {"mode": "flight", "n": s["gravity_samples"], "runs": runs, "warmup": g_warm,
                                   "seed": seed})
    rows.append(row("gravity_static", "GravityFromImage-v0 static, 64x64 RGB frames (child process, wall)",
                    "frames/s", static["wall"], target=(">=", TARGETS["gravity_static"]), cpu_time_rate=static["cpu"],
                    frames_per_run=s["gravity_frames"]))
    rows.append(row("gravity_static_rss", "GravityFromImage-v0 static process peak RSS", "MB",
                    [static["peak_rss_mb"]], higher_is_better=False, target=("<", TARGETS["rss_mb"])))
    rows.append(row("gravity_flight", "GravityFromImage-v0 flight, IMU samples (camera 10 Hz, LiDAR 5 Hz; wall)",
                    "samples/s", flight["wall"], cpu_time_rate=flight["cpu"], samples_per_run=s["gravity_samples"]))
    rows.append(row("gravity_flight_rss", "GravityFromImage-v0 flight process peak RSS", "MB",
                    [flight["peak_rss_mb"]], higher_is_better=False, target=("<", TARGETS["rss_mb"])))
    bar.update()

    rss = vector64_rss["rss_delta_mb"]
    notes.append(f"memory: peak RSS {peak_single:.0f} MB after the single-env runs, {peak_vector:.0f} MB after the "
                 f"vector runs; a 64-world vector env adds "
                 + ("n/a" if rss is None else f"{rss:+.1f} MB (VmRSS {vector64_rss['rss_after_mb']:.0f} MB after)"))
    notes.append("peers: highway-env in this process; QuadDepthAvoid-v1 and the gym-pybullet-drones HoverAviary each "
                 "in a fresh child process (drones peer: swarm-drone-gym's copy of gym_pybullet_drones run with "
                 "navzoo's pybullet, see benchmarks/sections/drones_peer.py); random actions, resets counted")
    med = lambda xs: sorted(xs)[len(xs) // 2]
    notes.append(f"GravityFromImage-v0 per CPU second (independent of other load): static {med(static['cpu']):,.0f} "
                 f"frames/s, flight {med(flight['cpu']):,.0f} samples/s")
    extra["memory"] = {"peak_rss_mb_after_single": peak_single, "peak_rss_mb_after_vector": peak_vector,
                       "vector64": vector64_rss}
    return rows, extra, notes

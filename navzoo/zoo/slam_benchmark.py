"""``navzoo slam-benchmark``: the Monte-Carlo benchmark of paper 002, SRCKF-PHD-SLAM vs RB-PHD-SLAM.

    navzoo slam-benchmark --workers 2                     # the full design, 480 jobs, resumable
    navzoo slam-benchmark --only ablation --workers 2     # one block
    navzoo slam-benchmark --quick --out-dir /tmp/slam     # smoke test: 2 seeds, 40 steps, 3 cells, 20 jobs

A *job* is one filter on one simulated run: (cell, variant, seed). A cell fixes the clutter
rate, P_D and the particle count; a variant fixes ``transform``, ``pose_spread`` and ``weighting``
of ``navzoo.estimators.slam.PHDSLAM``. Every variant but the weighting block's two weights the
particles by Mullane's single-feature strategy (``weighting="single_feature"``, the issue's).
The design (issue 56, item 10, plus the weighting block; every number ours except P_D 0.95,
the seed's):

* ``grid``: clutter rate in {0, 5, 10, 20} per scan x P_D in {0.95, 0.8}, 50 particles, RB and
  SRCKF (320 jobs at 20 seeds);
* ``particles``: 10 and 100 particles at clutter 10, P_D 0.95, RB and SRCKF (80 jobs);
* ``ablation``: {ekf, srckf} x {none, predictive} at clutter 10, P_D 0.95, 50 particles. Two of
  the four (RB = ekf + none, SRCKF = srckf + predictive) are the grid's jobs of that cell and are
  not run twice (40 new jobs);
* ``weighting``: RB and SRCKF with the scan weight (``weighting="scan"``: the PHD predictive
  likelihood of the whole scan, the single-cluster PHD weighting of Lee, Clark and Salvi and of
  Swain and Clark) at the same cell, ``rb_scan`` and ``srckf_scan`` (40 jobs); their
  single-feature counterparts are the grid's jobs of that cell. In all 480 jobs at 20 seeds.

Order: the default cell's rb, srckf, rb_scan and srckf_scan jobs come first, seed by seed (the
four variants of seed 1000, then of 1001, ...), so a partial run already holds paired headline
comparisons; then the rest, cell by cell.

Seeds: 20 paired seeds, ``BENCHMARK_SEEDS`` = 1000..1019, disjoint from the test seeds (9001-9003).
A seed is both the ``Scenario`` seed and the filter's seed, for every variant of a cell (common
random numbers: the variants of a pair see the same world, odometry and scans, and draw their
particles from the same generator state); the scenario's separate streams also keep the world,
odometry and measurement noise of a seed the same across cells. Each run is one full lap of
``ScenarioConfig``'s default loop (604 steps); the filter gets the true noise parameters of the
scenario (``filter_models``).

Per job (``run_job``), each step: position error (m), heading error (rad, wrapped), OSPA
(c = 5 m, p = 1) with its localisation part, GOSPA (c = 5 m, p = 1, alpha = 2) with the numbers
of assigned, missed and false landmarks (its three terms are ``loc = gospa - (c/2)(missed +
false)``, ``missed (c/2) n_missed``, ``false (c/2) n_false`` for p = 1), the expected landmark
count (the PHD mass), the extracted map size, the true count (landmarks seen so far,
``ScenarioRun.seen[k]``), the effective sample size and the milliseconds of ``PHDSLAM.step``. The
maps are scored against the landmarks seen so far. The estimated pose is kept too, and the
final extracted map. A summary (position and heading RMSE over the run, mean OSPA / GOSPA,
final count errors, median and mean ms per step, resampling count) is computed at full
resolution; the per-step arrays are stored every ``STRIDE`` = 2 steps (float16 for the errors,
counts and timings, float32 for the pose), which keeps a job file near 10 kB and the 480 files
near 5 MB.

Files: ``results/slam/jobs/<cell>__<variant>__seed<k>.npz`` (``job_path``), a compressed npz with
the arrays and a ``meta`` JSON string (the job's settings, ``Job.settings``: its fields, the
transform, the pose spread and, for a weighting other than single-feature, ``weighting``; the
summary, the metric parameters and the ``provenance``, ``navzoo.zoo.provenance``), written
atomically (``navzoo.core.atomic``). A rerun skips every job whose file loads and whose settings
and metric parameters equal the job's (``read_job``, ``metric_settings``): a killed run
resumes where it stopped. Jobs run in spawned worker processes
(``concurrent.futures.ProcessPoolExecutor``, as ``navzoo evaluate``; ``--workers 0`` in this
process) with a tqdm progress bar; each worker writes its own file, a failed job is reported
at the end (exit status 1) and does not stop the others. ``navzoo leaderboard`` builds
``results/tables/slam.md`` and the figures from the files (``navzoo.zoo.tables.slam``).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import io
import json
import math
import multiprocessing as mp
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from navzoo.core.atomic import atomic_write_bytes, remove_stale_temporaries

__all__ = ["Job", "VARIANTS", "LABELS", "ABLATION_VARIANTS", "WEIGHTING_VARIANTS", "HEAD_VARIANTS",
           "BLOCKS", "BENCHMARK_SEEDS", "TEST_SEEDS", "DEFAULT_CELL", "OSPA_C", "OSPA_P",
           "GOSPA_ALPHA", "STRIDE", "FORMAT", "RUNS_DIR", "QUICK_DIR", "plan_jobs", "job_path", "read_job",
           "filter_models", "metric_settings", "stored_steps", "run_job", "write_job_file", "run_benchmark", "main"]

#: variant name -> (transform, pose_spread, weighting) of PHDSLAM
VARIANTS = {
    "rb": ("ekf", "none", "single_feature"),                  # RB-PHD-SLAM (Mullane et al. 2011)
    "srckf": ("srckf", "predictive", "single_feature"),       # SRCKF-PHD-SLAM (paper 002)
    "ekf_predictive": ("ekf", "predictive", "single_feature"),
    "srckf_none": ("srckf", "none", "single_feature"),
    "rb_scan": ("ekf", "none", "scan"),                       # the weighting block
    "srckf_scan": ("srckf", "predictive", "scan"),
}
ABLATION_VARIANTS = ("rb", "srckf", "ekf_predictive", "srckf_none")
WEIGHTING_VARIANTS = ("rb_scan", "srckf_scan")
HEAD_VARIANTS = ("rb", "srckf", "rb_scan", "srckf_scan")  # the default cell's, run first
LABELS = {"rb": "RB-PHD-SLAM", "srckf": "SRCKF-PHD-SLAM", "ekf_predictive": "EKF + predictive",
          "srckf_none": "SRCKF + none", "rb_scan": "RB-PHD-SLAM, scan weight",
          "srckf_scan": "SRCKF-PHD-SLAM, scan weight"}
RESULTS_DIR = Path("results")  # navzoo.zoo.results.RESULTS_DIR; not imported, it would pull torch into each worker
BLOCKS = ("grid", "particles", "ablation", "weighting")
BENCHMARK_SEEDS = tuple(range(1000, 1020))  # 20 paired seeds; the tests use 9001-9003
TEST_SEEDS = (9001, 9002, 9003)
CLUTTER_RATES = (0.0, 5.0, 10.0, 20.0)
DETECTION_PROBS = (0.95, 0.8)
GRID_PARTICLES = 50
PARTICLE_COUNTS = (10, 100)
DEFAULT_CELL = (10.0, 0.95, 50)  # (clutter rate, P_D, particles): the particle, ablation and weighting block's cell
OSPA_C, OSPA_P, GOSPA_ALPHA = 5.0, 1.0, 2.0
STRIDE = 2  # per-step arrays are stored every STRIDE steps (the summary uses every step)
FORMAT = 1  # job-file format version
RUNS_DIR = RESULTS_DIR / "slam" / "jobs"
QUICK_DIR = RESULTS_DIR / "slam" / "quick"
QUICK_SEEDS, QUICK_STEPS = 2, 40

_SERIES = ("position_error", "heading_error", "ospa", "ospa_localisation", "gospa", "count", "ms", "ess")
_COUNTS = ("true_count", "map_size", "gospa_assigned", "gospa_missed", "gospa_false")


@dataclass(frozen=True, order=True)
class Job:
    """One filter on one run: the cell (clutter rate, P_D, particles), the variant and the seed.

    ``steps``: how many steps of the lap to run (None: the whole lap)."""

    clutter_rate: float
    p_d: float
    num_particles: int
    variant: str
    seed: int
    steps: int | None = None

    @property
    def cell(self) -> str:
        """``c10_pd0.95_n50``: the cell's name (file names, tables)."""
        return f"c{self.clutter_rate:g}_pd{self.p_d:g}_n{self.num_particles}"

    @property
    def name(self) -> str:
        return f"{self.cell}__{self.variant}__seed{self.seed}"

    @property
    def transform(self) -> str:
        return VARIANTS[self.variant][0]

    @property
    def pose_spread(self) -> str:
        return VARIANTS[self.variant][1]

    @property
    def weighting(self) -> str:
        return VARIANTS[self.variant][2]

    def settings(self) -> dict:
        """The job's settings as stored in its file (what ``read_job`` compares). ``weighting`` only
        when it is not the default single-feature one (the files made before it existed stay valid)."""
        out = {**asdict(self), "transform": self.transform, "pose_spread": self.pose_spread}
        if self.weighting != "single_feature":
            out["weighting"] = self.weighting
        return out


def _check_int(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{name}={value!r} must be an integer >= {low}")
    return int(value)


def _parse_blocks(only) -> tuple[str, ...]:
    if only is None:
        return BLOCKS
    blocks = [b.strip() for b in (only.split(",") if isinstance(only, str) else only)]
    bad = [b for b in blocks if b not in BLOCKS]
    if bad or not blocks:
        raise ValueError(f"only={only!r}: blocks must be a non-empty comma-separated subset of {', '.join(BLOCKS)}")
    return tuple(b for b in BLOCKS if b in blocks)


def plan_jobs(only=None, seeds=None, steps: int | None = None, num_particles: int | None = None,
              quick: bool = False) -> list[Job]:
    """The benchmark's jobs, each once, in a fixed order (module docstring).

    ``only``: blocks (``"grid,ablation"`` or a list; default all); ``seeds``: a number (the
    first of ``BENCHMARK_SEEDS`` and on) or a list of seeds; ``steps``: steps of the lap (None:
    all); ``num_particles``: replaces every cell's particle count (tests). ``quick``: 2 seeds,
    40 steps, the grid's two P_D cells at clutter 10, the particle block's 10 particles, the
    ablation and the weighting block. The default cell's ``HEAD_VARIANTS`` come first, seed by
    seed. Bad values raise ``ValueError`` naming them."""
    blocks = _parse_blocks(only)
    if seeds is None:
        seeds = QUICK_SEEDS if quick else len(BENCHMARK_SEEDS)
    if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
        n = _check_int("seeds", seeds, 1)
        seeds = [BENCHMARK_SEEDS[0] + i for i in range(n)]
    else:
        try:
            seeds = list(seeds)
        except TypeError:
            raise ValueError(f"seeds={seeds!r} must be a number of seeds or a list of seeds") from None
        if not seeds:
            raise ValueError("seeds=[]: give at least one seed")
        for s in seeds:
            _check_int("seeds", s, 0)
        if len(set(seeds)) != len(seeds):
            raise ValueError(f"seeds={seeds!r} holds a seed twice")
    if steps is None and quick:
        steps = QUICK_STEPS
    if steps is not None:
        steps = _check_int("steps", steps, 1)
    if num_particles is not None:
        num_particles = _check_int("num_particles", num_particles, 1)
    clutter, detection = (CLUTTER_RATES, DETECTION_PROBS) if not quick else ((DEFAULT_CELL[0],), DETECTION_PROBS)
    counts = PARTICLE_COUNTS if not quick else PARTICLE_COUNTS[:1]
    c0, pd0, n0 = DEFAULT_CELL
    cells: list[tuple[float, float, int, str]] = []
    if "grid" in blocks:
        cells += [(c, pd, GRID_PARTICLES, v) for pd in detection for c in clutter for v in ("rb", "srckf")]
    if "particles" in blocks:
        cells += [(c0, pd0, n, v) for n in counts for v in ("rb", "srckf")]
    if "ablation" in blocks:
        cells += [(c0, pd0, n0, v) for v in ABLATION_VARIANTS]
    if "weighting" in blocks:
        cells += [(c0, pd0, n0, v) for v in WEIGHTING_VARIANTS]
    head = [x for x in ((c0, pd0, n0, v) for v in HEAD_VARIANTS) if x in cells]
    order = [(s, x) for s in seeds for x in head] + [(s, x) for x in cells if x not in head for s in seeds]
    jobs, seen = [], set()
    for s, (c, pd, n, v) in order:
        job = Job(float(c), float(pd), num_particles or n, v, int(s), steps)
        if job not in seen:
            seen.add(job)
            jobs.append(job)
    return jobs


def job_path(out_dir: str | Path, job: Job) -> Path:
    """``<out_dir>/<cell>__<variant>__seed<k>.npz``."""
    return Path(out_dir) / f"{job.name}.npz"


def read_job(path: str | Path) -> dict:
    """A job file as ``{"meta": dict, <array name>: np.ndarray, ...}``; ``ValueError`` naming the file
    when it does not load or lacks a field."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            raw = {k: data[k] for k in data.files}
        meta = json.loads(raw.pop("meta").tobytes().decode("utf-8"))
        if meta.get("format") != FORMAT:
            raise ValueError(f"format {meta.get('format')!r}, expected {FORMAT}")
        missing = [k for k in ("settings", "summary", "metrics", "series", "counts") if k not in meta]
        missing += [k for k in ("series", "counts", "pose", "final_map") if k not in raw]
        if missing:
            raise ValueError(f"it lacks {', '.join(missing)}")
        index = stored_steps(int(meta["summary"]["steps"]), int(meta["metrics"]["stride"]))
        n = len(index)
        if raw["series"].shape != (len(meta["series"]), n) or raw["counts"].shape != (len(meta["counts"]), n) \
                or raw["pose"].shape != (n, 3):
            raise ValueError("its arrays do not match its step index")
        out = {"meta": meta, "step_index": index, "pose": raw["pose"],
               "final_map": raw["final_map"]}
        out.update(zip(meta["series"], raw["series"].astype(np.float32)))
        out.update(zip(meta["counts"], raw["counts"].astype(np.int64)))
        if missing := [k for k in (*_SERIES, *_COUNTS) if k not in out]:
            raise ValueError(f"it lacks {', '.join(missing)}")
    except Exception as exc:  # noqa: BLE001 (zip, npz, json and shape errors alike mean an unusable file)
        raise ValueError(f"job file {path} is not a usable slam-benchmark job file ({type(exc).__name__}: "
                         f"{exc})") from None
    return out


def metric_settings() -> dict:
    """The metric parameters and storage stride a job file records (a file with others is run again)."""
    return {"ospa_c": OSPA_C, "ospa_p": OSPA_P, "gospa_c": OSPA_C, "gospa_p": OSPA_P, "gospa_alpha": GOSPA_ALPHA,
            "stride": STRIDE, "heading_unit": "rad"}


def stored_steps(steps: int, stride: int = STRIDE) -> np.ndarray:
    """The steps (0-based) whose values a job file keeps: every ``stride``-th, and always the last."""
    index = np.arange(stride - 1, steps, stride)
    if index.size == 0 or index[-1] != steps - 1:
        index = np.append(index, steps - 1)
    return index


def _is_done(path: Path, job: Job) -> bool:
    if not path.is_file():
        return False
    try:
        meta = read_job(path)["meta"]
        return meta["settings"] == job.settings() and meta["metrics"] == metric_settings()
    except ValueError:
        return False


def filter_models(config):
    """(RangeBearingSensor, OdometryModel) with the scenario's true noise parameters."""
    from navzoo.estimators.slam import OdometryModel, RangeBearingSensor

    sensor = RangeBearingSensor(max_range=config.max_range, fov=config.fov,
                                sigma_r=max(config.sigma_range, 1e-9), sigma_b=max(config.sigma_bearing, 1e-9),
                                p_d=config.p_d, clutter_rate=config.clutter_rate)
    return sensor, OdometryModel(config.sigma_v, config.sigma_w)


def _rmse(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def run_job(job: Job, out_dir: str | Path) -> dict:
    """Run one job and write its file atomically; returns its summary."""
    from navzoo.estimators.slam import PHDSLAM, Scenario, ScenarioConfig, gospa, ospa, pose_errors
    config = ScenarioConfig(clutter_rate=job.clutter_rate, p_d=job.p_d)
    run = Scenario(config, job.seed).run()
    T = run.num_steps if job.steps is None else min(job.steps, run.num_steps)
    sensor, odometry = filter_models(config)
    slam = PHDSLAM(job.num_particles, sensor, odometry, transform=job.transform, pose_spread=job.pose_spread,
                   weighting=job.weighting, seed=job.seed)
    slam.reset(run.poses[0])
    series = {k: np.empty(T) for k in _SERIES}
    counts = {k: np.empty(T, dtype=np.int32) for k in _COUNTS}
    poses = np.empty((T, 3))
    resampled = 0
    estimate = None
    for k in range(T):
        t0 = time.perf_counter()
        estimate = slam.step(run.odometry[k], run.dt, run.scans[k])
        series["ms"][k] = 1e3 * (time.perf_counter() - t0)
        truth = run.landmarks[run.seen[k]]
        poses[k] = estimate.pose
        o = ospa(estimate.map, truth, OSPA_C, OSPA_P)
        g = gospa(estimate.map, truth, OSPA_C, OSPA_P, GOSPA_ALPHA)
        series["ospa"][k], series["ospa_localisation"][k] = o.total, o.localisation
        series["gospa"][k] = g.total
        counts["gospa_assigned"][k], counts["gospa_missed"][k], counts["gospa_false"][k] = (
            g.num_assigned, g.num_missed, g.num_false)
        series["count"][k], series["ess"][k] = estimate.count, estimate.ess
        counts["true_count"][k], counts["map_size"][k] = len(truth), len(estimate.map)
        resampled += bool(estimate.resampled)
    series["position_error"], series["heading_error"] = pose_errors(poses, run.poses[1:T + 1])
    summary = {
        "steps": T,
        "position_rmse": _rmse(series["position_error"]),
        "heading_rmse_deg": math.degrees(_rmse(series["heading_error"])),
        "mean_ospa": float(series["ospa"].mean()),
        "mean_gospa": float(series["gospa"].mean()),
        "final_position_error": float(series["position_error"][-1]),
        "final_ospa": float(series["ospa"][-1]),
        "final_gospa": float(series["gospa"][-1]),
        "final_count_error": float(series["count"][-1] - counts["true_count"][-1]),
        "final_map_count_error": int(counts["map_size"][-1] - counts["true_count"][-1]),
        "final_true_count": int(counts["true_count"][-1]),
        "median_ms": float(np.median(series["ms"])),
        "mean_ms": float(series["ms"].mean()),
        "resampled_steps": resampled,
        "weight_resets": int(estimate.weight_resets),
    }
    write_job_file(out_dir, job, summary, series, counts, poses, estimate.map, asdict(config))
    return summary


def write_job_file(out_dir: str | Path, job: Job, summary: dict, series: dict, counts: dict, poses: np.ndarray,
                   final_map: np.ndarray, scenario: dict) -> Path:
    """Write a job's file atomically (``run_job``'s output; tests write synthetic ones with it).

    ``series`` / ``counts``: {name: (T,) array} for every name of ``_SERIES`` / ``_COUNTS``, full
    resolution (``summary["steps"]`` = T); ``poses`` (T, 3); the arrays are kept every ``STRIDE``
    steps."""
    from navzoo.zoo.provenance import package_versions, provenance

    index = stored_steps(int(summary["steps"]), STRIDE)
    meta = {
        "format": FORMAT, "settings": job.settings(), "summary": summary,
        "metrics": metric_settings(),
        "scenario": scenario, "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "provenance": provenance(None),
        "libraries": package_versions(("numpy", "scipy", "numba")),  # what the filters run on
        "series": list(_SERIES), "counts": list(_COUNTS),
    }
    arrays = {"series": np.stack([np.asarray(series[k])[index] for k in _SERIES]).astype(np.float16),
              "counts": np.stack([np.asarray(counts[k])[index] for k in _COUNTS]).astype(np.int16),
              "pose": np.asarray(poses)[index].astype(np.float32),
              "final_map": np.asarray(final_map, dtype=np.float32).reshape(-1, 2)}
    buf = io.BytesIO()
    np.savez_compressed(buf, meta=np.frombuffer(json.dumps(meta, separators=(",", ":")).encode(), np.uint8), **arrays)
    return atomic_write_bytes(job_path(out_dir, job), buf.getvalue())


def _worker(job: Job, out_dir: str) -> tuple[Job, dict]:
    return job, run_job(job, out_dir)


@contextlib.contextmanager
def _single_threaded_blas():
    """Workers inherit one BLAS thread each (one process per core; the matrices are tiny)."""
    names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")
    old = {n: os.environ.get(n) for n in names}
    for n in names:
        os.environ.setdefault(n, "1")
    try:
        yield
    finally:
        for n, v in old.items():
            if v is None:
                os.environ.pop(n, None)
            else:
                os.environ[n] = v


def run_benchmark(jobs: list[Job], out_dir: str | Path = RUNS_DIR, workers: int = 2, progress: bool = True
                  ) -> dict:
    """Run every job whose file is missing or stale; returns ``{"done": n run now, "skipped": n already
    there, "failed": {job name: error}, "out_dir": path}``."""
    from tqdm import tqdm

    workers = _check_int("workers", workers, 0)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(out_dir)  # half-written files of a killed run (one run per folder at a time)
    todo = [j for j in jobs if not _is_done(job_path(out_dir, j), j)]
    report = {"done": 0, "skipped": len(jobs) - len(todo), "failed": {}, "out_dir": str(out_dir)}
    bar = tqdm(total=len(jobs), initial=report["skipped"], desc="slam benchmark jobs", unit="job",
               disable=not progress)

    def finished(job: Job, summary: dict | None, error: BaseException | None) -> None:
        if error is not None:
            report["failed"][job.name] = f"{type(error).__name__}: {error}"
        else:
            report["done"] += 1
            bar.set_postfix_str(f"{job.variant} {job.cell} pos {summary['position_rmse']:.2f} m "
                                f"{summary['median_ms']:.0f} ms/step", refresh=False)
        bar.update()

    try:
        if workers == 0 or len(todo) <= 1:
            for job in todo:
                try:
                    summary = run_job(job, out_dir)
                except Exception as exc:  # noqa: BLE001 (reported at the end, the other jobs go on)
                    finished(job, None, exc)
                else:
                    finished(job, summary, None)
        else:
            with _single_threaded_blas(), cf.ProcessPoolExecutor(
                    max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
                futures = {pool.submit(_worker, job, str(out_dir)): job for job in todo}
                try:
                    for fut in cf.as_completed(futures):
                        try:
                            _, summary = fut.result()
                        except Exception as exc:  # noqa: BLE001
                            finished(futures[fut], None, exc)
                        else:
                            finished(futures[fut], summary, None)
                except BaseException:
                    pool.shutdown(wait=True, cancel_futures=True)  # Ctrl-C: no new job; finished files stay
                    raise
    finally:
        bar.close()
    return report


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="navzoo slam-benchmark", description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="Resumable: jobs whose file is already there are skipped. Exit status 1 "
                                       "when a job failed (named on stderr), 0 otherwise.")
    p.add_argument("--only", default=None, help=f"comma-separated blocks of {','.join(BLOCKS)} (default: all)")
    p.add_argument("--seeds", type=int, default=None,
                   help=f"paired seeds per cell and variant, from {BENCHMARK_SEEDS[0]} on (default: "
                        f"{len(BENCHMARK_SEEDS)}; --quick: {QUICK_SEEDS})")
    p.add_argument("--steps", type=int, default=None, help="steps of the lap per run (default: the whole lap, "
                                                           f"604; --quick: {QUICK_STEPS})")
    p.add_argument("--particles", type=int, default=None, help="replace every cell's particle count (smoke tests)")
    p.add_argument("--workers", type=int, default=2, help="worker processes (0: in this process)")
    p.add_argument("--quick", action="store_true",
                   help=f"smoke test: {QUICK_SEEDS} seeds, {QUICK_STEPS} steps, a few cells, into {QUICK_DIR}")
    p.add_argument("--out-dir", default=None, help=f"job files (default: {RUNS_DIR}; --quick: {QUICK_DIR})")
    p.add_argument("--list", action="store_true", help="print the jobs still to run and exit")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    import sys

    args = _parser().parse_args(argv)
    try:
        jobs = plan_jobs(args.only, args.seeds, args.steps, args.particles, quick=args.quick)
        out_dir = Path(args.out_dir) if args.out_dir else (QUICK_DIR if args.quick else RUNS_DIR)
        if args.list:
            todo = [j for j in jobs if not _is_done(job_path(out_dir, j), j)]
            print("\n".join(j.name for j in todo))
            print(f"{len(todo)} of {len(jobs)} jobs to run into {out_dir}", file=sys.stderr)
            return 0
        t0 = time.perf_counter()
        report = run_benchmark(jobs, out_dir, args.workers, progress=not args.no_progress)
    except ValueError as exc:
        raise SystemExit(f"navzoo slam-benchmark: {exc}") from None
    print(f"{len(jobs)} jobs: {report['done']} run, {report['skipped']} already there, {len(report['failed'])} "
          f"failed; {time.perf_counter() - t0:.0f} s; files in {out_dir}")
    for name, error in report["failed"].items():
        print(f"navzoo slam-benchmark: job {name} failed: {error}", file=sys.stderr)
    return 1 if report["failed"] else 0


if __name__ == "__main__":
    raise SystemExit(main())

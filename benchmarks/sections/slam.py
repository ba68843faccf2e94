"""Section ``slam``: PHD-SLAM (paper 002) ms per scan, beside Stone Soup's GM-PHD update of one map.

* navzoo: ``PHDSLAM.step`` (sample poses, births, the batched GM-PHD map update of every particle,
  reduction, weights, resampling) at ``slam_particles`` particles (10 / 50 / 100), both variants:
  RB-PHD-SLAM (``transform="ekf"``, ``pose_spread="none"``) and SRCKF-PHD-SLAM (``"srckf"``,
  ``"predictive"``);
* the run: one seeded ``Scenario`` (its default world: 60 landmarks in 120 m x 120 m, range 30 m,
  FoV 180 deg, P_D 0.95) with ``clutter_rate = slam_clutter`` (15 per scan, ours), so a scan holds
  about 20 measurements (~5 detections + 15 clutter; the section reports the mean over the timed
  window); the filter's sensor and odometry models are the scenario's own;
* timing: per configuration one filter is stepped ``slam_warmup`` scans untimed (the maps fill:
  landmarks and the clutter births that are still being pruned), then each of ``runs`` runs steps
  a deep copy of that warmed filter through the next ``slam_steps`` scans, timing each
  ``step``; a run's figure is its median ms per step, the row's the median over the runs (every
  run does the identical work, so the spread is timing noise);
* peer, timed in the same process and run: Stone Soup's GM-PHD update of ONE map with a known pose,
  built as its GM-PHD tutorial builds it: ``DistanceHypothesiser`` (``KalmanPredictor`` of a static
  landmark, ``Mahalanobis``, ``missed_distance`` = sqrt of navzoo's birth gate, 3.03, the
  tutorial's 3) inside ``GaussianMixtureHypothesiser(order_by_detection=True)``, then
  ``PHDUpdater`` (P_D and the clutter density navzoo uses, per metre per radian) with a
  ``CubatureKalmanUpdater`` (beside SRCKF-PHD-SLAM) or an ``ExtendedKalmanUpdater`` (beside
  RB-PHD-SLAM); a ``CartesianToBearingRange`` measurement model with the pose as translation and
  rotation offset. Its maps are navzoo's: at every scan of the window (a separate, untimed pass of
  the 50-particle filter of that variant) the in-view components (bearing within FoV / 2, range
  <= max range + buffer, navzoo's rule) of particle 0's map after the step, that particle's pose
  and the scan it just took; so the peer's mixture holds as many in-view components as a navzoo
  particle map (the mean is reported). One figure per scan is ``hypothesise`` + ``update``
  (Stone Soup's update needs both; building its state and detection objects is not timed); a
  run's figure is the median over the ``slam_peer_scans`` scans, the row's the median of ``runs``;
* the ratio (> 1: navzoo faster) sets navzoo's whole SLAM step with 50 particles against Stone
  Soup's update of one map: navzoo's step does 50 maps plus births, reduction and weights, the
  peer one map's update; it is the comparison issue 56 asks for, not like for like.

Design target (ours, issue 56): SRCKF-PHD-SLAM <= 20 ms per scan at 50 particles. The seed paper
gives no timing; every number here is ours.
"""

from __future__ import annotations

import copy
import datetime as dt
import math
import statistics
import time
from typing import Any

import numpy as np
from tqdm import tqdm

from .common import peer_figure, peer_skipped, row

TITLE = "PHD-SLAM throughput"
TARGET_MS = 20.0
HEADLINE = 50  # particles of the target and the peer rows
# key: (name, transform, pose_spread, Stone Soup updater beside it)
VARIANTS = {
    "rb_phd_slam": ("RB-PHD-SLAM", "ekf", "none", "ExtendedKalmanUpdater"),
    "srckf_phd_slam": ("SRCKF-PHD-SLAM", "srckf", "predictive", "CubatureKalmanUpdater"),
}
DEFAULTS = {"runs": 5, "slam_particles": "10,50,100", "slam_warmup": 100, "slam_steps": 100,
            "slam_peer_scans": 100, "slam_clutter": 15.0}
QUICK = {"runs": 2, "slam_particles": "10,50,100", "slam_warmup": 5, "slam_steps": 3,
         "slam_peer_scans": 3, "slam_clutter": 15.0}


# --------------------------------------------------------------------------- navzoo
def make_run(s: dict[str, Any]):
    """The seeded scenario run (enough laps for warm-up + window) and the filter's models."""
    from navzoo.estimators.slam import OdometryModel, RangeBearingSensor, Scenario, ScenarioConfig

    need = s["slam_warmup"] + max(s["slam_steps"], s["slam_peer_scans"])
    lap = Scenario(ScenarioConfig(clutter_rate=s["slam_clutter"])).steps_per_lap
    cfg = ScenarioConfig(clutter_rate=s["slam_clutter"], laps=max(1, math.ceil(need / lap)))
    run = Scenario(cfg, seed=s["seed"]).run()
    sensor = RangeBearingSensor(max_range=cfg.max_range, fov=cfg.fov, sigma_r=cfg.sigma_range,
                                sigma_b=cfg.sigma_bearing, p_d=cfg.p_d, clutter_rate=cfg.clutter_rate)
    return run, sensor, OdometryModel(cfg.sigma_v, cfg.sigma_w)


def warmed_filter(run, sensor, odometry, particles: int, transform: str, pose_spread: str, warmup: int, seed: int):
    """A ``PHDSLAM`` reset at the run's start and stepped through its first ``warmup`` scans."""
    from navzoo.estimators.slam import PHDSLAM

    slam = PHDSLAM(particles, sensor, odometry, transform=transform, pose_spread=pose_spread, seed=seed)
    slam.reset(run.poses[0])
    for k in range(warmup):
        slam.step(run.odometry[k], run.dt, run.scans[k])
    return slam


def time_steps(slam, run, start: int, steps: int) -> float:
    """Median ms per ``step`` over scans ``start`` .. ``start + steps - 1``."""
    times = []
    for k in range(start, start + steps):
        t0 = time.perf_counter()
        slam.step(run.odometry[k], run.dt, run.scans[k])
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def in_view_index(sensor, pose: np.ndarray, means: np.ndarray) -> np.ndarray:
    """Indices of the components whose mean lies in the FoV widened by the buffer band (navzoo's update rule)."""
    from navzoo.estimators.filters import range_bearing

    if len(means) == 0:
        return np.zeros(0, dtype=int)
    rb = range_bearing(np.broadcast_to(pose, (len(means), 3)), means)
    keep = (np.abs(rb[:, 1]) <= 0.5 * sensor.fov) & (rb[:, 0] <= sensor.max_range + sensor.range_buffer)
    return np.flatnonzero(keep)


def record_maps(slam, run, sensor, start: int, steps: int) -> tuple[list[tuple], dict[str, float]]:
    """Step ``slam`` through the window (untimed): per scan, particle 0's in-view map, pose and scan, and the
    mean components per particle map (all and in view) over the window."""
    maps, totals, views = [], [], []
    for k in range(start, start + steps):
        slam.step(run.odometry[k], run.dt, run.scans[k])
        for p, (pose, mix) in enumerate(zip(slam.poses, slam.maps)):
            means = np.asarray(mix.means).reshape(-1, 2)
            idx = in_view_index(sensor, pose, means)
            totals.append(len(means))
            views.append(len(idx))
            if p == 0:
                maps.append((pose.copy(), np.asarray(mix.weights)[idx].copy(), means[idx].copy(),
                             np.asarray(mix.sqrt_covs).reshape(-1, 2, 2)[idx].copy(), np.array(run.scans[k])))
    stats = {"components_per_map": float(np.mean(totals)), "in_view_components_per_map": float(np.mean(views)),
             "peer_in_view_components": float(np.mean([len(m[1]) for m in maps]))}
    return maps, stats


# --------------------------------------------------------------------------- Stone Soup
def stonesoup_version() -> tuple[str | None, str | None]:
    """(version, None) when Stone Soup imports, else (None, the reason)."""
    try:
        import stonesoup
    except Exception as exc:  # noqa: BLE001 - any import failure is reported, never hidden
        return None, f"not measured: stonesoup does not import ({type(exc).__name__}: {exc})"
    return getattr(stonesoup, "__version__", "?"), None


def birth_gate() -> float:
    """navzoo's birth gate (a squared Mahalanobis distance); its square root is the peer's ``missed_distance``."""
    from navzoo.estimators.slam import GaussianMixturePHD

    return float(GaussianMixturePHD().birth_gate)


class StoneSoupPHD:
    """Stone Soup's GM-PHD update of one landmark map from a known pose, as its GM-PHD tutorial wires it."""

    def __init__(self, updater_name: str, sensor, missed_distance: float) -> None:
        from stonesoup.hypothesiser.distance import DistanceHypothesiser
        from stonesoup.hypothesiser.gaussianmixture import GaussianMixtureHypothesiser
        from stonesoup.measures import Mahalanobis
        from stonesoup.models.transition.linear import CombinedLinearGaussianTransitionModel, RandomWalk
        from stonesoup.predictor.kalman import KalmanPredictor
        from stonesoup.updater import kalman
        from stonesoup.updater.pointprocess import PHDUpdater

        self.sensor = sensor
        self.timestamp = dt.datetime(2000, 1, 1)
        static = CombinedLinearGaussianTransitionModel([RandomWalk(0.0), RandomWalk(0.0)])  # landmarks do not move
        kalman_updater = getattr(kalman, updater_name)(measurement_model=None)  # each detection carries its model
        base = DistanceHypothesiser(KalmanPredictor(static), kalman_updater, Mahalanobis(),
                                    missed_distance=missed_distance)
        self.hypothesiser = GaussianMixtureHypothesiser(base, order_by_detection=True)
        self.updater = PHDUpdater(kalman_updater, clutter_spatial_density=sensor.clutter_intensity,
                                  prob_detection=sensor.p_d, prob_survival=1.0)

    def inputs(self, pose, weights, means, sqrt_covs, scan) -> tuple[list, set]:
        """Stone Soup's mixture components and detections of one navzoo map, pose and scan (not timed)."""
        from stonesoup.models.measurement.nonlinear import CartesianToBearingRange
        from stonesoup.types.array import CovarianceMatrix, StateVector
        from stonesoup.types.detection import Detection
        from stonesoup.types.state import TaggedWeightedGaussianState

        s = self.sensor
        model = CartesianToBearingRange(ndim_state=2, mapping=(0, 1),
                                        noise_covar=CovarianceMatrix(np.diag([s.sigma_b ** 2, s.sigma_r ** 2])),
                                        translation_offset=StateVector([pose[0], pose[1]]),
                                        rotation_offset=StateVector([0.0, 0.0, pose[2]]))
        components = [TaggedWeightedGaussianState(state_vector=StateVector(m), covar=CovarianceMatrix(S @ S.T),
                                                  weight=float(w), tag=f"c{i}", timestamp=self.timestamp)
                      for i, (w, m, S) in enumerate(zip(weights, means, sqrt_covs))]
        detections = {Detection(StateVector([b, r]), timestamp=self.timestamp, measurement_model=model)
                      for r, b in scan}  # Stone Soup's order is (bearing, range)
        return components, detections

    def update(self, components: list, detections: set):
        """One map's GM-PHD update: hypothesise, then ``PHDUpdater.update``."""
        hypotheses = self.hypothesiser.hypothesise(components, detections, timestamp=self.timestamp,
                                                   order_by_detection=True)
        return self.updater.update(hypotheses)


def time_peer(peer: StoneSoupPHD, prepared: list) -> float:
    """Median ms per one-map update over the prepared (components, detections) scans."""
    times = []
    for components, detections in prepared:
        t0 = time.perf_counter()
        peer.update(components, detections)
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


# --------------------------------------------------------------------------- section
def particle_counts(s: dict[str, Any]) -> list[int]:
    """The particle counts timed, always with the headline's 50 (target and peer)."""
    return sorted(set(s["slam_particles"]) | {HEADLINE})


def tasks(s: dict[str, Any]) -> list[str]:
    return [*(f"{name} N={n}" for name, *_ in VARIANTS.values() for n in particle_counts(s)),
            *(f"Stone Soup {v[3]}" for v in VARIANTS.values())]


def run(s: dict[str, Any], bar: tqdm) -> tuple[list[dict[str, Any]], dict[str, Any], list[str]]:
    """Measure the section; returns (rows, extra JSON, notes)."""
    runs, seed, warmup, steps = s["runs"], s["seed"], s["slam_warmup"], s["slam_steps"]
    peer_scans = s["slam_peer_scans"]
    if steps < 1 or peer_scans < 1 or warmup < 0:
        raise ValueError(f"slam_steps={steps} and slam_peer_scans={peer_scans} must be >= 1, "
                         f"slam_warmup={warmup} >= 0")
    reps = lambda desc: tqdm(range(runs), desc=desc, unit="run", leave=False)
    scenario, sensor, odometry = make_run(s)
    window = [len(scenario.scans[k]) for k in range(warmup, warmup + steps)]
    m_mean = float(np.mean(window))

    version, reason = (None, "skipped (--no-peer)") if s["no_peer"] else stonesoup_version()
    rows: list[dict[str, Any]] = []
    components: dict[str, dict[str, float]] = {}
    for key, (name, transform, pose_spread, updater_name) in VARIANTS.items():
        peer_maps = None
        for n in particle_counts(s):
            bar.set_postfix_str(f"{name} N={n}")
            warm = warmed_filter(scenario, sensor, odometry, n, transform, pose_spread, warmup, seed)
            values = [time_steps(copy.deepcopy(warm), scenario, warmup, steps) for _ in reps(f"{name} N={n}")]
            if n == HEADLINE:  # the maps a particle holds over the window (untimed), for the peer and the report
                peer_maps, components[key] = record_maps(copy.deepcopy(warm), scenario, sensor, warmup,
                                                         max(steps, peer_scans))
                peer_maps = peer_maps[:peer_scans]
            rows.append(row(f"{key}_{n}", f"{name} ({transform} + {pose_spread}), {n} particles, "
                                          f"{m_mean:.1f} measurements/scan", "ms/scan", values,
                            higher_is_better=False, particles=n, transform=transform, pose_spread=pose_spread,
                            target=("<=", TARGET_MS) if key == "srckf_phd_slam" and n == HEADLINE else None,
                            steps_per_run=steps, warmup_steps=warmup))
            bar.update()

        bar.set_postfix_str(f"Stone Soup {updater_name}")
        head = next(r for r in rows if r["key"] == f"{key}_{HEADLINE}")
        desc = (f"Stone Soup {version or ''} PHDUpdater + {updater_name}, one map, known pose "
                f"({components[key]['peer_in_view_components']:.1f} in-view components)").replace("  ", " ")
        if version is None:
            head["peer"] = peer_skipped(desc, reason)
        else:
            peer = StoneSoupPHD(updater_name, sensor, math.sqrt(birth_gate()))
            prepared = [peer.inputs(*m) for m in peer_maps]
            peer.update(*prepared[0])  # warm-up
            head["peer"] = peer_figure(desc, [time_peer(peer, prepared) for _ in reps(updater_name)],
                                       version=version, updater=updater_name, scans_per_run=len(prepared),
                                       in_view_components=components[key]["peer_in_view_components"])
            head["ratio"] = head["peer"]["median"] / head["median"]
        bar.update()

    cfg = scenario.config
    extra = {"scenario": {"seed": seed, "clutter_rate": cfg.clutter_rate, "num_landmarks": cfg.num_landmarks,
                          "p_d": cfg.p_d, "max_range": cfg.max_range, "fov_deg": cfg.fov_deg, "laps": cfg.laps},
             "measurements_per_scan": {"mean": m_mean, "min": int(min(window)), "max": int(max(window)),
                                       "scans": len(window)},
             "map_components_at_50_particles": components, "stonesoup_version": version}
    comp_text = "; ".join(f"{VARIANTS[k][0]} {c['components_per_map']:.1f} components per particle map, "
                          f"{c['in_view_components_per_map']:.1f} of them in view"
                          for k, c in components.items())
    notes = [f"one seeded Scenario (seed {seed}, clutter rate {cfg.clutter_rate:g} per scan, its other defaults): "
             f"{m_mean:.1f} measurements per scan on average over the timed window (min {min(window)}, max "
             f"{max(window)}); scans {warmup} to {warmup + steps - 1} timed after {warmup} untimed",
             f"navzoo ms/scan: the whole PHDSLAM.step (all particles' maps, births, reduction, weights, "
             f"resampling), median over the window, median of {runs} runs of a deep copy of one warmed filter",
             f"maps over the window at {HEADLINE} particles (after each step, poses of the particles): {comp_text}",
             "peer: Stone Soup's GM-PHD tutorial wiring (DistanceHypothesiser + Mahalanobis inside "
             "GaussianMixtureHypothesiser, then PHDUpdater) on particle 0's in-view components, its pose and the "
             "same scans; ms per one-map update = hypothesise + update; the ratio sets navzoo's 50-particle SLAM "
             "step (50 maps and the weights) against that one map; the peer's map holds no births (navzoo's "
             "update also carries those of the previous scan's unexplained measurements) and Stone Soup updates "
             "only the gated (component, measurement) pairs",
             f"design target (ours, issue 56): SRCKF-PHD-SLAM <= {TARGET_MS:g} ms per scan at {HEADLINE} particles"]
    return rows, extra, notes

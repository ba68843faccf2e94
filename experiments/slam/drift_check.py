"""Drift check of PHD-SLAM against dead reckoning on one seeded lap of the paper-002 world.

    python experiments/slam/drift_check.py --seed 1000 --variant ekf+none --weighting single_feature
    python experiments/slam/drift_check.py --seed 1000 --variant srckf+predictive --weighting scan --clutter 0

Prints the position RMSE of the filter's pose and of dead reckoning from the same odometry, and
the errors at a few steps. A diagnostic for the lab notebook (``experiments/slam/NOTES.md``),
not a benchmark: ``navzoo slam-benchmark`` is the benchmark.
"""

from __future__ import annotations

import argparse

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.motion import integrate_pose
from navzoo.estimators.slam import PHDSLAM, OdometryModel, RangeBearingSensor, Scenario, ScenarioConfig


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--variant", default="ekf+none", help="transform+pose_spread")
    p.add_argument("--weighting", default="single_feature", choices=["single_feature", "scan"])
    p.add_argument("--particles", type=int, default=50)
    p.add_argument("--steps", type=int, default=604)
    p.add_argument("--clutter", type=float, default=10.0)
    p.add_argument("--landmarks", type=int, default=60)
    p.add_argument("--p-d", type=float, default=0.95)
    a = p.parse_args()
    cfg = ScenarioConfig(clutter_rate=a.clutter, num_landmarks=a.landmarks, p_d=a.p_d)
    run = Scenario(cfg, seed=a.seed).run()
    sensor = RangeBearingSensor(max_range=cfg.max_range, fov=cfg.fov, sigma_r=cfg.sigma_range,
                                sigma_b=cfg.sigma_bearing, p_d=cfg.p_d, clutter_rate=cfg.clutter_rate)
    transform, spread = a.variant.split("+")
    slam = PHDSLAM(a.particles, sensor, OdometryModel(cfg.sigma_v, cfg.sigma_w), transform=transform,
                   pose_spread=spread, seed=a.seed, weighting=a.weighting)
    slam.reset(run.poses[0])
    dr = run.poses[0].copy()
    err, dr_err, head = [], [], []
    steps = min(a.steps, run.num_steps)
    for k in range(steps):
        est = slam.step(run.odometry[k], run.dt, run.scans[k])
        dr = integrate_pose(dr[None], run.odometry[k][:1], run.odometry[k][1:], run.dt)[0]
        truth = run.poses[k + 1]
        err.append(np.linalg.norm(est.pose[:2] - truth[:2]))
        dr_err.append(np.linalg.norm(dr[:2] - truth[:2]))
        head.append(abs(float(wrap_angle(est.pose[2] - truth[2]))))
    err, dr_err = np.array(err), np.array(dr_err)
    at = [i for i in (99, 199, 399, 599) if i < steps]
    print(f"{a.variant} {a.weighting} seed {a.seed} clutter {a.clutter:g}: position RMSE "
          f"{np.sqrt(np.mean(err ** 2)):.2f} m (dead reckoning {np.sqrt(np.mean(dr_err ** 2)):.2f} m); "
          f"error at steps {[i + 1 for i in at]}: {np.round(err[at], 2).tolist()} "
          f"(dead reckoning {np.round(dr_err[at], 2).tolist()}); heading RMSE "
          f"{np.degrees(np.sqrt(np.mean(np.square(head)))):.2f} deg")


if __name__ == "__main__":
    main()

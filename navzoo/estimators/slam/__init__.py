"""Random-finite-set SLAM (paper 002, SRCKF-PHD-SLAM vs RB-PHD-SLAM; ``spec/phd_slam.md``).

- ``models``: the range-bearing sensor (field of view, detection probability, clutter) and
  the odometry noise model.
- ``gmphd``: a Gaussian-mixture PHD map with square-root covariances.
- ``phd_slam``: ``PHDSLAM``, the particle filter over trajectories with a GM-PHD map per particle
  (RB-PHD-SLAM = ekf + none, SRCKF-PHD-SLAM = srckf + predictive).
- ``metrics``: OSPA, GOSPA, pose RMSE, cardinality error.
- ``scenario``: the paper's 120 m x 120 m landmark world as a stand-alone, seeded simulator.

Imports neither gymnasium nor ``navzoo.envs`` (an import-linter contract checks it).
"""

from .gmphd import GaussianMixture, GaussianMixturePHD, PHDUpdate
from .metrics import cardinality_error, gospa, ospa, pose_errors, pose_rmse
from .models import OdometryModel, RangeBearingSensor
from .phd_slam import PHDSLAM, SLAMEstimate
from .scenario import Scenario, ScenarioConfig, ScenarioRun

__all__ = [
    "GaussianMixture",
    "GaussianMixturePHD",
    "OdometryModel",
    "PHDSLAM",
    "PHDUpdate",
    "RangeBearingSensor",
    "SLAMEstimate",
    "Scenario",
    "ScenarioConfig",
    "ScenarioRun",
    "cardinality_error",
    "gospa",
    "ospa",
    "pose_errors",
    "pose_rmse",
]

"""Mapping for exploration (paper 003, ``spec/exploration.md``).

- ``occupancy``: ``OccupancyGrid``, a 2D log-odds grid (OctoMap / RTAB-Map update model) that
  integrates scans by a supercover ray traversal (numba kernel, numpy reference), with
  probability, entropy, coverage and tri-state views.
- ``pointcloud``: depth images to points, voxel downsampling, normals, ground / obstacle
  segmentation and projection to grid cells.

Imports neither gymnasium nor ``navzoo.envs`` (an import-linter contract checks it).
"""

from .occupancy import OccupancyGrid, ScanUpdate, logit
from .pointcloud import (
    GROUND,
    IGNORED,
    OBSTACLE,
    CloudCells,
    DepthCounts,
    GridCells,
    depth_to_points,
    depths_to_cells,
    estimate_normals,
    project_to_grid,
    segment,
    voxel_downsample,
)

__all__ = ["OccupancyGrid", "ScanUpdate", "logit", "GROUND", "IGNORED", "OBSTACLE", "CloudCells", "DepthCounts",
           "GridCells", "depth_to_points", "depths_to_cells", "estimate_normals", "project_to_grid", "segment",
           "voxel_downsample"]

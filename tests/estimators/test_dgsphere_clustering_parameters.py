"""cluster_directions' documented defaults and seeding, on hand-made direction sets.

Defaults (signature, = DGSphereParams): ``angle_deg=5`` (inclusive radius), ``min_size=20``,
``max_clusters=16``, ``merge_deg=0`` (no absorption). Seeding: one candidate per occupied cell of a
grid over the sign-canonical axes, the most populated cells first, "so that even a small wall among
thousands of normals gets a seed" -- checked here with a small wall among 352 sparse noise
directions (more cells than the 256 seeds), whose normals come in both signs or straddle a fine grid
line. Float32 input is clustered in float64.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.estimators.attitude.dgsphere import cluster_directions

EX = np.array([1.0, 0.0, 0.0])
EZ = np.array([0.0, 0.0, 1.0])


def sph(polar_deg, azimuth_deg):
    """Unit vector at ``polar_deg`` from +z, azimuth measured from +x."""
    p, a = math.radians(polar_deg), math.radians(azimuth_deg)
    return np.array([math.sin(p) * math.cos(a), math.sin(p) * math.sin(a), math.cos(p)])


def in_plane(deg):
    """Unit vector in the x-y plane at ``deg`` from +x."""
    return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg)), 0.0])


def axial_deg(a, b):
    return math.degrees(math.acos(min(1.0, abs(float(np.dot(a, b))))))


def noise_directions():
    """352 directions (z > 0.1) pairwise more than 6 deg apart (axially), none within 12 deg of WALL."""
    n = 800
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = math.pi * (1 + 5 ** 0.5) * i
    r = np.sqrt(1 - z * z)
    f = np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)
    f = f[f[:, 2] > 0.1]
    return f[np.abs(f @ WALL) < math.cos(math.radians(12.0))]


WALL = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])


def test_noise_directions_are_sparse_and_more_than_the_seed_budget():
    f = noise_directions()
    g = np.abs(f @ f.T)
    np.fill_diagonal(g, 0.0)
    assert len(f) == 352 and math.degrees(math.acos(g.max())) > 6.0


# --- defaults --------------------------------------------------------------------------------------

def test_default_cluster_radius_is_5_degrees():
    # 30 along +x, one 4.9 deg toward +y (joins), one 5.5 deg toward -y (stays out)
    dirs = np.vstack([np.tile(EX, (30, 1)), in_plane(4.9), in_plane(-5.5)])
    axes, sizes = cluster_directions(dirs)
    assert sizes.tolist() == [31]
    assert axial_deg(axes[0], EX) < 0.2
    assert cluster_directions(dirs, angle_deg=6.0)[1].tolist() == [32]


def test_default_min_size_is_20():
    assert cluster_directions(np.tile(EX, (20, 1)))[1].tolist() == [20]
    axes, sizes = cluster_directions(np.tile(EX, (19, 1)))
    assert axes.shape == (0, 3) and sizes.shape == (0,)


def seventeen_walls():
    """17 directions 10 deg apart in the x-y plane with 20 .. 36 members (36 at 0 deg)."""
    return np.vstack([np.tile(in_plane(10.0 * k), (36 - k, 1)) for k in range(17)])


def test_default_max_clusters_is_16_keeping_the_largest():
    axes, sizes = cluster_directions(seventeen_walls())
    assert sizes.tolist() == list(range(36, 20, -1))
    for k, a in enumerate(axes):
        assert axial_deg(a, in_plane(10.0 * k)) < 1e-5


@pytest.mark.parametrize("max_clusters", [1, 2, 5])
def test_max_clusters_caps_the_number_of_clusters(max_clusters):
    axes, sizes = cluster_directions(seventeen_walls(), max_clusters=max_clusters)
    assert axes.shape == (max_clusters, 3)
    assert sizes.tolist() == list(range(36, 36 - max_clusters, -1))


def test_default_merge_deg_is_0_so_even_a_cluster_within_1_degree_is_kept():
    """A main cluster A (40 along +z plus two directions 0.5 deg off) and two clumps of 12 at 5.05 deg
    from +z, azimuth +-80 deg: the clumps are outside A's radius, and together (seeded from A's
    off-axis member) they form a second cluster whose axis is under 1 deg from A's."""
    dirs = np.vstack([sph(0.5, 1.0), np.tile(EZ, (40, 1)), sph(0.5, -1.0),
                      np.tile(sph(5.05, 80.0), (12, 1)), np.tile(sph(5.05, -80.0), (12, 1))])
    axes, sizes = cluster_directions(dirs)
    assert sizes.tolist() == [42, 24]
    assert axial_deg(axes[0], EZ) < 0.05 and axial_deg(axes[1], EZ) < 1.0
    axes, sizes = cluster_directions(dirs, merge_deg=1.0)
    assert sizes.tolist() == [66] and axial_deg(axes[0], EZ) < 0.05


# --- radius boundary ----------------------------------------------------------------------------------

def test_a_direction_exactly_on_the_cluster_radius_counts_toward_the_seed():
    cos_t = math.cos(math.radians(5.0))
    edge = np.array([cos_t, math.sqrt(1.0 - cos_t * cos_t), 0.0])  # edge @ EX == cos_t exactly
    axes, sizes = cluster_directions(np.vstack([np.tile(EX, (19, 1)), edge]))
    assert sizes.tolist() == [20]


# --- seeding ----------------------------------------------------------------------------------------------

def test_a_small_wall_with_normals_of_both_signs_gets_a_seed_among_many_noise_cells():
    """10 normals +w and 10 normals -w are one axial cell of 20; the 352 noise directions (15 copies
    each, too few for a cluster) fill more than the seed budget, so a split (10 + 10) wall would be
    left without a seed."""
    dirs = np.vstack([np.repeat(noise_directions(), 15, axis=0), np.tile(WALL, (10, 1)), np.tile(-WALL, (10, 1))])
    axes, sizes = cluster_directions(dirs)
    assert sizes.tolist() == [20]
    assert axial_deg(axes[0], WALL) < 1e-5


def test_a_small_wall_within_one_half_radius_cell_gets_a_seed_among_many_noise_cells():
    """Two groups of 10 normals 0.37 deg apart share one grid cell of size sin(angle/2) (they straddle a
    line of a finer grid): seeded as one cell of 20 ahead of the noise cells of 15."""
    w2 = np.array([0.3015, 0.4953, 0.8147]) / np.linalg.norm([0.3015, 0.4953, 0.8147])
    dirs = np.vstack([np.repeat(noise_directions(), 15, axis=0), np.tile(WALL, (10, 1)), np.tile(w2, (10, 1))])
    axes, sizes = cluster_directions(dirs)
    assert sizes.tolist() == [20]
    assert axial_deg(axes[0], WALL) < 0.4


# --- dtype --------------------------------------------------------------------------------------------------

def test_float32_directions_are_clustered_in_float64():
    rng = np.random.default_rng(0)
    d = WALL + rng.normal(0.0, 0.01, (25, 3))
    d32 = (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)
    axes, sizes = cluster_directions(d32)
    ref_axes, ref_sizes = cluster_directions(d32.astype(np.float64))
    assert axes.dtype == np.float64
    assert sizes.tolist() == ref_sizes.tolist() == [25]
    np.testing.assert_array_equal(axes, ref_axes)
    assert abs(np.linalg.norm(axes[0]) - 1.0) < 1e-15

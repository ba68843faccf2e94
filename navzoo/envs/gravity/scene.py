"""Procedural towns of GravityFromImage-v0: blocks, streets, buildings, walls, trees.

The paper renders AirSim's "Neighborhood" (docs/papers/attitude.md, "Dataset"); ours is a grid
town drawn per seed: ``blocks x blocks`` city blocks separated by streets. Each block
holds one to four buildings (boxes with a window facade texture, random height and
colour; a third of them turned by up to 30 deg so walls face several directions), a few
free-standing walls at random yaw and street trees (trunk + canopy) along its edges.
A 4 km textured ground gives a horizon; the sky colour, the sun direction and the light
coefficients vary by seed.

``generate_town`` returns plain numpy records (picklable, testable without a physics
client); ``build_town`` turns them into pybullet bodies with collision shapes, so the
LiDAR's ray casts see exactly what the camera renders.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from navzoo.envs.gravity.config import GravityConfig

__all__ = ["Town", "generate_town", "build_town", "street_pose_sampler", "texture_files"]

GROUND_HALF = 2000.0  # m: the ground reaches the horizon


@dataclass
class Town:
    """One procedural town, world frame (x, y on the ground, z up; metres)."""

    pitch: float  # distance between street centre lines
    street_width: float
    blocks: int
    buildings: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))  # x, y, yaw, hx, hy, hz, tint index
    walls: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))  # x, y, yaw, half length, half thick, hz
    trees: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))  # x, y, trunk height, canopy radius
    tints: np.ndarray = field(default_factory=lambda: np.ones((1, 4)))  # RGBA multipliers of the facades
    sky: np.ndarray = field(default_factory=lambda: np.array([170, 200, 235], dtype=np.uint8))
    light_direction: np.ndarray = field(default_factory=lambda: np.array([1.0, 1.0, 2.0]))
    light: tuple = (0.6, 0.5, 0.1)  # ambient, diffuse, specular coefficients

    @property
    def extent(self) -> float:
        """Side of the town (m): streets run at 0, pitch, ..., blocks * pitch."""
        return self.blocks * self.pitch


def generate_town(rng: np.random.Generator, config: GravityConfig) -> Town:
    """Draw a town with ``rng``; nothing in it reaches into a street."""
    pitch, sw = config.block_pitch, config.street_width
    half_block = config.block_size / 2.0
    buildings, walls, trees = [], [], []
    for i in range(config.blocks):
        for j in range(config.blocks):
            cx, cy = (i + 0.5) * pitch, (j + 0.5) * pitch
            splits = rng.integers(1, 3, size=2)  # 1 or 2 lots along x and along y
            lot_x, lot_y = config.block_size / splits[0], config.block_size / splits[1]
            for a in range(splits[0]):
                for b in range(splits[1]):
                    lx = cx - half_block + (a + 0.5) * lot_x
                    ly = cy - half_block + (b + 0.5) * lot_y
                    hx, hy = lot_x / 2.0 * rng.uniform(0.5, 0.85), lot_y / 2.0 * rng.uniform(0.5, 0.85)
                    yaw = rng.uniform(-np.pi / 6, np.pi / 6) if rng.random() < 1 / 3 else 0.0
                    if yaw:  # a turned building must stay inside its lot
                        c, s = abs(np.cos(yaw)), abs(np.sin(yaw))
                        shrink = min(lot_x / 2 / (hx * c + hy * s), lot_y / 2 / (hx * s + hy * c), 1.0) * 0.95
                        hx, hy = hx * shrink, hy * shrink
                    hz = rng.uniform(2.0, 8.0)
                    buildings.append([lx, ly, yaw, hx, hy, hz, rng.integers(0, 6)])
            for _ in range(rng.poisson(config.walls_per_block)):
                length = rng.uniform(3.0, 8.0)
                rng.uniform(-np.pi, np.pi)  # unused draw, kept so that seeded towns (and datasets) stay as released
                # on the block's edge strip, between the buildings and the street
                side = rng.integers(0, 4)
                along = rng.uniform(-half_block + length / 2, half_block - length / 2)
                inset = half_block - rng.uniform(0.5, 1.5)
                x, y = [(cx + along, cy - inset), (cx + along, cy + inset), (cx - inset, cy + along),
                        (cx + inset, cy + along)][side]
                yaw = [0.0, 0.0, np.pi / 2, np.pi / 2][side] + rng.uniform(-0.5, 0.5)
                half_len = min(length / 2, 0.9 * (half_block - abs(along)) + 0.5)
                walls.append([x, y, yaw, half_len, 0.15, rng.uniform(1.0, 2.5)])
            for _ in range(config.trees_per_block):
                side = rng.integers(0, 4)
                along = rng.uniform(-half_block, half_block)
                inset = half_block + 0.3
                x, y = [(cx + along, cy - inset), (cx + along, cy + inset), (cx - inset, cy + along),
                        (cx + inset, cy + along)][side]
                trees.append([x, y, rng.uniform(1.5, 3.0), rng.uniform(0.8, 1.5)])
    tints = np.c_[rng.uniform(0.55, 1.0, (6, 3)), np.ones(6)]
    sky = np.clip(np.array([150, 190, 235]) + rng.normal(0, 15, 3), 0, 255).astype(np.uint8)
    sun_az, sun_el = rng.uniform(-np.pi, np.pi), rng.uniform(0.3, 1.3)
    light_dir = np.array([np.cos(sun_el) * np.cos(sun_az), np.cos(sun_el) * np.sin(sun_az), np.sin(sun_el)])
    light = (rng.uniform(0.45, 0.75), rng.uniform(0.3, 0.6), rng.uniform(0.0, 0.2))
    return Town(pitch=pitch, street_width=sw, blocks=config.blocks, buildings=np.array(buildings).reshape(-1, 7),
                walls=np.array(walls).reshape(-1, 6), trees=np.array(trees).reshape(-1, 4), tints=tints, sky=sky,
                light_direction=light_dir, light=light)


def street_pose_sampler(town: Town, rng: np.random.Generator, margin: float = 2.5) -> np.ndarray:
    """A random (x, y) on a street, at least ``margin`` m inside its kerbs (clear of trees)."""
    street = rng.integers(1, town.blocks)  # inner streets: buildings on both sides
    along = rng.uniform(0.5 * town.pitch, (town.blocks - 0.5) * town.pitch)
    lateral = street * town.pitch + rng.uniform(-1.0, 1.0) * max(town.street_width / 2 - margin, 0.0)
    return np.array([along, lateral]) if rng.random() < 0.5 else np.array([lateral, along])


_TEXTURES: dict[str, str] = {}


def texture_files() -> dict[str, str]:
    """PNG textures (ground, street, facade), generated once per process into a temp folder."""
    if _TEXTURES and all(os.path.exists(f) for f in _TEXTURES.values()):
        return _TEXTURES
    import cv2

    rng = np.random.default_rng(12345)  # fixed: textures are part of the env, not of a seed
    folder = tempfile.mkdtemp(prefix="navzoo_gravity_")
    grass = np.clip(np.array([55, 120, 60]) + rng.normal(0, 18, (256, 256, 3)), 0, 255).astype(np.uint8)
    grass = cv2.GaussianBlur(grass, (3, 3), 0)
    street = np.clip(np.array([95, 95, 100]) + rng.normal(0, 4, (128, 128, 3)), 0, 255).astype(np.uint8)
    street[60:68, ::2] = (230, 230, 230)  # a dashed centre line
    facade = np.full((128, 128, 3), (200, 190, 175), np.uint8)
    facade += rng.integers(0, 12, facade.shape, dtype=np.uint8)
    for r in range(4):
        for c in range(6):
            facade[r * 32 + 8:r * 32 + 24, c * 21 + 5:c * 21 + 16] = (60, 70, 90)  # windows
    facade[:, :3] = facade[:, -3:] = (120, 110, 100)  # corner edges
    for name, img in (("ground", grass), ("street", street), ("facade", facade)):
        path = os.path.join(folder, f"{name}.png")
        cv2.imwrite(path, img[:, :, ::-1])
        _TEXTURES[name] = path
    return _TEXTURES


def _body(client: int, shape: int, half, pos, yaw: float, rgba, texture: int | None) -> int:
    col = p.createCollisionShape(shape, halfExtents=half, physicsClientId=client) if shape == p.GEOM_BOX else -1
    vis = p.createVisualShape(shape, halfExtents=half, rgbaColor=rgba, physicsClientId=client)
    body = p.createMultiBody(0.0, col, vis, pos, p.getQuaternionFromEuler([0, 0, yaw]), physicsClientId=client)
    if texture is not None:
        p.changeVisualShape(body, -1, textureUniqueId=texture, rgbaColor=rgba, physicsClientId=client)
    return body


def build_town(client: int, town: Town) -> None:
    """Create the town's bodies in a freshly reset pybullet client."""
    files = texture_files()
    tex = {k: p.loadTexture(v, physicsClientId=client) for k, v in files.items()}
    centre = town.extent / 2.0
    _body(client, p.GEOM_BOX, [GROUND_HALF, GROUND_HALF, 0.05], [centre, centre, -0.05], 0.0, [1, 1, 1, 1],
          tex["ground"])
    for k in range(town.blocks + 1):  # streets along x and along y
        half = [town.extent / 2 + town.street_width / 2, town.street_width / 2, 0.01]
        _body(client, p.GEOM_BOX, half, [centre, k * town.pitch, 0.005], 0.0, [1, 1, 1, 1], tex["street"])
        _body(client, p.GEOM_BOX, half, [k * town.pitch, centre, 0.006], np.pi / 2, [1, 1, 1, 1], tex["street"])
    for x, y, yaw, hx, hy, hz, tint in town.buildings:
        _body(client, p.GEOM_BOX, [hx, hy, hz], [x, y, hz], yaw, list(town.tints[int(tint)]), tex["facade"])
    for x, y, yaw, hl, ht, hz in town.walls:
        _body(client, p.GEOM_BOX, [hl, ht, hz], [x, y, hz], yaw, [0.75, 0.7, 0.65, 1.0], None)
    canopies: dict[float, tuple[int, int]] = {}  # one shape pair per canopy size (shape creation is slow)
    for x, y, trunk, canopy in town.trees:
        _body(client, p.GEOM_BOX, [0.12, 0.12, trunk / 2], [x, y, trunk / 2], 0.0, [0.4, 0.27, 0.15, 1], None)
        radius = round(float(canopy) * 5.0) / 5.0
        if radius not in canopies:
            col = p.createCollisionShape(p.GEOM_SPHERE, radius=radius * 0.9, physicsClientId=client)
            vis = p.createVisualShape(p.GEOM_MESH, vertices=(_ICOSAHEDRON * radius).tolist(),
                                      indices=_ICOSAHEDRON_FACES, rgbaColor=[0.15, 0.45, 0.15, 1],
                                      physicsClientId=client)
            canopies[radius] = (col, vis)
        col, vis = canopies[radius]
        p.createMultiBody(0.0, col, vis, [x, y, trunk + radius * 0.8], physicsClientId=client)


def _icosahedron() -> tuple[np.ndarray, list[int]]:
    """Unit icosahedron (12 vertices, 20 faces): a low-poly tree canopy, ~10x cheaper to render than a sphere."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=float)
    faces = [0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
             3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1]
    return v / np.linalg.norm(v, axis=1, keepdims=True), faces


_ICOSAHEDRON, _ICOSAHEDRON_FACES = _icosahedron()

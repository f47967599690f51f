"""Hexagonal lattices: a swarm at its flock's spacing (campaigns, fields, benchmarks)."""

from __future__ import annotations

import math

import numpy as np


def swarm(n: int, center: np.ndarray, spacing: float) -> np.ndarray:
    """n points of a hexagonal lattice around `center`, nearest first."""
    k = int(math.ceil(math.sqrt(n))) + 2
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
    pts = np.column_stack([(i + 0.5 * (j % 2)).ravel() * spacing, (j * math.sqrt(3) / 2).ravel() * spacing])
    pts = pts[np.argsort(np.linalg.norm(pts, axis=1), kind="stable")][:n]
    return pts - pts.mean(axis=0) + center

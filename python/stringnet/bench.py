"""``stringnet bench``: steps per second and real-time factors (a benchmark, not a test).

The paper scenario runs to its end; the swarm cases run `seconds` of simulated time
of the bundled scenario with its 4 attackers replaced by N attackers on a hexagonal
lattice at the flock's equilibrium spacing. Nothing is recorded, so the figures are
the core's stepping speed, on one core.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import _core
from .scenario import bundled_scenario, load_scenario


def swarm(n: int, center: np.ndarray, spacing: float) -> np.ndarray:
    """n points of a hexagonal lattice around `center`, nearest first."""
    k = int(math.ceil(math.sqrt(n))) + 2
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
    pts = np.column_stack([(i + 0.5 * (j % 2)).ravel() * spacing, (j * math.sqrt(3) / 2).ravel() * spacing])
    pts = pts[np.argsort(np.linalg.norm(pts, axis=1), kind="stable")][:n]
    return pts - pts.mean(axis=0) + center


def run_benchmarks(seconds: float = 20.0, sizes=(16, 64, 256, 1024)) -> list[dict]:
    rows = []
    base = load_scenario(bundled_scenario("cdc2019"))
    summary, _ = _core.run(base, False)
    rows.append({"case": "cdc2019 (4 attackers, 5 defenders)", "steps": summary["steps"], "sim": summary["t_final"],
                 "wall": summary["wall_seconds"]})
    p = base.params.attackers.neighbor
    spacing = p.R_hat + p.R_tilde
    center = np.array([2200.0, 1800.0])  # clear of the obstacles for every size
    for n in sizes:
        s = load_scenario(bundled_scenario("cdc2019"))
        pos = swarm(n, center, spacing)
        s.attacker_positions = pos
        s.attacker_velocities = np.tile(base.attacker_velocities[:1], (n, 1))
        sim = s.simulation
        sim.duration = seconds
        s.simulation = sim
        start = time.perf_counter()
        summary, _ = _core.run(s, False)
        wall = time.perf_counter() - start
        rows.append({"case": f"{n} attackers", "steps": summary["steps"], "sim": summary["t_final"], "wall": wall})
    print(f"{'case':38s} {'steps':>8s} {'steps/s':>10s} {'x real time':>12s}")
    for r in rows:
        print(f"{r['case']:38s} {r['steps']:8d} {r['steps'] / r['wall']:10.0f} {r['sim'] / r['wall']:12.1f}")
    return rows

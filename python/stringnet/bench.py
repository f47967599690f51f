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


CAMPAIGN = """
[campaign]
name = "throughput"
base = "cdc2019"
runs_per_cell = {runs}
master_seed = 1
[perturb]
acom_radius = 200.0
heading_deg = 30.0
rotate = true
[grid]
"strategy.b_close" = [5.0]
"""


def campaign_throughput(runs: int = 32, workers: int | None = None) -> dict:
    """Runs per minute of seeded variants of the paper scenario: one after another in
    this process, then as a campaign on the local pool; the parallel efficiency is the
    pool's rate over `workers` times the single-run rate."""
    import os
    import tempfile
    from pathlib import Path

    from .campaign import execute_runs, load_campaign, run_campaign

    workers = workers or os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "throughput.toml"
        path.write_text(CAMPAIGN.format(runs=runs))
        campaign = load_campaign(path)
        start = time.perf_counter()
        execute_runs(campaign.spec(), campaign.runs()[: max(4, runs // 4)])
        single = max(4, runs // 4) / (time.perf_counter() - start) * 60
        res = run_campaign(campaign, Path(tmp) / "out", workers=workers, progress=False)
        pool = res["ran"] / res["elapsed"] * 60
    return {"single": single, "pool": pool, "workers": workers, "efficiency": pool / (workers * single)}


def run_benchmarks(seconds: float = 20.0, sizes=(16, 64, 256, 1024), campaign_runs: int = 0) -> list[dict]:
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
    if campaign_runs:
        t = campaign_throughput(campaign_runs)
        print(f"campaign of {campaign_runs} paper-scenario variants: single run {t['single']:.0f} runs/min, "
              f"local pool of {t['workers']}: {t['pool']:.0f} runs/min, parallel efficiency {100 * t['efficiency']:.0f} %")
    return rows

"""``stringnet bench``: steps per second and real-time factors (a benchmark, not a test).

The paper scenario runs to its end; the swarm cases run 60 s (or `seconds`) of simulated time
of the bundled scenario with its 4 attackers replaced by N attackers on a hexagonal
lattice at the flock's equilibrium spacing. Nothing is recorded, so the figures are
the core's stepping speed, on one core.

A case that takes less than ``SHORTEST`` of wall time is too short to measure (the run's
set-up, about 0.1 ms, and the first steps' cold caches weigh in its rate): it is said so
beside its figures. The campaign's throughput and parallel efficiency are not measured
when its runs add up to less than ``SHORTEST_CAMPAIGN`` of one core's time, since the
pool's start-up and dispatch would then dominate them.
"""

from __future__ import annotations

import time

import numpy as np

from . import _core
from .lattice import swarm
from .scenario import bundled_scenario, load_scenario

SHORTEST = 0.01  # seconds of wall time a case needs for its figures to mean something
SHORTEST_CAMPAIGN = 5.0  # seconds of one core's time the throughput campaign needs


def bench_swarm(n: int, spacing: float) -> np.ndarray:
    """The swarm of a benchmark case: out along the bearing of (2200, 1800) m from P, far
    enough that its near edge stays there whatever its size (clear of P and the paper
    scenario's obstacles)."""
    bearing = np.array([2200.0, 1800.0])
    pos = swarm(n, np.zeros(2), spacing)
    return pos + bearing * (1.0 + np.linalg.norm(pos, axis=1).max() / np.linalg.norm(bearing))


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


def campaign_throughput(single_run_seconds: float, runs: int = 64, workers: int | None = None,
                        duration: float | None = None) -> dict:
    """Runs per minute of `runs` seeded variants of the paper scenario (shortened to
    `duration` if given) as a campaign on the local pool, and the parallel efficiency
    against the single-run rate of the paper scenario measured the same way (60 / its wall
    seconds, one core)."""
    import os
    import tempfile
    from pathlib import Path

    from .campaign import load_campaign, run_campaign  # here: campaigns import nothing of bench

    workers = workers or os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "throughput.toml"
        text = CAMPAIGN.format(runs=runs)
        if duration is not None:
            text += f'[overrides]\n"simulation.duration" = {duration!r}\n'
        path.write_text(text)
        res = run_campaign(load_campaign(path), Path(tmp) / "out", workers=workers, progress=False)
    single = 60.0 / single_run_seconds
    pool = res["ran"] / res["elapsed"] * 60
    return {"single": single, "pool": pool, "workers": workers, "efficiency": pool / (workers * single),
            "busy_efficiency": res["busy"] / (workers * res["elapsed"])}


def _shortened(s, seconds: float):
    sim = s.simulation
    sim.duration = min(sim.duration, seconds)
    s.simulation = sim
    return s


def run_benchmarks(seconds: float | None = None, sizes=(16, 64, 256, 1024), campaign_runs: int = 0) -> list[dict]:
    """`seconds`: simulated time of every case; None: the paper scenario to its end and
    60 s of each swarm. Each row says whether its case was too short to measure."""
    rows = []
    base = load_scenario(bundled_scenario("cdc2019"))
    if seconds is not None:
        base = _shortened(base, seconds)
    _core.run(base, False)  # warm-up: caches and the allocator, so the timed run below is steady
    start = time.perf_counter()
    summary, _ = _core.run(base, False)
    rows.append({"case": "cdc2019 (4 attackers, 5 defenders)", "steps": summary["steps"], "sim": summary["t_final"],
                 "wall": time.perf_counter() - start})
    p = base.params.attackers.neighbor.potential
    spacing = p.R_hat + p.R_tilde
    for n in sizes:
        s = load_scenario(bundled_scenario("cdc2019"))
        pos = bench_swarm(n, spacing)
        s.attacker_positions = pos
        s.attacker_velocities = np.tile(base.attacker_velocities[:1], (n, 1))
        s = _shortened(s, 60.0 if seconds is None else seconds)
        start = time.perf_counter()
        summary, _ = _core.run(s, False)
        wall = time.perf_counter() - start
        rows.append({"case": f"{n} attackers", "steps": summary["steps"], "sim": summary["t_final"], "wall": wall})
    print(f"{'case':38s} {'steps':>8s} {'steps/s':>10s} {'x real time':>12s}")
    for r in rows:
        r["too_short"] = r["wall"] < SHORTEST
        short = (f"  too short to measure: {1000 * r['wall']:.1f} ms of wall time, {1000 * SHORTEST:.0f} ms needed "
                 "(more --seconds)") if r["too_short"] else ""
        print(f"{r['case']:38s} {r['steps']:8d} {r['steps'] / r['wall']:10.0f} {r['sim'] / r['wall']:12.1f}{short}")
    work = campaign_runs * rows[0]["wall"]
    if campaign_runs and work < SHORTEST_CAMPAIGN:
        print(f"campaign throughput and parallel efficiency: not measured: {campaign_runs} runs of {rows[0]['sim']:g} s "
              f"simulated are {work:.2f} s of one core, less than the {SHORTEST_CAMPAIGN:g} s needed for the pool's "
              "start-up and dispatch not to dominate (more --seconds or --campaign-runs)")
    elif campaign_runs:
        t = campaign_throughput(rows[0]["wall"], campaign_runs, duration=base.simulation.duration)
        print(f"campaign of {campaign_runs} paper-scenario variants on a local pool of {t['workers']}: {t['pool']:.0f} runs/min; "
              f"single run (the paper scenario above) {t['single']:.0f} runs/min; parallel efficiency "
              f"{100 * t['efficiency']:.0f} % (cores busy {100 * t['busy_efficiency']:.0f} % of the time)")
    return rows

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

The bridge's loop (``bridge_vehicles``) is measured on emulated copters: ``stringnet
bridge --sim`` flies the bundled copter scenario with that many defenders round P for
``BRIDGE_SECONDS`` of vehicle time at ``BRIDGE_SPEEDUP``, and its summary says the wall
milliseconds of work per control period (pumping every link, the failsafe checks, the
core's step, the setpoints), on average and at most. The emulators run on the same host,
so that figure includes their competition for the cores.

With ``repeat`` each case is timed that many times: its figures are the median, with the
slowest and fastest beside them. ``report`` gathers a run's figures, the machine and the
options in one dict (``stringnet bench --json``), and ``compare`` prints each case's speed
against such a record (``--compare``), so that a change's cost is measured, not guessed.
"""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from . import _core
from .lattice import swarm
from .scenario import bundled_scenario, load_scenario

SHORTEST = 0.01  # seconds of wall time a case needs for its figures to mean something
SHORTEST_CAMPAIGN = 5.0  # seconds of one core's time the throughput campaign needs
BRIDGE_SECONDS = 30.0  # vehicle seconds of the bridge loop's mission
BRIDGE_SPEEDUP = 5.0  # the emulators' speedup: the one fly.md advises on a busy two-core host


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
    import tempfile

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


def bridge_loop(vehicles: int, seconds: float = BRIDGE_SECONDS, speedup: float = BRIDGE_SPEEDUP) -> dict:
    """The bridge's mission loop on `vehicles` emulated copters: the bundled copter scenario
    (within ArduCopter's GUIDED limits) with that many defenders on a circle of 60 m round
    P, flown by ``stringnet bridge --sim`` for `seconds` of vehicle time. Its work per
    control period in wall milliseconds (mean and largest) and in its thread's CPU
    milliseconds (mean), the periods it skipped and the steps it made. RuntimeError with
    the bridge's last words if it wrote no summary."""
    import subprocess
    import sys
    import tempfile
    import tomllib

    from .scenario import scenario_toml

    data = tomllib.loads(bundled_scenario("copter").read_text())
    angles = 2.0 * np.pi * np.arange(vehicles) / vehicles
    data["defenders"]["positions"] = [[float(60.0 * np.cos(a)), float(60.0 * np.sin(a))] for a in angles]
    data.setdefault("simulation", {})["duration"] = seconds
    with tempfile.TemporaryDirectory() as tmp:
        path, out = Path(tmp) / "bridge.toml", Path(tmp) / "out"
        path.write_text(scenario_toml(data))
        done = subprocess.run([sys.executable, "-m", "stringnet", "bridge", str(path), "--sim", "--speedup", f"{speedup:g}",
                               "--out", str(out)], capture_output=True, text=True, timeout=600)
        try:
            control = json.loads((out / "summary.json").read_text())["control"]
        except (OSError, ValueError, KeyError):
            last = (done.stderr.strip() or done.stdout.strip() or "no output").splitlines()[-1]
            raise RuntimeError(f"the bridge on {vehicles} emulated vehicles wrote no summary (exit {done.returncode}): "
                               f"{last}") from None
    return {"vehicles": vehicles, "speedup": speedup, "rate": control["rate"], "steps": control["steps"],
            "ms_per_period": control["busy_ms_per_period"], "cpu_ms_per_period": control["cpu_ms_per_period"],
            "max_ms": control["max_busy_ms"],
            "late_periods": control["late_periods"]}


def _shortened(s, seconds: float):
    sim = s.simulation
    sim.duration = min(sim.duration, seconds)
    s.simulation = sim
    return s


def _timed(scenario, repeat: int) -> tuple[dict, list[float]]:
    walls = []
    for _ in range(repeat):
        start = time.perf_counter()
        summary, _ = _core.run(scenario, False)
        walls.append(time.perf_counter() - start)
    return summary, walls


def _case(name: str, summary: dict, walls: list[float]) -> dict:
    wall = float(np.median(walls))
    return {"case": name, "steps": summary["steps"], "sim": summary["t_final"], "wall": wall, "walls": walls,
            "steps_per_s": summary["steps"] / wall, "real_time": summary["t_final"] / wall, "too_short": wall < SHORTEST}


def measure(seconds: float | None = None, sizes=(16, 64, 256, 1024), campaign_runs: int = 0, repeat: int = 1,
            bridge_vehicles=()) -> dict:
    """Every case's figures (``cases``), the campaign's (``campaign``, None when not
    measured, with ``not_measured`` saying why) and the bridge loop's per vehicle count
    (``bridge``); nothing printed."""
    if repeat < 1:
        raise ValueError(f"repeat = {repeat}: must be an integer >= 1")
    cases = []
    base = load_scenario(bundled_scenario("cdc2019"))
    if seconds is not None:
        base = _shortened(base, seconds)
    _core.run(base, False)  # warm-up: caches and the allocator, so the timed run below is steady
    cases.append(_case("cdc2019 (4 attackers, 5 defenders)", *_timed(base, repeat)))
    p = base.params.attackers.neighbor.potential
    spacing = p.R_hat + p.R_tilde
    for n in sizes:
        s = load_scenario(bundled_scenario("cdc2019"))
        s.attacker_positions = bench_swarm(n, spacing)
        s.attacker_velocities = np.tile(base.attacker_velocities[:1], (n, 1))
        s = _shortened(s, 60.0 if seconds is None else seconds)
        cases.append(_case(f"{n} attackers", *_timed(s, repeat)))
    out = {"cases": cases, "campaign": None, "not_measured": None,
           "bridge": [bridge_loop(n) for n in bridge_vehicles]}
    work = campaign_runs * cases[0]["wall"]
    if campaign_runs and work < SHORTEST_CAMPAIGN:
        out["not_measured"] = (f"{campaign_runs} runs of {cases[0]['sim']:g} s simulated are {work:.2f} s of one core, "
                               f"less than the {SHORTEST_CAMPAIGN:g} s needed for the pool's start-up and dispatch not "
                               "to dominate (more --seconds or --campaign-runs)")
    elif campaign_runs:
        out["campaign"] = {"runs": campaign_runs,
                           **campaign_throughput(cases[0]["wall"], campaign_runs, duration=base.simulation.duration)}
    return out


def print_figures(figures: dict) -> None:
    spread = any(len(c["walls"]) > 1 for c in figures["cases"])
    print(f"{'case':38s} {'steps':>8s} {'steps/s':>10s} {'x real time':>12s}" + ("  (slowest-fastest)" if spread else ""))
    for c in figures["cases"]:
        short = (f"  too short to measure: {1000 * c['wall']:.1f} ms of wall time, {1000 * SHORTEST:.0f} ms needed "
                 "(more --seconds)") if c["too_short"] else ""
        extra = (f"  ({c['sim'] / max(c['walls']):.1f}-{c['sim'] / min(c['walls']):.1f})" if spread else "")
        print(f"{c['case']:38s} {c['steps']:8d} {c['steps_per_s']:10.0f} {c['real_time']:12.1f}{extra}{short}")
    if figures["not_measured"]:
        print(f"campaign throughput and parallel efficiency: not measured: {figures['not_measured']}")
    t = figures["campaign"]
    if t:
        print(f"campaign of {t['runs']} paper-scenario variants on a local pool of {t['workers']}: {t['pool']:.0f} runs/min; "
              f"single run (the paper scenario above) {t['single']:.0f} runs/min; parallel efficiency "
              f"{100 * t['efficiency']:.0f} % (cores busy {100 * t['busy_efficiency']:.0f} % of the time)")
    for b in figures.get("bridge") or []:
        cpu = f", {b['cpu_ms_per_period']:.3f} ms of it the loop's own CPU time" if b.get("cpu_ms_per_period") else ""
        print(f"bridge loop, {b['vehicles']} emulated vehicles at speedup {b['speedup']:g}: {b['ms_per_period']:.3f} ms "
              f"of work per control period{cpu} (at most {b['max_ms']:.1f} ms; the period is {1000 / b['rate']:.0f} ms "
              f"of vehicle time), {b['late_periods']} of {b['steps']} periods skipped")


def run_benchmarks(seconds: float | None = None, sizes=(16, 64, 256, 1024), campaign_runs: int = 0,
                   repeat: int = 1) -> list[dict]:
    """`seconds`: simulated time of every case; None: the paper scenario to its end and
    60 s of each swarm. Prints the table; returns the cases, each saying whether it was
    too short to measure."""
    figures = measure(seconds, sizes, campaign_runs, repeat)
    print_figures(figures)
    return figures["cases"]


def report(figures: dict, options: dict) -> dict:
    """What `stringnet bench --json` writes: the figures, the options and the machine."""
    from . import __version__

    return {"stringnet": __version__, "when": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "processor": platform.machine(),
                        "python": platform.python_version(), "numpy": np.__version__},
            "options": options, **figures}


def read_report(path: str | Path) -> dict:
    """A record written by --json; ValueError naming the file and what is wrong with it."""
    try:
        data = json.loads(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f"--compare {path}: cannot read it ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"--compare {path}: not a bench record (not JSON: {exc})") from None
    cases = data.get("cases") if isinstance(data, dict) else None
    if not isinstance(cases, list) or not all(
            isinstance(c, dict) and isinstance(c.get("case"), str) and isinstance(c.get("steps_per_s"), (int, float))
            and not isinstance(c.get("steps_per_s"), bool) and c["steps_per_s"] > 0 for c in cases):
        raise ValueError(f"--compare {path}: not a bench record (it needs 'cases', each with a 'case' name and a "
                         "positive 'steps_per_s', as --json writes)")
    campaign = data.get("campaign")
    pool = campaign.get("pool") if isinstance(campaign, dict) else None
    if campaign is not None and (not isinstance(pool, (int, float)) or isinstance(pool, bool) or not pool > 0):
        raise ValueError(f"--compare {path}: its 'campaign' needs a positive 'pool' (runs per minute), as --json writes")
    bridge = data.get("bridge")
    if bridge is not None and not (isinstance(bridge, list) and all(
            isinstance(b, dict) and isinstance(b.get("vehicles"), int) and not isinstance(b.get("vehicles"), bool)
            and (b.get("ms_per_period") is None or (isinstance(b.get("ms_per_period"), (int, float))
                                                    and not isinstance(b.get("ms_per_period"), bool)
                                                    and b["ms_per_period"] > 0)) for b in bridge)):
        raise ValueError(f"--compare {path}: its 'bridge' needs a list of loops, each with an integer 'vehicles' and a "
                         "positive 'ms_per_period', as --json writes")
    return data


def compare(figures: dict, old: dict) -> list[tuple[str, float | None, float | None]]:
    """Each case's steps per second now against `old` (a --json record), and the
    campaign's runs per minute: (name, old, new); None where one side lacks it."""
    before = {c["case"]: c["steps_per_s"] for c in old["cases"]}
    now = {c["case"]: c["steps_per_s"] for c in figures["cases"]}
    rows = [(name, before.get(name), now.get(name)) for name in [*now, *(n for n in before if n not in now)]]
    # The bridge loop as control periods of work per wall second (higher is faster, as above).
    def loop_rates(record):
        return {b["vehicles"]: 1000.0 / b["ms_per_period"] for b in record.get("bridge") or [] if b.get("ms_per_period")}

    loops_then, loops_now = loop_rates(old), loop_rates(figures)
    rows += [(f"bridge loop, {v} vehicles (periods/s)", loops_then.get(v), loops_now.get(v))
             for v in sorted(set(loops_then) | set(loops_now))]
    old_pool = (old.get("campaign") or {}).get("pool")
    new_pool = (figures.get("campaign") or {}).get("pool")
    if old_pool is not None or new_pool is not None:
        rows.append(("campaign runs/min", old_pool, new_pool))
    return rows


def print_comparison(rows, path) -> None:
    print(f"against {path} (steps/s; the campaign in runs/min):")
    for name, before, now in rows:
        if before is None or now is None:
            print(f"  {name:36s} {'only now' if before is None else 'only then'}")
        else:
            print(f"  {name:36s} {before:10.0f} -> {now:10.0f}  x{now / before:.3f}")

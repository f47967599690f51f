"""Campaigns: seeded Monte Carlo sweeps over a scenario.

A campaign file (TOML)::

    [campaign]
    name = "frontier"
    base = "cdc2019"          # a bundled scenario, or a path relative to this file
    runs_per_cell = 12
    master_seed = 2019

    [overrides]               # dotted scenario keys applied to the base (optional)
    "strategy.tracking_bound" = 15.0

    [perturb]                 # seeded per run; every key optional, all off by default
    acom_radius = 200.0       # the attackers' center of mass moves uniformly in this disc [m]
    heading_deg = 30.0        # their velocities turn uniformly within +-heading_deg
    speed = [4.0, 6.0]        # their initial speed, uniform in [lo, hi] [m/s]
    rotate = true             # the swarm turns about its center by a uniform angle
    swarm_scale = [0.8, 1.2]  # its spread about the center scales uniformly in [lo, hi]
    defender_jitter = 10.0    # each defender start moves uniformly in this disc [m]
    obstacle_jitter = 10.0    # each obstacle moves uniformly in this disc [m]

    [grid]                    # the cartesian product of these lists; each list non-empty
    n_defenders = [2, 3, 4, 5]   # defenders on a ring around the base defenders' center
    speed_ratio = [0.8, 1.5]     # defenders' max_accel over the attackers'
    n_attackers = [4, 8]         # attackers on a hexagonal lattice at the flock's spacing
    noise = [0.0, 5.0]           # sensing.position_noise [m]
    "formation.c0" = [0.8, 0.9]  # or any dotted scenario key

A ``[field]`` table (the keys of ``stringnet.fields``) draws each run's whole world,
obstacles, swarm, defenders and S, from the run's seed instead; the base then gives the
parameters only, and ``[perturb]`` must be absent.

Every run has a stable id (``c<cell>-r<rep>``) and a seed derived from the master seed
and that id; the perturbations and the sensing noise draw from it. Unknown keys, empty
lists, negative counts and values the scenario rejects are errors before any run.

Execution appends each finished run to ``journal.jsonl`` in the output directory as
it completes; the same command resumes an interrupted campaign and runs only what the
journal lacks (``stringnet.journal`` says which lines count). The result table and the
per-cell summary are built from the journal.
"""

from __future__ import annotations

import collections
import copy
import csv
import hashlib
import itertools
import json
import math
import os
import re
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from . import __version__, _core, limits
from .bench import swarm
from .fields import FieldError, check_field_keys, field_dict
from .inputs import read_toml
from .journal import OUTCOME_COLUMNS, OUTCOMES, JournalWriter, read_rows, set_aside
from .scenario import ScenarioError, bundled_scenario, scenario_from_dict

__all__ = ["CampaignError", "Campaign", "load_campaign", "run_campaign", "wilson_interval", "bundled_campaign",
           "local_workers", "claim_output"]

BUNDLED_CAMPAIGNS = Path(__file__).parent / "campaigns"
SPECIAL = {"n_attackers", "n_defenders", "speed_ratio", "noise"}
PERTURB_KEYS = {"acom_radius", "heading_deg", "speed", "rotate", "swarm_scale", "defender_jitter", "obstacle_jitter"}
RESULT_COLUMNS = ["run_id", "seed", "cell"]


class CampaignError(ValueError):
    """A campaign that cannot start: names the file, the key and the rule."""


def bundled_campaign(name: str = "frontier") -> Path:
    path = BUNDLED_CAMPAIGNS / f"{name}.toml"
    if not path.is_file():
        raise CampaignError(f"{name}: no such bundled campaign")
    return path


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval for a binomial proportion (95 % by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    center = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At 0 or n successes one end is exactly 0 or 1; the formula leaves rounding dust there.
    lo = 0.0 if successes == 0 else max(0.0, center - half)
    hi = 1.0 if successes == n else min(1.0, center + half)
    return (lo, hi)


def run_seed(master_seed: int, run_id: str) -> int:
    digest = hashlib.sha256(f"{master_seed}/{run_id}".encode()).digest()
    return int.from_bytes(digest[:8], "little") >> 1  # 63 bits


# --- the campaign file --------------------------------------------------------------------

@dataclass
class Campaign:
    source: str
    name: str
    base: dict
    runs_per_cell: int
    master_seed: int
    perturb: dict
    grid: dict[str, list]
    field_keys: dict | None = None  # generator keys (stringnet.fields): each run draws its world
    fingerprint: str = ""
    cells: list[dict] = field(default_factory=list)

    def runs(self) -> list[dict]:
        """Every run: id, seed, cell index and the cell's grid values."""
        out = []
        for c, values in enumerate(self.cells):
            for r in range(self.runs_per_cell):
                run_id = f"c{c:03d}-r{r:03d}"
                out.append({"run_id": run_id, "seed": run_seed(self.master_seed, run_id), "cell": c, **values})
        return out

    def expected(self) -> dict[str, dict]:
        """Every run by id: what a journal record of it must repeat."""
        return {r["run_id"]: r for r in self.runs()}

    def spec(self) -> dict:
        """What a worker needs to build any run (plain data: picklable)."""
        return {"base": self.base, "perturb": self.perturb, "grid": list(self.grid), "source": self.source,
                "field": self.field_keys}


def _set_dotted(data: dict, key: str, value: Any) -> None:
    parts = key.split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise KeyError(key)
    node[parts[-1]] = value


def _number_pair(fail, key, value, positive=False):
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)):
        fail(key, "must be a pair [lo, hi] of finite numbers")
    lo, hi = float(value[0]), float(value[1])
    if lo > hi or lo < 0 or (positive and lo <= 0):
        fail(key, f"must have {'0 <' if positive else '0 <='} lo <= hi, got [{lo:g}, {hi:g}]")
    return [lo, hi]


def load_campaign(path: str | Path, force: bool = False) -> Campaign:
    """Read a campaign file and check it completely: every cell's scenario is built once.
    A campaign past the size limits of `stringnet.limits` is refused unless forced."""
    path = Path(path)
    src = str(path)

    def fail(key: str, rule: str):
        raise CampaignError(f"{src}: {key}: {rule}")

    data = read_toml(path, CampaignError)
    for key in data:
        if key not in ("campaign", "overrides", "perturb", "grid", "field"):
            fail(key, "unknown section (known: campaign, field, grid, overrides, perturb)")
    head = data.get("campaign")
    if not isinstance(head, dict):
        fail("campaign", "missing (required)")
    for key in head:
        if key not in ("name", "base", "runs_per_cell", "master_seed"):
            fail(f"campaign.{key}", "unknown key (known: base, master_seed, name, runs_per_cell)")
    for key in ("base", "runs_per_cell", "master_seed"):
        if key not in head:
            fail(f"campaign.{key}", "missing (required)")
    for key in ("runs_per_cell", "master_seed"):
        v = head[key]
        if not isinstance(v, int) or isinstance(v, bool):
            fail(f"campaign.{key}", f"must be an integer, got {v!r}")
    if head["runs_per_cell"] < 1:
        fail("campaign.runs_per_cell", f"must be at least 1, got {head['runs_per_cell']}")
    if head["master_seed"] < 0:
        fail("campaign.master_seed", f"must be non-negative, got {head['master_seed']}")
    # The name makes the default output directory (sweep-NAME): a plain name only, so that
    # no campaign writes outside the working directory.
    name = head.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.\-]{0,99}", name):
        fail("campaign.name", f"must be a plain name (up to 100 letters, digits, '_', '-', '.'; "
                              f"not starting with '.' or '-'), got {name!r}")
    base_name = head["base"]
    if not isinstance(base_name, str):
        fail("campaign.base", "must be a bundled scenario name or a path")
    base_path = path.parent / base_name
    if not base_path.exists():  # a bundled name (anything else there is read, or refused, below)
        try:
            base_path = bundled_scenario(base_name)
        except ScenarioError:
            fail("campaign.base", f"no scenario file {base_path} and no bundled scenario {base_name!r}")
    base = read_toml(base_path, CampaignError)

    overrides = data.get("overrides", {})
    if not isinstance(overrides, dict):
        fail("overrides", "must be a table of dotted scenario keys")
    for key, value in _flatten(overrides):
        try:
            _set_dotted(base, key, value)
        except KeyError:
            fail(f"overrides.{key}", "does not name a scenario key")

    try:
        scenario_from_dict(copy.deepcopy(base), src)
    except ScenarioError as exc:
        raise CampaignError(f"overrides (on {base_path.name}): {exc}") from None

    perturb = data.get("perturb", {})
    if not isinstance(perturb, dict):
        fail("perturb", "must be a table")
    clean: dict[str, Any] = {}
    for key, value in perturb.items():
        k = f"perturb.{key}"
        if key not in PERTURB_KEYS:
            fail(k, f"unknown key (known: {', '.join(sorted(PERTURB_KEYS))})")
        if key == "rotate":
            if not isinstance(value, bool):
                fail(k, "must be true or false")
            clean[key] = value
        elif key in ("speed", "swarm_scale"):
            clean[key] = _number_pair(fail, k, value, positive=key == "swarm_scale")
        else:
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value < 0:
                fail(k, f"must be a non-negative number, got {value!r}")
            clean[key] = float(value)

    grid = data.get("grid", {})
    if not isinstance(grid, dict):
        fail("grid", "must be a table of parameter = [values]")
    flat_grid = dict(_flatten(grid))
    if not flat_grid:
        fail("grid", "is empty: name at least one parameter with a list of values")
    for key, values in flat_grid.items():
        k = f"grid.{key}"
        if not isinstance(values, list) or not values:
            fail(k, "must be a non-empty list of values")
        if key in ("n_attackers", "n_defenders"):
            low = 1 if key == "n_attackers" else 2
            for v in values:
                if not isinstance(v, int) or isinstance(v, bool) or v < low:
                    fail(k, f"must list integers of at least {low}, got {v!r}")
        elif key in ("speed_ratio", "noise"):
            for v in values:
                if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0 or (key == "speed_ratio" and v == 0):
                    fail(k, f"must list {'positive' if key == 'speed_ratio' else 'non-negative'} numbers, got {v!r}")
        elif key.startswith("field."):  # a generator key, per cell
            if "field" not in data:
                fail(k, "names a [field] key, but the campaign has no [field]")
            for v in values:
                try:
                    check_field_keys({key[len("field."):]: v}, where="grid.field")
                except FieldError as exc:
                    raise CampaignError(f"{src}: {exc}") from None
        elif key not in SPECIAL and _is_unknown_key(base, key, values[0], src):
            fail(k, f"unknown parameter (neither one of {', '.join(sorted(SPECIAL))} nor a scenario key)")

    field_keys = data.get("field")
    if field_keys is not None:
        if not isinstance(field_keys, dict):
            fail("field", "must be a table of generator keys")
        if "perturb" in data:
            fail("perturb", "cannot go with [field]: a field draws the whole world")
        try:
            check_field_keys(field_keys)
        except FieldError as exc:
            raise CampaignError(f"{src}: {exc}") from None
    campaign = Campaign(source=src, name=name, base=base,
                        runs_per_cell=head["runs_per_cell"], master_seed=head["master_seed"], perturb=clean,
                        grid=flat_grid, field_keys=field_keys)
    keys = list(flat_grid)
    limits.check_campaign_counts(src, math.prod(len(v) for v in flat_grid.values()), campaign.runs_per_cell, force)
    campaign.cells = [dict(zip(keys, combo)) for combo in itertools.product(*(flat_grid[k] for k in keys))]
    # What makes two journals comparable: the spec, the runs, the seed and the code that ran them.
    campaign.fingerprint = hashlib.sha256(json.dumps({"spec": campaign.spec(), "runs": campaign.runs_per_cell,
                                                      "seed": campaign.master_seed, "version": __version__},
                                                     sort_keys=True).encode()).hexdigest()
    spec = campaign.spec()
    work = largest = 0.0
    for c, values in enumerate(campaign.cells):  # every cell's scenario must build: errors now, not mid-campaign
        try:
            cell_work = limits.run_work(build_scenario(spec, values, seed=None))
        except (ScenarioError, ValueError) as exc:
            desc = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise CampaignError(f"grid cell {c} ({desc}): {exc}") from None
        work, largest = work + cell_work * campaign.runs_per_cell, max(largest, cell_work)
    limits.check_campaign_work(src, work, largest, force)
    return campaign


def _flatten(table: dict, prefix: str = "") -> Iterable[tuple[str, Any]]:
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flatten(value, name + ".")
        else:
            yield name, value


def _is_unknown_key(base: dict, key: str, value: Any, source: str) -> bool:
    """Does the scenario reader reject this dotted key as unknown?"""
    data = copy.deepcopy(base)
    try:
        _set_dotted(data, key, value)
        scenario_from_dict(data, source)
    except KeyError:
        return True
    except ScenarioError as exc:
        return ": unknown key" in str(exc) or ": unknown section" in str(exc)
    return False


# --- building one run's scenario ----------------------------------------------------------

def _ring(center: np.ndarray, n: int, radius: float) -> np.ndarray:
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return center + radius * np.column_stack([np.cos(a), np.sin(a)])


def _rotation(angle: float) -> np.ndarray:
    return np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])


def _disc(rng: np.random.Generator, radius: float, n: int | None = None) -> np.ndarray:
    size = 1 if n is None else n
    r = radius * np.sqrt(rng.uniform(size=size))
    phi = rng.uniform(0.0, 2 * math.pi, size=size)
    out = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    return out[0] if n is None else out


def build_scenario(spec: dict, values: dict, seed: int | None) -> _core.Scenario:
    """The scenario of one run: the base, the cell's grid values, then (given a seed)
    the seeded perturbations and sensing-noise seed. With a [field], the run's seed
    (0 for the up-front check of a cell) draws the whole world instead."""
    data = copy.deepcopy(spec["base"])
    if spec.get("field") is not None:
        keys = dict(spec["field"])
        for key, value in values.items():
            if key in ("n_attackers", "n_defenders"):
                keys[key] = value  # the field draws them where they start
            elif key.startswith("field."):
                keys[key[len("field."):]] = value
            elif key in ("speed_ratio", "noise"):
                raise CampaignError(f"grid.{key}: not with a [field] (name the scenario key instead)")
            else:
                _set_dotted(data, key, value)
        world = field_dict(data, keys, 0 if seed is None else seed)
        if seed is not None:
            world.setdefault("sensing", {})["seed"] = int(seed)
        return scenario_from_dict(world, spec.get("source", "<campaign>"))
    att, dfn = data["attackers"], data["defenders"]
    pos = np.asarray(att["positions"], dtype=float)
    vel = np.asarray(att.get("velocities", np.zeros_like(pos)), dtype=float).reshape(-1, 2)
    for key, value in values.items():
        if key == "n_attackers":
            p = data.get("attackers", {}).get("neighbor", {}).get("potential", {})
            spacing = float(p.get("R_hat", 6.0)) + float(p.get("R_tilde", 30.0))
            pos = swarm(value, pos.mean(axis=0), spacing)
            vel = np.tile(vel.mean(axis=0), (value, 1))
        elif key == "n_defenders":
            start = np.asarray(dfn["positions"], dtype=float)
            dfn["positions"] = _ring(start.mean(axis=0), value, max(40.0, value * 15.0 / (2 * math.pi))).tolist()
            dfn.pop("velocities", None)
        elif key == "speed_ratio":
            dfn["max_accel"] = float(value) * float(att["max_accel"])
        elif key == "noise":
            data.setdefault("sensing", {})["position_noise"] = float(value)
        else:
            _set_dotted(data, key, value)
    if seed is not None:
        rng = np.random.default_rng(seed)
        p = spec["perturb"]
        center = pos.mean(axis=0)
        offsets = pos - center
        if "swarm_scale" in p:
            offsets = offsets * rng.uniform(*p["swarm_scale"])
        if p.get("rotate", False):
            offsets = offsets @ _rotation(rng.uniform(0.0, 2 * math.pi)).T
        if p.get("acom_radius", 0.0) > 0:
            center = center + _disc(rng, p["acom_radius"])
        pos = center + offsets
        if p.get("heading_deg", 0.0) > 0:
            vel = vel @ _rotation(math.radians(rng.uniform(-p["heading_deg"], p["heading_deg"]))).T
        if "speed" in p:
            speed = rng.uniform(*p["speed"])
            mean = vel.mean(axis=0)
            direction = mean / np.linalg.norm(mean) if np.linalg.norm(mean) > 0 else (
                (np.asarray(data["protected_area"]["center"]) - center) / np.linalg.norm(np.asarray(data["protected_area"]["center"]) - center))
            vel = np.tile(speed * direction, (len(pos), 1))
        if p.get("defender_jitter", 0.0) > 0:
            d = np.asarray(dfn["positions"], dtype=float)
            dfn["positions"] = (d + _disc(rng, p["defender_jitter"], len(d))).tolist()
        if p.get("obstacle_jitter", 0.0) > 0:
            for ob in data.get("obstacles", []):
                ob["center"] = (np.asarray(ob["center"], dtype=float) + _disc(rng, p["obstacle_jitter"])).tolist()
        data.setdefault("sensing", {})["seed"] = int(seed)
    att["positions"] = pos.tolist()
    att["velocities"] = vel.tolist()
    return scenario_from_dict(data, spec.get("source", "<campaign>"))


# --- running ---------------------------------------------------------------------------------

def _row(run: dict, summary: dict | None, error: str | None, wall: float) -> dict:
    row = dict(run)
    if error is not None or summary is None or summary.get("outcome") is None:
        row.update({k: None for k in OUTCOME_COLUMNS})
        row["outcome"] = "error"
        row["error"] = error or (summary or {}).get("error")
        row["wall_seconds"] = wall
        return row
    t = summary["phase_times"]
    r = summary["max_ratios"]
    row.update({
        "outcome": summary["outcome"], "reason": summary["reason"], "t_detected": t["detected"],
        "t_gathered": t["gathered"], "t_net_closed": t["net_closed"], "t_herded": t["herded"],
        "t_final": summary["t_final"],
        "herding_time": (t["herded"] - t["detected"]) if t["herded"] is not None and t["detected"] is not None else None,
        "max_dd": r["dd"], "max_ad": r["ad"], "max_aa": r["aa"], "max_ao": r["ao"], "max_do": r["do"],
        "max_as": r["as"], "tracking_formation": summary["tracking_error"]["formation"],
        "tracking_herding": summary["tracking_error"]["herding"], "contacts": summary["contacts"]["count"], "steps": summary["steps"], "error": None, "wall_seconds": wall,
    })
    return row


def execute_runs(spec: dict, runs: list[dict], threads: int = 1) -> list[dict]:
    """Build and run a batch of runs (in a worker process or a Dask task). A run whose
    scenario cannot be built, or that raises, is returned with its error."""
    start = time.perf_counter()
    scenarios, index, rows = [], [], [None] * len(runs)
    for k, run in enumerate(runs):
        values = {key: run[key] for key in spec["grid"]}
        try:
            scenarios.append(build_scenario(spec, values, run["seed"]))
            index.append(k)
        except Exception as exc:  # recorded, the campaign goes on
            rows[k] = _row(run, None, f"{type(exc).__name__}: {exc}", 0.0)
    summaries = _core.run_batch(scenarios, threads) if scenarios else []
    wall = (time.perf_counter() - start) / max(len(runs), 1)
    for k, summary in zip(index, summaries):
        rows[k] = _row(runs[k], summary, None, summary.get("wall_seconds", wall) if summary.get("outcome") else wall)
    return rows


def read_journal(campaign: Campaign, out: Path) -> dict[str, dict]:
    """The campaign's finished runs in the journal in `out` (damaged or foreign lines skipped)."""
    return read_rows(out / "journal.jsonl", campaign.fingerprint, campaign.expected())


class _Progress:
    def __init__(self, total: int, done: int, stream=sys.stderr):
        self.total, self.done, self.stream = total, done, stream
        self.start, self.start_done = time.monotonic(), done
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self.last_print = -1.0

    def update(self, n: int) -> None:
        self.done += n
        now = time.monotonic()
        if not self.tty and self.done < self.total and now - self.last_print < 5.0:
            return
        self.last_print = now
        rate = (self.done - self.start_done) / max(now - self.start, 1e-9)
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        width = 30
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        eta = f"{left:5.0f} s left" if math.isfinite(left) else "   ? s left"
        line = f"[{bar}] {self.done}/{self.total} runs, {rate * 60:6.0f} runs/min, {eta}"
        self.stream.write(("\r" if self.tty else "") + line + ("" if self.tty else "\n"))
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _chunks(items: list, size: int) -> list[list]:
    return [items[k:k + size] for k in range(0, len(items), size)]


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity where the platform has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return os.cpu_count() or 1


def local_workers(requested: int | None, tasks: int, cores: int | None = None) -> tuple[int, str | None]:
    """How many worker processes a local sweep starts: as asked (every core by default), but
    never more than the tasks left or the cores; the note says why a request was lowered."""
    cores = cores or usable_cores()
    left = max(tasks, 1)
    n = min(requested or cores, cores, left)
    if requested is None or n >= requested or tasks <= 0:
        return n, None
    why = f"{tasks} task(s) left to run" if left <= cores else f"{cores} core(s) to run on"
    return n, f"--workers {requested} lowered to {n}: {why}"


def _watch_parent(parent: int) -> None:
    """In a worker: exit as soon as the sweep that started it is gone (SIGKILL or SIGTERM of
    the sweep would otherwise leave the worker running under init)."""
    if sys.platform.startswith("linux"):
        try:  # the kernel's own signal on the parent's death, PR_SET_PDEATHSIG = 1
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass

    def watch() -> None:  # everywhere: poll the parent id (the core releases the GIL)
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    if os.getppid() != parent:
        os._exit(1)
    threading.Thread(target=watch, name="stringnet-parent-watch", daemon=True).start()


WORKER_DIED = "its worker process died (killed or crashed) while running it, twice"


def _pool_pass(spec: dict, queue: collections.deque, threads: int, workers: int, record: Callable[[list[dict]], None],
               execute: Callable) -> list[list[dict]]:
    """Run the queued tasks on one pool, at most 2 x workers of them in flight (the rest
    wait in the queue, not as futures). If a worker dies the pool is broken: the tasks in
    flight are returned and the rest stay queued."""
    with ProcessPoolExecutor(max_workers=workers, initializer=_watch_parent, initargs=(os.getpid(),)) as pool:
        in_flight: dict = {}
        try:
            while queue or in_flight:
                while queue and len(in_flight) < 2 * workers:
                    chunk = queue.popleft()
                    in_flight[pool.submit(execute, spec, chunk, threads)] = chunk
                finished, _ = wait(in_flight, return_when=FIRST_COMPLETED)
                broken = False
                for fut in finished:
                    try:
                        rows = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    record(rows)
                    del in_flight[fut]
                if broken:
                    return list(in_flight.values())
        except BaseException:
            for fut in in_flight:
                fut.cancel()
            raise
    return []


def _run_local(spec: dict, tasks: list[list[dict]], threads: int, workers: int, record: Callable[[list[dict]], None],
               execute: Callable = execute_runs) -> None:
    """Run the tasks on worker processes. When a worker dies, the tasks that were in flight
    are run again, each alone in a fresh worker, and one whose worker dies again is
    recorded as an error (WORKER_DIED); the others go on in a fresh pool. A run that kills
    its worker never stops the campaign, and a worker killed from outside loses nothing."""
    queue = collections.deque(tasks)
    while queue:
        for chunk in _pool_pass(spec, queue, threads, workers, record, execute):
            if _pool_pass(spec, collections.deque([chunk]), threads, 1, record, execute):
                record([_row(run, None, WORKER_DIED, 0.0) for run in chunk])


def claim_output(campaign: Campaign, out: Path) -> dict[str, dict]:
    """Make `out` this campaign's (or check that it is: campaign.json names the same
    fingerprint), set aside the journal's damaged or foreign lines (a note on stderr for
    each), and return the finished runs. Everything a sweep must know before it starts."""
    out.mkdir(parents=True, exist_ok=True)
    meta_path = out / "campaign.json"
    meta = {"name": campaign.name, "source": campaign.source, "fingerprint": campaign.fingerprint,
            "runs": len(campaign.cells) * campaign.runs_per_cell, "grid": campaign.grid,
            "runs_per_cell": campaign.runs_per_cell, "master_seed": campaign.master_seed, "version": __version__}
    journal_path = out / "journal.jsonl"
    if meta_path.exists():
        try:
            old = json.loads(meta_path.read_text())
        except (ValueError, UnicodeDecodeError):
            raise CampaignError(f"{meta_path}: not a campaign record (not JSON); use another --out") from None
        if not isinstance(old, dict) or old.get("fingerprint") != campaign.fingerprint:
            old = old if isinstance(old, dict) else {}
            changed = [f"{k} {old.get(k)!r} -> {meta[k]!r}" for k in ("name", "master_seed", "runs_per_cell", "grid", "source", "version")
                       if old.get(k) != meta[k]]
            raise CampaignError(f"{out}: holds the journal of another campaign ({'; '.join(changed) or 'its spec or base changed'}); "
                                "use another --out")
    else:
        if journal_path.exists() and journal_path.stat().st_size > 0:
            # Without its record the journal's campaign cannot be told: resuming into it could
            # mix runs of another spec or seed into this one's table.
            raise CampaignError(f"{out}: holds a journal but no campaign.json, so which campaign wrote it cannot be "
                                "told; use another --out")
        meta_path.write_text(json.dumps(meta, indent=2) + "\n")
    done, notes = set_aside(journal_path, campaign.fingerprint, campaign.expected())
    for note in notes:
        print(note, file=sys.stderr)
    return done


def run_campaign(campaign: Campaign, out: Path, workers: int | None = None, dask: str | None = None,
                 batch: int = 1, threads: int = 1, progress: bool = True, done: dict[str, dict] | None = None) -> dict:
    """Run what the journal in `out` lacks, then write the results. Returns the outputs' paths
    and the timing figures. `done`: what claim_output(campaign, out) returned, if called."""
    if done is None:
        done = claim_output(campaign, out)
    journal_path = out / "journal.jsonl"
    runs = campaign.runs()
    todo = [r for r in runs if r["run_id"] not in done]
    spec = campaign.spec()
    bar = _Progress(len(runs), len(runs) - len(todo)) if progress else None
    journal = JournalWriter(journal_path, campaign.fingerprint)
    started = time.perf_counter()
    busy = 0.0
    tasks = _chunks(todo, max(1, batch))
    n, _ = local_workers(workers, len(tasks))

    def record(rows: list[dict]) -> None:
        nonlocal busy
        journal.append(rows)
        busy += sum(r["wall_seconds"] or 0.0 for r in rows)
        bar and bar.update(len(rows))

    try:
        if dask is None:
            if todo and n == 1:
                for chunk in tasks:
                    record(execute_runs(spec, chunk, threads))
            elif todo:
                _run_local(spec, tasks, threads, n, record)
        elif todo:
            _run_on_dask(dask, workers, spec, tasks, threads, record)
    finally:
        journal.close()
        bar and bar.close()
    elapsed = time.perf_counter() - started
    outputs = write_results(campaign, out)
    outputs.update({"elapsed": elapsed, "ran": len(todo), "busy": busy, "workers": 1 if dask else n})
    return outputs


def connect_dask(address: str, workers: int | None):
    """A Dask client: `local` starts a LocalCluster; an address must answer within 5 s."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise CampaignError("--dask: the 'distributed' package is not installed (pip install distributed)") from None
    if address == "local":
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(address, timeout="5s"), None
    except Exception as exc:  # OSError, TimeoutError, ValueError from a bad address
        raise CampaignError(f"--dask {address}: the scheduler does not answer ({type(exc).__name__}: {exc})") from None


def _run_on_dask(address, workers, spec, tasks, threads, record: Callable[[list[dict]], None]) -> None:
    from distributed import as_completed

    client, cluster = connect_dask(address, workers)
    try:
        spec_future = client.scatter(spec, broadcast=True)
        futures = [client.submit(execute_runs, spec_future, chunk, threads, pure=False) for chunk in tasks]
        for fut in as_completed(futures):
            record(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# --- results -------------------------------------------------------------------------------

def result_table(campaign: Campaign, rows: dict[str, dict]) -> list[dict]:
    return [rows[r["run_id"]] for r in campaign.runs() if r["run_id"] in rows]


def cell_summaries(campaign: Campaign, table: list[dict]) -> list[dict]:
    by_cell: dict[int, list[dict]] = {}
    for row in table:
        by_cell.setdefault(row["cell"], []).append(row)
    out = []
    for c, values in enumerate(campaign.cells):
        rows = by_cell.get(c, [])
        n = len(rows)
        # A run that failed to build or raised says nothing of the defence: the rate is
        # over the judged runs only, the errors are counted apart.
        errors = sum(r["outcome"] == "error" for r in rows)
        judged = n - errors
        herded = sum(r["outcome"] == "herded" for r in rows)
        lo, hi = wilson_interval(herded, judged)
        times = sorted(r["herding_time"] for r in rows if r["outcome"] == "herded" and r["herding_time"] is not None)
        derived = _core.derive(build_scenario(campaign.spec(), values, seed=None))
        out.append({
            "cell": c, **values, "runs": n, "judged": judged, "errors": errors, "herded": herded,
            "success_rate": herded / judged if judged else None,
            "wilson_low": lo, "wilson_high": hi,
            "outcomes": {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES},
            "herding_time_median": float(np.median(times)) if times else None,
            "herding_time_p90": float(np.percentile(times, 90)) if times else None,
            "n_d_min": derived.n_d_min,
        })
    return out


def _write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else repr(row[k]) if isinstance(row.get(k), float) else row[k])
                        for k in columns})


def write_results(campaign: Campaign, out: Path) -> dict:
    rows = read_journal(campaign, out)
    table = result_table(campaign, rows)
    columns = RESULT_COLUMNS + list(campaign.grid) + OUTCOME_COLUMNS
    _write_csv(out / "results.csv", table, columns)
    cells = cell_summaries(campaign, table)
    flat_cells = [{**{k: v for k, v in c.items() if k != "outcomes"}, **{f"n_{o}": c["outcomes"][o] for o in OUTCOMES}}
                  for c in cells]
    cell_columns = ["cell", *campaign.grid, "runs", "judged", "errors", "herded", "success_rate", "wilson_low", "wilson_high",
                    *[f"n_{o}" for o in OUTCOMES], "herding_time_median", "herding_time_p90", "n_d_min"]
    _write_csv(out / "cells.csv", flat_cells, cell_columns)
    (out / "summary.json").write_text(json.dumps({"campaign": campaign.name, "runs": len(table),
                                                  "expected_runs": len(campaign.cells) * campaign.runs_per_cell,
                                                  "cells": cells}, indent=2) + "\n")
    plot_campaign(campaign, table, cells, out)
    return {"results": out / "results.csv", "cells": out / "cells.csv", "summary": out / "summary.json",
            "table": table, "cell_summaries": cells}


def plot_campaign(campaign: Campaign, table: list[dict], cells: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    params = list(campaign.grid)
    fig, axes = plt.subplots(1, len(params), figsize=(5 * len(params), 4), dpi=110, squeeze=False)
    for ax, p in zip(axes[0], params):
        others = [q for q in params if q != p]
        groups: dict[tuple, list[dict]] = {}
        for c in cells:
            groups.setdefault(tuple(c[q] for q in others), []).append(c)
        for key, group in groups.items():
            group = sorted(group, key=lambda c: c[p] if isinstance(c[p], (int, float)) else str(c[p]))
            xs = list(range(len(group))) if not all(isinstance(c[p], (int, float)) for c in group) else [c[p] for c in group]
            ys = [c["success_rate"] or 0.0 for c in group]
            err = [[max(0.0, y - c["wilson_low"]) for y, c in zip(ys, group)],
                   [max(0.0, c["wilson_high"] - y) for y, c in zip(ys, group)]]
            label = ", ".join(f"{q} = {v}" for q, v in zip(others, key)) or None
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=label)
        ax.set_xlabel(p)
        ax.set_ylabel("success rate (herded)")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        if len(groups) > 1 and len(groups) <= 8:
            ax.legend(fontsize=7)
    fig.suptitle(f"{campaign.name}: success rate with 95 % Wilson intervals")
    fig.tight_layout()
    fig.savefig(out / "success_rate.png")
    plt.close(fig)
    times = [r["herding_time"] for r in table if r["outcome"] == "herded" and r["herding_time"] is not None]
    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    if times:
        ax.hist(times, bins=min(30, max(5, len(times) // 5)), color="#5cb85c", edgecolor="k", lw=0.5)
    ax.set_xlabel("herding time: detection to every attacker in S [s]")
    ax.set_ylabel("runs")
    ax.set_title(f"{campaign.name}: {len(times)} herded runs")
    fig.tight_layout()
    fig.savefig(out / "herding_times.png")
    plt.close(fig)

"""Scenario files: TOML in, a validated core ``Scenario`` out.

Required keys (lengths in metres, times in seconds)::

    [simulation]      dt, duration
    [environment]     drag
    [protected_area]  center = [x, y], radius
    [safe_area]       center, radius    (or [[safe_areas]]: one or more, each center, radius)
    [[obstacles]]     center, size = [w, h]          (zero or more)
    [attackers]       positions = [[x, y], ...], radius, max_accel   (velocities optional)
    [defenders]       positions, radius, max_accel, sensing_radius   (velocities optional)

Every other parameter has a documented default (``stringnet.StringNetParams`` and
friends) and is set by its name: ``[attackers] k_goal = 0.02``,
``[attackers.defender.potential] mu = 40``, ``[formation] c0 = 0.8``,
``[strategy] rho_sn = 120``, ``[simulation] integrator = "exact"``,
``[sensing] position_noise = 5, seed = 7`` (Gaussian errors on what the defenders sense),
``[strings] model = "sensed"`` (strings only sensed through their potential: crossing one
is an escape; the default ``"barrier"`` stops an attacker at a string), ``[safety] filter =
false`` (the paper's law without the safety filter on the defenders' inputs). Unknown keys,
wrong types (a boolean is not a number), NaN or infinity are errors that name the
file, the key and the rule.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from collections.abc import Iterable
from typing import Any

import numpy as np

from . import _core
from .inputs import read_toml
from .names import bundled_folder, missing_key, not_bundled, unknown_key

__all__ = ["ScenarioError", "load_scenario", "scenario_from_dict", "scenario_toml", "published_timeline",
           "BUNDLED_SCENARIOS", "bundled_scenario", "scenario_argument"]

BUNDLED_SCENARIOS = bundled_folder("scenarios")


class ScenarioError(ValueError):
    """A scenario that cannot be run: the message names the file, the key and the rule."""


def bundled_scenario(name: str = "cdc2019") -> Path:
    """Path of a scenario shipped with the package (``cdc2019``, ``copter``, ...)."""
    path = BUNDLED_SCENARIOS / f"{name}.toml"
    if not path.is_file():
        raise ScenarioError(f"{name}: {not_bundled(name, BUNDLED_SCENARIOS, 'scenario')}")
    return path


def scenario_argument(text: str) -> Path:
    """What a command line means by SCENARIO: a file (a path that exists, or any name ending
    in .toml), else the name of a bundled scenario (``cdc2019``)."""
    path = Path(text)
    if path.suffix == ".toml" or path.exists():
        return path
    if not (BUNDLED_SCENARIOS / f"{text}.toml").is_file():
        raise ScenarioError(f"{text}: no such file, and {not_bundled(text, BUNDLED_SCENARIOS, 'scenario')}")
    return bundled_scenario(text)


def scenario_toml(data: dict) -> str:
    """A parsed scenario (or campaign) dict as TOML that reads back to the same dict:
    each table's plain keys first, then its sub-tables and arrays of tables."""
    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            if not math.isfinite(v):
                raise ValueError(f"scenario_toml: {v!r} has no TOML form a scenario accepts")
            return repr(v)
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return json.dumps(v)  # a TOML basic string: JSON's escapes are TOML's
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise TypeError(f"scenario_toml: cannot write {type(v).__name__} {v!r}")

    def key(k: str) -> str:
        return k if k and all(c.isalnum() or c in "_-" for c in k) else json.dumps(k)

    lines: list[str] = []

    def table(node: dict, prefix: list[str]) -> None:
        later = []
        for k, v in node.items():
            if isinstance(v, dict) or (isinstance(v, list) and v and all(isinstance(x, dict) for x in v)):
                later.append((k, v))
            else:
                lines.append(f"{key(k)} = {value(v)}")
        for k, v in later:
            name = ".".join(key(part) for part in [*prefix, k])
            if isinstance(v, dict):
                lines.append(f"\n[{name}]")
                table(v, [*prefix, k])
            else:
                for item in v:
                    lines.append(f"\n[[{name}]]")
                    table(item, [*prefix, k])

    table(data, [])
    return "\n".join(lines).lstrip("\n") + "\n"


def load_scenario(path: str | Path) -> _core.Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    return scenario_from_dict(read_toml(path, ScenarioError), source=str(path))


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class _Reader:
    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, rule: str) -> None:
        raise ScenarioError(f"{self.source}: {key}: {rule}")

    def table(self, data: dict, key: str) -> dict:
        if key not in data:
            self.fail(key, missing_key(key, data, SECTIONS))
        value = data[key]
        if not isinstance(value, dict):
            self.fail(key, "must be a table")
        return value

    def number(self, value: Any, key: str) -> float:
        if not _is_number(value):
            self.fail(key, f"must be a number, got {type(value).__name__} {value!r}")
        try:
            as_float = float(value)
        except OverflowError:  # an integer beyond any double
            self.fail(key, f"must be finite, got an integer of {len(str(abs(value)))} digits")
        if not math.isfinite(as_float):
            self.fail(key, f"must be finite, got {value}")
        return as_float

    def required(self, table: dict, section: str, name: str, known: Iterable[str]) -> Any:
        """table[name], or an error naming the key and any given key that looks like it."""
        if name not in table:
            self.fail(f"{section}.{name}", missing_key(name, table, known))
        return table[name]

    def point(self, value: Any, key: str) -> list[float]:
        if not isinstance(value, list) or len(value) != 2:
            self.fail(key, "must be a pair [x, y]")
        return [self.number(v, f"{key}[{i}]") for i, v in enumerate(value)]

    def points(self, value: Any, key: str) -> np.ndarray:
        if not isinstance(value, list):
            self.fail(key, "must be a list of [x, y] pairs")
        rows = [self.point(v, f"{key}[{i}]") for i, v in enumerate(value)]
        return np.array(rows, dtype=float).reshape(len(rows), 2)

    def fill(self, target: Any, values: dict, prefix: str, skip: set[str] = frozenset()) -> None:
        """Set the fields of a core parameter struct from a (nested) table, by name."""
        fields = type(target).fields
        for name, value in values.items():
            key = f"{prefix}.{name}"
            if name in skip:
                continue
            if name not in fields:
                self.fail(key, unknown_key(name, set(fields) | skip))
            current = getattr(target, name)
            if hasattr(type(current), "fields"):
                if not isinstance(value, dict):
                    self.fail(key, "must be a table")
                self.fill(current, value, key)
            elif hasattr(type(current), "__members__"):  # a core enum, named by a string
                members = type(current).__members__
                if not isinstance(value, str) or value not in members:
                    self.fail(key, f"must be one of {', '.join(members)}, got {value!r}")
                setattr(target, name, members[value])
            elif isinstance(current, bool):
                if not isinstance(value, bool):
                    self.fail(key, f"must be true or false, got {value!r}")
                setattr(target, name, value)
            elif isinstance(current, int):
                if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                    self.fail(key, f"must be a non-negative integer, got {value!r}")
                try:
                    setattr(target, name, value)
                except TypeError:  # beyond the core's integer (int, or uint64 for seeds)
                    limit = "2^64 - 1" if name == "seed" else "2^31 - 1"
                    self.fail(key, f"must be at most {limit}, got {value}")
            else:
                setattr(target, name, self.number(value, key))


SECTIONS = {"simulation", "environment", "protected_area", "safe_area", "safe_areas", "obstacles", "attackers", "defenders",
            "finite_time", "formation", "herding", "strategy", "sensing", "strings", "safety", "swarms", "published", "name",
            "description"}
# [published]: a run of the same world published elsewhere, its phase times [s] printed
# beside this run's by `stringnet run` (`source` says where they are from).
PUBLISHED_TIMES = ("in_place", "gathered", "net_closed", "herded")


def published_timeline(data: dict, source: str = "<scenario>") -> dict | None:
    """The scenario's [published] phase times and their source, checked; None without one."""
    if "published" not in data:
        return None
    rd = _Reader(source)
    table = rd.table(data, "published")
    out: dict = {"source": None}
    for key, value in table.items():
        if key == "source":
            if not isinstance(value, str):
                rd.fail("published.source", "must be a string")
            out["source"] = value
        elif key in PUBLISHED_TIMES:
            out[key] = rd.number(value, f"published.{key}")
        else:
            rd.fail(f"published.{key}", unknown_key(key, ("source", *PUBLISHED_TIMES)))
    if out["source"] is None:
        rd.fail("published.source", "missing (required): where the published times are from")
    return out


def scenario_from_dict(data: dict, source: str = "<scenario>") -> _core.Scenario:
    """Build and validate a scenario from the parsed contents of a scenario file."""
    rd = _Reader(source)
    for key in data:
        if key not in SECTIONS:
            rd.fail(key, unknown_key(key, SECTIONS, "unknown section"))
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            rd.fail(key, "must be a string")
    published_timeline(data, source)
    s = _core.Scenario()
    params = _core.StringNetParams()

    sim = rd.table(data, "simulation")
    simulation = _core.SimulationParams()
    for name in ("dt", "duration"):
        rd.required(sim, "simulation", name, type(simulation).fields)
    rd.fill(simulation, sim, "simulation")
    s.simulation = simulation

    env = rd.table(data, "environment")
    rd.required(env, "environment", "drag", type(params.environment).fields)
    rd.fill(params.environment, env, "environment")

    def disc(table: dict, area: str) -> _core.Disc:
        for name in ("center", "radius"):  # a misspelt required key is named as such first
            rd.required(table, area, name, ("center", "radius"))
        for key in table:
            if key not in ("center", "radius"):
                rd.fail(f"{area}.{key}", unknown_key(key, ("center", "radius")))
        return _core.Disc(rd.point(table["center"], f"{area}.center"), rd.number(table["radius"], f"{area}.radius"))

    s.protected_area = disc(rd.table(data, "protected_area"), "protected_area")
    # S: [safe_area], or [[safe_areas]] (one or more; each team takes its net to the nearest free one).
    if "safe_areas" in data:
        if "safe_area" in data:
            rd.fail("safe_areas", "give [safe_area] or [[safe_areas]], not both")
        areas = data["safe_areas"]
        if not isinstance(areas, list) or not areas or not all(isinstance(a, dict) for a in areas):
            rd.fail("safe_areas", "must be an array of one or more tables ([[safe_areas]])")
        discs = [disc(a, f"safe_areas[{k}]") for k, a in enumerate(areas)]
        s.safe_area, s.extra_safe_areas = discs[0], discs[1:]
    else:
        s.safe_area = disc(rd.table(data, "safe_area"), "safe_area")

    obstacles = data.get("obstacles", [])
    if not isinstance(obstacles, list) or not all(isinstance(o, dict) for o in obstacles):
        rd.fail("obstacles", "must be an array of tables ([[obstacles]])")
    rects = []
    for k, ob in enumerate(obstacles):
        key = f"obstacles[{k}]"
        for name in ("center", "size"):
            rd.required(ob, key, name, ("center", "size"))
        for name in ob:
            if name not in ("center", "size"):
                rd.fail(f"{key}.{name}", unknown_key(name, ("center", "size")))
        center = rd.point(ob["center"], f"{key}.center")
        w, h = rd.point(ob["size"], f"{key}.size")
        for i, v in enumerate((w, h)):
            if v <= 0:
                rd.fail(f"{key}.size[{i}]", f"must be positive, got {v:g}")
        rects.append(_core.Rectangle(center, w, h))
    s.obstacles = rects

    agents = {}
    for side, struct, extra in (("attackers", params.attackers, ()), ("defenders", params.defenders, ("sensing_radius",))):
        table = rd.table(data, side)
        known = {*type(struct).fields, "positions", "velocities", *extra}
        for name in ("positions", "radius", "max_accel", *extra):
            rd.required(table, side, name, known)
        positions = rd.points(table["positions"], f"{side}.positions")
        velocities = rd.points(table["velocities"], f"{side}.velocities") if "velocities" in table else np.zeros_like(positions)
        if len(velocities) != len(positions):
            rd.fail(f"{side}.velocities", f"must have one row per position ({len(positions)}), got {len(velocities)}")
        rd.fill(struct, table, side, skip={"positions", "velocities", *extra})
        agents[side] = (positions, velocities, table)
    s.attacker_positions, s.attacker_velocities = agents["attackers"][0], agents["attackers"][1]
    s.defender_positions, s.defender_velocities = agents["defenders"][0], agents["defenders"][1]
    s.sensing_radius = rd.number(agents["defenders"][2]["sensing_radius"], "defenders.sensing_radius")

    for section in ("finite_time", "formation", "herding"):
        if section in data:
            rd.fill(getattr(params, section), rd.table(data, section), section)
    sensing = _core.SensingParams()
    if "sensing" in data:
        rd.fill(sensing, rd.table(data, "sensing"), "sensing")
    s.sensing = sensing
    strings = _core.StringsParams()
    if "strings" in data:
        rd.fill(strings, rd.table(data, "strings"), "strings")
    s.strings = strings
    safety = _core.SafetyParams()
    if "safety" in data:
        rd.fill(safety, rd.table(data, "safety"), "safety")
    s.safety = safety
    swarms = _core.SwarmsParams()
    if "swarms" in data:
        rd.fill(swarms, rd.table(data, "swarms"), "swarms")
    s.swarms = swarms
    strategy = _core.StrategyParams()
    if "strategy" in data:
        table = dict(rd.table(data, "strategy"))
        # b_d is one key: metres, or the rule that derives it (TrackingRule).
        if "tracking_rule" in table:
            rd.fail("strategy.tracking_rule", 'not a scenario key: name the rule in tracking_bound ("peak" or "theorem")')
        bound = table.pop("tracking_bound", None)
        rd.fill(strategy, table, "strategy")
        rules = _core.TrackingRule.__members__
        if isinstance(bound, str) and bound in rules:
            strategy.tracking_rule = rules[bound]
        elif bound is not None:
            if not _is_number(bound):
                rd.fail("strategy.tracking_bound", f"must be a number [m] or one of {', '.join(rules)}, got {bound!r}")
            strategy.tracking_bound = rd.number(bound, "strategy.tracking_bound")
    s.strategy = strategy
    s.params = params
    try:
        s.validate()
    except ValueError as exc:
        message = str(exc)
        if "safe_areas" in data:  # the core calls the first of [[safe_areas]] S, "safe_area"
            message = re.sub(r"\bsafe_area\b", "safe_areas[0]", message)
        raise ScenarioError(f"{source}: {message}") from None
    return s

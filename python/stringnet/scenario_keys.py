"""Every key a scenario file may set, with its default, unit and meaning, read from the core.

``scenario_keys()`` walks the tables that ``stringnet.scenario`` reads and, below them,
the core's parameter structs: the default is a fresh struct's value (None: derived from
the rest of the scenario by the rules of ``scenario.hpp``, reported by ``stringnet
params``), the meaning and the unit its field's docstring (the unit in brackets, as
``[m/s^2]``). The keys that are not struct fields (the geometry) are described here.
The documentation's scenario reference is made from it (docs/pages.py); a test checks
these keys against what the loader accepts.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from . import _core

__all__ = ["ScenarioKey", "scenario_keys"]


@dataclass(frozen=True)
class ScenarioKey:
    key: str          # dotted, as in a campaign's [overrides]: "attackers.neighbor.potential.mu"
    default: Any      # None: derived, or (required) none
    unit: str
    meaning: str
    required: bool = False


# The keys that are not fields of a core struct: (table, name, default (None: required),
# unit, meaning).
GEOMETRY = [
    ("", "name", "none", "", "a short name (text)"),
    ("", "description", "none", "", "one line about the scenario (text)"),
    ("protected_area", "center", None, "m", "[x, y] of P, the area the defenders protect"),
    ("protected_area", "radius", None, "m", "its radius"),
    ("safe_area", "center", None, "m", "[x, y] of S, where the attackers are herded"),
    ("safe_area", "radius", None, "m", "its radius: holding the net (rho_s >= rho_sn + b_d + rho_d) a run can end "
     "herded, else contained"),
    ("safe_areas", "center", "not given", "m", "[[safe_areas]] instead of [safe_area]: one or more safe areas, the "
     "first S; each team takes its net to the nearest one no other team takes (the one net: to the first)"),
    ("safe_areas", "radius", "not given", "m", "that safe area's radius"),
    ("obstacles", "center", None, "m", "[x, y] of a rectangle; [[obstacles]] repeats, zero or more times"),
    ("obstacles", "size", None, "m", "[width, height] of that rectangle"),
    ("attackers", "positions", None, "m", "[[x, y], ...]: one row per attacker"),
    ("attackers", "velocities", "at rest", "m/s", "[[vx, vy], ...] at the start, one row per attacker"),
    ("defenders", "positions", None, "m", "[[x, y], ...]: one row per defender"),
    ("defenders", "velocities", "at rest", "m/s", "[[vx, vy], ...] at the start, one row per defender"),
    ("defenders", "sensing_radius", None, "m", "the defenders sense the attackers within this distance of P (Z_d^s)"),
    ("published", "source", "not given", "", "[published] (optional): where a published run of the same world is from (text)"),
    ("published", "in_place", "not given", "s", "its defenders in their gathering slots; `stringnet run` prints it beside this run's"),
    ("published", "gathered", "not given", "s", "its formation starting"),
    ("published", "net_closed", "not given", "s", "its net closed"),
    ("published", "herded", "not given", "s", "its swarm herded"),
]
# Fields whose docstring gives a unit and no meaning.
MEANING = {"simulation.duration": "the run stops at this time if nothing has ended it"}
# Struct fields the loader requires although the struct has a default.
REQUIRED = {"simulation.dt", "simulation.duration", "environment.drag", "attackers.radius", "attackers.max_accel",
            "defenders.radius", "defenders.max_accel"}
# Fields of the structs that a scenario does not set under their own name.
NOT_KEYS = {"strategy.tracking_rule"}  # named by its value in strategy.tracking_bound
UNIT = re.compile(r"\s*\[([^\]]*)\]")


def _split_unit(doc: str) -> tuple[str, str]:
    """('k_a^r toward r_p', '1/s^2') from 'k_a^r toward r_p [1/s^2]'."""
    found = UNIT.search(doc)
    if not found:
        return doc.strip(), ""
    meaning = (doc[:found.start()] + doc[found.end():]).strip().lstrip(";").strip()
    return meaning or "-", found.group(1)


def _value(value: Any) -> Any:
    if hasattr(type(value), "__members__"):  # a core enum: named by its string
        return value.name
    return value


def _walk(struct: Any, prefix: str) -> list[ScenarioKey]:
    keys = []
    for name in type(struct).fields:
        value, key = getattr(struct, name), f"{prefix}{name}"
        if hasattr(type(value), "fields"):
            keys += _walk(value, key + ".")
            continue
        if key in NOT_KEYS:
            continue
        meaning, unit = _split_unit(getattr(type(struct), name).__doc__ or "")
        meaning = MEANING.get(key, meaning)
        keys.append(ScenarioKey(key, _value(value), unit, meaning, key in REQUIRED))
    return keys


# The tables the loader reads, in a file's usual order, and the core struct behind each.
def _structs() -> list[tuple[str, Any]]:
    params = _core.StringNetParams()
    return [("simulation", _core.SimulationParams()), ("environment", params.environment),
            ("attackers", params.attackers), ("defenders", params.defenders), ("finite_time", params.finite_time),
            ("formation", params.formation), ("herding", params.herding), ("strategy", _core.StrategyParams()),
            ("sensing", _core.SensingParams()), ("strings", _core.StringsParams()), ("safety", _core.SafetyParams()),
            ("swarms", _core.SwarmsParams())]


def scenario_keys() -> list[ScenarioKey]:
    """Every key a scenario file may set, dotted, in the order of the reference."""
    geometry = {table: [ScenarioKey(f"{table}.{name}" if table else name, default, unit, meaning, default is None)
                        for t, name, default, unit, meaning in GEOMETRY if t == table]
                for table in dict.fromkeys(t for t, *_ in GEOMETRY)}
    keys = list(geometry.pop(""))
    for table in ("protected_area", "safe_area", "safe_areas", "obstacles"):
        keys += geometry.pop(table)
    for table, struct in _structs():
        keys += geometry.pop(table, [])
        for entry in _walk(struct, table + "."):
            if entry.key == "strategy.tracking_bound":  # metres, or the rule's name
                entry = ScenarioKey(entry.key, "peak", "m",
                                    "b_d, the tracking bound the net is sized with: metres, or the rule that derives "
                                    'it: "peak" (the formation error\'s worst case) or "theorem" (Theorem 1)')
            keys.append(entry)
    keys += geometry.pop("published")
    assert not geometry, geometry
    return keys

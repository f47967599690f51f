"""Seeded obstacle fields: whole scenarios in the style of the paper's figure, for
judging the defence on worlds it was not tuned on.

``field_scenario(base, keys, seed)`` takes every parameter from a base scenario (a
parsed scenario file) and draws the world from `seed`:

- P at the origin with the base's radius; the swarm's centre ``attacker_distance`` from
  P in a uniform direction, ``n_attackers`` on a hexagonal lattice of the attackers'
  desired spacing, all heading for P at ``attacker_speed``;
- S ``safe_distance`` from P, at least 60 degrees off the swarm's approach, its radius
  the smallest multiple of 5 m that holds the net with b_d to spare
  (rho_sn + b_d + rho_d, the rule of the bundled scenarios);
- ``n_defenders`` starting ``near_p`` (on a ring 60-100 m around P), ``spread`` (uniform
  over the disc of ``field_radius`` around P, outside P, ``clearance`` from every attacker)
  or ``mixed`` (half each);
- ``n_obstacles`` rectangles with sides in ``obstacle_size``: a share ``on_route`` of
  them centred on the swarm's approach to P or on the route from P's side to S (with a
  lateral offset of up to one obstacle size), the rest scattered over the field; none
  within ``clearance`` of P, S, an agent's start or another obstacle;
- ``n_near_p`` more obstacles (none by default) across the swarm's approach close to P:
  centred ``near_p_distance`` from P's centre on its line to the swarm, with a lateral
  offset of up to one obstacle size (the same ``clearance`` rules);
- the defenders' sensing zone reaching 150 m beyond the swarm;
- with ``n_swarms`` above 1 (issue 21's several swarms at once): the ``n_attackers`` cut
  into that many flocks of sizes differing by one at most (three at least each: a draw
  of fewer attackers is drawn again), each
  from its own bearing (any two at least 25 degrees apart) and its own
  ``attacker_distance``; one safe area per swarm ([[safe_areas]]), each drawn as S is
  (off every approach by 30 degrees, clear of the others), all of the radius that holds
  the largest swarm's net;
- with ``defenders_per_need`` above 0: the defenders number that multiple (drawn, rounded
  up) of the sum of what each swarm's net needs (``stringnet.defenders_needed`` of the
  plan the defence derives for that swarm alone, before the obstacles), instead of
  ``n_defenders``;
- with ``net_fits`` (the default), only worlds where the paper's standing assumption on
  the net can hold: some rho_sn with rho_ac + b_d < rho_sn <= rho_sn_max - b_d (the
  StringNet formation section), rho_sn_max derived as the defence derives it (the widest
  formation that passes from the expected gathering center to S). A world whose
  obstacles close every such passage is drawn again; ``net_fits = false`` keeps it;
- with ``swarm_holds`` (the default), only worlds where the attackers, flying alone (no
  defenders), reach P together: none meets an obstacle, and every one is within
  2 rho_ac of their centre when the first enters P. The paper assumes the swarm stays
  within its connectivity region; a reference attacker (it steers by potentials alone)
  can be held for good behind an obstacle that stands square across its line to P
  while the rest fly on, a world where no StringNet takes the whole swarm.
  ``swarm_holds = false`` keeps it.

Every numeric key is a value or an inclusive range ``[lo, hi]`` drawn uniformly
(integers for the counts, at most ``COUNT_LIMITS``: 1,000 attackers, 100 defenders, 100
obstacles). A draw that cannot place its obstacles, or (``net_fits``,
``swarm_holds``) leaves no room for the net or splits the swarm, is drawn again from
the same generator; after ``MAX_DRAWS`` the field is refused with a FieldError.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from . import _core
from .lattice import swarm
from .names import unknown_key
from .scenario import ScenarioError, scenario_from_dict
from .scenario import _is_number as _is_scenario_number

__all__ = ["FIELD_DEFAULTS", "FieldError", "check_field_keys", "field_scenario"]

FIELD_DEFAULTS: dict[str, Any] = {
    "n_attackers": [3, 8],
    "n_defenders": [5, 8],
    "n_obstacles": [1, 8],
    "obstacle_size": [20.0, 250.0],     # each side [m]
    "attacker_distance": [900.0, 1100.0],  # swarm centre from P [m]
    "attacker_speed": [4.0, 5.5],       # [m/s]
    "safe_distance": [500.0, 900.0],    # S's centre from P [m]
    "field_radius": 1000.0,             # where `spread` defenders and scattered obstacles go [m]
    "defender_start": "near_p",         # near_p | spread | mixed
    "on_route": 0.6,                    # share of obstacles on the approach or the route to S
    "n_near_p": 0,                      # more obstacles across the approach close to P
    "near_p_distance": [120.0, 190.0],  # their centres' distance from P's centre [m]
    "clearance": 40.0,                  # obstacles' free margin around P, S, starts, each other [m]
    "net_fits": True,                   # redraw worlds where no StringNet fits (rho_sn_max <= rho_ac + 2 b_d)
    "swarm_holds": True,                # redraw worlds that split the undefended swarm for good
    "n_swarms": 1,                      # flocks at once, each from its own bearing, with its own safe area
    "defenders_per_need": 0.0,          # > 0: defenders this multiple of the swarms' summed need (else n_defenders)
}
SWITCH_KEYS = ("net_fits", "swarm_holds")
COUNT_KEYS = ("n_attackers", "n_defenders", "n_obstacles", "n_near_p", "n_swarms")
# The most a field draws of each, far past the defence's scale (the core runs 1,024
# attackers at about 3,000 steps/s; each obstacle is placed by trial against the others).
COUNT_LIMITS = {"n_attackers": 1000, "n_defenders": 100, "n_obstacles": 100, "n_near_p": 100, "n_swarms": 8}
DEFENDER_STARTS = ("near_p", "spread", "mixed")
MAX_DRAWS = 200


class FieldError(ValueError):
    """A field specification that cannot be drawn: names the key and the rule."""


def _is_number(v: Any) -> bool:
    try:
        return _is_scenario_number(v) and math.isfinite(v)
    except OverflowError:  # an integer beyond any double
        return False


def check_field_keys(keys: dict, where: str = "field") -> dict:
    """The keys with the defaults filled in, each checked (FieldError naming it)."""
    out = dict(FIELD_DEFAULTS)
    for key, value in keys.items():
        name = f"{where}.{key}"
        if key not in FIELD_DEFAULTS:
            raise FieldError(f"{name}: {unknown_key(key, FIELD_DEFAULTS)}")
        if key in SWITCH_KEYS:
            if not isinstance(value, bool):
                raise FieldError(f"{name}: must be true or false, got {value!r}")
        elif key == "defender_start":
            if value not in DEFENDER_STARTS:
                raise FieldError(f"{name}: must be one of {', '.join(DEFENDER_STARTS)}, got {value!r}")
        else:
            pair = value if isinstance(value, list) else [value, value]
            if len(pair) != 2 or not all(_is_number(v) for v in pair) or pair[0] > pair[1]:
                raise FieldError(f"{name}: must be a number or a range [lo, hi] with lo <= hi, got {value!r}")
            if key in COUNT_KEYS and not all(isinstance(v, int) for v in pair):
                raise FieldError(f"{name}: must be whole numbers, got {value!r}")
            if key in COUNT_KEYS and pair[1] > COUNT_LIMITS[key]:
                raise FieldError(f"{name}: must be at most {COUNT_LIMITS[key]}, got {value!r}")
            low = {"n_attackers": 1, "n_defenders": 2, "n_obstacles": 0, "n_near_p": 0, "n_swarms": 1}.get(key, 0.0)
            if pair[0] < low or (key not in COUNT_KEYS and key not in ("on_route", "clearance", "defenders_per_need")
                                 and pair[0] <= 0):
                raise FieldError(f"{name}: must be {'at least ' + str(low) if key in COUNT_KEYS else 'positive'}, got {value!r}")
            if key == "on_route" and pair[1] > 1:
                raise FieldError(f"{name}: is a share, at most 1, got {value!r}")
        out[key] = value
    return out


def _draw(rng: np.random.Generator, value, integer: bool = False):
    lo, hi = (value if isinstance(value, list) else [value, value])
    return int(rng.integers(lo, hi + 1)) if integer else float(rng.uniform(lo, hi))


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def _rects_gap(a_center, a_size, b_center, b_size=(0.0, 0.0)) -> float:
    """The gap between two axis-aligned rectangles (a point: size 0)."""
    d = np.maximum(np.abs(np.asarray(a_center) - b_center) - (np.asarray(a_size) + b_size) / 2, 0.0)
    return float(np.hypot(*d))


def field_scenario(base: dict, keys: dict, seed: int, source: str = "<field>") -> _core.Scenario:
    """The seeded field's scenario (validated)."""
    return scenario_from_dict(field_dict(base, keys, seed), source)


def field_dict(base: dict, keys: dict, seed: int) -> dict:
    """The seeded field as a scenario dict: the base's parameters, a drawn world."""
    spec = check_field_keys(keys)
    several = spec["n_swarms"] != 1
    if several and spec["swarm_holds"]:
        raise FieldError("field.swarm_holds: only with n_swarms = 1 (several swarms are apart by design); "
                         "set swarm_holds = false")
    bounds = lambda v: v if isinstance(v, list) else [v, v]  # noqa: E731
    if 3 * bounds(spec["n_swarms"])[0] > bounds(spec["n_attackers"])[1]:
        raise FieldError(f"field.n_attackers: at most {bounds(spec['n_attackers'])[1]}, too few for "
                         f"n_swarms = {bounds(spec['n_swarms'])[0]} (three attackers a swarm at least)")
    if several and spec["net_fits"]:
        raise FieldError("field.net_fits: only with n_swarms = 1 (it judges one net for the whole swarm); "
                         "set net_fits = false")
    rng = np.random.default_rng(seed)
    for _ in range(MAX_DRAWS):
        data = _try_draw(base, spec, rng)
        if data is not None:
            return data
    kept = " that keep the assumptions asked (net_fits, swarm_holds)" if spec["net_fits"] or spec["swarm_holds"] else ""
    raise FieldError(f"field (seed {seed}): no placement of the obstacles found in {MAX_DRAWS} draws{kept}; "
                     "fewer or smaller obstacles, a larger field_radius or a smaller clearance")


def _try_draw(base: dict, spec: dict, rng: np.random.Generator) -> dict | None:
    data = copy.deepcopy(base)
    data.pop("obstacles", None)
    if "safe_areas" in data:  # a base with [[safe_areas]]: the field draws its own, from the first
        data["safe_area"] = dict(data.pop("safe_areas")[0])
    p_radius = float(data["protected_area"]["radius"])
    data["protected_area"]["center"] = [0.0, 0.0]
    n_a = _draw(rng, spec["n_attackers"], integer=True)
    n_d = _draw(rng, spec["n_defenders"], integer=True)
    n_o = _draw(rng, spec["n_obstacles"], integer=True)
    aa = data.get("attackers", {}).get("neighbor", {}).get("potential", {})
    spacing = float(aa.get("R_hat", 6.0)) + float(aa.get("R_tilde", 30.0))
    # Drawn only when asked for, so that a field of one swarm draws what it always did.
    n_s = _draw(rng, spec["n_swarms"], integer=True) if spec["n_swarms"] != 1 else 1
    if n_s == 1:
        # The swarm.
        approach = rng.uniform(0.0, 2 * math.pi)
        acom = _draw(rng, spec["attacker_distance"]) * _unit(approach)
        attackers = swarm(n_a, acom, spacing)
        heading = -acom / np.linalg.norm(acom)
        speed = _draw(rng, spec["attacker_speed"])
        data["attackers"]["positions"] = attackers.tolist()
        data["attackers"]["velocities"] = np.tile(speed * heading, (n_a, 1)).tolist()
        # S, off the approach.
        s_angle = approach + rng.uniform(math.pi / 3, 5 * math.pi / 3)
        s_centers = [_draw(rng, spec["safe_distance"]) * _unit(s_angle)]
        data["safe_area"]["center"] = s_centers[0].tolist()
        acoms, sizes = [acom], [n_a]
    else:
        drawn = _draw_swarms(data, spec, rng, n_a, n_s, spacing)
        if drawn is None:
            return None
        acoms, sizes, s_centers = drawn
        attackers = np.asarray(data["attackers"]["positions"], dtype=float)
    # The defenders (clear of the swarm: the field's obstacle clearance, drawn at its
    # lower end here, before the obstacles draw theirs).
    field_radius = _draw(rng, spec["field_radius"])
    apart = min(spec["clearance"]) if isinstance(spec["clearance"], list) else spec["clearance"]
    data["defenders"]["sensing_radius"] = max(float(np.linalg.norm(c)) + 150.0 + spacing * math.sqrt(n)
                                              for c, n in zip(acoms, sizes))
    # Several swarms, or defenders by need: each swarm's own net (derived for it alone,
    # before the obstacles, with a provisional safe area that does not shrink it), its
    # defenders and the safe areas' radius, the largest that net needs.
    by_swarm = n_s > 1 or spec["defenders_per_need"] != 0
    needs, s_radius = [], 0.0
    for k in range(len(acoms) if by_swarm else 0):
        try:
            derived = _core.derive(scenario_from_dict(_one_swarm(data, k, sizes, s_centers, p_radius), "<field>"))
        except ScenarioError:
            return None
        s_radius = max(s_radius, 5.0 * math.ceil((derived.rho_sn + derived.b_d + float(data["defenders"]["radius"])) / 5.0))
        needs.append(_core.defenders_needed(derived))
    if spec["defenders_per_need"] != 0:
        n_d = max(2, math.ceil(_draw(rng, spec["defenders_per_need"]) * sum(needs) - 1e-9))
    start = spec["defender_start"]
    near = n_d if start == "near_p" else (0 if start == "spread" else n_d // 2)
    ring = rng.uniform(0.0, 2 * math.pi) + 2 * math.pi * np.arange(near) / max(near, 1)
    defenders = [rng.uniform(60.0, 100.0) * _unit(a) for a in ring]
    if by_swarm and near > 1 and any(np.linalg.norm(a - b) <= 15.0 for a, b in zip(defenders, defenders[1:] + defenders[:1])):
        return None  # a ring too crowded for this many defenders
    while len(defenders) < n_d:
        r = field_radius * math.sqrt(rng.uniform())
        p = r * _unit(rng.uniform(0.0, 2 * math.pi))
        if r > p_radius + 60.0 and all(np.linalg.norm(p - q) > 20.0 for q in defenders) and \
                all(np.linalg.norm(p - a) > apart for a in attackers):
            defenders.append(p)
    defenders = np.array(defenders)
    data["defenders"]["positions"] = defenders.tolist()
    data["defenders"].pop("velocities", None)
    if not by_swarm:  # the one swarm's net, with the defenders it has
        data["safe_area"]["radius"] = 0.5 * (float(np.linalg.norm(s_centers[0])) - p_radius)
        try:
            derived = _core.derive(scenario_from_dict(copy.deepcopy(data), "<field>"))
        except ScenarioError:
            return None
        s_radius = 5.0 * math.ceil((derived.rho_sn + derived.b_d + float(data["defenders"]["radius"])) / 5.0)
    for area in (data["safe_areas"] if n_s > 1 else [data["safe_area"]]):
        area["radius"] = s_radius
    if any(np.linalg.norm(c) <= p_radius + s_radius + 50.0 for c in s_centers):
        return None
    if any(np.linalg.norm(a - b) <= 2 * s_radius + 50.0 for i, a in enumerate(s_centers) for b in s_centers[:i]):
        return None
    # The obstacles.
    clearance = _draw(rng, spec["clearance"])
    share = _draw(rng, spec["on_route"])
    keep_clear = [(np.zeros(2), p_radius + clearance)] + [(c, s_radius + clearance) for c in s_centers]
    keep_clear += [(a, clearance) for a in attackers] + [(d, clearance) for d in defenders]
    obstacles: list[tuple[np.ndarray, np.ndarray]] = []
    pick = (lambda xs: xs[0]) if n_s == 1 else (lambda xs: xs[int(rng.integers(len(xs)))])
    n_near = _draw(rng, spec["n_near_p"], integer=True) if spec["n_near_p"] != 0 else 0
    for k in range(n_o + n_near):
        for _attempt in range(50):
            size = np.array([_draw(rng, spec["obstacle_size"]), _draw(rng, spec["obstacle_size"])])
            if k >= n_o:  # across an approach, close to P
                acom = pick(acoms)
                toward = acom / np.linalg.norm(acom)
                lateral = rng.uniform(-1.0, 1.0) * float(size.max())
                center = _draw(rng, spec["near_p_distance"]) * toward + lateral * np.array([-toward[1], toward[0]])
            elif rng.uniform() < share:
                # On an approach (a swarm to P) or on a route (P's side to a safe area).
                a, b = (pick(acoms), np.zeros(2)) if rng.uniform() < 0.5 else (np.zeros(2), pick(s_centers))
                along = a + rng.uniform(0.2, 0.8) * (b - a)
                normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
                center = along + rng.uniform(-1.0, 1.0) * float(size.max()) * normal
            else:
                center = field_radius * math.sqrt(rng.uniform()) * _unit(rng.uniform(0.0, 2 * math.pi))
            if all(_rects_gap(center, size, p) > m for p, m in keep_clear) and \
                    all(_rects_gap(center, size, c, s) > clearance for c, s in obstacles):
                obstacles.append((center, size))
                break
        else:
            return None
    data["obstacles"] = [{"center": c.tolist(), "size": s.tolist()} for c, s in obstacles]
    if spec["net_fits"] or spec["swarm_holds"]:
        derived = _core.derive(scenario_from_dict(copy.deepcopy(data), "<field>"))
        if spec["net_fits"] and derived.n_d_min == 0:
            return None  # N_d^min is 0 exactly when rho_sn_max <= rho_ac + 2 b_d
        if spec["swarm_holds"] and not _swarm_holds(data, derived.rho_ac, float(np.linalg.norm(acom)) / speed):
            return None
    return data


def _draw_swarms(data: dict, spec: dict, rng: np.random.Generator, n_a: int, n_s: int, spacing: float):
    """n_s flocks from bearings at least 25 degrees apart, and a safe area for each off
    every approach: (centres, sizes, safe areas' centres), or None to draw again."""
    if n_a < 3 * n_s:
        return None  # three attackers a swarm at least: drawn again
    bearings: list[float] = []
    for _attempt in range(50):
        b = rng.uniform(0.0, 2 * math.pi)
        if all(abs(math.remainder(b - c, 2 * math.pi)) >= math.radians(25) for c in bearings):
            bearings.append(b)
            if len(bearings) == n_s:
                break
    else:
        return None
    sizes = [n_a // n_s + (k < n_a % n_s) for k in range(n_s)]
    positions, velocities, acoms = [], [], []
    for b, n in zip(bearings, sizes):
        acom = _draw(rng, spec["attacker_distance"]) * _unit(b)
        speed = _draw(rng, spec["attacker_speed"])
        positions += swarm(n, acom, spacing).tolist()
        velocities += np.tile(-speed * acom / np.linalg.norm(acom), (n, 1)).tolist()
        acoms.append(acom)
    s_centers: list[np.ndarray] = []
    for _attempt in range(50 * n_s):
        angle = rng.uniform(0.0, 2 * math.pi)
        if all(abs(math.remainder(angle - b, 2 * math.pi)) >= math.radians(30) for b in bearings):
            s_centers.append(_draw(rng, spec["safe_distance"]) * _unit(angle))
            if len(s_centers) == n_s:
                break
    else:
        return None
    data["attackers"]["positions"], data["attackers"]["velocities"] = positions, velocities
    data.pop("safe_area", None)
    data["safe_areas"] = [{"center": c.tolist(), "radius": 1.0} for c in s_centers]
    return acoms, sizes, s_centers


def _one_swarm(data: dict, k: int, sizes: list[int], s_centers: list, p_radius: float) -> dict:
    """The world so far with swarm k alone and the safe area nearest it, provisionally wide
    (half its distance from P's edge: not what shrinks the net)."""
    alone = copy.deepcopy(data)
    first = sum(sizes[:k])
    for key in ("positions", "velocities"):
        alone["attackers"][key] = data["attackers"][key][first:first + sizes[k]]
    acom = np.mean(np.asarray(alone["attackers"]["positions"], dtype=float), axis=0)
    center = min(s_centers, key=lambda c: float(np.linalg.norm(np.asarray(c) - acom)))
    alone.pop("safe_areas", None)
    alone["safe_area"] = {"center": np.asarray(center).tolist(), "radius": 0.5 * (float(np.linalg.norm(center)) - p_radius)}
    alone["defenders"]["positions"] = [[0.0, 60.0 + p_radius], [0.0, -60.0 - p_radius]]
    alone["defenders"].pop("velocities", None)
    return alone


def _swarm_holds(data: dict, rho_ac: float, eta: float) -> bool:
    """Do the attackers, alone, reach P together (every one within 2 rho_ac of their
    centre when the first enters P)? The defenders are put out of reach (1 km beyond the
    farthest obstacle, agent or S, on the far side of P from the swarm; sensing only P
    itself: farther out, the neighbour grid grows large); the flight gets three times the
    swarm's straight-line time."""
    alone = copy.deepcopy(data)
    acom = np.mean(np.asarray(data["attackers"]["positions"], dtype=float), axis=0)
    reach = [np.linalg.norm(ob["center"]) + np.hypot(*ob["size"]) for ob in data["obstacles"]]
    reach += [np.linalg.norm(p) for p in data["attackers"]["positions"] + data["defenders"]["positions"]]
    reach += [np.linalg.norm(data["safe_area"]["center"]) + data["safe_area"]["radius"]]
    far = -(max(reach) + 1000.0) * acom / np.linalg.norm(acom)
    alone["defenders"]["positions"] = [far.tolist(), (far + [0.0, 50.0]).tolist()]
    alone["defenders"]["sensing_radius"] = float(data["protected_area"]["radius"]) * 1.001
    alone.setdefault("simulation", {})["duration"] = 3.0 * eta
    summary, arrays = _core.run(scenario_from_dict(alone, "<field>"), True)
    if summary["outcome"] != "breached":
        return False
    last = np.asarray(arrays["attacker_positions"])[-1]
    return bool(np.all(np.linalg.norm(last - last.mean(axis=0), axis=1) <= 2.0 * rho_ac))

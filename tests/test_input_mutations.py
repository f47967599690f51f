"""Randomly mutated input files (issue 11): whatever a scenario or campaign file holds,
the CLI exits 0 or 2, never with a traceback, a crash, a warning or a hang, and exit 2
is one line on stderr naming the file, the key and the rule.

Every case takes one bundled file (each of ``scenarios/*.toml`` and
``campaigns/*.toml``, or a campaign whose ``base`` is a mutated bundled scenario) and
applies one to three mutations: a value of another TOML type (number, string, bool,
array, table, date-time), an extreme number (0, -1, +-1e308, nan, inf, 2^63, 2^64,
5e-324, 10^400, ...), a deleted key or element, an unknown key (odd names included), a
known key set to a random value, an empty array, an array of the wrong length, two
values swapped, a strange ``campaign.base``; or, on the text, a truncation at a random
byte, random bytes / non-UTF-8 / NUL / a BOM inserted, a flipped byte, a duplicated
line or table, two tables swapped, a table header of the other kind, CRLF or CR line
ends, deep nesting (``[[[[...]]]]``, ``{a = {a = ...}}``, a 5,000-part dotted header), a
number turned into an integer literal of up to 20,000 digits, a key of a shape the TOML
parser itself chokes on (issue 22, family 8: up to 30,000 dotted parts, a million
characters).

Journals (issue 22, family 9) go through ``stringnet sweep`` on a copy of a bundled
campaign whose output directory holds its campaign.json and a journal of synthetic
records, mutated: fields of other JSON types (ids that are lists or dicts, infinities,
huge integers, nesting), lines that are junk, truncated, nested 200,000 deep or longer
than a record may be, the journal, its quarantine or campaign.json a FIFO, a directory or
/dev/zero. The sweep must resume (setting bad lines aside) or exit 2 naming the file.

Scenarios go through ``stringnet params FILE`` (the same load and validation as
``run``, which adds the size check, the output directory and the simulation); half of
those it accepts, when they are cheap to simulate (at most RUN_MAX_WORK agent-steps),
through ``stringnet run FILE`` too. Campaigns go through ``stringnet sweep FILE --out DIR``
with ``stringnet.campaign.run_campaign`` replaced by a stub that runs nothing: the
whole spec is loaded and every cell's scenario built, as ``sweep`` does before it
starts running. The CLI is called in-process, in a worker process of its own (a
crash, a hang or runaway memory kills the worker, not pytest; it is restarted), with a
per-case time guard.

Mutations where the key at fault is known (a value of the wrong type, an unknown key,
a pair of the wrong length, alone in their case) must exit 2 naming that key; every
other exit 2 must still have the shape ``FILE: KEY: RULE`` (or ``FILE: not valid
TOML: ...`` and the like).

Deterministic per run: the seeds are SEEDS, CASES cases each, and case K of seed S is
drawn from ``random.Random(f"{S}/{K}")`` alone. To explore other seeds by hand:

    STRINGNET_MUTATION_SEED=12345 python3 -m pytest -q tests/test_input_mutations.py
    STRINGNET_MUTATION_SEED=1,2,3 STRINGNET_MUTATION_CASES=1000 python3 -m pytest ...

and to replay one case that failed (its seed and case number are in the report, with
its file and mutations; the mutated file is kept under pytest's tmp_path):

    STRINGNET_MUTATION_SEED=S STRINGNET_MUTATION_CASE=K python3 -m pytest -q tests/test_input_mutations.py
"""

from __future__ import annotations

import copy
import datetime
import json
import math
import os
import random
import re
import select
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
CAMPAIGNS = sorted((ROOT / "campaigns").glob("*.toml"))

SEEDS = (11, 2019, 31337, 424242)
CASES = 300            # per seed: 1,200 a run
CASE_TIMEOUT = 10.0    # seconds; a case that takes longer is a hang
RUN_SHARE = 0.5        # accepted scenarios that are also simulated (`stringnet run`)
RUN_MAX_WORK = 3e6     # agent-steps (the bundled scenarios: 0.4e6-1.9e6, about a second at most)
RUN_MAX_OBSTACLES = 20   # (the bundled scenarios: 1-6)
WORKER_MEMORY = 4 << 30  # bytes of address space: runaway allocation is a MemoryError, not a dead machine


def _seeds() -> tuple[int, ...]:
    text = os.environ.get("STRINGNET_MUTATION_SEED", "").strip()
    return tuple(int(s) for s in text.split(",") if s.strip()) if text else SEEDS


def _cases() -> list[int]:
    if os.environ.get("STRINGNET_MUTATION_CASE", "").strip():
        return [int(os.environ["STRINGNET_MUTATION_CASE"])]
    return list(range(int(os.environ.get("STRINGNET_MUTATION_CASES", CASES))))


# --- TOML out -----------------------------------------------------------------------------

_BARE = re.compile(r"[A-Za-z0-9_-]+")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _key(k: str) -> str:
    return k if _BARE.fullmatch(k) else _string(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (datetime.datetime, datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def dump_toml(data: dict, rng: random.Random | None = None) -> str:
    """`data` as TOML: scalars first, then [tables] and [[arrays of tables]] (inline
    tables instead, at random, given an rng)."""
    lines: list[str] = []

    def table(node: dict, prefix: list[str]) -> None:
        later = []
        for k, v in node.items():
            inline = rng is not None and rng.random() < 0.3
            if isinstance(v, dict) and not inline:
                later.append((k, v, False))
            elif _is_table_array(v) and not inline:
                later.append((k, v, True))
            else:
                lines.append(f"{_key(k)} = {_value(v)}")
        for k, v, many in later:
            name = ".".join(_key(p) for p in [*prefix, k])
            if many:
                for item in v:
                    lines.append(f"\n[[{name}]]")
                    lines.extend(f"{_key(ik)} = {_value(iv)}" for ik, iv in item.items())
            else:
                lines.append(f"\n[{name}]")
                table(v, [*prefix, k])

    table(data, [])
    return "\n".join(lines) + "\n"


# --- the mutations ---------------------------------------------------------------------------

EXTREMES = [0, -1, 1, -0.0, 0.5, 1e308, -1e308, math.nan, math.inf, -math.inf, 2**63 - 1, 2**63, -2**63, 2**64,
            2**64 - 1, 2**31, 2**31 - 1, 5e-324, 1e-300, 10**400, -10**400, 1e9, 10_000_001.0, 1e-9, 3, 0.01]
STRINGS = ["", "x", "0.5", "nan", "true", "rk4", "barrier", "cdc2019", "ü✓ 漢字", "a\nb", "tab\there", "nul\x00",
           "\u2028", "\\", '"', "x" * 10_000, "../../etc/passwd", "{}", "[1, 2]"]
KEY_NAMES = ["bogus", "Bogus_Key", "", " ", "a.b", "ключ", "🐝", "a\nb", "cr\rkey", "nul\x00", "x" * 300,
             "k = v", "[table]", "0", "-", "center ", "radius2"]
# Known optional keys, by file kind: (dotted path, ...), set to a random value.
KNOWN = {
    "scenario": ["simulation.integrator", "simulation.record_every", "sensing.seed", "sensing.position_noise",
                 "strings.model", "strategy.rho_sn", "strategy.rho_sn_max", "strategy.b_close", "strategy.epsilon",
                 "strategy.replan_period", "strategy.gathering_route", "strategy.formation_split",
                 "attackers.velocities", "defenders.velocities", "attackers.k_goal", "formation.c0",
                 "herding.max_accel_herd", "finite_time.alpha_velocity", "simulation.record_budget",
                 "simulation.record_overflow"],
    "campaign": ["grid.n_attackers", "grid.n_defenders", "grid.speed_ratio", "grid.noise", "perturb.acom_radius",
                 "perturb.speed", "perturb.swarm_scale", "perturb.rotate", "perturb.heading_deg",
                 "perturb.obstacle_jitter", "field.n_attackers", "field.n_obstacles", "field.obstacle_size",
                 "field.attacker_speed", "field.attacker_distance", "field.safe_distance", "field.clearance",
                 "field.net_fits", "field.swarm_holds", "field.defender_start", "campaign.name",
                 "campaign.runs_per_cell", "campaign.master_seed", "overrides.simulation.dt"],
}
BASE_REFERENCES = ["", ".", "..", "/", "/dev/zero", "/dev/null", "/proc/self/status", "nonexistent", "cdc2019",
                   "copter", "clutter", "frontier", "cdc2019.toml", "../campaigns/frontier", "a\x00b", "x" * 300,
                   "line\nbreak.toml", "ü.toml", "~/base.toml", "__FIFO__", "__DIR__", "__CAMPAIGN__", "__ABS__"]
JUNK = [b"\x00", b"\xff", b"\xfe\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\xef\xbb\xbf", b"\r", b"\r\n", b"\t", b"\x1b[31m",
        "\u2028".encode(), b"=", b"[", b"]", b"[[", b'"', b"'''", b'"""', b"#", b"\\", b"\n[simulation]\n", b"\nx = 1\n",
        b"\x7f", b"\x0c"]
TYPES = ("number", "string", "bool", "array", "table", "datetime")


def _type_of(v) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "array"
    if isinstance(v, dict):
        return "table"
    return "datetime"


def _random_number(rng: random.Random):
    # Plain integers stay small: a count of a few hundred is valid, and slow to validate for a
    # field campaign (each cell's world is drawn, the swarm flown alone): work, not a hang.
    return rng.choice(EXTREMES) if rng.random() < 0.6 else rng.choice([rng.randint(-10, 60), rng.uniform(-2000, 2000)])


def _random_value(rng: random.Random, kind: str | None = None, depth: int = 0):
    kind = kind or rng.choice(TYPES)
    if kind == "number":
        return _random_number(rng)
    if kind == "string":
        return rng.choice(STRINGS)
    if kind == "bool":
        return rng.random() < 0.5
    if kind == "datetime":
        return rng.choice([datetime.datetime(1979, 5, 27, 7, 32, tzinfo=datetime.timezone.utc),
                           datetime.datetime(1979, 5, 27, 7, 32), datetime.date(1979, 5, 27), datetime.time(7, 32)])
    if kind == "array":
        n = rng.choice([0, 1, 2, 2, 3, 5])
        inner = rng.choice(["number", "number", "string", "bool", "array", "table"]) if depth < 2 else "number"
        return [_random_value(rng, inner, depth + 1) for _ in range(n)]
    n = rng.choice([0, 1, 2])
    return {rng.choice(["x", "center", "radius", "mu", "seed"]): _random_value(rng, "number") for _ in range(n)}


def _children(node) -> list:
    return list(node.items()) if isinstance(node, dict) else list(enumerate(node)) if isinstance(node, list) else []


def _pick(rng: random.Random, tree: dict, want=lambda path, v: True) -> tuple | None:
    """A random node's path: down from the root, stopping at each level with
    probability 0.4 (so every section gets its share, whatever its size)."""
    for _ in range(30):
        path, node = [], tree
        while True:
            children = _children(node)
            if not children:
                break
            key, node = rng.choice(children)
            path.append(key)
            if not _children(node) or rng.random() < 0.4:
                break
        if path and want(tuple(path), node):
            return tuple(path)
    return None


def _get(tree, path):
    for p in path:
        tree = tree[p]
    return tree


def _set(tree, path, value):
    _get(tree, path[:-1])[path[-1]] = value


def _delete(tree, path):
    del _get(tree, path[:-1])[path[-1]]


def display(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


class Mutation:
    """What one mutation did: a description, and when the key at fault is known, that
    key (the file must then be refused naming it)."""

    def __init__(self, text: str, key: tuple | None = None):
        self.text, self.key = text, key

    def __repr__(self) -> str:
        return self.text


def m_retype(rng, data, kind):
    path = _pick(rng, data)
    if path is None:
        return None
    old = _get(data, path)
    new_type = rng.choice([t for t in TYPES if t != _type_of(old)])
    new = _random_value(rng, new_type)
    _set(data, path, new)
    # A number may be valid where a string was (tracking_bound = "peak" -> 15): not a known fault.
    return Mutation(f"retype {display(path)} = {new!r:.60} (was {_type_of(old)})", None if new_type == "number" else path)


def m_extreme(rng, data, kind):
    path = _pick(rng, data, lambda p, v: not _children(v) or rng.random() < 0.2)
    if path is None:
        return None
    new = rng.choice(EXTREMES)
    _set(data, path, new)
    return Mutation(f"extreme {display(path)} = {new!r:.40}")


def m_delete(rng, data, kind):
    path = _pick(rng, data)
    if path is None:
        return None
    _delete(data, path)
    return Mutation(f"delete {display(path)}")


def m_unknown_key(rng, data, kind):
    path = _pick(rng, data, lambda p, v: isinstance(v, dict))
    parent = data if path is None or rng.random() < 0.15 else _get(data, path)
    path = () if parent is data else path
    name = rng.choice(KEY_NAMES)
    if name in parent:
        return None
    parent[name] = _random_value(rng)
    return Mutation(f"unknown key {display((*path, name))!r} = {parent[name]!r:.60}", (*path, name))


def m_known_key(rng, data, kind):
    dotted = rng.choice(KNOWN[kind]).split(".")
    node = data
    for part in dotted[:-1]:
        if not isinstance(node.get(part, {}), dict):
            return None
        node = node.setdefault(part, {})
    node[dotted[-1]] = _random_value(rng) if rng.random() < 0.7 else [_random_number(rng) for _ in range(rng.randint(0, 3))]
    return Mutation(f"set {'.'.join(dotted)} = {node[dotted[-1]]!r:.60}")


def m_empty_array(rng, data, kind):
    path = _pick(rng, data, lambda p, v: isinstance(v, list) or rng.random() < 0.1)
    if path is None:
        return None
    _set(data, path, [])
    return Mutation(f"empty array {display(path)}")


def m_wrong_length(rng, data, kind):
    path = _pick(rng, data, lambda p, v: isinstance(v, list) and bool(v))
    if path is None:
        return None
    arr = _get(data, path)
    pair = len(arr) == 2 and all(_type_of(v) == "number" for v in arr)
    choice = rng.choice(["drop", "add", "many"])
    if choice == "drop":
        arr.pop(rng.randrange(len(arr)))
    elif choice == "add":
        arr.append(arr[rng.randrange(len(arr))] if rng.random() < 0.7 else _random_value(rng))
    else:  # a few more (a campaign's grid list multiplies its cells, each built before any run;
        # thousands of defenders or obstacles are valid, and minutes of planning: work, not a hang)
        arr.extend([arr[-1]] * (10 if kind == "campaign" else rng.choice([10, 200])))
    return Mutation(f"wrong length {display(path)} ({choice}: {len(arr)})", path if pair else None)


def m_swap(rng, data, kind):
    a = _pick(rng, data)
    b = _pick(rng, data)
    if a is None or b is None or a == b or a[:len(b)] == b or b[:len(a)] == a:
        return None
    va, vb = _get(data, a), _get(data, b)
    _set(data, a, vb)
    _set(data, b, va)
    return Mutation(f"swap {display(a)} <-> {display(b)}")


def m_duplicate_item(rng, data, kind):
    path = _pick(rng, data, lambda p, v: _is_table_array(v) or (isinstance(v, list) and bool(v)))
    if path is None:
        return None
    arr = _get(data, path)
    arr.insert(rng.randrange(len(arr) + 1), copy.deepcopy(arr[rng.randrange(len(arr))]))
    return Mutation(f"duplicate an item of {display(path)}")


def m_base_reference(rng, data, kind, tmp: Path | None = None):
    if kind != "campaign" or not isinstance(data.get("campaign"), dict):
        return None
    ref = rng.choice(BASE_REFERENCES)
    if ref == "__FIFO__":
        ref = str(tmp / "fifo.toml")
    elif ref == "__DIR__":
        ref = str(tmp)
    elif ref == "__CAMPAIGN__":
        ref = str(rng.choice(CAMPAIGNS))
    elif ref == "__ABS__":
        ref = str(rng.choice(SCENARIOS))
    data["campaign"]["base"] = ref
    return Mutation(f"campaign.base = {ref!r:.60}")


DICT_MUTATIONS = [(m_retype, 4), (m_extreme, 4), (m_delete, 2), (m_unknown_key, 2), (m_known_key, 2), (m_empty_array, 1),
                  (m_wrong_length, 2), (m_swap, 1), (m_duplicate_item, 1), (m_base_reference, 1)]


def _blocks(text: str) -> list[str]:
    """The file cut before each table header: [preamble, [a] ..., [[b]] ..., ...]."""
    parts, current = [], []
    for line in text.splitlines(keepends=True):
        if re.match(r"\s*\[", line) and current:
            parts.append("".join(current))
            current = []
        current.append(line)
    parts.append("".join(current))
    return parts


def t_truncate(rng, data: bytes):
    n = rng.randrange(len(data) + 1)
    return data[:n], f"truncate at byte {n} of {len(data)}"


def t_insert(rng, data: bytes):
    at = 0 if rng.random() < 0.1 else rng.randrange(len(data) + 1)
    junk = rng.choice(JUNK) if rng.random() < 0.7 else rng.randbytes(rng.randint(1, 8))
    return data[:at] + junk + data[at:], f"insert {junk!r} at byte {at}"


def t_flip(rng, data: bytes):
    if not data:
        return None
    at = rng.randrange(len(data))
    bit = rng.randint(1, 255)
    return data[:at] + bytes([data[at] ^ bit]) + data[at + 1:], f"byte {at} ^= {bit:#x}"


def t_lines(rng, data: bytes):
    lines = data.splitlines(keepends=True)
    if len(lines) < 2:
        return None
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    op = rng.choice(["duplicate", "delete", "swap"])
    if op == "duplicate":
        lines.insert(j, lines[i])
    elif op == "delete":
        del lines[i]
    else:
        lines[i], lines[j] = lines[j], lines[i]
    return b"".join(lines), f"{op} line {i + 1}" + (f" / {j + 1}" if op != "delete" else "")


def t_tables(rng, data: bytes):
    blocks = _blocks(data.decode(errors="surrogateescape"))
    if len(blocks) < 3:
        return None
    i, j = rng.sample(range(1, len(blocks)), 2)
    op = rng.choice(["duplicate", "swap", "kind"])
    if op == "duplicate":
        blocks.insert(j, blocks[i])
    elif op == "swap":
        blocks[i], blocks[j] = blocks[j], blocks[i]
    else:  # [x] <-> [[x]]
        head, _, rest = blocks[i].partition("\n")
        if head.lstrip().startswith("[["):
            head = head.replace("[[", "[", 1).replace("]]", "]", 1)
        else:
            head = head.replace("[", "[[", 1).replace("]", "]]", 1)
        blocks[i] = head + "\n" + rest
    name = blocks[i].splitlines()[0] if blocks[i].strip() else "?"
    return "".join(blocks).encode(errors="surrogateescape"), f"{op} table {name!r}" + (f" (with table {j})" if op != "kind" else "")


def t_line_ends(rng, data: bytes):
    end = rng.choice([b"\r\n", b"\r"])
    return data.replace(b"\n", end), f"line ends {end!r}"


def t_deep(rng, data: bytes):
    depth = rng.choice([20, 300, 900, 2000, 50_000])
    style = rng.choice(["array", "inline", "dotted"])
    tables = re.findall(rb"^\[([A-Za-z_.]+)\]", data, re.M) or [b"x"]
    where = rng.choice(tables).decode()
    if style == "array":  # in a new table under an existing one ([x] twice is only a TOML error)
        text = f"\n[{where}.deep]\nnested = " + "[" * depth + "1" + "]" * depth + "\n"
    elif style == "inline":
        text = f"\n[{where}.deep]\nnested = " + "{a = " * depth + "1" + "}" * depth + "\n"
    else:
        depth = min(depth, 5000)
        text = f"\n[{where}.{'.'.join(['n'] * depth)}]\nx = 1\n"
    return data + text.encode(), f"nest {style} {depth} deep under [{where}]"


def t_long_literal(rng, data: bytes):
    """A number of the file as an integer literal of hundreds or thousands of digits
    (Python reads at most 4300)."""
    numbers = list(re.finditer(rb"(?<== )-?[0-9][0-9.e+-]*", data))
    if not numbers:
        return None
    m = rng.choice(numbers)
    digits = rng.choice([400, 4299, 4300, 4301, 20_000])
    return data[:m.start()] + b"1" + b"0" * (digits - 1) + data[m.end():], f"a {digits}-digit integer at byte {m.start()}"


def t_key_shape(rng, data: bytes):
    """A key the TOML parser itself would choke on (issue 22, family 8): tens of thousands of
    dotted parts (tomllib is quadratic in them: 30,000 took 3.8 GB), with spaces round the
    dots, quoted parts, in a header, a key/value pair or an inline table; or a very long key."""
    parts = rng.choice([33, 1000, 30_000])
    part = rng.choice(["n", '"q"', "'l'", "k_1-2"])
    joined = rng.choice([".", " . ", "\t.\t"]).join([part] * parts)
    tables = re.findall(rb"^\[([A-Za-z_.]+)\]", data, re.M) or [b"x"]
    where = rng.choice(tables).decode()
    style = rng.choice(["header", "pair", "inline", "long"])
    if style == "header":
        text = f"\n[{where}.{joined}]\nx = 1\n"
    elif style == "pair":
        text = f"\n[{where}.extra]\n{joined} = 1\n"
    elif style == "inline":
        text = f"\n[{where}.extra]\nt = {{{joined} = 1}}\n"
    else:
        parts, text = 1, f"\n[{where}.extra]\n{'k' * rng.choice([10_000, 1_000_000])} = 1\n"
    return data + text.encode(), f"a key of {parts} part(s) ({style}) under [{where}]"


TEXT_MUTATIONS = [(t_long_literal, 1), (t_truncate, 3), (t_insert, 3), (t_flip, 2), (t_lines, 2), (t_tables, 2), (t_line_ends, 1), (t_deep, 2),
                  (t_key_shape, 1)]


def _anchored(data: dict, source: Path) -> bool:
    """A campaign copied out of campaigns/ keeps its base: a path relative to the file
    made absolute (a bundled name stays). Was it changed?"""
    head = data.get("campaign")
    if isinstance(head, dict) and isinstance(head.get("base"), str) and (source.parent / head["base"]).is_file():
        head["base"] = str(source.parent / head["base"])
        return True
    return False


def _weighted(rng, table):
    return rng.choices([f for f, _ in table], weights=[w for _, w in table])[0]


class Case:
    def __init__(self, seed: int, index: int, tmp: Path):
        self.seed, self.index = seed, index
        rng = random.Random(f"{seed}/{index}")
        self.dir = tmp / f"s{seed}-c{index:04d}"
        self.dir.mkdir(parents=True)
        os.mkfifo(self.dir / "fifo.toml")
        roll = rng.random()
        self.kind = "scenario" if roll < 0.55 else "campaign"
        self.mutations: list[str] = []
        self.known_key: tuple | None = None
        self.base: Path | None = None
        if self.kind == "scenario":
            self.source = rng.choice(SCENARIOS)
            self.command = "params"
            self.wants_run = rng.random() < RUN_SHARE
            self.path = self.dir / self.source.name
            self.path.write_bytes(self._mutate(rng, self.source, "scenario"))
            self.argv = [self.command, str(self.path)]
        else:
            self.source = rng.choice(CAMPAIGNS)
            self.command = "sweep"
            self.path = self.dir / self.source.name
            mutate_base = roll > 0.85
            if mutate_base:
                base_source = rng.choice(SCENARIOS)
                self.base = self.dir / f"base-{base_source.name}"
                self.base.write_bytes(self._mutate(rng, base_source, "scenario", label="base: "))
            self.path.write_bytes(self._mutate(rng, self.source, "campaign", base=self.base.name if self.base else None,
                                               few=mutate_base))
            if mutate_base:  # its overrides and grid may set the key at fault, or mask it: no known key
                self.known_key = None
            self.argv = ["sweep", str(self.path), "--out", str(self.dir / "out"), "--quiet"]

    def _mutate(self, rng, source: Path, kind: str, base=None, label="", few=False) -> bytes:
        raw = source.read_bytes()
        count = 0 if few and rng.random() < 0.5 else rng.choices([1, 1, 1, 2, 3])[0]
        text_only = count > 0 and rng.random() < 0.3
        dict_steps = 0 if text_only else count
        data = tomllib.loads(raw.decode())
        if _anchored(data, source):
            raw = dump_toml(data).encode()
        if base is not None:
            data["campaign"]["base"] = base
            self.mutations.append(f"campaign.base = {base!r}")
        done = []
        for _ in range(dict_steps):
            for _attempt in range(20):
                f = _weighted(rng, DICT_MUTATIONS)
                m = f(rng, data, kind, self.dir) if f is m_base_reference else f(rng, data, kind)
                if m is not None:
                    done.append(m)
                    break
        if done or base is not None:
            raw = dump_toml(data, rng).encode()
        self.mutations.extend(label + m.text for m in done)
        if len(done) == 1 and count == 1:
            self.known_key = done[0].key
        if text_only:
            for _ in range(count):
                for _attempt in range(20):
                    out = _weighted(rng, TEXT_MUTATIONS)(rng, raw)
                    if out is not None:
                        raw, what = out
                        self.mutations.append(label + what)
                        break
        if count == 0:
            self.mutations.append(label + "unchanged")
        return raw

    def then_run(self) -> bool:
        """Simulate this accepted scenario too (`stringnet run`)? When drawn so, and cheap."""
        if self.kind != "scenario" or not self.wants_run or self.command == "run":
            return False
        data = tomllib.loads(self.path.read_text())
        steps = data["simulation"]["duration"] / data["simulation"]["dt"]
        agents = len(data["attackers"]["positions"]) + len(data["defenders"]["positions"])
        # Every step looks at every obstacle: hundreds of them are valid, and a long run.
        if not 0 < steps * agents <= RUN_MAX_WORK or len(data.get("obstacles", [])) > RUN_MAX_OBSTACLES:
            return False
        self.command, self.argv = "run", ["run", str(self.path)]
        return True

    def describe(self) -> str:
        what = "; ".join(self.mutations)
        return (f"seed {self.seed} case {self.index}: stringnet {self.command} on {self.source.relative_to(ROOT)}"
                f"{' (its base mutated)' if self.base else ''}: {what}\n    files: {self.dir}\n"
                f"    replay: STRINGNET_MUTATION_SEED={self.seed} STRINGNET_MUTATION_CASE={self.index} "
                f"python3 -m pytest -q tests/test_input_mutations.py")


# --- the judge ---------------------------------------------------------------------------

FILE_RULES = re.compile(r"^: (not valid TOML: |not UTF-8 text |no such file|not a regular file |cannot read it |\d+ bytes, more than "
                        r"|\d+ values, separators and lines, more than )")
KEY_RULE = re.compile(r"^: .*?(: | = )\S")  # "KEY: RULE" or "KEY = VALUE...: RULE" (a key may end in a space)


def _key_forms(path: tuple) -> set[str]:
    """How a message may name the key at `path`: in full, without its trailing indices,
    without its first part (a campaign's overrides and grid name the scenario key)."""
    forms, p = set(), list(path)
    printable = all(not isinstance(x, str) or x.isprintable() for x in p)
    if not printable:  # an odd name is shown escaped; its table must still be named
        p = p[:-1]
    while p:
        forms.add(display(p))
        if len(p) > 1 and isinstance(p[1], str):
            forms.add(display(p[1:]))
            if p[0] in ("overrides", "grid") and "." in str(p[-1]):  # a dotted name is a path there
                forms.add(display([*p[1:-1], p[-1].split(".")[0]]))
        if isinstance(p[-1], int):
            p.pop()
        else:
            break
    return forms or {""}


def judge(case: Case, result: dict) -> str | None:
    """Why the case failed, or None."""
    if "hang" in result:
        return f"hang: no answer in {CASE_TIMEOUT:g} s\n{result['hang']}"
    if "crash" in result:
        return f"crash: the worker died ({result['crash']})"
    if result["traceback"]:
        return "traceback:\n" + "\n".join(result["traceback"].rstrip().splitlines()[-6:])
    if result["warnings"]:
        return "warning: " + "; ".join(result["warnings"])
    code, err = result["code"], result["stderr"]
    if code not in (0, 2):
        return f"exit status {code!r}, stderr {err!r}"
    if code == 0:
        if case.known_key is not None:
            return f"exit 0: accepted although {display(case.known_key)!r} is wrong"
        return None
    prefix = f"stringnet {case.command}: "
    line = err[:-1] if err.endswith("\n") else err
    if "\n" in line or "\r" in line or not err.endswith("\n"):
        return f"exit 2 but stderr is not one line: {err!r:.600}"
    if not line.startswith(prefix):
        return f"exit 2 but stderr does not start {prefix!r}: {err!r:.600}"
    files = [str(case.path)] + ([str(case.base)] if case.base else [])
    if case.kind == "campaign":  # the base it names, whatever it is
        try:
            head = tomllib.loads(case.path.read_text())["campaign"]["base"]
            files += [str(case.path.parent / head), str(head)]
        except Exception:
            pass
    found = [f for f in files if f and f in line]
    if not found:
        return f"exit 2 but the message names no file ({', '.join(files)}): {line!r:.600}"
    rest = line[line.index(found[0]) + len(found[0]):]
    if not (FILE_RULES.match(rest) or KEY_RULE.match(rest)):
        return f"exit 2 but the message is not FILE: KEY: RULE: {line!r:.600}"
    if case.known_key is not None and not any(form in line for form in _key_forms(case.known_key)):
        return f"exit 2 but the message does not name {display(case.known_key)!r}: {line!r:.600}"
    return None


# --- mutated journals (issue 22, family 9) -------------------------------------------------

JOURNAL_CASES = 40     # per seed
_CAMPAIGNS: dict[Path, object] = {}
JOURNAL_VALUES = [None, True, False, 0, -1, 1.5, 2**64, 10**30, "", "x", "c000-r000", [], [1], ["c000-r000"], {},
                  {"run_id": "c000-r000"}, math.inf, -math.inf, math.nan, 1e308, "herded", [[[[[[1]]]]]]]
JOURNAL_LINES = [b"", b"\x00" * 8, b"\xff\xfe", b"[" * 200_000, b"[" * 30_000, b"{" * 5000, b"1" * 5000, b'{"run_id": 1e400}',
                 b"Infinity", b"NaN", b"null", b"[]", b'"x"', b"x" * 70_000, b"\r", b'{"campaign": null}']
JOURNAL_FILES = ["journal-fifo", "journal-dir", "journal-zero", "quarantine-fifo", "tmp-fifo", "meta-fifo",
                 "meta-list", "meta-junk", "meta-none"]


def _campaign(source: Path):
    """The bundled campaign, loaded once (its fingerprint is its content's: any copy has it)."""
    if source not in _CAMPAIGNS:
        from stringnet.campaign import load_campaign

        data = tomllib.loads(source.read_text())
        _anchored(data, source)
        path = Path(os.environ.get("TMPDIR", "/tmp")) / f"stringnet-journal-{os.getpid()}-{source.name}"
        path.write_text(dump_toml(data))
        _CAMPAIGNS[source] = (load_campaign(path), dump_toml(data))
        path.unlink()
    return _CAMPAIGNS[source]


def _record(run: dict, fingerprint: str) -> dict:
    from stringnet.campaign.journal import OUTCOME_COLUMNS

    row = {**run, **{k: None for k in OUTCOME_COLUMNS}, "campaign": fingerprint}
    row.update(outcome="herded", reason="", t_detected=10.0, t_gathered=20.0, t_net_closed=30.0, t_herded=40.0,
               t_final=40.0, herding_time=30.0, max_dd=0.5, max_ad=0.5, max_aa=0.5, max_ao=0.5, max_do=0.5,
               max_as=0.5, tracking_formation=1.0, tracking_herding=1.0, contacts=0, steps=4000, wall_seconds=0.1)
    return row


class JournalCase:
    """A bundled campaign, copied, with an output directory of its own holding its
    campaign.json and a journal of synthetic records of some or all of its runs, then one
    to three mutations of the records' fields, of the lines, or of the files themselves."""

    kind, known_key, base, command = "journal", None, None, "sweep"

    def __init__(self, seed: int, index: int, tmp: Path):
        self.seed, self.index = seed, index
        rng = random.Random(f"journal/{seed}/{index}")
        self.dir = tmp / f"j{seed}-c{index:04d}"
        self.dir.mkdir(parents=True)
        self.source = rng.choice(CAMPAIGNS)
        campaign, text = _campaign(self.source)
        self.path = self.dir / self.source.name
        self.path.write_text(text)
        self.out = self.dir / "out"
        self.out.mkdir()
        meta = self.out / "campaign.json"
        meta.write_text(json.dumps({"name": campaign.name, "fingerprint": campaign.fingerprint}))
        runs = campaign.runs()
        rows = [_record(r, campaign.fingerprint) for r in runs[:rng.choice([1, 3, len(runs)])]]
        self.mutations: list[str] = []
        lines = None
        for _ in range(rng.choice([1, 1, 2, 3])):
            roll = rng.random()
            if roll < 0.55 and rows:
                row = rng.choice(rows)
                key = rng.choice(list(row))
                if rng.random() < 0.15:
                    del row[key]
                    self.mutations.append(f"delete {key} of {row.get('run_id')!r:.30}")
                else:
                    row[key] = rng.choice(JOURNAL_VALUES)
                    self.mutations.append(f"{key} = {row[key]!r:.40}")
            elif roll < 0.65 and rows:
                rows.insert(rng.randrange(len(rows) + 1), copy.deepcopy(rng.choice(rows)))
                self.mutations.append("a record twice")
            elif roll < 0.85:
                lines = lines if lines is not None else [json.dumps(r).encode() for r in rows]
                junk = rng.choice(JOURNAL_LINES)
                at = rng.randrange(len(lines) + 1)
                if lines and rng.random() < 0.3:
                    lines[at - 1] = lines[at - 1][:rng.randrange(len(lines[at - 1]) + 1)]
                    self.mutations.append(f"line {at} truncated")
                else:
                    lines.insert(at, junk)
                    self.mutations.append(f"line {at + 1} = {junk[:24]!r}" + (f" ({len(junk)} bytes)" if len(junk) > 24 else ""))
            else:
                self.mutations.append(self._odd_file(rng.choice(JOURNAL_FILES), meta))
        journal = self.out / "journal.jsonl"
        if not journal.exists() and not journal.is_symlink():
            lines = lines if lines is not None else [json.dumps(r).encode() for r in rows]
            journal.write_bytes(b"".join(line + b"\n" for line in lines) + (b"" if rng.random() < 0.8 else b'{"torn'))
        self.argv = ["sweep", str(self.path), "--out", str(self.out), "--quiet"]

    def _odd_file(self, what: str, meta: Path) -> str:
        journal = self.out / "journal.jsonl"
        if what.startswith("journal-") and (journal.exists() or journal.is_symlink()):
            return "journal already odd"
        if what.startswith("meta-"):
            meta.unlink(missing_ok=True)  # (never written through: it may be a FIFO by now)
        for name in ("quarantine.jsonl", "journal.jsonl.tmp"):
            (self.out / name).unlink(missing_ok=True)
        if what == "journal-fifo":
            os.mkfifo(journal)
        elif what == "journal-dir":
            journal.mkdir()
        elif what == "journal-zero":
            journal.symlink_to("/dev/zero")
        elif what == "quarantine-fifo":
            os.mkfifo(self.out / "quarantine.jsonl")
        elif what == "tmp-fifo":
            os.mkfifo(self.out / "journal.jsonl.tmp")
        elif what == "meta-fifo":
            os.mkfifo(meta)
        elif what == "meta-list":
            meta.write_text("[1, 2]")
        elif what == "meta-junk":
            meta.write_bytes(b"\xff{")
        return what

    def describe(self) -> str:
        return (f"journal seed {self.seed} case {self.index}: stringnet sweep on {self.source.name}, its out: "
                f"{'; '.join(self.mutations)}\n    files: {self.dir}")


JOURNAL_RULES = re.compile(r"^: (not a regular file |not a campaign record |cannot (read|write) it |holds the journal of "
                           r"another campaign |holds a journal but no campaign\.json)")


def judge_journal(case: JournalCase, result: dict) -> str | None:
    """Why a journal case failed, or None: exit 0, or exit 2 in one line naming a file of the
    output directory (or the directory) and the reason."""
    if {"hang", "crash"} & set(result) or result.get("traceback") or result.get("warnings"):
        return judge(case, result)
    code, err = result["code"], result["stderr"]
    if code == 0:
        return None
    if code != 2 or err.count("\n") != 1 or not err.endswith("\n"):
        return f"exit status {code!r}, stderr {err!r:.600}"
    line = err[:-1].removeprefix("stringnet sweep: ")
    for name in ("journal.jsonl", "quarantine.jsonl", "journal.jsonl.tmp", "campaign.json", ""):
        where = str(case.out / name) if name else str(case.out)
        if line.startswith(where) and JOURNAL_RULES.match(line[len(where):]):
            return None
    return f"exit 2 but not OUT/FILE: RULE: {err!r:.600}"


# --- the worker --------------------------------------------------------------------------

def _serve() -> None:
    """Run CLI requests (JSON lines on stdin) in this process, one answer line each."""
    import contextlib
    import faulthandler
    import io
    import resource
    import tempfile
    import traceback
    import warnings

    resource.setrlimit(resource.RLIMIT_AS, (WORKER_MEMORY, WORKER_MEMORY))
    answers = os.fdopen(os.dup(1), "w")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    err_fd = os.dup(2)
    log = open(err_fd, "w", closefd=False)  # the worker's log, where fd 2 points between cases
    faulthandler.enable(file=log)
    faulthandler.register(signal.SIGUSR1, file=log, all_threads=True)

    import stringnet.campaign
    import stringnet.cli

    def no_runs(campaign, out, **kwargs):  # everything sweep does before the first run, and no run
        done = kwargs.get("done") or {}
        if done and len(done) == len(campaign.cells) * campaign.runs_per_cell:  # the report of what counted
            from stringnet.campaign.report import cell_summaries, result_table

            cell_summaries(campaign, result_table(campaign, done))
        return {"ran": 0, "elapsed": 0.0, "busy": 0.0, "workers": 1, "cell_summaries": [], "figures": {}}

    stringnet.campaign.run_campaign = no_runs
    answers.write("ready\n")
    answers.flush()
    for request in sys.stdin:
        argv = json.loads(request)
        out, err = io.StringIO(), io.StringIO()
        code, tb = None, None
        with tempfile.TemporaryFile() as c_err, warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            os.dup2(c_err.fileno(), 2)  # what the core might write to fd 2 counts too
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    code = stringnet.cli.main(argv)
            except SystemExit as exc:
                code = exc.code
            except BaseException:
                tb = traceback.format_exc()
            finally:
                os.dup2(err_fd, 2)
            c_err.seek(0)
            c_text = c_err.read().decode(errors="replace")
        answers.write(json.dumps({"code": code, "stderr": err.getvalue() + c_text, "traceback": tb,
                                  "warnings": [f"{w.category.__name__}: {w.message}" for w in caught]}) + "\n")
        answers.flush()


class Worker:
    def __init__(self, log: Path):
        self.log = log
        self.proc = None

    def start(self):
        self.errors = self.log.open("ab")
        self.proc = subprocess.Popen([sys.executable, __file__, "--serve"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.errors, cwd=ROOT, bufsize=0)
        line = self._read(60.0)
        if line != b"ready\n":
            raise RuntimeError(f"the mutation worker did not start: {line!r}; see {self.log}")

    def _read(self, timeout: float) -> bytes | None:
        buf = b""
        deadline = time.monotonic() + timeout
        while not buf.endswith(b"\n"):
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.proc.stdout], [], [], left)[0]:
                return None
            chunk = os.read(self.proc.stdout.fileno(), 1 << 20)
            if not chunk:
                return b""
            buf += chunk
        return buf

    def ask(self, argv: list[str]) -> dict:
        if self.proc is None:
            self.start()
        mark = self.log.stat().st_size
        try:
            self.proc.stdin.write((json.dumps(argv) + "\n").encode())
            line = self._read(CASE_TIMEOUT)
        except BrokenPipeError:
            line = b""
        if line:
            return json.loads(line)
        if line is None:  # still running: where?
            self.proc.send_signal(signal.SIGUSR1)
            time.sleep(0.3)
            self.stop()
            return {"hang": self._tail(mark)}
        self.proc.wait()
        status = self.proc.returncode
        self.stop()
        return {"crash": f"status {status}" + (f" ({signal.Signals(-status).name})" if status < 0 else "") + "\n"
                         + self._tail(mark)}

    def _tail(self, mark: int) -> str:
        with self.log.open("rb") as f:
            f.seek(mark)
            return "\n".join(f.read().decode(errors="replace").splitlines()[-12:])

    def stop(self):
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            self.proc.stdin.close()
            self.proc.stdout.close()
            self.errors.close()
            self.proc = None


@pytest.fixture(scope="module")
def worker(tmp_path_factory):
    w = Worker(tmp_path_factory.mktemp("mutation-worker") / "worker.log")
    w.log.touch()
    yield w
    w.stop()


# --- the tests ---------------------------------------------------------------------------

@pytest.mark.parametrize("source", SCENARIOS + CAMPAIGNS, ids=lambda p: p.name)
def test_every_bundled_file_passes_as_it_is_and_as_the_mutator_writes_it(source, worker, tmp_path):
    """The baseline: unmutated files exit 0, so a failure below is the mutation's."""
    data = tomllib.loads(source.read_text())
    _anchored(data, source)
    for k, rng in enumerate([None, random.Random(1), random.Random(2)]):
        text = dump_toml(data) if k == 0 else dump_toml(data, rng)
        assert tomllib.loads(text) == data
        path = tmp_path / f"{k}-{source.name}"
        path.write_text(text)
        argv = ["params", str(path)] if source in SCENARIOS else ["sweep", str(path), "--out", str(tmp_path / f"out{k}"), "--quiet"]
        assert worker.ask(argv) == {"code": 0, "stderr": "", "traceback": None, "warnings": []}


def test_the_judge_refuses_what_the_issue_forbids(tmp_path):
    case = Case(SEEDS[0], 0, tmp_path)
    case.known_key = None
    ok = {"code": 2, "traceback": None, "warnings": []}
    assert judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: simulation.dt: must be positive\n")) is None
    assert judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: not valid TOML: Expected '=' (at line 3, column 1)\n")) is None
    assert "not one line" in judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: a\nb: unknown section\n"))
    assert "names no file" in judge(case, dict(ok, stderr=f"stringnet {case.command}: embedded null byte\n"))
    assert "not FILE: KEY: RULE" in judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: oops\n"))
    assert judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: a.b = 3 x 4, past the limit of 1\n")) is None
    assert judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: grid.center : unknown parameter\n")) is None
    assert "exit status 1" in judge(case, dict(ok, code=1, stderr=""))
    assert "traceback" in judge(case, dict(ok, code=None, stderr="", traceback="Traceback ...\nKeyError: 'x'\n"))
    case.known_key = ("attackers", "radius")
    assert "does not name 'attackers.radius'" in judge(case, dict(ok, stderr=f"stringnet {case.command}: {case.path}: simulation.dt: x\n"))
    assert "exit 0: accepted" in judge(case, dict(ok, code=0, stderr=""))


def _signature(why: str, case: Case) -> str:
    """One entry per kind of failure: the judge's category, and for a traceback its
    exception and where it was raised; for the others the first mutation's kind and the file's."""
    category = re.split(r"[:(]", why, maxsplit=1)[0]
    if category == "traceback":
        lines = why.splitlines()
        where = [ln.strip() for ln in lines if ln.strip().startswith("File ")]
        return f"traceback {lines[-1].split(':')[0]} at {where[-1] if where else '?'}"
    op = case.mutations[-1].removeprefix("base: ").split(" ")[0] if case.mutations else "?"
    return f"{category} / {case.kind} / {op}"


@pytest.mark.parametrize("seed", _seeds())
def test_mutated_inputs_exit_0_or_2_with_one_line(seed, worker, tmp_path):
    cases = _cases()
    failures: dict[str, list[str]] = {}
    started = time.monotonic()
    tally: dict[str, int] = {}
    for k in cases:
        case = Case(seed, k, tmp_path)
        while True:
            result = worker.ask(case.argv)
            outcome = f"{case.command} {result.get('code', 'failed') if not result.get('traceback') else 'traceback'}"
            tally[outcome] = tally.get(outcome, 0) + 1
            why = judge(case, result)
            if why is not None or result.get("code") != 0 or not case.then_run():
                break
        if why is not None:
            failures.setdefault(_signature(why, case), []).append(f"{case.describe()}\n    {why}".replace("\n", "\n    "))
    elapsed = time.monotonic() - started
    print(f"seed {seed}: {len(cases)} mutated files in {elapsed:.1f} s ({', '.join(f'{k}: {v}' for k, v in sorted(tally.items()))})")
    if failures:
        report = [f"{len(v)} case(s) [{kind}]:\n" + "\n".join(v[:3]) + (f"\n    (and {len(v) - 3} more like these)" if len(v) > 3 else "")
                  for kind, v in failures.items()]
        pytest.fail(f"seed {seed}: {sum(map(len, failures.values()))} of {len(cases)} cases failed, "
                    f"{len(failures)} distinct:\n\n" + "\n\n".join(report), pytrace=False)


@pytest.mark.parametrize("seed", _seeds())
def test_mutated_journals_resume_or_exit_2_with_one_line(seed, worker, tmp_path):
    """Family 9: whatever the journal, its neighbours or campaign.json hold (ids of other JSON
    types, infinities, nesting 200,000 deep, lines past MAX_LINE, a FIFO or /dev/zero as the
    journal), `stringnet sweep` sets the bad lines aside and resumes (its report computed on
    what counted, when the journal has every run) or exits 2 naming the file; never a
    traceback, a hang or a crash."""
    failures = []
    cases = [k for k in _cases() if k < JOURNAL_CASES]
    for k in cases:
        case = JournalCase(seed, k, tmp_path)
        why = judge_journal(case, worker.ask(case.argv))
        if why is not None:
            failures.append(f"{case.describe()}\n    {why}".replace("\n", "\n    "))
    if failures:
        pytest.fail(f"journal seed {seed}: {len(failures)} of {len(cases)} cases failed:\n\n" + "\n\n".join(failures[:8]),
                    pytrace=False)


if __name__ == "__main__" and sys.argv[1:] == ["--serve"]:
    _serve()

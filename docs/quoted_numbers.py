"""The numbers README.md and docs/ quote, computed from the code, and the campaign tables
computed from recorded campaign results.

A quoted number sits between markers that say what it is:

    herded at t = <!--n:cdc2019.t_final-->600.38<!--/n--> s

and a table between block markers, blank lines round it so that Markdown sees a table:

    <!--table:frontier-->

    | n_defenders | speed_ratio = 0.4 | ... |

    <!--/table-->

``QUANTITIES`` says how each name is computed: from a run of a bundled scenario (cheap:
they run unrecorded, under a second each), from what the defence derives, or from the
recorded results of a bundled campaign (``docs/results/NAME.csv``, written by
``--record`` from a sweep's results.csv, with the campaign's fingerprint and the command
in ``NAME.json``). tests/test_docs.py checks every marker against ``QUANTITIES`` and
every table against its recorded results, and re-runs a few recorded runs of each
campaign to check that the results are today's code's.

    python docs/quoted_numbers.py                      check; exit 1 naming each stale number
    python docs/quoted_numbers.py --write              rewrite every marked number and table
    python docs/quoted_numbers.py --sweeps [NAME ...]  run the bundled campaigns (all, or those
                                                named) into sweep-docs/, record their
                                                results, then --write
    python docs/quoted_numbers.py --record DIR ...     record finished sweeps' results, then --write
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import re
import subprocess
import sys
from pathlib import Path

import stringnet as sn
from stringnet.campaign import load_campaign, wilson_interval
from stringnet.campaign.spec import BUNDLED_CAMPAIGNS
from stringnet.limits import run_work

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
RESULTS = DOCS / "results"
ATTACKS = RESULTS / "attacks"  # recorded `stringnet attack` searches, one per bundled scenario
NUMBER = re.compile(r"<!--n:([\w.\-]+)-->(.*?)<!--/n-->", re.S)
TABLE = re.compile(r"<!--table:([\w.\-]+)-->\n(.*?)<!--/table-->", re.S)
# The columns a recorded result keeps: what the docs quote, nothing of the host (wall time).
RECORDED = ["run_id", "cell", "outcome", "collision", "t_final", "herding_time", "max_dd", "max_ad", "max_aa", "max_ao",
             "max_do", "max_as", "tracking_formation", "tracking_herding", "contacts"]
NUMBERS_FROM = 4  # the recorded columns from t_final on are numbers


def documents() -> list[Path]:
    """The files whose numbers are checked: the README and every page of docs/."""
    pages = [p for p in sorted(DOCS.rglob("*.md")) if not {"_build", "_generated"} & set(p.relative_to(DOCS).parts)]
    return [ROOT / "README.md", *pages]


# --- what the quantities are computed from -------------------------------------------------

@functools.cache
def run(name: str) -> dict:
    """The summary of a bundled scenario's run (unrecorded: the same outcome and times)."""
    return sn.simulate(sn.load_scenario(sn.bundled_scenario(name)), record=False).summary


@functools.cache
def derived(name: str) -> dict:
    return sn.derive(sn.load_scenario(sn.bundled_scenario(name))).as_dict()


@functools.cache
def results(name: str) -> list[dict]:
    """A campaign's recorded results, one dict per run (numbers as floats, '' as None)."""
    with open(RESULTS / f"{name}.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        for key in RECORDED[NUMBERS_FROM:]:
            row[key] = float(row[key]) if row[key] != "" else None
        row["cell"] = int(row["cell"])
    return rows


@functools.cache
def attack(name: str) -> dict:
    """A recorded attack search's summary (docs/results/attacks/NAME.json)."""
    return json.loads((ATTACKS / f"{name}.json").read_text())["summary"]


def attack_split(name: str, outcome: str, split: bool) -> str:
    """How many of the attacks that split (or stayed a flock) ended in `outcome`, of how many."""
    groups = [v for g, v in attack(name)["outcomes_by_groups"].items() if (g != "1") == split]
    return f"{sum(v[outcome] for v in groups):,} of {sum(sum(v.values()) for v in groups):,}"


def herded(name: str) -> int:
    return sum(r["outcome"] == "herded" for r in results(name))


def runs(name: str) -> int:
    return len(results(name))


def share(name: str) -> str:
    """'232 of 240 (96.7 % [0.94, 0.98])': herded, judged, rate and its Wilson interval."""
    k, n = herded(name), runs(name)
    lo, hi = wilson_interval(k, n)
    return f"{k} of {n} ({100 * k / n:.1f} % [{lo:.2f}, {hi:.2f}])"


def held_share(name: str) -> str:
    """Herded or contained (the defence's goal met either way), as share() gives it."""
    k, n = sum(r["outcome"] in ("herded", "contained") for r in results(name)), runs(name)
    lo, hi = wilson_interval(k, n)
    return f"{k} of {n} ({100 * k / n:.1f} % [{lo:.2f}, {hi:.2f}])"


def defender_collisions(name: str) -> str:
    """Collisions a defender took part in: with an attacker, an obstacle or another defender."""
    return f"{sum(r['collision'] in ('d', 'q', 'p') for r in results(name))}"


def largest_ratio(name: str, ratio: str) -> str:
    return f"{max(r[f'max_{ratio}'] for r in results(name) if r['outcome'] == 'herded'):.2f}"


def median(values: list[float]) -> float:
    values = sorted(values)
    mid = len(values) // 2
    return values[mid] if len(values) % 2 else (values[mid - 1] + values[mid]) / 2


@functools.cache
def variant(name: str, section: str, key: str, value) -> tuple[dict, dict]:
    """(summary, derived) of a bundled scenario with one [section] key set."""
    data = sn.inputs.read_toml(sn.bundled_scenario(name), ValueError)
    data.setdefault(section, {})[key] = value
    scenario = sn.scenario_from_dict(data, f"{name} with {section}.{key} = {value!r}")
    return sn.simulate(scenario, record=False).summary, sn.derive(scenario).as_dict()


@functools.cache
def tour() -> dict:
    """The README's changed scenario, as its tour writes it: the paper scenario with the
    lines its `cat >> mine.toml` appends."""
    import tomllib

    text = (ROOT / "README.md").read_text()
    appended = re.search(r"cat >> mine\.toml <<'EOF'\n(.*?)\nEOF\n", text, re.S).group(1)
    data = tomllib.loads(sn.bundled_scenario("cdc2019").read_text() + "\n" + appended + "\n")
    return sn.simulate(sn.scenario_from_dict(data, "mine.toml"), record=False).summary


def formation_seconds(summary: dict) -> str:
    times = summary["phase_times"]
    return f"{times['net_closed'] - times['gathered']:.0f}"


def herded_in(name: str, key: str, value) -> str:
    """Herded runs of the cell(s) where the grid key has that value."""
    campaign = load_campaign(BUNDLED_CAMPAIGNS / f"{name}.toml")
    cells = {c for c, values in enumerate(campaign.cells) if values[key] == value}
    return f"{sum(r['outcome'] == 'herded' for r in results(name) if r['cell'] in cells)}"


def herded_rows(name: str) -> list[dict]:
    return [r for r in results(name) if r["outcome"] == "herded"]


def percentile(values: list[float], q: float) -> float:
    import numpy as np

    return float(np.percentile(values, q))


def phase(name: str, key: str) -> str:
    return f"{run(name)['phase_times'][key]:.2f}"


# Every quoted number: its name and how it is computed (a string, formatted as quoted).
QUANTITIES = {
    **{f"{s}.{key}": functools.partial(phase, s, key) for s in ("cdc2019", "clutter", "copter")
       for key in ("detected", "gathered", "net_closed")},
    **{f"authors.{key}": functools.partial(phase, "authors", key) for key in ("in_place", "net_closed")},
    "authors.max_ratio": lambda: f"{max(run('authors')['max_ratios'].values()):.2f}",
    **{f"{s}.outcome": (lambda s=s: run(s)["outcome"]) for s in ("cdc2019", "clutter", "copter", "authors", "split")},
    **{f"{s}.t_final": (lambda s=s: f"{run(s)['t_final']:.2f}") for s in ("cdc2019", "copter", "split")},
    "split.nets": lambda: f"{sum(t['dissolved'] is None for t in run('split')['teams'])}",
    "attack.cdc2019.runs": lambda: f"{attack('cdc2019')['runs']:,}",
    "attack.cdc2019.breached": lambda: f"{attack('cdc2019')['outcomes']['breached']:,}",
    "attack.cdc2019.first_breach": lambda: f"{attack('cdc2019')['first_breach_after']}",
    "attack.cdc2019.worst_margin": lambda: f"{attack('cdc2019')['worst']['margin']:.3f}",
    "attack.cdc2019.given_margin": lambda: f"{attack('cdc2019')['given']['margin']:.0f}",
    "attack.cdc2019.flock_herded": lambda: attack_split("cdc2019", "herded", split=False),
    "attack.cdc2019.split_breached": lambda: attack_split("cdc2019", "breached", split=True),
    **{f"{s}.t_final.1": (lambda s=s: f"{run(s)['t_final']:.1f}") for s in ("cdc2019", "clutter", "copter", "authors")},
    **{f"cdc2019.max_{k}": (lambda k=k: f"{run('cdc2019')['max_ratios'][k]:.3f}") for k in sn.RATIO_NAMES},
    "cdc2019.contacts": lambda: f"{run('cdc2019')['contacts']['count']}",
    "cdc2019.closest_approach": lambda: f"{run('cdc2019')['contacts']['closest_approach']:.2f}",
    "cdc2019.gathering_distance": lambda: f"{run('cdc2019')['gathering']['distance_from_p']:.0f}",
    "cdc2019.tracking_formation": lambda: f"{run('cdc2019')['tracking_error']['formation']:.1f}",
    "cdc2019.tracking_herding": lambda: f"{run('cdc2019')['tracking_error']['herding']:.1f}",
    "cdc2019.agent_steps": lambda: f"{run_work(sn.load_scenario(sn.bundled_scenario('cdc2019'))):.1e}".replace("e+0", "e"),
    **{f"cdc2019.{k}": (lambda k=k: f"{derived('cdc2019')[k]:.0f}") for k in ("rho_sn", "rho_df_g", "d_ac_max", "rho_ac")},
    "cdc2019.b_d_peak": lambda: f"{derived('cdc2019')['b_d_peak']:.1f}",
    "cdc2019.b_d_theorem": lambda: f"{derived('cdc2019')['b_d_theorem']:.0f}",
    "cdc2019.n_d_min": lambda: f"{derived('cdc2019')['n_d_min']}",
    "clutter.max_ratio": lambda: f"{max(run('clutter')['max_ratios'].values()):.2f}",
    "clutter.contacts": lambda: f"{run('clutter')['contacts']['count']}",
    "copter.max_ratio": lambda: f"{max(run('copter')['max_ratios'].values()):.2f}",
    **{f"{c}.runs": functools.partial(lambda c: f"{runs(c):,}", c)
       for c in ("frontier", "boldness", "obstacle_fields", "every_world", "multi_swarm")},
    **{f"{c}.defender_collisions": functools.partial(defender_collisions, c)
       for c in ("frontier", "boldness", "obstacle_fields", "every_world", "multi_swarm")},
    "multi_swarm.share": lambda: share("multi_swarm"),
    "multi_swarm.held": lambda: held_share("multi_swarm"),
    "every_world.share": lambda: share("every_world"),
    "every_world.held": lambda: held_share("every_world"),
    **{f"{c}.herded": functools.partial(lambda c: f"{herded(c)}", c) for c in ("frontier", "boldness", "every_world")},
    **{f"every_world.{letter}": functools.partial(lambda letter: f"{sum(_letter(r) == letter for r in results('every_world') if r['outcome'] != 'herded')}", letter)
       for letter in ("b", "o", "t")},
    "obstacle_fields.share": lambda: share("obstacle_fields"),
    **{f"obstacle_fields.largest_{k}": functools.partial(largest_ratio, "obstacle_fields", k) for k in sn.RATIO_NAMES},
    "obstacle_fields.median_herding_time": lambda: f"{median([r['herding_time'] for r in results('obstacle_fields') if r['outcome'] == 'herded']):.0f}",
    "obstacle_fields.median_tracking_formation": lambda: f"{median([r['tracking_formation'] for r in results('obstacle_fields') if r['outcome'] == 'herded']):.1f}",
    "obstacle_fields.largest_tracking_herding": lambda: f"{max(r['tracking_herding'] for r in results('obstacle_fields') if r['outcome'] == 'herded'):.1f}",
    "tour.outcome": lambda: tour()["outcome"],
    "tour.t_final": lambda: f"{tour()['t_final']:.2f}",
    "cdc2019.formation_seconds": lambda: formation_seconds(run("cdc2019")),
    "cdc2019.paper_split.formation_seconds": lambda: formation_seconds(variant("cdc2019", "strategy", "formation_split", "paper")[0]),
    "cdc2019.paper_split.d_ac_max": lambda: f"{variant('cdc2019', 'strategy', 'formation_split', 'paper')[1]['d_ac_max']:.0f}",
    "cdc2019.paper_split.rho_df_g": lambda: f"{variant('cdc2019', 'strategy', 'formation_split', 'paper')[1]['rho_df_g']:.0f}",
    "obstacle_fields.near_herded": lambda: herded_in("obstacle_fields", "field.defender_start", "near_p"),
    "obstacle_fields.spread_herded": lambda: herded_in("obstacle_fields", "field.defender_start", "spread"),
    "obstacle_fields.p90_tracking_formation": lambda: f"{percentile([r['tracking_formation'] for r in herded_rows('obstacle_fields')], 90):.1f}",
    "obstacle_fields.above_b_d_peak": lambda: f"{sum(r['tracking_formation'] > derived('cdc2019')['b_d_peak'] for r in herded_rows('obstacle_fields'))}",
    "obstacle_fields.largest_tracking_formation": lambda: f"{max(r['tracking_formation'] for r in herded_rows('obstacle_fields')):.1f}",
    "obstacle_fields.defender_obstacle_collisions": lambda: f"{sum(r['collision'] == 'q' for r in results('obstacle_fields'))}",
}


# --- campaign tables ------------------------------------------------------------------------

LETTERS = {"contained": "k", "breached": "b", "escaped": "e", "timeout": "t", "error": "x"}


def _letter(row: dict) -> str:
    """The letter of a run that did not herd; a collision's is recorded with it."""
    return row["collision"] if row["outcome"] == "collision" else LETTERS[row["outcome"]]


def collision_kind(reason: str) -> str:
    """A collision by what met (the core's reason): d an attacker and a defender, o an
    attacker and an obstacle, q a defender and an obstacle, p two defenders, c any other."""
    words = reason.split()
    if words[:1] == ["attacker"] and "defender" in words[:4]:
        return "d"
    if words[:1] == ["defenders"]:
        return "p"
    if "obstacle" in words[:6]:
        return {"attacker": "o", "defender": "q"}.get(words[0], "c")
    return "c"


def _cell_text(rows: list[dict]) -> str:
    """'8 (4b)': herded, and the other outcomes by their letters, most first."""
    counts: dict[str, int] = {}
    for r in rows:
        if r["outcome"] != "herded":
            counts[_letter(r)] = counts.get(_letter(r), 0) + 1
    rest = " ".join(f"{n}{letter}" for letter, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))
    k = sum(r["outcome"] == "herded" for r in rows)
    return f"{k} ({rest})" if rest else f"{k}"


def _by_cell(name: str) -> tuple[object, dict[int, list[dict]]]:
    campaign = load_campaign(BUNDLED_CAMPAIGNS / f"{name}.toml")
    cells: dict[int, list[dict]] = {}
    for r in results(name):
        cells.setdefault(r["cell"], []).append(r)
    return campaign, cells


def _grid_value(value):
    """A grid value as a table shows it: a range [lo, hi] as lo-hi."""
    return "-".join(f"{v:g}" for v in value) if isinstance(value, list) else value


def table(name: str) -> str:
    """A campaign's table: the last grid key across (named in a line above it), the others
    down, each cell its herded runs and the other outcomes by letter (b breached, e escaped,
    d, o or c a collision, t timeout, x error)."""
    campaign, cells = _by_cell(name)
    keys = list(campaign.grid)
    across, down = keys[-1], keys[:-1]
    columns = list(dict.fromkeys(_grid_value(c[across]) for c in campaign.cells))
    rows: dict[tuple, dict] = {}
    for c, values in enumerate(campaign.cells):
        rows.setdefault(tuple(_grid_value(values[k]) for k in down), {})[_grid_value(values[across])] = \
            _cell_text(cells.get(c, []))
    lines = [f"Across: `{across}`.", "",
             "| " + " | ".join([*down, *(f"{v}" for v in columns)]) + " |",
             "|" + "---|" * (len(down) + len(columns))]
    for head, row in rows.items():
        lines.append("| " + " | ".join([*(str(v) for v in head), *(row.get(v, "") for v in columns)]) + " |")
    return "\n".join(lines) + "\n"


def run_output(name: str) -> str:
    """What `stringnet run NAME` prints, as a text block: the file's folder and the host's
    timing left out (they are the machine's, not the code's)."""
    import contextlib
    import io

    from stringnet.cli import main as cli

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        cli(["run", name])
    lines = out.getvalue().splitlines()
    lines[0] = re.sub(r"\(bundled: .*/", "(bundled: .../", lines[0])
    lines[-1] = re.sub(r"; \d+ steps in [\d.]+ s$", "; ...", lines[-1])
    return "```text\n" + "\n".join(lines) + "\n```\n"


# A table for every recorded campaign (a test asks that each is on a page), and the run.
TABLES = {**{p.stem: functools.partial(table, p.stem) for p in sorted(RESULTS.glob("*.json"))},
          "run.cdc2019": functools.partial(run_output, "cdc2019")}


# --- checking and writing -------------------------------------------------------------------

# A line that starts with a marker starts an HTML block in Markdown: it would end the
# paragraph it is in. A marker goes after a word.
MARKER_AT_LINE_START = re.compile(r"^[ \t]*<!--n:", re.M)


def stale(text: str, path: str = "") -> list[str]:
    """Every marked number or table of `text` that is not what QUANTITIES or TABLES give,
    and every marker at the start of a line."""
    found = [f"{path}:{text.count(chr(10), 0, m.start()) + 1}: a line starts with a marker: join it to the line before"
             for m in MARKER_AT_LINE_START.finditer(text)]
    for match in NUMBER.finditer(text):
        name, quoted = match.groups()
        if name not in QUANTITIES:
            found.append(f"{path}: {name}: no such quantity (docs/quoted_numbers.py QUANTITIES)")
        elif quoted != QUANTITIES[name]():
            found.append(f"{path}: {name}: quoted {quoted!r}, the code gives {QUANTITIES[name]()!r}")
    for match in TABLE.finditer(text):
        name, quoted = match.groups()
        if name not in TABLES:
            found.append(f"{path}: table {name}: no such table (docs/quoted_numbers.py TABLES)")
        elif quoted.strip() != TABLES[name]().strip():
            found.append(f"{path}: table {name}: differs from its recorded results (docs/results/{name}.csv)")
    return found


def rewrite(text: str) -> str:
    text = NUMBER.sub(lambda m: f"<!--n:{m[1]}-->{QUANTITIES[m[1]]()}<!--/n-->", text)
    return TABLE.sub(lambda m: f"<!--table:{m[1]}-->\n\n{TABLES[m[1]]()}\n<!--/table-->", text)


def record(out: Path) -> Path:
    """A finished sweep's results.csv as docs/results/NAME.csv (the recorded columns), and
    NAME.json: the campaign's fingerprint, its run count and the command."""
    if (out / "attack.json").exists():
        return record_attack(out)
    summary = json.loads((out / "summary.json").read_text())
    name = summary["campaign"]
    campaign = load_campaign(BUNDLED_CAMPAIGNS / f"{name}.toml")
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != len(campaign.cells) * campaign.runs_per_cell:
        raise SystemExit(f"{out}: {len(rows)} runs, the campaign has {len(campaign.cells) * campaign.runs_per_cell}: "
                         "finish the sweep first (the same command resumes it)")
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / f"{name}.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, RECORDED, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        for row in rows:
            row["collision"] = collision_kind(row["reason"]) if row["outcome"] == "collision" else ""
            writer.writerow({k: _short(row[k]) for k in RECORDED})
    (RESULTS / f"{name}.json").write_text(json.dumps(
        {"campaign": name, "fingerprint": campaign.fingerprint, "runs": len(rows),
         "command": f"stringnet sweep {name}"}, indent=2) + "\n")
    return RESULTS / f"{name}.csv"


def record_attack(out: Path) -> Path:
    """A finished `stringnet attack` of a bundled scenario as docs/results/attacks/NAME.json:
    its summary (not the host's timing), its fingerprint and one candidate of each
    outcome (at most four) for tests/test_docs.py to run again."""
    meta = json.loads((out / "attack.json").read_text())
    summary = json.loads((out / "summary.json").read_text())
    name = Path(meta["target"]).stem
    rows = {}
    for line in (out / "journal.jsonl").read_text().splitlines():
        row = json.loads(line)
        rows.setdefault(row["outcome"], {k: row[k] for k in ("run_id", "x", "margin", "outcome")})
    kept = {k: v for k, v in summary.items() if k not in ("elapsed", "ran", "files")}
    ATTACKS.mkdir(parents=True, exist_ok=True)
    (ATTACKS / f"{name}.json").write_text(json.dumps(
        {"target": name, "fingerprint": meta["fingerprint"], "seed": meta["seed"], "popsize": meta["popsize"],
         "command": f"stringnet attack {name} --budget {summary['budget']}", "summary": kept,
         "checks": list(rows.values())[:4]}, indent=1) + "\n")
    return ATTACKS / f"{name}.json"


def _short(value: str) -> str:
    """Numbers to 4 decimals (the recorded results need no more), the rest as written."""
    try:
        number = float(value)
    except ValueError:
        return value
    return value if number.is_integer() and "." not in value else f"{number:.4f}".rstrip("0").rstrip(".")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Check or rewrite the numbers README.md and docs/ quote.")
    parser.add_argument("--write", action="store_true", help="rewrite every marked number and table")
    parser.add_argument("--record", nargs="+", type=Path, metavar="DIR", help="record finished sweeps, then --write")
    parser.add_argument("--sweeps", nargs="*", metavar="NAME", help="run the bundled campaigns, record them, then --write")
    args = parser.parse_args(argv)
    if args.sweeps is not None:
        names = args.sweeps or [p.stem for p in sorted(BUNDLED_CAMPAIGNS.glob("*.toml"))]
        args.record = []
        for name in names:
            out = ROOT / "sweep-docs" / name
            subprocess.run([sys.executable, "-m", "stringnet", "sweep", name, "--out", str(out), "--quiet"], check=True)
            args.record.append(out)
    for out in args.record or []:
        print(f"recorded {record(out)}")
    if args.write or args.record:
        for path in documents():
            text = path.read_text()
            new = rewrite(text)
            if new != text:
                path.write_text(new)
                print(f"rewrote {path.relative_to(ROOT)}")
    problems = [p for path in documents() for p in stale(path.read_text(), str(path.relative_to(ROOT)))]
    for problem in problems:
        print(problem, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())

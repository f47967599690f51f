"""The README and docs/ as a reader meets them: the site builds without a warning, the
scenario reference lists exactly the keys the loader accepts, every quoted number and
table is what the code (or the recorded campaign results) gives, the recorded results
are today's code's, and the README's picture shows today's run."""

import copy
import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

import stringnet as sn
from stringnet.campaign import execute_runs, load_campaign
from stringnet.campaign.spec import BUNDLED_CAMPAIGNS
from stringnet.scenario_keys import scenario_keys
from scenario_helpers import paper_dict

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))
import quoted_numbers  # noqa: E402

PROBE = "zz_probe"


def test_the_docs_build_without_warnings(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html", str(DOCS),
                           str(tmp_path / "html")], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert not proc.stderr.strip(), proc.stderr
    keys = (tmp_path / "html" / "reference" / "scenario-keys.html").read_text()
    assert all(f"<code class=\"docutils literal notranslate\"><span class=\"pre\">{k.key}</span></code>" in keys
               for k in scenario_keys())
    cli = (tmp_path / "html" / "reference" / "cli.html").read_text()
    for command in ("run", "params", "list", "bench", "sweep", "bridge", "vehicle", "bounds"):
        assert f"stringnet {command}" in cli, command


def _rejected(data: dict) -> str:
    with pytest.raises(sn.ScenarioError) as err:
        sn.scenario_from_dict(data, "probe.toml")
    return str(err.value)


def _known(message: str) -> list[str]:
    return message.rsplit("known: ", 1)[1].rstrip(")").split(", ")


def _accepted_keys() -> set[str]:
    """Every key the loader accepts, found by asking it: an unknown key in a table makes it
    list the table's known names; a name given a table of an unknown key says whether it is
    a table (it lists that table's names) or a value."""
    base = paper_dict()
    found: set[str] = set()

    def walk(path: list, dotted: str, start: dict = base):
        data = copy.deepcopy(start)
        table = data
        for part in path:
            table = table.setdefault(part, {}) if not isinstance(part, int) else table[part]
        table[PROBE] = 1
        for name in _known(_rejected(data)):
            data = copy.deepcopy(start)
            table = data
            for part in path:
                table = table.setdefault(part, {}) if not isinstance(part, int) else table[part]
            table[name] = {PROBE: 1}
            message = _rejected(data)
            if f"{dotted}.{name}.{PROBE}: unknown key" in message:
                walk(path + [name], f"{dotted}.{name}", start)
            elif "not a scenario key" not in message:
                found.add(f"{dotted}.{name}")

    data = copy.deepcopy(base)
    data[PROBE] = {}
    for section in _known(_rejected(data)):
        if section in ("name", "description"):
            found.add(section)
        elif section == "obstacles":
            walk(["obstacles", 0], "obstacles[0]")
        elif section == "safe_areas":  # instead of [safe_area]: the paper's S as the first of them
            listed = copy.deepcopy(base)
            listed["safe_areas"] = [listed.pop("safe_area")]
            walk(["safe_areas", 0], "safe_areas[0]", listed)
        else:
            walk([section], section)
    return {key.replace("obstacles[0]", "obstacles").replace("safe_areas[0]", "safe_areas") for key in found}


def test_the_scenario_reference_lists_exactly_the_keys_the_loader_accepts():
    documented = {k.key for k in scenario_keys()}
    accepted = _accepted_keys()
    assert len(accepted) > 100
    assert documented == accepted, (sorted(documented - accepted), sorted(accepted - documented))
    # Every default the reference gives is one the loader takes (and keeps).
    for key in scenario_keys():
        if key.required or key.default is None or isinstance(key.default, str) and " " in key.default:
            continue
        data = paper_dict()
        *tables, name = key.key.split(".")
        table = data
        for part in tables:
            table = table.setdefault(part, {})
        table[name] = key.default
        sn.scenario_from_dict(data, f"default of {key.key}")


@pytest.fixture(scope="module")
def documents():
    return {str(p.relative_to(ROOT)): p.read_text() for p in quoted_numbers.documents()}


def test_every_quoted_number_and_table_is_what_the_code_gives(documents):
    problems = [p for path, text in documents.items() for p in quoted_numbers.stale(text, path)]
    assert not problems, "\n".join(problems) + "\n(python docs/quoted_numbers.py --write rewrites them)"
    used = {m[1] for text in documents.values() for m in quoted_numbers.NUMBER.finditer(text)}
    tables = {m[1] for text in documents.values() for m in quoted_numbers.TABLE.finditer(text)}
    assert used == set(quoted_numbers.QUANTITIES), set(quoted_numbers.QUANTITIES) ^ used  # none unused
    assert tables == set(quoted_numbers.TABLES)


def test_a_number_that_drifted_is_caught(documents):
    readme = documents["README.md"]
    quoted = quoted_numbers.QUANTITIES["cdc2019.t_final"]()
    drifted = readme.replace(f"<!--n:cdc2019.t_final-->{quoted}<!--/n-->", "<!--n:cdc2019.t_final-->412.70<!--/n-->")
    assert drifted != readme
    (problem,) = {p for p in quoted_numbers.stale(drifted, "README.md") if "cdc2019.t_final" in p}
    assert f"quoted '412.70', the code gives '{quoted}'" in problem
    page = documents["docs/campaigns.md"]
    row = next(line for line in page[page.index("<!--table:frontier-->"):].splitlines() if line.startswith("| 4 |"))
    cell = row.split("|")[2]
    table = page.replace(row, row.replace(f"|{cell}|", "| 0 (12b) |" if cell.strip() != "0 (12b)" else "| 12 |", 1), 1)
    assert table != page
    assert any("table frontier" in p for p in quoted_numbers.stale(table))
    assert quoted_numbers.rewrite(drifted) == readme  # --write puts it back
    # A marker that starts a line would end its paragraph (an HTML block): caught too.
    broken = readme.replace(" <!--n:cdc2019.t_final-->", "\n<!--n:cdc2019.t_final-->", 1)
    assert broken != readme and any("a line starts with a marker" in p for p in quoted_numbers.stale(broken))


def _recorded(name: str) -> list[dict]:
    with open(DOCS / "results" / f"{name}.csv", newline="") as f:
        return list(csv.DictReader(f))


RECORDED = sorted(p.stem for p in (DOCS / "results").glob("*.json"))


@pytest.mark.parametrize("name", RECORDED)
def test_recorded_results_are_todays_code(name):
    """The recorded results are of the bundled campaign as it is (its fingerprint: spec,
    seed, runs and version), every run of it, and a few runs done again give the same
    outcome and time: one of each outcome recorded, at most four."""
    campaign = load_campaign(BUNDLED_CAMPAIGNS / f"{name}.toml")
    meta = json.loads((DOCS / "results" / f"{name}.json").read_text())
    assert meta["fingerprint"] == campaign.fingerprint, f"campaigns/{name}.toml changed: {meta['command']} again"
    rows = {r["run_id"]: r for r in _recorded(name)}
    runs = {r["run_id"]: r for r in campaign.runs()}
    assert set(rows) == set(runs) and meta["runs"] == len(rows)
    chosen = {}
    for run_id, row in rows.items():
        chosen.setdefault(row["outcome"], run_id)
    again = execute_runs(campaign.spec(), [runs[i] for i in list(chosen.values())[:4]])
    for result in again:
        row = rows[result["run_id"]]
        assert (result["outcome"], round(result["t_final"], 2)) == (row["outcome"], float(row["t_final"])), \
            f"{name} {result['run_id']}: now {result['outcome']} at {result['t_final']:.2f} s, recorded " \
            f"{row['outcome']} at {row['t_final']} s: python docs/quoted_numbers.py --sweeps {name}"


ATTACKS = sorted(p.stem for p in (DOCS / "results" / "attacks").glob("*.json"))


@pytest.mark.parametrize("name", ATTACKS)
def test_recorded_attacks_are_todays_code(name):
    """A recorded attack search is of the bundled scenario as it is (its fingerprint: world,
    seed, generation size, choices, version), and its recorded candidates (one of each
    outcome) run again to exactly the recorded margin, the worst among them."""
    from stringnet.attack import attack_fingerprint, attack_spec, attack_target, evaluate

    meta = json.loads((DOCS / "results" / "attacks" / f"{name}.json").read_text())
    target = attack_target(name)
    assert meta["fingerprint"] == attack_fingerprint(target, meta["seed"], meta["popsize"]), \
        f"scenarios/{name}.toml or the search changed: {meta['command']} --out DIR, then --record DIR"
    worst = meta["summary"]["worst"]
    checks = meta["checks"] + [{"run_id": worst["run_id"], "x": worst["x"], "margin": worst["margin"],
                                "outcome": worst["outcome"]}]
    again = evaluate(attack_spec(target), [{"run_id": c["run_id"], "x": c["x"]} for c in checks])
    for check, row in zip(checks, again):
        assert (row["outcome"], row["margin"]) == (check["outcome"], check["margin"]), \
            f"{name} {check['run_id']}: now {row['outcome']}, margin {row['margin']}: {meta['command']} again"


def test_the_readme_picture_shows_todays_run():
    from PIL import Image

    import figures

    with Image.open(figures.README_PICTURE) as picture:
        shown = picture.text["stringnet-run"]
        assert picture.size[0] >= 600
    today = figures.shown(quoted_numbers.run("cdc2019"))
    assert json.loads(shown) == json.loads(today), "python docs/figures.py --readme draws it again"


def test_the_readme_is_a_short_guide_that_reaches_a_changed_scenario_early():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 250
    assert lines[2].startswith("![") and "docs/images/paths.png" in lines[2]  # a picture first
    first = "\n".join(lines[:80])
    for step in ("<!-- main-command -->", "<!-- test-command -->", "stringnet run cdc2019", "paths.png",
                 "overview.png", "metrics.png", "cp scenarios/cdc2019.toml mine.toml", "stringnet run mine.toml"):
        assert step in first, step
    for page in ("guide/run", "guide/scenarios", "guide/sweeps", "guide/fly", "guide/python", "reference/scenario-keys",
                 "reference/cli", "reference/api", "campaigns", "design", "development"):
        assert f"(docs/{page}.md)" in "\n".join(lines) and (DOCS / f"{page}.md").is_file(), page

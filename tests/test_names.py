"""Names a new user types: bundled scenarios and campaigns by name, `stringnet list`, and
a suggestion for every unknown or misspelt key; and the run of every bundled scenario
says nothing against the project's own files."""

import copy
import textwrap

import pytest

import stringnet as sn
from stringnet.campaign import CampaignError, load_campaign
from stringnet.cli import main
from stringnet.names import bundled_names
from stringnet.scenario import BUNDLED_SCENARIOS
from stringnet.campaign.spec import BUNDLED_CAMPAIGNS
from scenario_helpers import paper_dict

SCENARIOS = bundled_names(BUNDLED_SCENARIOS)


def load(mod):
    data = copy.deepcopy(paper_dict())
    mod(data)
    return sn.scenario_from_dict(data, "test.toml")


def rename(table: dict, old: str, new: str) -> None:
    table[new] = table.pop(old)


@pytest.mark.parametrize("mod, message", [
    # A misspelt required key: named as the key that is missing, and the look-alike given.
    (lambda d: rename(d["defenders"], "sensing_radius", "sensing_raduis"),
     "test.toml: defenders.sensing_radius: missing (required); sensing_raduis is given: a misspelling of sensing_radius?"),
    (lambda d: rename(d["simulation"], "duration", "duraton"),
     "simulation.duration: missing (required); duraton is given: a misspelling of duration?"),
    (lambda d: rename(d["safe_area"], "radius", "raduis"), "safe_area.radius: missing (required); raduis is given"),
    (lambda d: rename(d["obstacles"][0], "size", "sise"), "obstacles[0].size: missing (required); sise is given"),
    (lambda d: rename(d, "attackers", "atackers"), "atackers: unknown section (did you mean attackers? known:"),
    # A missing key with nothing like it given says only that.
    (lambda d: d["defenders"].pop("max_accel"), "defenders.max_accel: missing (required)$"),
    # An unknown key: the closest known ones first.
    (lambda d: d["attackers"].update(k_gaol=0.01), "attackers.k_gaol: unknown key (did you mean k_goal"),
    (lambda d: d["attackers"].update(defender={"potential": {"R_hta": 8}}),
     "attackers.defender.potential.R_hta: unknown key (did you mean R_hat? known: R_hat, R_tilde, mu, zeta)"),
    (lambda d: d["strategy"].update(rho_sm=100), "strategy.rho_sm: unknown key (did you mean rho_sn or "),
    (lambda d: d["protected_area"].update(centre=[0, 0]), "protected_area.centre: unknown key (did you mean center?"),
])
def test_a_misspelt_or_unknown_key_is_named_with_what_was_meant(mod, message):
    with pytest.raises(sn.ScenarioError) as err:
        load(mod)
    text = str(err.value)
    assert text.endswith(message[:-1]) if message.endswith("$") else message in text, text


def test_a_campaign_key_misspelt_is_named_with_what_was_meant(tmp_path):
    path = tmp_path / "c.toml"

    def refused(text: str) -> str:
        path.write_text(textwrap.dedent(text))
        with pytest.raises(CampaignError) as err:
            load_campaign(path)
        return str(err.value)

    head = '[campaign]\nname = "c"\nbase = "cdc2019"\nruns_per_cell = 1\nmaster_seed = 1\n'
    assert "campaign.master_seed: missing (required); master_sead is given: a misspelling of master_seed?" in refused(
        head.replace("master_seed", "master_sead") + "[grid]\nn_defenders = [5]\n")
    assert "perturb.heading: unknown key (did you mean heading_deg?" in refused(
        head + "[perturb]\nheading = 3.0\n[grid]\nn_defenders = [5]\n")
    assert "grid: unknown section" not in refused(head + "[grdi]\nn_defenders = [5]\n")
    assert "grdi: unknown section (did you mean grid?" in refused(head + "[grdi]\nn_defenders = [5]\n")
    assert 'grid.formation.c1: unknown parameter (did you mean formation.c0 or ' in refused(
        head + '[grid]\n"formation.c1" = [0.8]\n')
    assert "grid.speed_ration: unknown parameter (did you mean speed_ratio or " in refused(
        head + "[grid]\nspeed_ration = [1.0]\n")
    assert "field.n_attacker: unknown key (did you mean n_attackers" in refused(
        head + "[field]\nn_attacker = [3, 4]\n[grid]\nn_defenders = [5]\n")


def test_bundled_names_work_wherever_a_scenario_or_campaign_is_asked(capsys):
    assert main(["params", "copter"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"scenario: copter (bundled: {BUNDLED_SCENARIOS / 'copter.toml'})")
    assert main(["run", "cdc2091"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("stringnet run: cdc2091: no such file, and no such bundled scenario (did you mean cdc2019? "
                           f"bundled: {', '.join(SCENARIOS)})")
    assert main(["sweep", "frontire", "--out", "unused"]) == 2
    assert "frontire: no such bundled campaign (did you mean frontier? bundled: " in capsys.readouterr().err
    assert main(["sweep", "tiny"]) == 2
    assert f"tiny: no such bundled campaign (bundled: {', '.join(bundled_names(BUNDLED_CAMPAIGNS))})" in capsys.readouterr().err


def test_list_names_every_bundled_scenario_and_campaign(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert SCENARIOS and bundled_names(BUNDLED_CAMPAIGNS)
    for name in SCENARIOS:
        description = sn.inputs.read_toml(BUNDLED_SCENARIOS / f"{name}.toml", ValueError).get("description", "")
        assert f"  {name:18s} {description}" in out.splitlines()
    for name in bundled_names(BUNDLED_CAMPAIGNS):
        campaign = load_campaign(BUNDLED_CAMPAIGNS / f"{name}.toml")
        assert any(line.startswith(f"  {name:18s} {len(campaign.cells)} cells x {campaign.runs_per_cell} runs")
                   for line in out.splitlines()), name


@pytest.mark.parametrize("name", SCENARIOS)
def test_running_a_bundled_scenario_prints_no_warning(name, capsys):
    """A new user's first screens: nothing against the project's own files. A broken
    assumption that the scenario asks for on purpose (the authors' b_d) is one plain note
    that says what to change."""
    assert main(["run", name]) == 0
    out = capsys.readouterr().out
    assert "warning" not in out.lower(), out
    notes = [line for line in out.splitlines() if line.startswith("note: ")]
    scenario = sn.load_scenario(sn.bundled_scenario(name))
    derived = sn.derive(scenario)
    given_below_peak = scenario.strategy.tracking_bound is not None and derived.b_d < derived.b_d_peak
    # The authors' own 16 s gathering lead (authors.toml) is more than their world gives.
    lead_short = name == "authors"
    assert len(notes) == given_below_peak + lead_short
    if given_below_peak:
        assert f"({derived.b_d:g} m)" in notes[0] and 'tracking_bound = "peak"' in notes[0]
    if lead_short:
        assert "gathering_lead this scenario asks (16 s)" in notes[-1]


def test_other_broken_assumptions_stay_warnings():
    """The note is only for the value given on purpose: too few defenders is a warning."""
    from stringnet.cli import _split_warnings

    scenario = load(lambda d: d["defenders"].update(positions=d["defenders"]["positions"][:2]))
    notes, warnings = _split_warnings(scenario, sn.simulate(scenario, record=False).summary)
    assert any(w.startswith("fewer defenders (2) than N_d^min") for w in warnings)
    assert len(notes) == 1 and not any(w.startswith("the tracking bound") for w in warnings)

"""The safety filter on the defenders' inputs ([safety]; cpp/include/stringnet/safety.hpp)
and the drag models ([environment] drag_model)."""

import copy
import math

import numpy as np
import pytest

import stringnet as sn
from stringnet.inputs import read_toml
from stringnet.scenario import ScenarioError, scenario_from_dict


def paper():
    return read_toml(sn.bundled_scenario("cdc2019"), ScenarioError)


def straight_through_an_obstacle(filter_on: bool) -> dict:
    """The paper scenario with the paper's gathering (straight at the slots) and a
    200 m block between the defenders near P and their slots: the law flies defender 2
    into it 54 s in."""
    d = paper()
    d["obstacles"].append({"center": [300.0, 80.0], "size": [200.0, 200.0]})
    d.setdefault("strategy", {})["gathering_route"] = "direct"
    d["safety"] = {"filter": filter_on}
    d["simulation"]["duration"] = 250.0
    return d


def test_the_defaults_and_their_rules():
    p = sn.SafetyParams()
    assert (p.filter, p.rate, p.margin, p.braking) == (True, 2.0, 1.0, 0.7)
    assert (p.attacker_margin, p.herding_margin) == (0.25, 0.01)
    for bad, message in ((dict(rate=0.0), r"SafetyParams\.rate = 0: must be positive"),
                         (dict(herding_margin=-0.01), r"SafetyParams\.herding_margin = -0\.01: must be non-negative"),
                         (dict(margin=-1.0), r"SafetyParams\.margin = -1: must be non-negative"),
                         (dict(braking=1.5), r"SafetyParams\.braking = 1\.5: must be at most 1 \(all of u_md\)")):
        with pytest.raises(ValueError, match=message):
            sn.SafetyParams(**bad)


def test_a_scenario_file_turns_the_filter_off_by_name_and_a_bad_value_is_named():
    d = paper()
    assert scenario_from_dict(copy.deepcopy(d)).safety.filter is True
    d["safety"] = {"filter": False, "margin": 2.0}
    s = scenario_from_dict(copy.deepcopy(d))
    assert (s.safety.filter, s.safety.margin) == (False, 2.0)
    for table, message in (({"filter": 1}, r"safety\.filter: must be true or false, got 1"),
                           ({"filtre": True}, r"safety\.filtre: unknown key"),
                           ({"rate": -2.0}, r"safety\.rate = -2: must be positive")):
        d["safety"] = table
        with pytest.raises(ScenarioError, match=message):
            scenario_from_dict(copy.deepcopy(d), "x.toml")


def test_without_the_filter_the_law_flies_a_defender_into_an_obstacle_and_with_it_none():
    off = sn.simulate(scenario_from_dict(straight_through_an_obstacle(False)), record=False).summary
    assert off["outcome"] == "collision" and "within R_hat of obstacle 3" in off["reason"]
    assert off["safety_filter"] == {"on": False, "infeasible_steps": 0, "first_infeasible": None, "first_hazards": None}
    on = sn.simulate(scenario_from_dict(straight_through_an_obstacle(True))).summary
    assert on["outcome"] != "collision" and on["t_final"] > off["t_final"] + 100.0
    assert on["safety_filter"]["on"] and on["safety_filter"]["infeasible_steps"] == 0
    # The filter changed inputs while gathering only, and only there: a fraction per defender.
    gathering = on["saturation"]["gathering"]["filtered"]
    assert len(gathering) == 5 and max(gathering) > 0.0 and all(0.0 <= f <= 1.0 for f in gathering)
    assert max(on["saturation"]["idle"]["filtered"]) == 0.0


def test_the_filter_leaves_the_paper_scenario_as_it_was():
    # Its defenders never come near what the filter guards against: the same run step for step.
    d = paper()
    on = sn.simulate(scenario_from_dict(copy.deepcopy(d)))
    d["safety"] = {"filter": False}
    off = sn.simulate(scenario_from_dict(d))
    assert on.summary["outcome"] == off.summary["outcome"] == "herded"
    assert np.array_equal(on.defender_positions, off.defender_positions)
    assert all(max(v["filtered"]) == 0.0 for v in on.summary["saturation"].values())


def quadratic(d: dict) -> dict:
    # The authors' later model: C_d = 0.2 1/m, attackers 7.2 m/s^2 (6 m/s), defenders 22.14 (10.52 m/s).
    d["environment"] = {"drag": 0.2, "drag_model": "quadratic"}
    d["attackers"]["max_accel"] = 7.2
    d["defenders"]["max_accel"] = 22.14
    return d


def test_quadratic_drag_sets_the_top_speeds_and_theorem_2s_overshoot():
    s = scenario_from_dict(quadratic(paper()))
    assert s.params.environment.drag_model == sn.DragModel.quadratic
    d = sn.derive(s)
    assert d.v_ma == pytest.approx(6.0, rel=1e-12) and d.v_md == pytest.approx(math.sqrt(22.14 / 0.2), rel=1e-12)
    # rho_bar: the integral of v dv / (u + C v^2) up to the top speed, ln 2 / (2 C).
    assert d.rho_bar == pytest.approx(math.log(2) / 0.4, rel=1e-12)
    assert sn.herding_overshoot(d.u_md_h, s.params.environment) == d.rho_bar
    assert s.params.environment.top_speed(22.14) == pytest.approx(d.v_md, rel=1e-15)


def test_quadratic_drag_is_refused_with_the_exact_integrator_and_checked_for_stability():
    d = quadratic(paper())
    d["simulation"]["integrator"] = "exact"
    with pytest.raises(ScenarioError, match=r"simulation\.integrator = exact: only with environment\.drag_model = linear"):
        scenario_from_dict(copy.deepcopy(d))
    d["simulation"]["integrator"] = "rk4"
    d["environment"]["drag"] = 3000.0  # the linearised rate 2 sqrt(C u) = 515 1/s: rk4 needs dt < 0.0054
    with pytest.raises(ScenarioError, match=r"simulation\.dt = 0\.01: must be less than 2\.7853 / \(2 sqrt"):
        scenario_from_dict(copy.deepcopy(d))
    d["environment"] = {"drag": 0.2, "drag_model": "cubic"}
    with pytest.raises(ScenarioError, match=r"environment\.drag_model: must be one of linear, quadratic, got 'cubic'"):
        scenario_from_dict(d)


def test_the_integrate_binding_takes_the_drag_model():
    # One agent from rest under u along x: v(t) = sqrt(u / C) tanh(t sqrt(u C)).
    r, v = np.zeros((1, 2)), np.zeros((1, 2))
    u = np.array([[22.14, 0.0]])
    for _ in range(100):
        r, v = sn.integrate(sn.Integrator.rk4, 0.2, 0.01, r, v, u, drag_model=sn.DragModel.quadratic)
    assert v[0, 0] == pytest.approx(math.sqrt(22.14 / 0.2) * math.tanh(math.sqrt(22.14 * 0.2)), rel=1e-8)
    with pytest.raises(ValueError, match="method = exact: only with the linear drag"):
        sn.integrate(sn.Integrator.exact, 0.2, 0.01, r, v, u, drag_model=sn.DragModel.quadratic)


def test_the_paper_scenario_with_quadratic_drag_runs_to_an_outcome_with_finite_states():
    result = sn.simulate(scenario_from_dict(quadratic(paper())))
    assert result.summary["outcome"] in {"herded", "breached", "escaped", "timeout", "collision"}
    assert np.isfinite(result.defender_positions).all() and np.isfinite(result.attacker_velocities).all()
    speeds = np.linalg.norm(result.defender_velocities, axis=2)
    assert speeds.max() <= math.sqrt(22.14 / 0.2) + 1e-6  # from rest, never past the top speed

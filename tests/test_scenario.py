"""Scenario files: required keys, defaults by name, and clear errors."""

import math
import re
import tomllib
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified, paper_dict


def test_bundled_paper_scenario_loads_at_reference_scale():
    s = sn.load_scenario(sn.bundled_scenario())
    assert s.attacker_positions.shape == (4, 2) and s.defender_positions.shape == (5, 2)
    assert len(s.obstacles) >= 3
    assert s.params.attackers.radius == s.params.defenders.radius == 0.5
    assert s.protected_area.radius == 45.0
    assert s.simulation.dt == 0.01 and s.simulation.integrator == sn.Integrator.rk4
    start = np.linalg.norm(s.attacker_positions.mean(axis=0) - s.protected_area.center)
    assert 1000 < start < 2000


def test_every_parameter_is_overridable_by_name():
    def mod(d):
        d["attackers"]["k_goal"] = 0.02
        d["attackers"]["defender"] = {"potential": {"mu": 40.0}, "blend": {"lo": 60.0}}
        d["formation"] = {"c0": 0.8, "disturbance_bound": 9.0}
        d["finite_time"] = {"alpha_velocity": 0.8}
        d["herding"] = {"max_accel_herd": 5.0, "obstacle": {"clearance": 4.0}}
        d["strategy"] = {"b_close": 3.0, "tracking_bound": 40.0, "replan_period": 2.0}
        d["simulation"]["integrator"] = "exact"
        d["simulation"]["record_every"] = 10
    s = modified(mod)
    assert s.params.attackers.k_goal == 0.02
    assert s.params.attackers.defender.potential.mu == 40.0 and s.params.attackers.defender.blend.lo == 60.0
    assert s.params.attackers.defender.potential.R_hat == 8.4  # untouched siblings keep their defaults
    assert s.params.formation.c0 == 0.8 and s.params.formation.disturbance_bound == 9.0
    assert s.params.finite_time.alpha_velocity == 0.8
    assert s.params.herding.max_accel_herd == 5.0 and s.params.herding.obstacle.clearance == 4.0
    assert s.strategy.b_close == 3.0 and s.strategy.tracking_bound == 40.0 and s.strategy.replan_period == 2.0
    assert s.simulation.integrator == sn.Integrator.exact and s.simulation.record_every == 10
    assert sn.derive(s).b_d == 40.0


def _drop(section, key=None):
    def mod(d):
        if key is None:
            del d[section]
        else:
            del d[section][key]
    return mod


@pytest.mark.parametrize(
    "mod, message",
    [
        (_drop("simulation"), r"test\.toml: simulation: missing \(required\)"),
        (_drop("simulation", "dt"), r"test\.toml: simulation\.dt: missing"),
        (_drop("defenders", "sensing_radius"), r"defenders\.sensing_radius: missing"),
        (_drop("attackers", "max_accel"), r"attackers\.max_accel: missing"),
        (_drop("safe_area", "center"), r"safe_area\.center: missing"),
        (lambda d: d.update(extra={"a": 1}), r"test\.toml: extra: unknown section"),
        (lambda d: d["attackers"].update(speed=3), r"attackers\.speed: unknown key"),
        (lambda d: d["attackers"].update(defender={"potential": {"nu": 1}}), r"attackers\.defender\.potential\.nu: unknown key"),
        (lambda d: d["obstacles"][0].update(angle=3), r"obstacles\[0\]\.angle: unknown key"),
        (lambda d: d["environment"].update(drag=True), r"environment\.drag: must be a number, got bool True"),
        (lambda d: d["attackers"].update(radius="0.5"), r"attackers\.radius: must be a number, got str"),
        (lambda d: d["simulation"].update(dt=math.nan), r"simulation\.dt: must be finite, got nan"),
        (lambda d: d["safe_area"].update(radius=math.inf), r"safe_area\.radius: must be finite, got inf"),
        (lambda d: d["defenders"].update(radius=-0.5), r"defenders\.radius = -0\.5: must be positive"),
        (lambda d: d["attackers"].update(radius=-1.0), r"attackers\.radius = -1: must be positive"),
        (lambda d: d["protected_area"].update(radius=0.0), r"protected_area\.radius = 0: must be positive"),
        (lambda d: d["obstacles"][1].update(size=[-3.0, 4.0]), r"obstacles\[1\]\.size\[0\]: must be positive"),
        (lambda d: d["simulation"].update(integrator="leapfrog"), r"simulation\.integrator: must be one of rk4, euler, exact"),
        (lambda d: d["obstacles"].append({"center": [0.0, 60.0], "size": [40.0, 40.0]}),
         r"obstacles\[3\]: must not overlap the protected area"),
        (lambda d: d["obstacles"].append({"center": [-500.0, 1110.0], "size": [40.0, 40.0]}),
         r"obstacles\[3\]: must not overlap the safe area"),
        (lambda d: d["attackers"].update(velocities=[[0.0, 0.0]]), r"attackers\.velocities: must have one row per position"),
        (lambda d: d["defenders"].update(positions=[[0.0, 100.0]]), r"defenders\.positions: must list at least two defenders"),
        (lambda d: d["defenders"].update(radius=0.7), r"defenders\.radius = 0\.7: must be at most attackers\.radius"),
        (lambda d: d.update(strategy={"rho_sn": 60.0}), r"strategy\.rho_sn = 60: must be greater than rho_ac \+ b_d"),
        (lambda d: d.update(strategy={"rho_df_g": 100.0}), r"strategy\.rho_df_g = 100: must be greater than protected_area\.radius \+ d_ac_max"),
        (lambda d: d.update(finite_time={"alpha_velocity": 1.5}), r"finite_time\.alpha_velocity = 1\.5: must be in the open interval"),
        # Values beyond what a double, the core's integers or a planar world in metres hold.
        (lambda d: d["simulation"].update(dt=10**400), r"simulation\.dt: must be finite, got an integer of 401 digits"),
        (lambda d: d["simulation"].update(record_every=2**31), r"simulation\.record_every: must be at most 2\^31 - 1, got 2147483648"),
        (lambda d: d.setdefault("sensing", {}).update(seed=2**64), r"sensing\.seed: must be at most 2\^64 - 1, got 18446744073709551616"),
        (lambda d: d["attackers"]["positions"].__setitem__(0, [1e200, 0.0]),
         r"attackers\.positions\[0\]\[0\] = 1e\+200: must be within \+- the world's extent \(10000000\)"),
        (lambda d: d["obstacles"][0].update(size=[1e8, 10.0]), r"obstacles\[0\]\.size\[0\] = 100000000: must be within \+- the world's extent \(10000000\)"),
        # Beyond the integrator's stability for the drag (C_d dt = 3 > 2.785 for rk4, 2.5 > 2 for euler).
        (lambda d: d["environment"].update(drag=300.0),
         r"simulation\.dt = 0\.01: must be less than 2\.7853 / environment\.drag \(rk4's stability limit for the drag\) \(0\.009284"),
        (lambda d: (d["environment"].update(drag=250.0), d["simulation"].update(integrator="euler")),
         r"simulation\.dt = 0\.01: must be less than 2 / environment\.drag \(euler's stability limit for the drag\) \(0\.008\)"),
    ],
)
def test_bad_scenarios_raise_value_error_naming_file_key_and_rule(mod, message):
    with pytest.raises(ValueError, match=message):
        modified(mod)


def test_the_exact_integrator_takes_any_drag_and_the_others_up_to_their_limit():
    stiff = modified(lambda d: (d["environment"].update(drag=300.0), d["simulation"].update(integrator="exact")))
    assert stiff.params.environment.drag == 300.0
    # Just inside rk4's limit: C_d dt = 2.78 < 2.7853.
    assert modified(lambda d: d["environment"].update(drag=278.0)).simulation.dt == 0.01


def test_bad_file_exits_2_with_one_line(tmp_path):
    text = sn.bundled_scenario().read_text().replace("drag = 1.5", "drag = true")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    proc = subprocess.run([sys.executable, "-m", "stringnet", "run", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert f"{bad}: environment.drag: must be a number, got bool True" in proc.stderr
    missing = subprocess.run([sys.executable, "-m", "stringnet", "params", str(tmp_path / "none.toml")], capture_output=True, text=True)
    assert missing.returncode == 2 and "no such file" in missing.stderr
    (tmp_path / "broken.toml").write_text("[simulation\n")
    broken = subprocess.run([sys.executable, "-m", "stringnet", "run", str(tmp_path / "broken.toml")], capture_output=True, text=True)
    assert broken.returncode == 2 and "not valid TOML" in broken.stderr and "Traceback" not in broken.stderr


def test_assumptions_broken_are_warnings_not_errors():
    few = modified(lambda d: d["defenders"].update(positions=d["defenders"]["positions"][:3]))
    warnings = sn.broken_assumptions(few, sn.derive(few))
    assert any("fewer defenders (3) than N_d^min = 5" in w for w in warnings)
    slow = modified(lambda d: (d["defenders"].update(max_accel=6.0), d.update(herding={"max_accel_herd": 4.0})))
    assert any("defenders are not faster than the attackers" in w for w in sn.broken_assumptions(slow, sn.derive(slow)))
    # A given rho_sn_max of 91.9 m shrinks the net to 91.9 - 15 = 76.9 m (a derived one
    # would leave S's rho_d out): rho_sn + b_d + rho_d = 92.4 m, more than a 92 m S holds.
    tight = modified(lambda d: (d["safe_area"].update(radius=92.0), d["strategy"].update(rho_sn_max=91.9)))
    assert any(w.startswith("the safe area (radius 92 m) cannot hold the net with b_d to spare (rho_sn + b_d + rho_d = 92.4 m)")
               for w in sn.broken_assumptions(tight, sn.derive(tight)))
    paper = sn.load_scenario(sn.bundled_scenario())
    # The one assumption the paper scenario breaks on purpose: the practical tracking bound.
    assert sn.broken_assumptions(paper, sn.derive(paper)) == ["the tracking bound b_d = 15 m is below the formation's worst-case tracking error 19.8 m (Theorem 1's bound: 106.4 m)"]


@pytest.mark.parametrize(
    "mod, reason",
    [
        (lambda d: d["attackers"]["positions"].__setitem__(0, [1150.0, 520.0]), "attacker 0 inside the safety contour of obstacle 0"),
        (lambda d: d["attackers"]["positions"].__setitem__(1, [1503.0, 422.0]), "attackers 0 and 1"),
        (lambda d: d["defenders"]["positions"].__setitem__(1, [60.0, -40.0]), "defenders 0 and 1"),  # coincident
    ],
)
def test_a_start_in_collision_is_a_collision_at_t_0_and_a_warning(mod, reason):
    s = modified(mod)  # valid input: not an error
    assert any(w == f"the start state is a collision: {reason}" for w in sn.broken_assumptions(s, sn.derive(s)))
    summary = sn.simulate(s).summary
    assert (summary["outcome"], summary["t_final"], summary["steps"]) == ("collision", 0.0, 0)
    assert summary["reason"] == f"{reason} at the start"


def test_a_scenario_chooses_the_tracking_bound_by_rule_or_by_value():
    d = sn.derive(sn.load_scenario(sn.bundled_scenario()))
    f = sn.load_scenario(sn.bundled_scenario()).params.formation
    # 2 u_ma = 18 m/s^2 through e'' + k2 e' + k1 e = g: poles -0.5 +- 1.118i, so the
    # impulse response's half-periods shrink by q = exp(-0.5 pi / 1.118) = 0.2456 and
    # b_d = 18 (1 + q) / ((1 - q) 1.5) = 19.80 m.
    q = math.exp(-0.5 * math.pi / math.sqrt(f.k_sn_position - 0.25))
    assert d.b_d_peak == pytest.approx(18 * (1 + q) / ((1 - q) * 1.5), rel=1e-12) == pytest.approx(19.804, abs=1e-3)
    def by(**strategy):
        def mod(data):
            del data["strategy"]["tracking_bound"]
            data["strategy"].update(strategy)
        return mod


    by_rule = {}
    for rule in ("peak", "theorem"):
        s = modified(by(tracking_bound=rule))
        assert s.strategy.tracking_rule == getattr(sn.TrackingRule, rule) and s.strategy.tracking_bound is None
        by_rule[rule] = sn.derive(s)
    assert by_rule["peak"].b_d == pytest.approx(d.b_d_peak) and by_rule["theorem"].b_d == pytest.approx(d.b_d_theorem)
    # rho_sn and N_d^min follow the bound in use; both bounds stay reported. With 19.8 m the
    # rule's 42 + 19.8 + 20 = 81.8 m exceeds rho_sn_max - b_d = 94.5 - 19.8 = 74.7 m and
    # shrinks to it; with 106 m no net fits (N_d^min = 0): the tightest net that holds the
    # swarm, rho_ac + b_d + b_close.
    peak, theorem = by_rule["peak"], by_rule["theorem"]
    assert peak.rho_sn == pytest.approx(peak.rho_sn_max - peak.b_d) == pytest.approx(74.696, abs=1e-3)
    assert peak.n_d_min == sn.minimum_defenders(peak.rho_ac, peak.b_d, peak.rho_sn_max)
    assert theorem.rho_sn == pytest.approx(theorem.rho_ac + theorem.b_d + theorem.b_close) and theorem.n_d_min == 0
    for dd in by_rule.values():
        assert (dd.b_d_peak, dd.b_d_theorem) == pytest.approx((d.b_d_peak, d.b_d_theorem))
    s = modified(by())
    assert s.strategy.tracking_rule == sn.TrackingRule.peak  # the default
    assert not any("tracking bound" in w for w in sn.broken_assumptions(s, sn.derive(s)))
    with pytest.raises(ValueError, match=r"strategy\.tracking_bound: must be a number \[m\] or one of peak, theorem, got 'lyapunov'"):
        modified(by(tracking_bound="lyapunov"))
    with pytest.raises(ValueError, match=r"strategy\.tracking_bound: must be a number \[m\] or one of peak, theorem, got True"):
        modified(by(tracking_bound=True))
    with pytest.raises(ValueError, match=r"strategy\.tracking_rule: not a scenario key: name the rule in tracking_bound"):
        modified(by(tracking_rule="theorem"))


def test_a_derived_net_too_wide_for_the_route_shrinks_within_the_papers_interval():
    # The paper scenario's net is rho_ac + b_d + 20 = 42 + 15 + 20 = 77 m. A safe area of
    # 85 m carries at most rho_sn_max = 85 - rho_d = 84.5 m, so rho_sn <= 84.5 - 15 =
    # 69.5 m, still above rho_ac + b_d = 57 m: the net shrinks to 69.5 m and the
    # semicircle and epsilon with it.
    small = modified(lambda d: d["safe_area"].update(radius=85.0))
    d = sn.derive(small)
    assert d.rho_sn_max == pytest.approx(84.5) and d.rho_sn == pytest.approx(69.5)
    assert d.rho_ac + d.b_d < d.rho_sn <= d.rho_sn_max - d.b_d + 1e-9
    assert d.rho_df_s == d.rho_sn and d.epsilon == pytest.approx(69.5 - 8.4)
    assert not any("exceeds rho_sn_max - b_d" in w for w in sn.broken_assumptions(small, d))
    # 70 m: 69.5 - 15 = 54.5 < 57, no net fits: the tightest net that holds the swarm,
    # 42 + 15 + 5 = 62 m, and what that gives up is said; S cannot hold even that net with
    # b_d to spare (62 + 15 + 0.5 > 70): the run's goal is contained.
    tiny = modified(lambda d: d["safe_area"].update(radius=70.0))
    d = sn.derive(tiny)
    assert d.rho_sn == pytest.approx(62.0) and d.n_d_min == 0
    assert any("exceeds rho_sn_max - b_d" in w for w in sn.broken_assumptions(tiny, d))
    given_up = sn.given_up(tiny, d)
    assert len(given_up) == 2 and given_up[0].startswith("no rho_sn fits") and "contained" in given_up[1]
    assert not sn.safe_area_holds_net(tiny, d) and sn.safe_area_holds_net(small, sn.derive(small))
    # A given rho_sn is never changed: beyond rho_sn_max - b_d it is a guarantee given up,
    # said; against a given rho_sn_max too, an error.
    wide = modified(lambda d: (d["safe_area"].update(radius=85.0), d["strategy"].update(rho_sn=77.0)))
    assert sn.derive(wide).rho_sn == 77.0 and "wider than rho_sn_max - b_d" in sn.given_up(wide, sn.derive(wide))[0]
    with pytest.raises(ValueError, match=r"strategy\.rho_sn = 77: must be at most rho_sn_max - b_d"):
        modified(lambda d: d["strategy"].update(rho_sn=77.0, rho_sn_max=80.0))


def test_derived_parameters_follow_their_documented_rules():
    s = sn.load_scenario(sn.bundled_scenario())
    d = sn.derive(s)
    p = s.params
    pos = s.attacker_positions
    spread = np.linalg.norm(pos - pos.mean(axis=0), axis=1).max()
    aa = p.attackers.neighbor.potential
    lattice = 0.5 * (aa.R_hat + aa.R_tilde) * math.sqrt(len(pos))
    assert d.rho_ac == pytest.approx(max(spread, lattice) + aa.R_hat)
    tb = sn.tracking_error_bound(p.formation.k_sn_position, p.formation.k_sn_velocity, 2 * p.attackers.max_accel, p.formation.c0)
    assert d.b_d_theorem == pytest.approx(tb.bound)
    assert d.b_d == s.strategy.tracking_bound == 15.0  # the scenario's practical bound is the one in use
    assert d.rho_sn == pytest.approx(d.rho_ac + d.b_d + p.formation.connectivity.blend.hi)
    assert d.rho_ac + d.b_d < d.rho_sn <= d.rho_sn_max - d.b_d  # the paper's inequality
    assert d.rho_df_s == d.rho_sn and d.rho_df_g > s.protected_area.radius + d.d_ac_max
    assert d.u_md_h == pytest.approx(0.7 * p.attackers.max_accel)
    assert d.rho_bar == pytest.approx(sn.herding_overshoot(d.u_md_h, p.environment.drag))
    assert d.n_d_min == sn.minimum_defenders(d.rho_ac, d.b_d, d.rho_sn_max) <= len(s.defender_positions)
    assert d.v_ma == pytest.approx(6.0) and d.epsilon == pytest.approx(d.rho_df_s - p.attackers.defender.potential.R_hat)
    assert set(d.as_dict()) >= {"rho_ac", "rho_sn", "rho_sn_max", "rho_df_g", "rho_df_s", "d_ac_max", "b_d", "n_d_min"}
    # The virtual agent's contours keep the net's footprint (Theorem 2's overshoot included) and the margin.
    assert d.herd_clearance == pytest.approx(d.rho_sn + p.defenders.radius + d.rho_bar + p.herding.obstacle.clearance)
    assert d.rho_bar > 0


def test_rho_ac_is_the_swarms_spread_when_that_is_wider_than_its_lattice():
    """rho_ac = max(spread about the ACoM, (R^_aa + R~_aa) sqrt(N_a) / 2) + R^_aa: four
    attackers 60 m from their centre (the lattice of four is 36 m) take the spread."""
    def spread_out(d):
        c = np.mean(d["attackers"]["positions"], axis=0)
        d["attackers"]["positions"] = [[c[0] - 60, c[1]], [c[0] + 60, c[1]], [c[0], c[1] - 60], [c[0], c[1] + 60]]
    s = modified(spread_out)
    aa = s.params.attackers.neighbor.potential
    lattice = 0.5 * (aa.R_hat + aa.R_tilde) * math.sqrt(4)
    assert lattice < 60.0
    assert sn.derive(s).rho_ac == pytest.approx(60.0 + aa.R_hat)
    # Huddled closer than the lattice: the lattice.
    assert sn.derive(modified()).rho_ac == pytest.approx(lattice + aa.R_hat)


@pytest.mark.parametrize("rule", ["peak", "theorem", None])
def test_the_tracking_bound_named_by_its_rule_is_the_one_in_use(rule):
    """strategy.tracking_bound = "peak" (the default when unset) takes the worst case of the
    formation's error dynamics, "theorem" Theorem 1's bound; the two differ."""
    def named(d):
        if rule is None:
            del d["strategy"]["tracking_bound"]
        else:
            d["strategy"]["tracking_bound"] = rule
    s = modified(named)
    d = sn.derive(s)
    f, u_ma = s.params.formation, s.params.attackers.max_accel
    peak = sn.peak_tracking_error(f.k_sn_position, f.k_sn_velocity, f.disturbance(u_ma))
    theorem = sn.tracking_error_bound(f.k_sn_position, f.k_sn_velocity, f.disturbance(u_ma), f.c0).bound
    assert d.b_d_peak == pytest.approx(peak) and d.b_d_theorem == pytest.approx(theorem)
    assert abs(peak - theorem) > 1.0
    assert d.b_d == pytest.approx(theorem if rule == "theorem" else peak)


def test_scenario_objects_and_struct_bindings():
    s = sn.Scenario()
    assert isinstance(s.simulation, sn.SimulationParams) and isinstance(s.strategy, sn.StrategyParams)
    assert sn.StrategyParams().rho_ac is None  # derived unless given
    disc = sn.Disc([1.0, 2.0], 3.0)
    assert disc.radius == 3.0 and list(disc.center) == [1.0, 2.0]
    with pytest.raises(ValueError, match="SimulationParams.dt = 0: must be positive"):
        sn.SimulationParams(dt=0.0)
    with pytest.raises(ValueError, match="StrategyParams.b_close = -1"):
        sn.StrategyParams(b_close=-1.0)
    with pytest.raises(ValueError, match="attackers.positions: must list at least one attacker"):
        s.validate()
    with pytest.raises(sn.ScenarioError, match="nope: no such bundled scenario"):
        sn.bundled_scenario("nope")
    assert paper_dict()["name"] == "cdc2019"


def test_the_herding_input_bound_follows_slower_attackers():
    """3 attackers with max_accel 5 (a first scenario from the README) used to fail on a
    fixed u_md^h = 6.3 >= u_ma; the default is 0.7 u_ma, reported as derived."""
    def slow(d):
        d["attackers"]["max_accel"] = 5.0
        d["attackers"]["positions"] = d["attackers"]["positions"][:3]
        d["attackers"]["velocities"] = d["attackers"]["velocities"][:3]
    s = modified(slow)
    d = sn._core.derive(s)
    assert d.u_md_h == pytest.approx(3.5) and d.as_dict()["u_md_h"] == pytest.approx(3.5)
    assert d.rho_bar == pytest.approx(3.5 * (1 - np.log(2)) / s.params.environment.drag ** 2)
    # Given, it is checked against the attackers' bound.
    with pytest.raises(ValueError, match=r"herding\.max_accel_herd = 6\.3: must be less than .*attackers\.max_accel \(5\)"):
        modified(lambda data: (slow(data), data.update(herding={"max_accel_herd": 6.3})))


def test_a_huge_epsilon_or_a_tiny_gathering_step_never_exhausts_the_planner():
    """Found by tests/test_input_mutations.py: strategy.epsilon = 1e308 sampled the path every
    gathering_step up to epsilon (std::bad_alloc); a gathering step of 1e-9 m would never end."""
    clutter = tomllib.loads((Path(__file__).parents[1] / "scenarios" / "clutter.toml").read_text())
    clutter.setdefault("strategy", {})["epsilon"] = 1e308
    s = sn.scenario_from_dict(clutter, "clutter.toml")
    assert list(sn._core.broken_assumptions(s, sn.derive(s))) is not None
    with pytest.raises(ValueError, match=r"strategy\.gathering_step = 1e-09: must be at least 0\.1 m"):
        modified(lambda d: d.setdefault("strategy", {}).update(gathering_step=1e-9))


@pytest.mark.parametrize("drag, shown", [(1e-300, "9e+300"), (5e-324, "inf"), (0.005, "1800")])
def test_a_drag_that_makes_the_top_speed_unbounded_is_refused(drag, shown):
    """Found by tests/test_input_mutations.py: drag = 1e-300 hung the planner, 5e-324 gave an
    error naming no key (top speeds u / C_d past any drone's)."""
    with pytest.raises(ValueError, match=rf"test\.toml: attackers\.max_accel / environment\.drag \(the top speed\) = "
                                         rf"{re.escape(shown)}: must be "):
        modified(lambda d: d["environment"].update(drag=drag))


@pytest.mark.parametrize("accel, shown", [(1e-300, "6.666666667e-301"), (1e-9, "6.666666667e-10")])
def test_defenders_that_cannot_move_are_refused(accel, shown):
    """Found by tests/test_input_mutations.py: max_accel = 1e-9 hung the run, 1e-300 failed in
    the assignment naming no key (travel times past any double)."""
    with pytest.raises(ValueError, match=rf"defenders\.max_accel / environment\.drag \(the top speed\) = {re.escape(shown)}: "
                                         rf"must be at least 0\.001 m/s"):
        modified(lambda d: d["defenders"].update(max_accel=accel))


@pytest.mark.parametrize("bound", [1e7, 2147483648.0])
def test_a_huge_tracking_bound_runs_in_bounded_time_and_memory(bound):
    """Found by tests/test_input_mutations.py: a net trillions of metres across made the
    route checks sample without bound (a hang, or std::bad_alloc after 2 GB). It is a broken
    assumption, not an error, and the run ends."""
    s = modified(lambda d: d["strategy"].update(tracking_bound=bound))
    result = sn.simulate(s, record=False)
    assert result.summary["outcome"] in ("collision", "breached", "escaped", "timeout")
    assert result.summary["warnings"][0].startswith("no StringNet fits: rho_sn_max = 94.5 m is not above rho_ac + 2 b_d")

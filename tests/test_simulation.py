"""The closed loop end to end: the paper scenario, its variants, every outcome."""

import numpy as np
import pytest

import stringnet as sn
from stringnet.plot import net_snapshots
from scenario_helpers import modified, polygon_angles


@pytest.fixture(scope="module")
def paper():
    scenario = sn.load_scenario(sn.bundled_scenario())
    return scenario, sn.simulate(scenario)


def test_paper_scenario_is_herded_safely_with_phases_in_order(paper):
    scenario, result = paper
    s = result.summary
    assert s["outcome"] == "herded", s["reason"]
    assert all(v < 1 for v in s["max_ratios"].values()), s["max_ratios"]
    times = s["phase_times"]
    assert 0 < times["detected"] < times["gathered"] < times["net_closed"] <= times["herded"] == s["t_final"]
    assert s["attackers_in_safe_area"] == 4 and s["defenders_in_safe_area"] == 5
    assert s["warnings"] == ["the tracking bound b_d = 15 m is below the formation's worst-case tracking error 19.8 m (Theorem 1's bound: 106.4 m)"]
    # What the controllers achieve, against the 15 m the net is sized with.
    assert 0 < s["tracking_error"]["formation"] < 15 and 0 < s["tracking_error"]["herding"] < 15
    assert s["steps"] == len(result.time) - 1
    # The reference attackers keep off the barrier strings by themselves here: no contact,
    # though they come within a few centimetres of the string potential's R_hat.
    assert s["contacts"]["count"] == 0 and s["contacts"]["max_impulse_per_mass"] == [0.0] * 5
    assert scenario.params.attackers.string.potential.R_hat < s["contacts"]["closest_approach"] < 9.0


def test_data_behind_the_paths_figure(paper):
    scenario, result = paper
    ra, rd = result.attacker_positions, result.defender_positions
    # Every attacker and defender ends wholly inside S, the attackers inside the closed net, and no
    # attacker ever entered P.
    S = scenario.safe_area
    assert np.all(np.linalg.norm(ra[-1] - S.center, axis=1) + scenario.params.attackers.radius <= S.radius)
    assert np.all(np.linalg.norm(rd[-1] - S.center, axis=1) + scenario.params.defenders.radius <= S.radius)
    assert np.all(np.linalg.norm(ra - scenario.protected_area.center, axis=2) > scenario.protected_area.radius)
    assert result.strings[-1].all()
    roles = result.summary["roles"]
    polygon = rd[-1][roles]
    from matplotlib.path import Path

    assert Path(polygon).contains_points(ra[-1]).all()
    # The net is drawn closed at the last snapshot and open before the formation.
    snaps = net_snapshots(result)
    assert result.strings[snaps[-1]].all() and not result.strings[snaps[0]].all()
    # The flock passed an obstacle with its beta-agent terms active (sigma > 0: closer to the contour
    # than the term's upper blending distance).
    term = scenario.params.attackers.obstacle
    assert term.blend_over == sn.ObstacleBlend.distance
    zones = [sn.Superellipse.around(o, term.clearance) for o in scenario.obstacles]
    points = ra.reshape(-1, 2)
    active = [np.any(np.linalg.norm(points - z.project(points)[0], axis=1) < term.distance_blend.hi) for z in zones]
    assert any(active)
    # The phases follow each other in order: idle, gathering, formation, herding.
    assert np.all(np.diff(result.phase.astype(int)) >= 0) and set(np.unique(result.phase)) == {0, 1, 2, 3}


def test_data_behind_the_metrics_figure(paper):
    scenario, result = paper
    assert result.ratios.shape == (len(result.time), 6) and sn.RATIO_NAMES[5] == "as"
    assert np.all(np.isfinite(result.ratios)) and result.ratios.max() < 1
    np.testing.assert_allclose(result.ratios.max(axis=0), list(result.summary["max_ratios"].values()))
    # Inputs are bounded by each side's own limit.
    assert result.attacker_control_norms.max() <= scenario.params.attackers.max_accel * (1 + 1e-12)
    assert result.defender_control_norms.max() <= scenario.params.defenders.max_accel * (1 + 1e-12)
    for name in result.ARRAYS:
        a = getattr(result, name)
        assert len(a) == len(result.time)
        if a.dtype.kind == "f":
            assert np.all(np.isfinite(a)), name
    # Delta_a^a recomputed independently from the positions.
    ra = result.attacker_positions
    d = np.linalg.norm(ra[:, :, None] - ra[:, None, :], axis=3) + np.eye(ra.shape[1])[None] * 1e9
    np.testing.assert_allclose(result.ratios[:, 2], scenario.params.attackers.neighbor.potential.R_hat / d.min(axis=(1, 2)),
                               rtol=1e-12)
    # Delta_a^s, barrier strings: rho_a over each attacker's distance to the nearest string, the
    # strings rebuilt from the recorded edges and roles. A step is judged with the strings it
    # started with: those recorded at the step before (strings form between steps).
    assert scenario.strings.model == sn.StringModel.barrier and sn.StringsParams().model == sn.StringModel.barrier
    roles = result.summary["roles"]
    nd = len(roles)
    expected = np.zeros(len(result.time))
    for k in range(1, len(result.time)):
        for e in np.flatnonzero(result.strings[k - 1]):
            p, q = result.defender_positions[k, roles[e]], result.defender_positions[k, roles[(e + 1) % nd]]
            t = np.clip((ra[k] - p) @ (q - p) / ((q - p) @ (q - p)), 0.0, 1.0)
            dist = np.linalg.norm(ra[k] - (p + t[:, None] * (q - p)), axis=1)
            expected[k] = max(expected[k], (scenario.params.attackers.radius / dist).max())
    np.testing.assert_allclose(result.ratios[:, 5], expected, rtol=1e-9)


def test_two_runs_are_bit_identical():
    scenario = sn.load_scenario(sn.bundled_scenario())
    a, b = sn.simulate(scenario), sn.simulate(scenario)
    for name in a.ARRAYS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.summary["t_final"] == b.summary["t_final"]


def test_twenty_seeded_variants_are_herded():
    base = sn.load_scenario(sn.bundled_scenario())
    outcomes = []
    for seed in range(20):
        variant = sn.seeded_variant(base, seed, acom_radius=200.0, heading_deg=30.0)
        shift = np.linalg.norm(variant.attacker_positions.mean(axis=0) - base.attacker_positions.mean(axis=0))
        assert shift <= 200.0
        summary, _ = sn.run(variant, False)
        outcomes.append((seed, summary["outcome"], summary["reason"]))
        assert max(summary["max_ratios"].values()) < 1
    assert all(o == "herded" for _, o, _ in outcomes), outcomes


def _outcome(mod):
    scenario = modified(mod)
    result = sn.simulate(scenario, record=False)
    return result.summary


def test_too_few_defenders_lose_the_swarm():
    s = _outcome(lambda d: d["defenders"].update(positions=d["defenders"]["positions"][:2]))
    # Two defenders' "net" is two strings between the same two defenders: it encloses nothing,
    # so when it closes every attacker is outside it, attacker 0 first in the order judged.
    assert (s["outcome"], s["reason"]) == ("escaped", "attacker 0 was outside the net when it closed"), s
    assert s["t_final"] == pytest.approx(s["phase_times"]["net_closed"] + 0.01)  # judged the step after it closed
    assert any("fewer defenders (2) than N_d^min" in w for w in s["warnings"])


def test_slow_defenders_never_close_the_net():
    """Defenders a third as quick as the attackers hold the swarm off P with the open net but
    cannot close round it: the supervisor plans the closing again and again (said in the
    timeline), and the run ends in a timeout, warned of up front."""
    s = _outcome(lambda d: (d["defenders"].update(max_accel=3.0), d.update(herding={"max_accel_herd": 2.0})))
    assert s["outcome"] == "timeout" and s["phase_times"]["net_closed"] is None
    assert sum("the net did not close" in r["why"] for r in s["replans"]) >= 3
    assert any("defenders are not faster than the attackers" in w for w in s["warnings"])


def test_attackers_that_barely_fear_strings_escape_sensed_strings_and_press_on_barriers():
    timid = {"potential": {"mu": 0.05}}  # a tenth of the reference's fear
    s = _outcome(lambda d: (d["attackers"].update(string=timid), d.update(strings={"model": "sensed"})))
    assert s["outcome"] == "escaped" and "crossed the string" in s["reason"]
    assert s["phase_times"]["gathered"] is not None and s["contacts"]["count"] == 0
    s = _outcome(lambda d: d["attackers"].update(string=timid))
    assert s["outcome"] == "herded", s["reason"]
    contacts = s["contacts"]
    assert contacts["count"] >= 1 and contacts["max_normal_speed"] > 0 and max(contacts["max_impulse_per_mass"]) > 0
    assert contacts["closest_approach"] == pytest.approx(0.5)  # held at rho_a: in contact, never through
    assert s["max_ratios"]["as"] == pytest.approx(1.0)


def test_weak_obstacle_avoidance_is_a_collision():
    def mod(d):
        d["attackers"]["obstacle"] = {"potential": {"mu": 0.01, "zeta": 0.0}}
        d["attackers"]["positions"] = [[1400, 250], [1430, 270], [1410, 215], [1445, 235]]
        d["attackers"]["velocities"] = [[-6, 0]] * 4
    s = _outcome(mod)
    assert s["outcome"] == "collision" and "obstacle" in s["reason"]
    assert all(np.isfinite(v) for v in s["max_ratios"].values())


def test_a_short_duration_is_a_timeout():
    s = _outcome(lambda d: d["simulation"].update(duration=120.0))
    assert s["outcome"] == "timeout" and s["t_final"] == pytest.approx(120.0)


def test_stepping_by_hand_matches_run():
    scenario = modified(lambda d: d["simulation"].update(duration=60.0))
    sim = sn.Simulator(scenario)
    while sim.step():
        pass
    result = sn.simulate(scenario)
    assert sim.outcome == result.summary["outcome"] == "timeout"
    np.testing.assert_array_equal(sim.attacker_positions, result.attacker_positions[-1])
    np.testing.assert_array_equal(sim.defender_velocities, result.defender_velocities[-1])
    assert sim.phase == sn.Phase.gathering and sim.time == pytest.approx(60.0)
    np.testing.assert_array_equal(sim.attacker_velocities, result.attacker_velocities[-1])
    np.testing.assert_array_equal(sim.defender_positions, result.defender_positions[-1])
    assert isinstance(sim.derived, sn.Derived)


def test_a_hand_stepped_run_reports_what_run_reports():
    # The bridge steps the loop itself and reports sim.summary(): it must be run()'s summary.
    scenario = sn.load_scenario(sn.bundled_scenario("copter"))
    sim = sn.Simulator(scenario)
    while sim.step():
        pass
    by_hand, whole = sim.summary(), sn.simulate(scenario).summary
    assert by_hand["outcome"] == whole["outcome"] == "herded"
    for key in ("t_final", "phase_times", "max_ratios", "attackers_in_safe_area", "reason"):
        assert by_hand[key] == whole[key], key
    assert by_hand["phase_times"]["herded"] == pytest.approx(by_hand["t_final"])


def test_integrators_agree_on_the_outcome():
    for method in ("exact", "euler"):
        s = _outcome(lambda d: d["simulation"].update(integrator=method))
        assert s["outcome"] == "herded", (method, s["reason"])


def test_a_drag_too_stiff_for_the_explicit_integrators_runs_with_the_exact_one():
    """C_d = 1000 (a terminal speed of u_max / 1000): rk4 is refused at dt 0.01 (C_d dt =
    10 > 2.785), the exact zero-order hold runs, nobody gets anywhere, and it ends a
    timeout with finite states rather than an error from inside the defence."""
    def stiff(integrator):
        def edit(d):
            d["environment"]["drag"] = 1000.0
            d["simulation"].update(integrator=integrator, duration=60.0)
        return edit
    with pytest.raises(ValueError, match=r"simulation\.dt = 0\.01: must be less than 2\.7853 / environment\.drag"):
        modified(stiff("rk4"))
    result = sn.simulate(modified(stiff("exact")))
    assert result.summary["outcome"] == "timeout" and np.isfinite(result.attacker_positions).all()
    # Every agent creeps at most at its terminal speed, u_max / C_d.
    assert np.abs(result.defender_velocities).max() <= modified().params.defenders.max_accel / 1000.0 + 1e-9


def test_run_batch_equals_single_runs_and_reports_errors():
    base = sn.load_scenario(sn.bundled_scenario())
    variants = [sn.seeded_variant(base, seed) for seed in range(4)]
    batch = sn.run_batch(variants, threads=2)
    for v, b in zip(variants, batch):
        single, _ = sn.run(v, False)
        assert b["outcome"] == single["outcome"] and b["t_final"] == single["t_final"]
        assert b["max_ratios"] == single["max_ratios"]
    broken = sn.Scenario()  # no attackers: its run raises inside the batch
    out = sn.run_batch([variants[0], broken], threads=2)
    assert out[0]["outcome"] == batch[0]["outcome"]
    assert out[1]["outcome"] is None and "at least one attacker" in out[1]["error"]
    with pytest.raises(ValueError, match="threads"):
        sn.run_batch(variants, threads=0)


def test_sensing_noise_is_seeded_and_changes_what_the_defenders_see():
    def noisy(seed, sigma=8.0):
        return modified(lambda d: d.update(sensing={"position_noise": sigma, "velocity_noise": 0.5, "seed": seed}))
    a1, a2, b = sn.simulate(noisy(1)), sn.simulate(noisy(1)), sn.simulate(noisy(2))
    assert np.array_equal(a1.acom, a2.acom) and np.array_equal(a1.defender_positions, a2.defender_positions)
    assert not np.array_equal(a1.acom, b.acom)
    scenario = modified()
    exact = sn.simulate(scenario)

    def all_sensed(result):  # steps with every attacker in Z_d^s (the last step is judged, not sensed)
        inside = np.linalg.norm(result.attacker_positions - scenario.protected_area.center, axis=2) <= scenario.sensing_radius
        mask = inside.all(axis=1)
        mask[-1] = False
        return mask

    m = all_sensed(a1)
    error = np.linalg.norm(a1.acom[m] - a1.attacker_positions[m].mean(axis=1), axis=1)
    assert 0 < np.median(error) < 3 * 8.0 / np.sqrt(4)  # the mean of 4 noisy positions
    m = all_sensed(exact)
    np.testing.assert_allclose(exact.acom[m], exact.attacker_positions[m].mean(axis=1), rtol=0, atol=1e-9)
    params = sn.SensingParams(position_noise=1.0, seed=3)
    assert params.velocity_noise == 0.0
    with pytest.raises(ValueError, match="position_noise = -1: must be non-negative"):
        sn.SensingParams(position_noise=-1.0)


def test_with_the_swarm_coasting_the_net_closes_on_its_arc_references_with_no_lag():
    """Formation along arcs (eq. def_control2 with the arcs' acceleration fed forward): with
    the ACoM not accelerating (the swarm made to coast at its velocity from the formation's
    start) the error obeys e'' = -k2 e' - k1 e with no forcing. Each arc's reference starts
    where its defender is, so the only error is the free response to the defenders' velocity
    mismatch dv = v_d - v_ac at the start: |e(t)| = |dv| h(t), h the impulse response
    exp(-a t) sin(w t) / w (a = k2 / 2, w^2 = k1 - a^2), at most |dv| max h."""
    scenario = sn.load_scenario(sn.bundled_scenario())
    f = scenario.params.formation
    a = f.k_sn_velocity / 2
    w = np.sqrt(f.k_sn_position - a * a)
    t = np.linspace(0.0, 20.0, 200001)
    peak = np.max(np.exp(-a * t) * np.sin(w * t) / w)
    sim = sn.Simulator(scenario)
    while sim.phase != sn.Phase.formation:
        assert sim.step()
    r0 = sim.attacker_positions.copy()
    v_ac = sim.attacker_velocities.mean(axis=0)
    dv = np.linalg.norm(sim.defender_velocities - v_ac, axis=1).max()
    assert dv > 1.0  # the defenders wait in their slots while the swarm comes on: a real transient
    t0 = sim.time
    while sim.phase == sn.Phase.formation:
        sim.set_attackers(r0 + v_ac * (sim.time - t0), np.tile(v_ac, (len(r0), 1)))
        assert sim.step()
    assert sim.phase == sn.Phase.herding and sim.summary()["phase_times"]["net_closed"] is not None
    assert sim.summary()["tracking_error"]["formation"] <= peak * dv + 0.05


def test_herding_defenders_settle_on_their_places_and_stay_there():
    """Herding (eq. def_control1 with the virtual agent's acceleration fed forward), the
    paper's rigid formation (strategy.face_p_share = 0: no turn toward P): the
    finite-time tracker brings each defender onto its place round the virtual agent in
    finite time, and then it stays there whatever the virtual agent does (braking at
    route_braking, turning round the route's corners): to within a millimetre (the
    integration) from 20 s into herding on. A lag would show at once: holding a 0.03 m/s^2
    deceleration takes k1 |e|^alpha1 = 0.03, |e| = 5 mm."""
    scenario = modified(lambda d: d["strategy"].update(face_p_share=0.0))
    r = sn.simulate(scenario)
    s = r.summary
    roles = s["roles"]
    n = len(roles)
    herding = np.flatnonzero(r.phase == sn.Phase.herding.value)
    angles = polygon_angles(s["path_heading"] - np.pi / 2, n)
    places = s["derived"]["rho_sn"] * np.column_stack([np.cos(angles), np.sin(angles)])
    error = np.linalg.norm(r.defender_positions[herding][:, roles] - r.virtual_agent[herding][:, None, :] - places,
                           axis=2).max(axis=1)
    since = r.time[herding] - r.time[herding[0]]
    assert since[-1] > 100.0 and error[since < 5.0].max() > 0.1  # it does have an error to remove at first
    assert error[since >= 20.0].max() < 1e-3


def test_herded_by_the_papers_law_the_net_goes_round_p_to_a_safe_area_behind_it():
    """S moved behind P, herding by eq. def_des_control3 alone (no route): the straight way
    from where herding starts to r_s crosses P's footprint circle (radius rho_p + rho_sn +
    rho_d + rho_bar, Theorem 2's), and the virtual agent's P term takes it round: it never
    enters that circle, so the net and its overshoot never reach P."""
    def behind(d):
        d["safe_area"]["center"] = [-1000.0, -200.0]
        d["strategy"]["herding_route"] = "direct"
    scenario = modified(behind)
    r = sn.simulate(scenario)
    s = r.summary
    assert s["outcome"] == "herded", s["reason"]
    d = s["derived"]
    footprint = scenario.protected_area.radius + d["rho_sn"] + scenario.params.defenders.radius + d["rho_bar"]
    p = np.asarray(scenario.protected_area.center)
    herding = r.phase == sn.Phase.herding.value
    va = r.virtual_agent[herding]
    start, goal = va[0], np.asarray(scenario.safe_area.center)
    along = np.clip(np.dot(p - start, goal - start) / np.dot(goal - start, goal - start), 0.0, 1.0)
    assert np.linalg.norm(start + along * (goal - start) - p) < 0.5 * footprint  # straight on would cross it
    assert (np.linalg.norm(va - p, axis=1) - footprint).min() > 0.0


def test_the_herding_net_turns_a_string_toward_p_and_keeps_its_shape(paper):
    """By default (strategy.face_p_share) the herding polygon turns so that the middle of a
    string, not a defender, faces P (the attackers, pulled toward P, slide along the
    strings to the net's point nearest P), its places moving round the virtual agent at
    no more than face_p_share v_md. The formation stays a regular polygon of radius rho_sn
    round the virtual agent (the turn's velocity and centripetal acceleration fed
    forward: within 5 cm from 20 s on), and at the end P's bearing from the net's centre
    is within 2 degrees of a string's middle."""
    scenario, r = paper
    s = r.summary
    roles = s["roles"]
    n = len(roles)
    herding = np.flatnonzero(r.phase == sn.Phase.herding.value)
    since = r.time[herding] - r.time[herding[0]]
    arms = r.defender_positions[herding][:, roles] - r.virtual_agent[herding][:, None, :]
    late = since >= 20.0
    rho_sn = s["derived"]["rho_sn"]
    assert np.abs(np.linalg.norm(arms[late], axis=2) - rho_sn).max() < 0.05
    angles = np.arctan2(arms[..., 1], arms[..., 0])
    spacing = np.angle(np.exp(1j * (np.roll(angles, -1, axis=1) - angles)))
    assert np.abs(np.abs(spacing[late]) - 2 * np.pi / n).max() < 0.05 / rho_sn
    # At the end: P's bearing against the string middles (between consecutive places).
    end = arms[-1]
    middles = np.angle(np.exp(1j * angles[-1]) + np.exp(1j * np.roll(angles[-1], -1)))
    to_p = np.asarray(scenario.protected_area.center) - r.virtual_agent[herding][-1]
    bearing = np.arctan2(to_p[1], to_p[0])
    assert np.degrees(np.abs(np.angle(np.exp(1j * (middles - bearing)))).min()) < 2.0
    # The paper's rigid net (face_p_share = 0) keeps the orientation it closed with: a
    # defender, not a string, is what faced P there at the end of this run.
    rigid = sn.simulate(modified(lambda d: d["strategy"].update(face_p_share=0.0)), record=True)
    h = np.flatnonzero(rigid.phase == sn.Phase.herding.value)
    a = rigid.defender_positions[h[-1]][rigid.summary["roles"]] - rigid.virtual_agent[h[-1]]
    ang = np.arctan2(a[:, 1], a[:, 0])
    mid = np.angle(np.exp(1j * ang) + np.exp(1j * np.roll(ang, -1)))
    to_p = np.asarray(scenario.protected_area.center) - rigid.virtual_agent[h[-1]]
    assert np.degrees(np.abs(np.angle(np.exp(1j * (mid - np.arctan2(to_p[1], to_p[0]))))).min()) > 5.0

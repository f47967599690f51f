"""The mission clock against vehicles whose true clocks and delivery delays are known."""

import math
import random

import pytest

from bridge_helpers import ScriptedLink

from stringnet.bridge.clock import BASE_WINDOW, MissionClock

EPOCH = 11_000.0  # a host's monotonic clock reads hours, not zero: the estimates must not care


def fleet_run(speedup=10.0, boots=(0.0, 4.0, -2.5), seconds=6.0, period=0.005, seed=1, delay=None):
    """Every vehicle sends a fix every `period` wall seconds, stamped with its true time
    (speedup * (wall - its boot)), which arrives after a random delay. Returns the clock
    and, per check, (wall, mission time, true reference time)."""
    rng = random.Random(seed)
    delay = delay or (lambda: 0.0005 + rng.expovariate(1 / 0.003))  # 0.5 ms floor, 3 ms mean
    clock = MissionClock()
    inbox = []
    wall, checks = EPOCH, []
    while wall < EPOCH + seconds:
        for k, boot in enumerate(boots):
            inbox.append((wall + delay(), k, speedup * (wall - EPOCH - boot)))
        wall += period
        inbox.sort()
        while inbox and inbox[0][0] <= wall:
            w, k, t = inbox.pop(0)
            clock.observe(k, t, w, reference=k == 0)
        checks.append((wall, clock.now(wall), speedup * (wall - EPOCH - boots[0])))
    return clock, checks


def test_the_rate_offsets_and_mission_time_follow_the_true_clocks():
    speedup, boots = 10.0, (0.0, 4.0, -2.5)
    clock, checks = fleet_run(speedup, boots)
    assert clock.rate == pytest.approx(speedup, rel=1e-3)
    for k, boot in enumerate(boots):
        # Vehicle k's time plus its offset is the reference's time: offset = speedup * (boot_k - boot_0).
        assert clock.offset(k) == pytest.approx(speedup * (boot - boots[0]), abs=0.005)
    # Once measured, mission time trails the reference's true clock by about the smallest
    # delay (0.5 ms, 0.005 vehicle seconds) and never leads it by more than the rate's error.
    for wall, mission, true in checks[-200:]:
        assert -0.002 < true - mission < 0.01


def test_a_late_burst_from_the_reference_does_not_drag_the_clock_back():
    clock, checks = fleet_run()
    wall = checks[-1][0]
    before = clock.now(wall)
    # The reference's process was paused for 0.2 s: its fixes of that time arrive together now.
    for j in range(40):
        clock.observe(0, 10.0 * (wall - EPOCH - 0.2 + j * 0.005), wall + 0.001, reference=True)
    assert clock.now(wall + 0.001) >= before
    assert clock.now(wall + 0.001) == pytest.approx(10.0 * (wall + 0.001 - EPOCH), abs=0.02)


def test_the_age_is_the_time_since_the_last_fix_was_sent():
    clock, checks = fleet_run(seconds=3.0)
    wall = checks[-1][0]
    # Vehicle 2 sends nothing more; the reference goes on.
    for j in range(1, 101):
        w = wall + 0.005 * j
        clock.observe(0, 10.0 * (w - EPOCH), w, reference=True)
    sent = EPOCH - 2.5 + clock.tracks[2].newest_t / 10.0  # the wall time vehicle 2's last fix left it
    assert clock.age(2, wall + 0.5) == pytest.approx(10.0 * (wall + 0.5 - sent), abs=0.01)
    assert clock.age(0, wall + 0.5) == pytest.approx(0.0, abs=0.02)
    assert math.isinf(clock.age("never heard", wall))


def test_an_old_least_delayed_fix_is_forgotten_after_the_window():
    # A vehicle whose delivery gets slower for good (a congested link): the envelope
    # follows within BASE_WINDOW instead of holding on to the fast early fixes forever.
    clock = MissionClock()
    wall = EPOCH
    while wall < EPOCH + 3 * BASE_WINDOW:
        slow = 0.05 if wall > EPOCH + BASE_WINDOW else 0.0
        clock.observe(0, 10.0 * (wall - EPOCH), wall, reference=True)
        clock.observe(1, 10.0 * (wall - EPOCH - slow), wall)
        wall += 0.01
    assert clock.offset(1) == pytest.approx(10.0 * 0.05, abs=0.02)


def test_each_vehicle_has_its_own_rate():
    # SITL instances at one --speedup run at 9.86-10.0x: a vehicle 3 % slower than the
    # reference, its fixes on time, must not age.
    clock = MissionClock()
    wall, worst = EPOCH, 0.0
    while wall < EPOCH + 12.0:
        clock.observe(0, 10.0 * (wall - EPOCH), wall, reference=True)
        clock.observe(1, 9.7 * (wall - EPOCH), wall)
        worst = max(worst, clock.age(1, wall + 0.004))  # checked just before the next fix
        wall += 0.005
    assert clock.tracks[1].rate == pytest.approx(9.7, rel=1e-4)
    assert worst < 0.05


def test_mission_time_never_steps_back():
    # The reference's delivery gets 200 ms slower for good (2 s of its time at rate 10):
    # the rate fitted across the step sags, and when the last fast fix leaves the anchor
    # window the estimate drops by up to 0.3 s at once, more than the 0.1 s between two
    # checks. Mission time holds instead. (At 50 ms the drops hid inside that 0.1 s.)
    clock = MissionClock()
    wall, previous, drops = EPOCH, -math.inf, 0
    while wall < EPOCH + 3 * BASE_WINDOW:
        slow = 0.2 if wall > EPOCH + BASE_WINDOW else 0.0
        clock.observe(0, 10.0 * (wall - EPOCH - slow), wall, reference=True)
        drops += clock.tracks[0].estimate(wall, clock.rate) < previous
        now = clock.now(wall)
        assert now >= previous
        previous = now
        wall += 0.01
    assert drops >= 2  # the estimate did step back: the guard was needed
    assert clock.now(wall) == pytest.approx(10.0 * (wall - EPOCH - 0.2), abs=0.01)  # and it caught up


def test_a_reordered_fix_does_not_make_a_vehicle_younger_or_older():
    clock, checks = fleet_run(seconds=2.0)
    wall = checks[-1][0]
    before = clock.age(1, wall)
    clock.observe(1, clock.tracks[1].newest_t - 0.3, wall)  # an old fix, overtaken on the way
    assert clock.age(1, wall) == pytest.approx(before, abs=1e-9)


def test_a_reordered_fix_is_dropped_by_the_bridge_and_moves_no_state():
    """A GLOBAL_POSITION_INT overtaken on the way by a newer one: its position, velocity and
    stamp are older, so the vehicle keeps the newer fix's (and counts the drop)."""
    from stringnet import bundled_scenario
    from stringnet.bridge.runner import Bridge, BridgeConfig, Vehicle

    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    enc = mavlink.MAVLink(None)

    def fix(ms, north_cm_s, lat):
        return enc.global_position_int_encode(ms, lat, -837166000, 270000, 10000, north_cm_s, 0, 0, 65535)

    url = "udpout:127.0.0.1:9001"
    bridge = Bridge(BridgeConfig(scenario=bundled_scenario("copter"), defenders=[url] * 4))
    newer, older = fix(60_100, 300, 422936100), fix(60_050, 100, 422936050)
    link = ScriptedLink(url, [fix(60_000, 0, 422936000), newer, older])
    bridge.vehicles = [Vehicle(0, link)]
    bridge.reference = bridge.vehicles[0]
    bridge.pump()
    v = bridge.vehicles[0]
    assert v.boot_ms == 60_100 and v.position[0] == pytest.approx(42.2936100, abs=1e-9)
    assert v.velocity_ned[0] == pytest.approx(3.0) and v.fixes == [60.0, 60.1]
    assert (v.fixes_taken, v.reordered) == (2, 1)
    assert bridge.clock.tracks[("defender", 0)].newest_t == 60.1
    assert bridge.link_health()["links"]["defender 0"]["reordered_fixes"] == 1


def paused_run(jump, silence=0.2, rate=10.0, period=0.01):
    """A vehicle on time at `rate` for 3 s, then nothing for `silence` wall seconds, then its
    next fix stamped `jump` vehicle seconds after its last: the clock's track."""
    clock = MissionClock()
    wall = EPOCH
    t = 0.0
    while wall < EPOCH + 3.0:
        clock.observe(0, t, wall, reference=True)
        wall += period
        t += rate * period
    last = t - rate * period
    wall += silence - period
    clock.observe(0, last + jump, wall, reference=True)
    return clock, wall


@pytest.mark.parametrize("jump, paused", [(0.1, True), (0.95, True), (1.05, False), (2.0, False)])
def test_a_clock_that_stood_still_is_told_by_half_the_rate_over_the_silence(jump, paused):
    # 0.2 s of silence at rate 10: a fix less than 1 s of vehicle time on is a clock that
    # stood still (re-anchored: fresh at once); more is a delayed link (its age shows it).
    clock, wall = paused_run(jump)
    track = clock.tracks[0]
    assert track.pauses == int(paused)
    if paused:
        assert clock.age(0, wall) == pytest.approx(0.0, abs=1e-9) and len(track.fixes) == 1
    else:
        assert clock.age(0, wall) == pytest.approx(2.0 - jump, abs=0.02)


def test_the_jump_is_measured_from_the_last_fix_and_a_short_silence_is_none():
    # (The fix before the last is a period further back: measured from it, 0.95 would be 1.05.)
    clock, _ = paused_run(0.95)
    assert clock.tracks[0].pauses == 1
    clock, _ = paused_run(0.0, silence=0.099)  # under PAUSED_CLOCK_WALL: no pause, whatever the stamp
    assert clock.tracks[0].pauses == 0
    clock, wall = paused_run(0.1)
    for k in range(1, 30):  # it goes on from its new line, then stands still again
        clock.observe(0, 0.1 + clock.tracks[0].newest_t, wall + 0.01 * k, reference=True)
    clock.observe(0, clock.tracks[0].newest_t + 0.1, wall + 0.29 + 0.2, reference=True)
    assert clock.tracks[0].pauses == 2


# The boundaries of a track's rules, each met exactly (binary-exact times), as the module
# states them: "or more", "over RATE_WINDOW", "while the window fills" (span under 2 s).
def _anchored_track():
    from stringnet.bridge.clock import Track

    track = Track()
    track.add(10.0, 100.0, 1.0)  # anchored at once; no rate yet (span 0)
    assert track.anchor == (100.0, 10.0) and track.rate is None
    return track


def test_a_silence_of_exactly_paused_clock_wall_may_be_a_pause():
    from stringnet.bridge.clock import PAUSED_CLOCK_WALL

    track = _anchored_track()
    track.add(10.0, 100.0 + PAUSED_CLOCK_WALL, 1.0, silence=PAUSED_CLOCK_WALL)  # the clock did not move
    assert track.pauses == 1


def test_a_clock_that_moved_exactly_half_the_rate_over_the_silence_did_not_stand_still():
    # "less than half": 0.0625 s of vehicle time over 0.125 s of silence at rate 1 is not less.
    track = _anchored_track()
    track.add(10.0625, 100.125, 1.0, silence=0.125)
    assert track.pauses == 0
    track.add(10.0625 + 0.0625 - 2.0 ** -20, 100.25, 1.0, silence=0.125)  # a hair less: it stood still
    assert track.pauses == 1


def test_a_fix_exactly_rate_window_old_stays_in_the_window():
    from stringnet.bridge.clock import RATE_WINDOW, Track

    track = Track()
    track.add(0.0, 0.0, 1.0)
    track.add(RATE_WINDOW, RATE_WINDOW, 1.0)
    assert [w for w, _ in track.fixes] == [0.0, RATE_WINDOW]
    track.add(RATE_WINDOW + 0.5, RATE_WINDOW + 0.5, 1.0)
    assert [w for w, _ in track.fixes] == [RATE_WINDOW, RATE_WINDOW + 0.5]


def test_the_rate_is_measured_from_a_span_of_exactly_rate_min_span():
    from stringnet.bridge.clock import RATE_MIN_SPAN, Track

    track = Track()
    track.add(0.0, 0.0, 1.0)
    track.add(0.5 * RATE_MIN_SPAN, 0.5 * RATE_MIN_SPAN, 1.0)
    assert track.rate is None  # too short a span
    track.add(2.0 * RATE_MIN_SPAN, RATE_MIN_SPAN, 1.0)  # span exactly RATE_MIN_SPAN: measured
    assert track.rate is not None and track.rate > 0


def test_once_the_span_reaches_two_seconds_the_fit_waits_refit_every():
    from stringnet.bridge.clock import REFIT_EVERY, Track

    track = Track()
    for k in range(8):  # walls 0, 0.25, ..., 1.75: span under 2 s, refit at every fix
        track.add(0.25 * k, 0.25 * k, 1.0)
        assert track.fitted_wall == 0.25 * k
    track.add(2.0, 2.0, 1.0)  # span exactly 2 s, 0.25 s since the last fit (< REFIT_EVERY): none
    assert track.fitted_wall == 1.75 and 2.0 - 1.75 <= REFIT_EVERY
    track.add(1.75 + REFIT_EVERY, 1.75 + REFIT_EVERY, 1.0)  # exactly REFIT_EVERY since: not yet
    assert track.fitted_wall == 1.75
    track.add(2.5, 2.5, 1.0)  # more than REFIT_EVERY: refitted
    assert track.fitted_wall == 2.5


def test_a_stamp_that_stands_or_goes_back_is_no_rate():
    from stringnet.bridge.clock import Track

    for stamps in ([5.0, 5.0, 5.0, 5.0], [5.0, 4.75, 4.5, 4.25]):  # slope 0, slope < 0
        track = Track()
        for k, t in enumerate(stamps):
            track.add(t, 0.25 * k, 1.0)
        assert track.rate is None, stamps


def test_a_fix_given_no_silence_is_never_a_pause():
    track = _anchored_track()
    track.add(10.0, 100.5, 1.0)  # the same stamp, but the caller said nothing of a silence
    assert track.pauses == 0

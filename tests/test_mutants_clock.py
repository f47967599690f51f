"""The mission clock before its first fix, on the host's clock, and at another rate than
SITL's: cases the mutation check (tests/mutation/run) found untested."""

import math
import time

import pytest

from stringnet.bridge.clock import REFIT_EVERY, MissionClock


def test_before_the_first_fix_mission_time_is_the_wall_clock_at_rate_one():
    clock = MissionClock()
    assert not clock.started and clock.rate == 1.0
    assert clock.now(2.0) == 2.0 and clock.now(8.5) == 8.5
    assert clock.age("defender 0", 3.0) == math.inf


def test_now_and_age_read_the_hosts_monotonic_clock_when_not_given_a_time():
    clock = MissionClock()
    wall = time.monotonic()
    for k in range(30):  # fixes 10 ms apart, stamped 100 s after boot onward, at rate 1
        clock.observe("reference", 100.0 + 0.01 * k, wall - 0.3 + 0.01 * k, reference=True)
    assert clock.started
    newest = wall - 0.01  # the wall time of the newest fix, stamped 100.29 s
    now, age = clock.now(), clock.age("reference")
    elapsed = time.monotonic() - newest
    # At rate 1 the clock runs on from that fix by the wall time since it: at most `elapsed`.
    assert 100.29 - 1e-9 <= now <= 100.29 + elapsed + 1e-9
    assert 0.0 <= age <= elapsed + 1e-9


def test_a_vehicle_at_half_speed_has_its_rate_measured():
    clock = MissionClock()
    for k in range(101):  # a second of wall time, half a second of vehicle time
        clock.observe("slow", 50.0 + 0.005 * k, 1000.0 + 0.01 * k, reference=True)
    assert clock.rate == pytest.approx(0.5, rel=1e-9)
    assert clock.now(1001.0 + 0.2) == pytest.approx(50.5 + 0.1, rel=1e-9)


def test_a_fix_less_delayed_than_the_anchor_becomes_the_anchor_at_once():
    """Between two refits (every REFIT_EVERY) a fix that arrives with less delay than the
    anchor's moves the anchor to itself: the reference's fixes came 0.1 s late for 3 s
    (mission time 1 s behind at rate 10), then one comes on time."""
    clock = MissionClock()
    wall = 5000.0
    while wall < 5003.0:
        clock.observe(0, 10.0 * (wall - 5000.1), wall, reference=True)
        wall += 0.01
    track = clock.tracks[0]
    assert clock.now(wall) == pytest.approx(10.0 * (wall - 5000.1), abs=1e-6)
    fitted = track.fitted_wall
    on_time = fitted + REFIT_EVERY / 5  # after the last fix, well before the next refit
    assert on_time > wall - 0.01
    clock.observe(0, 10.0 * (on_time - 5000.0), on_time, reference=True)
    assert track.fitted_wall == fitted and track.anchor == (on_time, 10.0 * (on_time - 5000.0))
    assert clock.now(on_time + 0.01) == pytest.approx(10.0 * (on_time + 0.01 - 5000.0), abs=1e-6)

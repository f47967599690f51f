"""The staleness failsafe on a scripted clock: real silence fires it, a host pause does not.

Vehicle 2 falls silent in most of these in the way a lost GPS does: its fixes stop while
its link still brings other traffic (`chatter`), which fires as soon as the staleness is
confirmed. A link wholly silent since its last fix (a dead vehicle, or a lock-step SITL
starved of CPU, whose own clock stops with it) fires only once silent STALE_SILENT_WALL."""

from types import SimpleNamespace

import math

import pytest

from stringnet import bundled_scenario
from stringnet.bridge import runner
from stringnet.bridge.runner import (GUIDED, PAUSE_WALL, STALE_CONFIRM_WALL, STALE_HARD_WALL, STALE_SILENT_WALL,
                                     Abort, Bridge, BridgeConfig, Vehicle)

SPEEDUP = 10.0  # vehicle seconds per wall second


class Host:
    """Wall time under the test's control; every vehicle's clock runs SPEEDUP times faster."""

    def __init__(self):
        self.wall = 11_000.0  # a monotonic clock hours after boot

    def monotonic(self):
        return self.wall


@pytest.fixture
def rig(monkeypatch):
    host = Host()
    monkeypatch.setattr(runner.time, "monotonic", host.monotonic)
    bridge = Bridge(BridgeConfig(scenario=bundled_scenario("copter"), defenders=[f"udpout:127.0.0.1:{p}" for p in
                                                                                 (9001, 9002, 9003, 9004)]))
    bridge.vehicles = [Vehicle(k, SimpleNamespace(url=f"udpout:127.0.0.1:{9001 + k}", loss=lambda: (0, 0),
                                                 dropped={}, cut_short=0, heard=-math.inf),
                               mode=GUIDED) for k in range(4)]
    bridge.reference = bridge.vehicles[0]

    def deliver(*indices, chatter=(2,), paused=0.0):
        """The vehicles named send a fix stamped with their vehicle time now (each booted
        at its own instant; `paused` vehicle seconds less, a clock that stood still that
        long), received at once; those in `chatter` send other traffic (no fix)."""
        for k in indices:
            bridge.vehicles[k].link.heard = host.wall
            bridge.clock.observe(("defender", k), host.wall * SPEEDUP - 7.0 * k - paused, host.wall, reference=k == 0)
        for k in chatter:
            bridge.vehicles[k].link.heard = max(bridge.vehicles[k].link.heard, host.wall)

    for _ in range(100):  # a second of fixes: the clock has its rate
        host.wall += 0.01
        deliver(0, 1, 2, 3)
    return host, bridge, deliver


def test_a_silent_vehicle_fires_once_the_staleness_has_lasted(rig):
    host, bridge, deliver = rig
    step = 0.005  # the bridge's loop checks every few milliseconds of wall time
    fired_at = None
    try:
        start = host.wall
        while host.wall < start + 1.0:
            host.wall += step
            deliver(0, 1, 3)  # vehicle 2 went silent at `start`
            bridge.check_failsafes()
    except Abort as exc:
        fired_at, lost = host.wall, exc.lost
    assert fired_at is not None and lost is bridge.vehicles[2]
    limit_wall = bridge.cfg.telemetry_timeout / SPEEDUP
    # It fires after the limit plus the confirmation, not before, and no later than a check after.
    assert limit_wall + STALE_CONFIRM_WALL <= fired_at - start <= limit_wall + STALE_CONFIRM_WALL + 2 * step
    assert bridge.vehicles[2].max_age > bridge.cfg.telemetry_timeout


def test_a_host_pause_does_not_fire_while_the_vehicles_catch_up(rig):
    host, bridge, deliver = rig
    for _ in range(20):
        host.wall += 0.005
        deliver(0, 1, 2, 3)
        bridge.check_failsafes()
    # The whole host pauses for 0.3 s (3 s of vehicle time): on waking, the reference
    # vehicle's burst arrives first and the others' a few milliseconds later.
    host.wall += 0.3
    deliver(0)
    bridge.check_failsafes()
    for _ in range(3):
        host.wall += 0.005
        deliver(0, 1)
        bridge.check_failsafes()
    host.wall += 0.005
    deliver(0, 1, 2, 3)
    bridge.check_failsafes()
    assert all(v.stale_since is None for v in bridge.vehicles)
    assert bridge.vehicles[2].max_age > bridge.cfg.telemetry_timeout  # reported, not acted on


def test_a_vehicle_still_silent_after_a_pause_fires(rig):
    host, bridge, deliver = rig
    host.wall += 0.3
    woke = host.wall
    deliver(0, 1, 3)
    bridge.check_failsafes()
    with pytest.raises(Abort) as exc:
        for _ in range(100):
            host.wall += 0.005
            deliver(0, 1, 3)
            bridge.check_failsafes()
    assert exc.value.lost is bridge.vehicles[2] and "telemetry" in exc.value.reason
    assert host.wall - woke >= STALE_CONFIRM_WALL


def test_the_link_health_is_reported(rig):
    host, bridge, deliver = rig
    host.wall += 0.05
    deliver(0, 1, 2)
    bridge.check_failsafes()
    health = bridge.link_health()["telemetry_max_age"]
    assert health["defender 0"] == 0.0 and health["defender 3"] == pytest.approx(0.5)


def test_a_mode_change_fires_at_once_whatever_the_staleness(rig):
    host, bridge, deliver = rig
    host.wall += 0.3  # everyone looks stale after a pause: the mode check must still run
    bridge.vehicles[3].mode = 5  # LOITER: a pilot took over
    with pytest.raises(Abort) as exc:
        bridge.check_failsafes()
    assert exc.value.lost is bridge.vehicles[3] and "left GUIDED for LOITER" in exc.value.reason


def silent_until_abort(host, bridge, deliver, step, limit=5.0):
    """Vehicle 2 falls silent now; the others go on. The wall time the failsafe took."""
    start = host.wall
    with pytest.raises(Abort) as exc:
        while host.wall < start + limit:
            host.wall += step
            deliver(0, 1, 3)
            bridge.check_failsafes()
    assert exc.value.lost is bridge.vehicles[2]
    return host.wall - start


def test_checks_far_apart_still_fire_soon(rig):
    # A loaded host: checks every 30 ms (under PAUSE_WALL), each one counts.
    host, bridge, deliver = rig
    took = silent_until_abort(host, bridge, deliver, 0.03)
    limit_wall = bridge.cfg.telemetry_timeout / SPEEDUP
    assert took <= limit_wall + 0.03 + STALE_CONFIRM_WALL + 0.03


def test_checks_that_all_look_like_pauses_fire_by_the_hard_limit(rig):
    host, bridge, deliver = rig
    step = PAUSE_WALL + 0.01
    took = silent_until_abort(host, bridge, deliver, step)
    limit_wall = bridge.cfg.telemetry_timeout / SPEEDUP
    assert STALE_HARD_WALL <= took - limit_wall <= STALE_HARD_WALL + 2 * step


def stale_then_paused(host, bridge, deliver):
    """Vehicle 2 falls silent and is stale for 30 ms of reading (under STALE_CONFIRM_WALL);
    then the host pauses for 0.3 s and, on waking, its burst is not in yet. The wall time
    the bridge woke at."""
    limit_wall = bridge.cfg.telemetry_timeout / SPEEDUP
    start = host.wall
    while host.wall < start + limit_wall + 0.03:
        host.wall += 0.005
        deliver(0, 1, 3)
        bridge.check_failsafes()
    assert bridge.vehicles[2].stale_since is not None
    assert STALE_CONFIRM_WALL - 0.03 > 0.005 and 0.3 >= PAUSE_WALL
    host.wall += 0.3
    deliver(0, 1, 3)
    bridge.check_failsafes()  # would have fired had the pause counted
    return host.wall


def test_a_pause_while_already_stale_is_not_counted(rig):
    host, bridge, deliver = rig
    stale_then_paused(host, bridge, deliver)
    host.wall += 0.005
    deliver(0, 1, 2, 3)  # it arrives
    bridge.check_failsafes()
    assert bridge.vehicles[2].stale_since is None


def test_a_pause_while_already_stale_starts_the_count_again(rig):
    # The 30 ms read before the pause are forgotten: a vehicle still silent after it fires
    # only once a whole STALE_CONFIRM_WALL has been read since the bridge woke (a count
    # frozen over the pause would fire 20 ms after waking).
    host, bridge, deliver = rig
    woke = stale_then_paused(host, bridge, deliver)
    assert bridge.vehicles[2].stale_reading == 0.0
    step = 0.005
    with pytest.raises(Abort) as exc:
        while host.wall < woke + 1.0:
            host.wall += step
            deliver(0, 1, 3)
            bridge.check_failsafes()
    assert exc.value.lost is bridge.vehicles[2]
    assert STALE_CONFIRM_WALL <= host.wall - woke <= STALE_CONFIRM_WALL + 2 * step


def test_a_wholly_silent_link_fires_once_silent_for_stale_silent_wall(rig):
    host, bridge, deliver = rig
    step, start = 0.005, host.wall
    with pytest.raises(Abort) as exc:
        while host.wall < start + 2.0:
            host.wall += step
            deliver(0, 1, 3, chatter=())  # vehicle 2 sends nothing at all from `start`
            bridge.check_failsafes()
    limit_wall = bridge.cfg.telemetry_timeout / SPEEDUP
    assert exc.value.lost is bridge.vehicles[2] and limit_wall + STALE_CONFIRM_WALL < STALE_SILENT_WALL
    assert STALE_SILENT_WALL <= host.wall - start <= STALE_SILENT_WALL + 2 * step


def test_a_lock_step_vehicle_whose_clock_stood_still_is_not_stale_when_it_resumes(rig):
    """A starved lock-step SITL: 0.3 s of wall time without a fix (under STALE_SILENT_WALL),
    then its fixes go on from its last stamp, 3 s of vehicle time behind its line. It flew
    nothing meanwhile: once it speaks again it is fresh (its line re-anchored), not stale
    for the rest of the anchor window."""
    host, bridge, deliver = rig
    start = host.wall
    while host.wall < start + 0.3:
        host.wall += 0.005
        deliver(0, 1, 3, chatter=())
        bridge.check_failsafes()
    paused = 0.3 * SPEEDUP
    for _ in range(400):  # 2 s on
        host.wall += 0.005
        deliver(0, 1, 3, chatter=())
        deliver(2, chatter=(), paused=paused)
        bridge.check_failsafes()
    assert bridge.clock.age(("defender", 2), host.wall) < 0.1
    assert bridge.link_health()["links"]["defender 2"]["clock_pauses"] == 1  # said in summary.json
    assert bridge.link_health()["links"]["defender 1"]["clock_pauses"] == 0

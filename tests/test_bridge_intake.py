"""What the bridge takes from its links (issue 22, findings 2, 3, 5, 6 and 10), without a
network: vehicles scripted with in-memory MAVLink encoders (tests/bridge_helpers.py), and
real Links on loopback where the link itself decides.

- mode and armed state come from the vehicle's autopilot alone, never from a companion
  computer's HEARTBEAT on the same system;
- a fix the vehicle cannot have flown (off the globe, outside the scenario's world, faster
  than it flies, farther from its last fix than it can have gone) is dropped and counted,
  and IMPLAUSIBLE_LIMIT of them in a row are a failsafe naming the vehicle;
- a parameter arriving in flight that gives less than the scenario needs is a failsafe;
- the scenario is the one read and checked at start, whatever happens to its file;
- one flooded link cannot keep the bridge from reading the others."""

import socket
import time

import numpy as np
import pytest

from bridge_helpers import ScriptedLink, vehicle_mav

import stringnet as sn
from stringnet.bridge import frames, link as linkmod
from stringnet.bridge.link import Link
from stringnet.bridge.runner import GUIDED, IMPLAUSIBLE_LIMIT, Abort, Bridge, BridgeConfig, Vehicle
from pymavlink.dialects.v20 import ardupilotmega as mavlink

COPTER = sn.bundled_scenario("copter")
URLS = [f"udpout:127.0.0.1:{9001 + k}" for k in range(4)]
HOME = (42.2936, -83.7166, 270.0)
ARMED = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def autopilot_heartbeat(mav, mode=GUIDED):
    return mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, ARMED, mode,
                                mavlink.MAV_STATE_ACTIVE)


def companion_heartbeat(mav):
    """What a companion computer on the vehicle sends (mode 0 would read as STABILIZE)."""
    return mav.heartbeat_encode(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID, 0, 0,
                                mavlink.MAV_STATE_ACTIVE)


def fix(mav, t, east=0.0, north=0.0, v_north=0.0, v_east=0.0, latlon=None):
    """GLOBAL_POSITION_INT at vehicle time t [s], `east`/`north` metres from HOME."""
    lat, lon, alt = frames.enu_to_geodetic([east, north, 10.0], HOME) if latlon is None else (*latlon, HOME[2])
    return mav.global_position_int_encode(int(round(t * 1000)), int(round(lat * 1e7)), int(round(lon * 1e7)),
                                          int(round(alt * 1000)), 10000, int(round(v_north * 100)),
                                          int(round(v_east * 100)), 0, 65535)


def one_vehicle(messages):
    bridge = Bridge(BridgeConfig(scenario=COPTER, defenders=URLS))
    v = Vehicle(0, ScriptedLink(URLS[0], messages), sysid=1, mode=GUIDED)
    v.params = {"WPNAV_SPEED": 1000.0, "WPNAV_ACCEL": 250.0, "PSC_JERK_XY": 5.0}
    bridge.vehicles = bridge.defenders = [v]
    bridge.attackers = []
    bridge.reference = v
    return bridge, v


def test_a_companion_computers_heartbeat_never_sets_the_mode():
    autopilot, companion = vehicle_mav(1, 1), vehicle_mav(1, 191)
    bridge, v = one_vehicle([autopilot_heartbeat(autopilot), fix(autopilot, 60.0), companion_heartbeat(companion)])
    bridge.pump()
    assert (v.mode, v.armed) == (GUIDED, True)
    bridge.check_failsafes()  # no "left GUIDED for STABILIZE (a pilot took over)"
    v.link.queue = [autopilot_heartbeat(autopilot, mode=5)]  # the autopilot itself: LOITER
    bridge.pump()
    with pytest.raises(Abort, match="left GUIDED for LOITER"):
        bridge.check_failsafes()


def udp_pair(sysid=1, component=1, signing_key=None):
    """A Link listening on loopback, bound to (sysid, component), and a vehicle-side sender."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    link = Link(f"udpin:127.0.0.1:{port}", signing_key=signing_key, sysid=sysid)
    link.component = component
    return link, port


def sender(port, sysid, component):
    from pymavlink import mavutil

    return mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=sysid, source_component=component,
                                      dialect="ardupilotmega")


def read_all(link, wait=0.1):
    time.sleep(wait)
    got = []
    while batch := link.read():
        got += batch
    return got


def test_a_link_bound_to_its_autopilot_drops_other_components_and_notes_them():
    link, port = udp_pair()
    companion, autopilot = sender(port, 1, 191), sender(port, 1, 1)
    try:
        companion.mav.send(companion_heartbeat(companion.mav))
        companion.mav.send(fix(companion.mav, 5.0))
        autopilot.mav.send(fix(autopilot.mav, 5.0))
        got = read_all(link)
        assert [(m.get_type(), m.get_srcComponent()) for m in got] == [("GLOBAL_POSITION_INT", 1)]
        assert link.components == {191: "MAV_TYPE_ONBOARD_CONTROLLER"} and link.dropped["other_components"] == 2
        assert link.others == set()  # a companion is no other autopilot
    finally:
        companion.close()
        autopilot.close()
        link.close()


def test_a_signed_link_drops_unsigned_input_from_its_own_system():
    key = b"k" * 32
    link, port = udp_pair(signing_key=key)
    unsigned, signed = sender(port, 1, 1), sender(port, 1, 1)
    signed.setup_signing(key, sign_outgoing=True)
    try:
        unsigned.mav.send(autopilot_heartbeat(unsigned.mav))
        unsigned.mav.send(fix(unsigned.mav, 5.0))
        assert read_all(link) == [] and link.dropped["bad_data"] >= 2
        signed.mav.send(fix(signed.mav, 5.1))
        assert [m.get_type() for m in read_all(link)] == ["GLOBAL_POSITION_INT"]
    finally:
        unsigned.close()
        signed.close()
        link.close()


def flown(mav, t0, seconds, v_north=2.0):
    """Fixes at 20 Hz of a vehicle flying north at v_north from HOME, from vehicle time t0."""
    return [fix(mav, t0 + k * 0.05, north=v_north * k * 0.05, v_north=v_north) for k in range(int(seconds * 20))]


@pytest.mark.parametrize("bad, why", [
    (dict(latlon=(90.0, 180.0)), "implausible fix dropped: "),  # the red team's: 4,723 km away
    (dict(north=10.0, v_north=327.0), "at 327.0 m/s, beyond the 20.0 m/s it can fly"),
    (dict(north=300.0, v_north=2.0), "m from its fix 0.05 s before, beyond the 11.0 m it can fly"),
    (dict(north=10.0, v_north=-15.0), "its velocity 17.0 m/s from its fix 0.05 s before, beyond the 3.2 m/s it can"),
])
def test_a_fix_the_vehicle_cannot_have_flown_is_dropped_and_a_run_of_them_is_a_failsafe(bad, why, capsys):
    mav = vehicle_mav(1, 1)
    good = flown(mav, 60.0, 1.0)
    bridge, v = one_vehicle(good)
    bridge.pump()
    before = (v.position, tuple(v.velocity_ned), v.boot_ms)
    t = 60.0 + len(good) * 0.05
    moved = {"north": 2.0 * (t - 60.0), "v_north": 2.0}
    v.link.queue = [fix(mav, t, **{**moved, **bad})]
    bridge.pump()
    assert (v.position, tuple(v.velocity_ned), v.boot_ms) == before  # not taken
    assert v.implausible == 1 and why in capsys.readouterr().out
    v.link.queue = [fix(mav, t + 0.05, north=moved["north"] + 0.1, v_north=2.0)]  # a good one: the run ends
    bridge.pump()
    assert v.boot_ms == int(round((t + 0.05) * 1000)) and v.implausible_run == 0
    assert bridge.link_health()["links"]["defender 0"]["implausible_fixes"] == 1
    v.link.queue = [fix(mav, t + 0.1 + 0.05 * k, **{**moved, **bad}) for k in range(IMPLAUSIBLE_LIMIT)]
    with pytest.raises(Abort) as exc:
        bridge.pump()
    assert exc.value.reason.startswith(f"defender 0 ({URLS[0]}): {IMPLAUSIBLE_LIMIT} implausible fixes in a row")
    assert exc.value.lost is v


def test_a_fix_outside_the_scenarios_world_is_implausible_once_the_mission_has_an_origin():
    mav = vehicle_mav(1, 1)
    bridge, v = one_vehicle(flown(mav, 60.0, 0.5))
    bridge.pump()
    bridge.origin_used = HOME
    far = bridge.world_radius + 50.0
    assert bridge.implausible(v, (60.5, *frames.enu_to_geodetic([0.0, far, 10.0], HOME), 0.0, 0.0, 0.0)) == \
        f"{far:.0f} m from the scenario's origin, beyond its world ({bridge.world_radius:.0f} m)"
    assert bridge.implausible(v, (60.5, *frames.enu_to_geodetic([0.0, 1.0, 10.0], HOME), 2.0, 0.0, 0.0)) is None


@pytest.mark.parametrize("name, value, short", [
    ("WPNAV_ACCEL", 50.0, "WPNAV_ACCEL gives 0.5 m/s^2, below the scenario's defenders.max_accel = 2.25 m/s^2"),
    ("WPNAV_SPEED", 20.0, "WPNAV_SPEED gives 0.2 m/s, below the scenario's defenders.max_accel / environment.drag "
                          "(the top speed) = 4.5 m/s"),
])
def test_a_parameter_in_flight_that_gives_less_than_the_scenario_needs_is_a_failsafe(name, value, short):
    bridge, v = one_vehicle([])
    bridge.flying = True
    enough = {"WPNAV_ACCEL": 300.0, "WPNAV_SPEED": 1200.0}[name]
    bridge.take_param(v, name, enough)  # taken
    assert v.params[name] == enough
    with pytest.raises(Abort) as exc:
        bridge.take_param(v, name, value)  # in ArduPilot's documented range, but too little
    assert exc.value.reason == f"defender 0 ({URLS[0]}): {short} (PARAM_VALUE in flight)" and exc.value.status == 3


def test_the_scenario_flown_is_the_one_read_and_checked_at_start(tmp_path):
    scenario = tmp_path / "copter.toml"
    text = COPTER.read_text()
    scenario.write_text(text)
    bridge = Bridge(BridgeConfig(scenario=scenario, defenders=URLS, rate=20.0))
    faster = text.replace("max_accel = 2.25", "max_accel = 25.0")  # faster than the vehicles checked
    assert faster != text
    scenario.write_text(faster)
    assert bridge.loop_scenario().params.defenders.max_accel == 2.25
    scenario.write_text("not TOML at all [")  # and then broken: nothing reads it again
    flown_ = bridge.loop_scenario()
    assert flown_.simulation.dt == pytest.approx(0.05) and bridge.scenario.simulation.dt != flown_.simulation.dt


def test_a_flooded_link_cannot_keep_the_bridge_from_reading_the_others():
    flooded, port0 = udp_pair(sysid=1)
    quiet, port1 = udp_pair(sysid=2)
    flood, vehicle2 = socket.socket(socket.AF_INET, socket.SOCK_DGRAM), sender(port1, 2, 1)
    bridge = Bridge(BridgeConfig(scenario=COPTER, defenders=URLS))
    bridge.vehicles = [Vehicle(0, flooded, sysid=1, mode=GUIDED), Vehicle(1, quiet, sysid=2, mode=GUIDED)]
    bridge.defenders, bridge.attackers, bridge.reference = bridge.vehicles, [], bridge.vehicles[0]
    try:
        packet = autopilot_heartbeat(vehicle_mav(1, 1)).pack(vehicle_mav(1, 1))
        for _ in range(3000):  # a flood waiting on link 0 (fewer than its socket holds)
            flood.sendto(packet, ("127.0.0.1", port0))
        vehicle2.mav.send(fix(vehicle2.mav, 7.0))
        time.sleep(0.1)
        got = bridge.pump()
        from_flooded = sum(1 for v, _ in got if v.index == 0)
        assert 0 < from_flooded <= linkmod.READ_PACKETS and flooded.cut_short == 1  # its share, the rest waits
        assert bridge.vehicles[1].fixes_taken == 1  # the other link was read in the same pump
        assert bridge.link_health()["links"]["defender 0"]["reads_cut_short"] == 1
    finally:
        flood.close()
        vehicle2.close()
        bridge.close()


def test_a_quadratic_drag_scenario_is_refused_before_any_link(tmp_path):
    # The setpoints predict the defender model in linear drag's closed form: a quadratic
    # scenario would be flown with the wrong model, so it is one line naming the key.
    scenario = tmp_path / "quadratic.toml"
    scenario.write_text(COPTER.read_text().replace("[environment]\n", '[environment]\ndrag_model = "quadratic"\n', 1))
    assert 'drag_model = "quadratic"' in scenario.read_text()
    from stringnet.bridge.link import BridgeInputError

    with pytest.raises(BridgeInputError, match=r'environment\.drag_model = "quadratic": the bridge flies the defender model '
                                               r'of linear drag only'):
        Bridge(BridgeConfig(scenario=scenario, defenders=URLS)).check_config()


def test_a_pump_reads_the_links_with_input_waiting_and_skips_the_idle_ones(monkeypatch):
    # ready(): one select() over the sockets. A link with a datagram waiting is read, an
    # idle one is not (reading it would find nothing), and one whose bytes already wait in
    # pymavlink's parser (a read cut short mid-datagram), which no select() shows, is read.
    busy, port0 = udp_pair(sysid=1)
    idle, _ = udp_pair(sysid=2)
    parsed, _ = udp_pair(sysid=3)
    vehicle1 = sender(port0, 1, 1)
    bridge = Bridge(BridgeConfig(scenario=COPTER, defenders=URLS))
    bridge.vehicles = [Vehicle(k, link, sysid=k + 1, mode=GUIDED) for k, link in enumerate((busy, idle, parsed))]
    bridge.defenders, bridge.attackers, bridge.reference = bridge.vehicles, [], bridge.vehicles[0]
    reads = []
    for v in bridge.vehicles:
        monkeypatch.setattr(v.link, "read", lambda link=v.link, read=v.link.read: reads.append(link) or read())
    try:
        vehicle1.mav.send(fix(vehicle1.mav, 7.0))
        two = fix(vehicle_mav(3, 1), 8.0).pack(vehicle_mav(3, 1)) * 2
        parsed.conn.mav.buf.extend(two)  # as if received and not yet parsed
        time.sleep(0.1)
        assert bridge.ready() == [bridge.vehicles[0], bridge.vehicles[2]]
        got = bridge.pump()
        assert reads == [busy, parsed]
        assert [v.index for v, _ in got] == [0, 2, 2]  # the fix from the socket, both parsed from the buffer
        assert bridge.vehicles[0].fixes_taken == 1 and bridge.vehicles[2].fixes_taken == 2
        reads.clear()
        assert bridge.pump() == [] and reads == []  # nothing waits anywhere: nothing is read
    finally:
        vehicle1.close()
        bridge.close()

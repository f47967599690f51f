"""The staleness failsafe's boundary, found untested by the mutation check
(tests/mutation/run): telemetry exactly --telemetry-timeout old is not stale."""

from types import SimpleNamespace

from stringnet import bundled_scenario
from stringnet.bridge import runner
from stringnet.bridge.runner import GUIDED, STALE_HARD_WALL, Bridge, BridgeConfig, Vehicle


def test_telemetry_exactly_as_old_as_the_timeout_never_fires(monkeypatch):
    wall = [11_000.0]
    monkeypatch.setattr(runner.time, "monotonic", lambda: wall[0])
    urls = [f"udpout:127.0.0.1:{9001 + k}" for k in range(4)]
    bridge = Bridge(BridgeConfig(scenario=bundled_scenario("copter"), defenders=urls))
    bridge.vehicles = [Vehicle(k, SimpleNamespace(url=url), mode=GUIDED) for k, url in enumerate(urls)]
    bridge.reference = bridge.vehicles[0]
    monkeypatch.setattr(bridge.clock, "age", lambda key, wall=None: bridge.cfg.telemetry_timeout)
    bridge.last_check_wall = wall[0]
    start = wall[0]
    while wall[0] < start + 2 * STALE_HARD_WALL:  # checks every 5 ms, past even the hard limit
        wall[0] += 0.005
        bridge.check_failsafes()
    assert all(v.stale_since is None and v.max_age == bridge.cfg.telemetry_timeout for v in bridge.vehicles)

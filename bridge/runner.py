"""``stringnet bridge``: fly a scenario's defenders on MAVLink vehicles.

Before any link opens (Bridge()): every option within OPTION_RANGES, every connection
string's address usable, the scenario read (once: the one flown is the one checked) and
checked as the loop steps it at the control rate, with every derived quantity finite, --out
writable and the tlog opened. Bad input there is one line and exit 2.

Pre-flight (per vehicle): an autopilot HEARTBEAT (not MAV_AUTOPILOT_INVALID) from the system
id the link is bound to (--sysids; with --sim the emulators' own; otherwise the first
autopilot HEARTBEAT's, and a link on which another autopilot also sends HEARTBEATs before
arming is refused at once), whose component the link is then bound to, distinct system ids,
GLOBAL_POSITION_INT at 20 Hz
through MAV_CMD_SET_MESSAGE_INTERVAL (ACK and measured rate checked), then, read with
PARAM_REQUEST_READ (repeated every second, within PARAM_DEADLINE), the GUIDED limits and
what the response model needs: WPNAV_SPEED, WPNAV_ACCEL, PSC_JERK_XY. Each value must be
finite and in ArduPilot's documented range, and the scenario's defenders must not need
more than the vehicle gives (defenders.max_accel against WPNAV_ACCEL, the top speed
max_accel / drag against WPNAV_SPEED); otherwise exit 2 before anything arms, one line
naming the vehicle, the parameter and the scenario key; a margin under THIN_MARGIN is a
warning. That takes about a second of vehicle time. Then GUIDED, arming retried until a
deadline of vehicle time, a takeoff right after each accepted arm, every defender at
altitude. There is no identification manoeuvre: the response is modelled from the
parameters (bridge/response.py). Each command is resent until its COMMAND_ACK, as often as
the loss counted on that vehicle's sequence numbers asks (command_attempts: 6 on a clean
link, 14 at 20 % loss). Every wait has its own bound and the whole pre-flight ends within
--preflight-timeout of wall time (exit 4 naming the wait).

Mission: the core steps the closed loop at the control rate on the vehicles' measured
states (the attackers are simulated and react to them); each defender's acceleration
becomes a velocity setpoint sent every period (stringnet.bridge.setpoints): by default
led by the ArduCopter response modelled from that vehicle's parameters (the prediction
over its delay, its jerk and acceleration limits), with --velocity-lag by a first-order
lag of that time constant instead. A used parameter that changes mid-flight (PARAM_VALUE)
is taken if valid and enough for the scenario; otherwise it is a failsafe. Each pump reads
every link within Link.read's bounds, so one flooded link cannot starve the others. Mode
and armed state come from the autopilot's HEARTBEAT alone. Every fix passes a plausibility
gate (Bridge.implausible: on the globe, in the scenario's world once the mission has its
origin, no faster than the vehicle flies, no farther from its last fix and no further from
its last velocity than its limits allow in the vehicle time between them); an implausible
fix is dropped and counted, IMPLAUSIBLE_LIMIT of them in a row are a failsafe.

One clock (stringnet.bridge.clock): mission time is the reference vehicle's time_boot_ms
(the first defender's), and each vehicle's telemetry age is measured in its own vehicle
time. Periods, staleness and deadlines count in vehicle time, so a SITL at --speedup K
works unchanged; a vehicle whose time goes back by more than 1 s has rebooted, and a fix
older than the newest one received (reordered on the way) is dropped.

Outputs: summary.json is `stringnet run`'s summary (stringnet.sim.simulate's keys, with
the warnings, the bridge's among them, and the derived parameters) for the loop that was
flown: its steps, its wall time, the defence's plan; and the link health: telemetry_max_age,
per vehicle `links` (packets received and lost, fixes taken and dropped as reordered or
implausible, setpoints sent, what the link dropped by kind and how often a read was cut
short at its bounds) and `control` (when the loop started in vehicle time, how long it ran,
the periods it skipped for falling behind, its latest step, the vehicles' speedup). A loop
that skips more than LATE_SHARE of its periods is warned of: the core's time then ran
behind the vehicles'. Each output is written whole or not at all; one that cannot be
written (a full disk) is a warning naming it, as is a tlog that cannot be written any more,
and neither ever keeps the safe stop from the vehicles. One line says what was written where.

Failsafes: telemetry older than the timeout, a vehicle leaving GUIDED (a pilot took
over), an invalid PARAM_VALUE of a used parameter or a lost link (a tcp: connection closed
or reset, any socket error; stringnet.bridge.link never reconnects, so a dead vehicle cannot
block the loop) ends the mission: that vehicle is never commanded again, every other defender gets
a zero-velocity setpoint at once, then the final action; the outcome is `aborted`, exit
status 3. Ctrl-C (130), SIGTERM (143) and any exception (after the traceback) stop the
same way: once an arm command has been sent, every failure ends in the safe stop, which
never raises. Staleness must last STALE_CONFIRM_WALL of wall time in which the bridge was
reading (a pause of its own, PAUSE_WALL or longer, starts the count again), or
STALE_HARD_WALL whatever happens: when the whole host pauses (a loaded VM), every process
wakes at once, and until each co-hosted SITL or emulator has sent what it owes, a healthy
vehicle looks stale. With real vehicles this delays the failsafe by 50 ms and a check.
"""

from __future__ import annotations

import copy
import json
import math
import os
import select
import signal
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mavlink

import stringnet as sn
from stringnet.outdir import prepare_output_dir, write_atomic

from . import frames, setpoints
from .clock import MissionClock
from .link import BridgeInputError, Link, LinkLost, TLog, check_address, check_url, is_autopilot, read_signing_key, unsigned_warning
from .response import BRIDGE_PARAMETERS, PARAMETERS, RESPONSES, ResponseParams
from .vehicle import BRAKE, GUIDED, LAND, LOITER, RTL

FINAL_ACTIONS = {"loiter": LOITER, "brake": BRAKE, "land": LAND, "rtl": RTL}
MODE_NAMES = {GUIDED: "GUIDED", LOITER: "LOITER", BRAKE: "BRAKE", LAND: "LAND", RTL: "RTL", 0: "STABILIZE"}
STALE_CONFIRM_WALL = 0.05  # wall seconds of reading a staleness must last before the failsafe fires
PAUSE_WALL = 0.05          # a wall gap between two checks this long: the bridge itself was paused
# Vehicle seconds between two reads of the links while the loop waits for its tick: ten a
# control period at 10 Hz whatever the speedup (2 ms of wall time at 5x, as before; 10 ms
# at 1x, where polling every 2 ms made the idle reads most of the loop's work).
POLL_VEHICLE = 0.01
STALE_HARD_WALL = 1.0      # wall seconds after which a staleness fires whatever the pauses
STALE_SILENT_WALL = 0.5    # wall seconds a link silent since its last fix must have been so before its staleness fires
DEFAULT_ORIGIN = (42.2936, -83.7166)  # where --sim places its vehicles when no --origin is given
PARAM_DEADLINE = 20.0      # vehicle seconds for the telemetry rate and every parameter
THIN_MARGIN = 0.1          # a vehicle limit within this fraction above the scenario's need: a warning
LATE_SHARE = 0.01          # control periods skipped beyond this share of the steps: a warning
COMMAND_MISS = 1e-6        # the chance, at a link's measured loss, that no attempt of a command is answered
MIN_ATTEMPTS, MAX_ATTEMPTS = 6, 30  # of each command (1.5 vehicle seconds each)
CLIMB_WAIT = 60.0          # vehicle seconds for every vehicle to reach 90 % of --altitude
# What each option may be, checked before anything opens: (option, attribute, lowest, highest,
# whether the lowest is allowed, unit, why).
OPTION_RANGES = (
    ("--rate", "rate", 1.0, 50.0, True, "Hz", "ArduCopter stops after GUID_TIMEOUT (3 s) without a setpoint, "
                                              "and fixes come at 20 Hz"),
    ("--altitude", "altitude", 0.0, 120.0, False, "m", f"the climb is waited for {CLIMB_WAIT:g} s of vehicle time"),
    ("--telemetry-timeout", "telemetry_timeout", 0.0, 10.0, False, "s", "older telemetry is no state to fly on"),
    ("--heartbeat-timeout", "heartbeat_timeout", 0.0, 3600.0, False, "s", ""),
    ("--arm-deadline", "arm_deadline", 0.0, 3600.0, False, "s", ""),
    ("--preflight-timeout", "preflight_timeout", 0.0, 3600.0, False, "s", ""),
    ("--speedup", "speedup", 0.0, 1000.0, False, "", ""),
)
MAX_VELOCITY_LAG = 5.0     # s: the measured GUIDED responses reach 63 % in 0.9-3.3 s
# The plausibility gate on each fix (Bridge.implausible): how far beyond its own limits a
# vehicle's reported motion may go before a fix is taken for a fault.
SPEED_MARGIN, SPEED_SLACK = 1.5, 5.0     # horizontal speed: 1.5 WPNAV_SPEED + 5 m/s (wind, overshoot)
ACCEL_MARGIN, VELOCITY_SLACK = 2.0, 3.0  # velocity change: 2 WPNAV_ACCEL per second + 3 m/s
VERTICAL_SPEED = 20.0      # m/s up or down (ArduCopter climbs at 2.5 and lands at 0.5 by default)
POSITION_SLACK = 10.0      # m beyond what the speed allows between two fixes (a GPS glitch, an EKF reset)
WORLD_MARGIN = 1000.0      # m beyond the scenario's farthest point from its origin: the world
IMPLAUSIBLE_LIMIT = 5      # implausible fixes in a row (a quarter of a second at 20 Hz): a failsafe


class Abort(Exception):
    """The mission stops safely: `reason` in words, `status` the exit status."""

    def __init__(self, reason: str, status: int = 3, lost: "Vehicle | None" = None):
        super().__init__(reason)
        self.reason, self.status, self.lost = reason, status, lost


class Deadline(Abort):
    """A wait that ran out of time (a command is resent on it; a lost link is not one)."""


@dataclass
class BridgeConfig:
    scenario: Path
    defenders: list[str]
    attackers: list[str] = field(default_factory=list)  # empty: the core simulates them
    origin: tuple[float, float] | None = None
    altitude: float = 10.0
    rate: float = 10.0
    tlog: Path | None = None
    signing_key: Path | None = None
    setup_signing: bool = False
    final_action: str = "loiter"
    out: Path | None = None
    heartbeat_timeout: float = 10.0  # wall seconds for the first HEARTBEAT
    preflight_timeout: float = 300.0  # wall seconds for the whole pre-flight, from the first link's opening
    telemetry_timeout: float = 1.0   # vehicle seconds
    velocity_lag: float | None = None  # first-order lead [vehicle s]; None: the modelled ArduCopter response
    arm_deadline: float = 90.0       # vehicle seconds
    sim: bool = False
    speedup: float = 1.0
    sim_faults: list[str] = field(default_factory=list)  # extra `stringnet vehicle` arguments per vehicle
    sim_response: str = "arducopter"  # the emulators' response model with --sim
    sysids: list[int | None] | None = None  # per connection, defenders then attackers; None: adopt the first HEARTBEAT's


@dataclass
class Vehicle:
    index: int
    link: Link
    kind: str = "defender"
    sysid: int = 0
    mode: int = -1
    armed: bool = False
    boot_ms: int | None = None
    position: tuple[float, float, float] | None = None  # lat, lon, alt (AMSL) [deg, deg, m]
    relative_alt: float = 0.0
    velocity_ned: np.ndarray = field(default_factory=lambda: np.zeros(3))
    lost: bool = False
    params: dict = field(default_factory=dict)
    max_age: float = 0.0               # the oldest its telemetry was at a mission check [s]
    stale_since: float | None = None   # wall time its telemetry was first seen too old
    stale_reading: float = 0.0         # wall seconds of reading since then (pauses excluded)
    fixes: list = field(default_factory=list)  # (vehicle time) of recent GLOBAL_POSITION_INT
    fixes_taken: int = 0               # GLOBAL_POSITION_INT taken (the reordered ones not counted)
    reordered: int = 0                 # GLOBAL_POSITION_INT dropped: older than one already taken
    setpoints: int = 0                 # velocity setpoints sent in the mission loop
    bad_param: str | None = None       # the first invalid PARAM_VALUE of a used parameter, in words
    implausible: int = 0               # fixes dropped by the plausibility gate
    implausible_run: int = 0           # of them in a row, up to the last fix taken
    last_fix: tuple | None = None      # (t, lat, lon, alt, vx, vy, vz) of the last fix taken [s, deg, m, m/s]
    lead: setpoints.ResponseLead | None = None
    expected_sysid: int | None = None  # given (--sysids, --sim); None: adopted from its first HEARTBEAT
    others_said: set = field(default_factory=set)      # other autopilots on its link, warned of
    components_said: set = field(default_factory=set)  # other components of its system, noted

    @property
    def name(self) -> str:
        return f"{self.kind} {self.index} ({self.link.url})"


class Bridge:
    def __init__(self, cfg: BridgeConfig):
        """Every check that needs no vehicle, before any link opens: the options, the
        scenario (read here, once: the one flown is the one checked) and what the loop
        derives from it at the control rate; then --out is prepared and the tlog opened."""
        self.cfg = cfg
        self.scenario = sn.load_scenario(cfg.scenario)
        self.check_config()
        if cfg.out is not None:  # before anything arms: a mission must not end unable to write its summary
            prepare_output_dir(cfg.out, "--out", BridgeInputError)
        self.key = read_signing_key(cfg.signing_key) if cfg.signing_key else None
        self.velocity_lag = cfg.velocity_lag
        self.flying = False  # the mission loop runs: an invalid parameter is then a failsafe
        self.arming = False  # an arm command has been sent: from then on every failure ends in the safe stop
        self.stopping = False  # the safe stop has begun: a signal from then on must not cut it short
        self.log: list[str] = []
        self.tlog = TLog(cfg.tlog, on_error=self.say) if cfg.tlog else None
        self.clock = MissionClock()
        self.vehicles: list[Vehicle] = []
        self.last_gcs_heartbeat = -math.inf
        self.last_check_wall = -math.inf
        self.sim: sn.Simulator | None = None
        self.mission_scenario: sn.Scenario | None = None  # the one the loop runs: measured starts, dt = 1 / rate
        self.origin_used: tuple[float, float, float] | None = None  # the scenario's (0, 0), once the mission starts
        self.preflight_end = math.inf  # wall time by which the pre-flight must be done (--preflight-timeout)
        self.steps = 0            # mission loop steps (the core's, one per control period)
        self.late_periods = 0     # control periods skipped because the loop fell behind
        self.busy = 0.0           # wall seconds the mission loop worked (not sleeping)
        self.busy_cpu = 0.0       # CPU seconds of the loop's thread in that work
        self.max_period_busy = 0.0  # the most wall seconds of work one control period took
        self.max_lateness = 0.0   # the latest a period's step came, in vehicle seconds
        self.mission_start: tuple[float, float] | None = None  # (wall, mission time) the loop started at
        self.mission_end: tuple[float, float] | None = None
        self.late_warned = False
        self.records: dict[str, list] = {k: [] for k in ("time", "attacker_positions", "attacker_velocities",
                                                         "attacker_controls", "defender_positions", "defender_velocities",
                                                         "defender_controls", "acom", "virtual_agent", "ratios", "phase",
                                                         "strings", "links", "team")}

    def say(self, line: str) -> None:
        self.log.append(line)
        try:
            print(line, flush=True)
        except OSError:  # nobody reads stdout any more (a closed pipe): the mission goes on
            pass

    def check_config(self) -> None:
        """The options against their ranges and the scenario (BridgeInputError, one line)."""
        cfg, scenario = self.cfg, self.scenario
        for option, name, low, high, closed, unit, why in OPTION_RANGES:
            value = getattr(cfg, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and
                    (low <= value if closed else low < value) and value <= high):
                rule = f"in [{low:g}, {high:g}]" if closed else f"above {low:g} and at most {high:g}"
                shown = f"{value:g}" if isinstance(value, (int, float)) else repr(value)
                raise BridgeInputError(f"{option} {shown}: must be {rule}{' ' + unit if unit else ''}"
                                       + (f" ({why})" if why else ""))
        lag = cfg.velocity_lag
        if lag is not None and not (isinstance(lag, (int, float)) and 0 <= lag <= MAX_VELOCITY_LAG):
            raise BridgeInputError(f"--velocity-lag {lag:g}: must be in [0, {MAX_VELOCITY_LAG:g}] s")
        if cfg.final_action not in FINAL_ACTIONS:
            raise BridgeInputError(f"--final-action {cfg.final_action}: must be one of {', '.join(FINAL_ACTIONS)}")
        if cfg.sim_response not in RESPONSES:
            raise BridgeInputError(f"--sim-response {cfg.sim_response}: must be one of {', '.join(RESPONSES)}")
        if cfg.tlog is not None and Path(cfg.tlog).is_dir():
            raise BridgeInputError(f"--tlog {cfg.tlog}: is a directory (name a file)")
        n, n_att = len(scenario.defender_positions), len(scenario.attacker_positions)
        if not cfg.sim and len(cfg.defenders) != n:  # (--sim starts one emulator per defender)
            raise BridgeInputError(f"--defenders: {len(cfg.defenders)} connection string(s) for the scenario's {n} defenders")
        if cfg.attackers and len(cfg.attackers) != n_att:
            raise BridgeInputError(f"--attackers: {len(cfg.attackers)} connection string(s) for the scenario's {n_att} attackers")
        for kind, urls in (("defender", cfg.defenders), ("attacker", cfg.attackers)):
            for k, url in enumerate(urls):
                check_url(url)
                try:
                    check_address(url)
                except LinkLost as exc:
                    raise BridgeInputError(f"{kind} {k} ({url}): {exc}") from None
        n_links = (n if cfg.sim else len(cfg.defenders)) + len(cfg.attackers)
        if cfg.sysids is not None:
            if len(cfg.sysids) != n_links:
                raise BridgeInputError(f"--sysids: {len(cfg.sysids)} system id(s) for {n_links} connection(s) "
                                       f"({n_links - len(cfg.attackers)} defender(s), then {len(cfg.attackers)} attacker(s))")
            if not all(isinstance(i, int) and 1 <= i <= 255 for i in cfg.sysids) or len(set(cfg.sysids)) < n_links:
                raise BridgeInputError(f"--sysids {cfg.sysids}: must be distinct system ids in 1..255")
        # The setpoints predict the defender model's velocity over a period in closed form,
        # which is linear drag's (setpoints.py): a quadratic-drag scenario would be flown
        # with the wrong model.
        if scenario.params.environment.drag_model != sn.DragModel.linear:
            raise BridgeInputError(f"{cfg.scenario}: environment.drag_model = \"quadratic\": the bridge flies the "
                                   "defender model of linear drag only (bridge/setpoints.py); give drag_model = \"linear\"")
        # The scenario as the loop steps it, at the control rate, and what it derives.
        try:
            loop = self.loop_scenario()
            loop.validate()
            derived = sn.derive(loop).as_dict()
        except ValueError as exc:
            raise BridgeInputError(f"--rate {cfg.rate:g}: {cfg.scenario} stepped every {1.0 / cfg.rate:g} s: {exc}") from None
        infinite = [k for k, v in derived.items() if not math.isfinite(v)]
        if infinite:
            raise BridgeInputError(f"{cfg.scenario}: derives {', '.join(infinite)} = {derived[infinite[0]]:g}: "
                                   "must be finite (stringnet params says how)")
        self.world_radius = world_radius(scenario)

    # -- plumbing
    def open(self) -> None:
        self.preflight_end = time.monotonic() + self.cfg.preflight_timeout
        expected = self.cfg.sysids or [None] * (len(self.cfg.defenders) + len(self.cfg.attackers))
        for kind, urls in (("defender", self.cfg.defenders), ("attacker", self.cfg.attackers)):
            for k, url in enumerate(urls):
                sysid = expected[len(self.vehicles)]
                try:
                    link = Link(url, signing_key=self.key, tlog=self.tlog, sysid=sysid,
                                connect_timeout=self.cfg.heartbeat_timeout)
                except LinkLost as exc:  # never connected: like a missing HEARTBEAT, before anything arms
                    raise BridgeInputError(f"{kind} {k} ({url}): {exc}") from None
                self.vehicles.append(Vehicle(k, link, kind, expected_sysid=sysid))
        self.reference = self.vehicles[0]  # the first defender's clock is the mission clock
        self.defenders = [v for v in self.vehicles if v.kind == "defender"]
        self.attackers = [v for v in self.vehicles if v.kind == "attacker"]

    def gcs_heartbeat(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self.last_gcs_heartbeat < 1.0:
            return
        self.last_gcs_heartbeat = now
        for v in self.vehicles:
            v.link.send(v.link.mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0,
                                                    mavlink.MAV_STATE_ACTIVE))

    def pump(self) -> list[tuple[Vehicle, object]]:
        """Read every link, each within its bounds (Link.read), so that no link can starve
        the others; keep the vehicles' states and the clock up to date."""
        got = []
        self.gcs_heartbeat()
        for v in self.ready():
            for msg in v.link.read():
                kind = msg.get_type()
                if kind == "HEARTBEAT":
                    self.take_heartbeat(v, msg)
                elif kind == "GLOBAL_POSITION_INT":
                    if not self.take_fix(v, msg):
                        continue
                elif kind == "PARAM_VALUE":
                    name = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode()
                    self.take_param(v, name.rstrip("\x00"), msg.param_value)
                got.append((v, msg))
            if v.link.lost:
                raise Abort(f"{v.name}: link lost: {v.link.lost}", lost=v)
            for component in sorted(set(v.link.components) - v.components_said):
                v.components_said.add(component)
                self.say(f"note: {v.name}: system {v.sysid} component {component} ({v.link.components[component]}) "
                         "on this link: not its autopilot, ignored")
        if not self.arming:
            self.check_one_system_per_link()
        return got

    def ready(self) -> list[Vehicle]:
        """The vehicles whose links have input waiting (one select() over their sockets, or
        bytes left in pymavlink's parser), and those without a socket to watch (lost,
        closed): reading an idle link costs about as much as the select over all of them,
        and the loop polls every link many times a period."""
        ports = {}
        for v in self.vehicles:
            port = v.link.socket() if v.link.lost is None and not v.link.buffered() else None
            if port is not None:
                ports[port] = v
        marked: set = set()
        if ports:
            try:
                readable, _, broken = select.select(list(ports), [], list(ports), 0.0)
            except (OSError, ValueError):  # a socket closed meanwhile: each read says what happened
                return list(self.vehicles)
            marked = {id(ports[port]) for port in (*readable, *broken)}
        watched = {id(v) for v in ports.values()}
        return [v for v in self.vehicles if id(v) in marked or id(v) not in watched]

    def take_heartbeat(self, v: Vehicle, msg) -> None:
        """Mode and armed state, from the vehicle's autopilot only (the link passes no other
        component once bound; before that, a HEARTBEAT of MAV_AUTOPILOT_INVALID is a ground
        station's, a companion computer's or a gimbal's)."""
        if is_autopilot(msg):
            v.mode = msg.custom_mode
            v.armed = bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)

    def take_fix(self, v: Vehicle, msg) -> bool:
        """Take a GLOBAL_POSITION_INT (True) or drop it: reordered on the way, or implausible
        (IMPLAUSIBLE_LIMIT of those in a row are a failsafe). A clock that went back is a reboot."""
        t = msg.time_boot_ms / 1000.0
        if v.boot_ms is not None and msg.time_boot_ms < v.boot_ms - 1000:
            raise Abort(f"{v.kind} {v.index} ({v.link.url}): its clock went backwards (a reboot)", lost=v)
        if v.boot_ms is not None and msg.time_boot_ms < v.boot_ms:
            v.reordered += 1
            return False  # overtaken on the way by a newer fix: its state is older
        fix = (t, msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3, msg.vx * 0.01, msg.vy * 0.01, msg.vz * 0.01)
        fault = self.implausible(v, fix)
        if fault is not None:
            v.implausible += 1
            v.implausible_run += 1
            if v.implausible == 1:
                self.say(f"warning: {v.name}: implausible fix dropped: {fault}")
            if v.implausible_run >= IMPLAUSIBLE_LIMIT:
                raise Abort(f"{v.name}: {v.implausible_run} implausible fixes in a row, the last {fault}", lost=v)
            return False
        v.implausible_run = 0
        v.last_fix = fix
        v.boot_ms = msg.time_boot_ms
        v.fixes_taken += 1
        self.clock.observe((v.kind, v.index), t, time.monotonic(), reference=v is self.reference)
        v.position = fix[1:4]
        v.relative_alt = msg.relative_alt * 1e-3
        v.velocity_ned = np.array(fix[4:])
        fixes = v.fixes  # the last 2 s of fix times (the pre-flight's rate), trimmed in place
        fixes.append(t)
        old = 0
        while t - fixes[old] >= 2.0:
            old += 1
        del fixes[:old]
        return True

    def implausible(self, v: Vehicle, fix: tuple) -> str | None:
        """Why a fix cannot be the vehicle's (None: it can be): outside the globe or the
        scenario's world, faster than the vehicle flies, or farther from its last fix,
        or at a velocity further from its last one, than its limits allow in the vehicle
        time between them (WPNAV_SPEED and WPNAV_ACCEL once read, ArduPilot's largest
        documented values before)."""
        t, lat, lon, alt, vx, vy, vz = fix
        if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
            return f"at lat {lat:g}, lon {lon:g}"
        speed_limit = PARAMETERS["WPNAV_SPEED"].scale * v.params.get("WPNAV_SPEED", PARAMETERS["WPNAV_SPEED"].high)
        accel_limit = PARAMETERS["WPNAV_ACCEL"].scale * v.params.get("WPNAV_ACCEL", PARAMETERS["WPNAV_ACCEL"].high)
        top = SPEED_MARGIN * speed_limit + SPEED_SLACK
        speed = math.hypot(vx, vy)
        if speed > top:
            return f"at {speed:.1f} m/s, beyond the {top:.1f} m/s it can fly"
        if abs(vz) > VERTICAL_SPEED:
            return f"at {vz:.1f} m/s down, beyond {VERTICAL_SPEED:g} m/s"
        if self.origin_used is not None:
            east, north, _ = frames.enu(lat, lon, alt, self.origin_used)
            away = math.hypot(east, north)
            if away > self.world_radius:
                return f"{away:.0f} m from the scenario's origin, beyond its world ({self.world_radius:.0f} m)"
        if v.last_fix is not None:
            t0, lat0, lon0, alt0, vx0, vy0, vz0 = v.last_fix
            dt = t - t0
            east, north, up = frames.enu(lat, lon, alt, (lat0, lon0, alt0))
            reach = top * dt + POSITION_SLACK
            if math.hypot(east, north) > reach or abs(up) > VERTICAL_SPEED * dt + POSITION_SLACK:
                return f"{math.hypot(east, north, up):.1f} m from its fix {dt:.2f} s before, beyond the {reach:.1f} m it can fly"
            change = math.hypot(vx - vx0, vy - vy0)
            allowed = ACCEL_MARGIN * accel_limit * dt + VELOCITY_SLACK
            if change > allowed:
                return f"its velocity {change:.1f} m/s from its fix {dt:.2f} s before, beyond the {allowed:.1f} m/s it can change"
        return None

    def take_param(self, v: Vehicle, name: str, value: float) -> None:
        """Keep a parameter; one the bridge uses must be valid (finite, in range) and, for a
        defender, give what the scenario needs: in flight a failsafe, else exit 2 before
        anything arms (preflight)."""
        if name not in BRIDGE_PARAMETERS:
            v.params[name] = value
            return
        rule = PARAMETERS[name].check(value)
        if rule is not None:
            reason = f"{v.name}: PARAM_VALUE {name} = {value:g}: {rule}"
            if self.flying:
                raise Abort(reason, lost=None)
            v.bad_param = v.bad_param or reason
            return
        v.params[name] = value
        if self.flying:  # a valid change mid-flight: fly on it, if it gives what the scenario needs
            short, thin = self.against_scenario(v, name)
            if short is not None:
                raise Abort(f"{short} (PARAM_VALUE in flight)", lost=None)
            if thin is not None:
                self.say(f"warning: {thin} (PARAM_VALUE in flight)")
            v.lead = setpoints.ResponseLead(ResponseParams.from_vehicle(v.params))

    def against_scenario(self, v: Vehicle, name: str) -> tuple[str | None, str | None]:
        """(a shortfall, a thin margin) of vehicle parameter `name` against what the
        scenario's defenders need (defenders.max_accel against WPNAV_ACCEL, the top speed
        max_accel / drag against WPNAV_SPEED); (None, None) for an attacker or another
        parameter."""
        p = self.scenario.params
        needs = {"WPNAV_ACCEL": (p.defenders.max_accel, "defenders.max_accel", "m/s^2"),
                 "WPNAV_SPEED": (p.defenders.max_accel / p.environment.drag,
                                 "defenders.max_accel / environment.drag (the top speed)", "m/s")}
        if v.kind != "defender" or name not in needs or name not in v.params:
            return None, None
        need, key, unit = needs[name]
        gives = v.params[name] * PARAMETERS[name].scale
        if gives < need:
            return f"{v.name}: {name} gives {gives:g} {unit}, below the scenario's {key} = {need:g} {unit}", None
        if gives < need * (1.0 + THIN_MARGIN):
            return None, (f"{v.name}: {name} gives {gives:g} {unit}, within {THIN_MARGIN:.0%} of the scenario's "
                          f"{key} = {need:g} {unit}: a thin margin")
        return None, None

    def check_against_scenario(self) -> None:
        """Refuse a scenario whose defenders need more than a vehicle gives; warn on a thin margin."""
        for v in self.defenders:
            for name in ("WPNAV_ACCEL", "WPNAV_SPEED"):
                short, thin = self.against_scenario(v, name)
                if short is not None:
                    raise BridgeInputError(short)
                if thin is not None:
                    self.say(f"warning: {thin}")

    def check_one_system_per_link(self) -> None:
        """Another autopilot's HEARTBEATs on a link, since it was bound: with an adopted id the
        first HEARTBEAT may have been the wrong system's, so refuse at once (this runs at
        every pump until arming); with a given id they are only dropped, and said once."""
        for v in self.vehicles:
            others = v.link.others - v.others_said
            if not others or not v.sysid:
                continue
            names = ", ".join(map(str, sorted(v.link.others)))
            if v.expected_sysid is None:
                raise BridgeInputError(f"{v.name}: system {v.sysid} answered first, but system {names} also sends "
                                       f"HEARTBEATs on this link; name the vehicles' ids with --sysids")
            v.others_said |= others
            self.say(f"warning: {v.name}: ignoring system {', '.join(map(str, sorted(others)))} on this link")

    def wait_for(self, predicate, vehicle_seconds: float | None = None, wall_seconds: float | None = None, what=""):
        """Pump until predicate() is true; raise Deadline when the deadline passes (and Abort
        when a link is lost meanwhile)."""
        start_v, start_w = self.clock.now(), time.monotonic()
        counting = self.clock.started  # vehicle time counts from the reference's first fix
        while True:
            self.check_preflight_time(what)
            for v, msg in self.pump():
                if predicate(v, msg):
                    return v, msg
            if not counting and self.clock.started:
                start_v, counting = self.clock.now(), True
            if vehicle_seconds is not None and self.clock.started and self.clock.now() - start_v > vehicle_seconds:
                raise Deadline(what)
            if wall_seconds is not None and time.monotonic() - start_w > wall_seconds:
                raise Deadline(what, status=2)
            time.sleep(0.002)

    def check_preflight_time(self, what: str) -> None:
        """Before the mission: past --preflight-timeout of wall time, exit 4 naming the wait."""
        if not self.flying and time.monotonic() > self.preflight_end:
            raise Abort(f"the pre-flight took more than --preflight-timeout {self.cfg.preflight_timeout:g} s of wall "
                        f"time{': ' + what if what else ''}", status=4)

    def command(self, v: Vehicle, cmd: int, *params, timeout: float = 1.5, purpose: str = "") -> int:
        """COMMAND_LONG and its ACK within `timeout` vehicle seconds, resent on silence, as
        many times as the link's measured loss asks (command_attempts); `purpose` names the
        step of the pre-flight in what a timeout says."""
        name = f"command {cmd}" + (f" ({purpose})" if purpose else "")
        attempt = 0
        while attempt < command_attempts(*v.link.loss()):
            attempt += 1
            v.link.send(v.link.mav.command_long_encode(v.sysid, 1, cmd, 0, *params, *([0.0] * (7 - len(params)))))
            try:
                _, ack = self.wait_for(lambda w, m: w is v and m.get_type() == "COMMAND_ACK" and m.command == cmd,
                                       vehicle_seconds=timeout, wall_seconds=30.0,
                                       what=f"{v.kind} {v.index} ({v.link.url}): no COMMAND_ACK for {name}")
                return ack.result
            except Deadline:
                continue
        lost, received = v.link.loss()
        raise Abort(f"{v.kind} {v.index} ({v.link.url}): no COMMAND_ACK for {name} in {attempt} attempts "
                    f"({lost} of {lost + received} packets from it lost)")

    # -- pre-flight
    def preflight(self) -> None:
        cfg = self.cfg
        for v in self.vehicles:
            try:
                _, hb = self.wait_for(lambda w, m: w is v and m.get_type() == "HEARTBEAT" and is_autopilot(m),
                                      wall_seconds=cfg.heartbeat_timeout, what=f"{v.name}: its HEARTBEAT")
            except Deadline:
                whose = "" if v.expected_sysid is None else f" from system {v.expected_sysid}"
                heard = f" (heard system {', '.join(map(str, sorted(v.link.others)))})" if v.link.others else ""
                raise BridgeInputError(f"{v.link.url}: no HEARTBEAT{whose} within {cfg.heartbeat_timeout:g} s{heard}") from None
            v.sysid = hb.get_srcSystem()
            v.link.sysid, v.link.component = v.sysid, hb.get_srcComponent()  # its autopilot, from now on
        for k, v in enumerate(self.vehicles):
            for w in self.vehicles[k + 1:]:
                if w.sysid == v.sysid:
                    raise BridgeInputError(f"system id {v.sysid} answers on more than one connection: {v.name} and {w.name}")
        if cfg.setup_signing and self.key is not None:
            for v in self.vehicles:
                v.link.send(v.link.mav.setup_signing_encode(v.sysid, 1, self.key, int((time.time() - 1420070400) * 1e5)))
        for v in self.vehicles:
            result = self.command(v, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 50000)
            if result != mavlink.MAV_RESULT_ACCEPTED:
                raise Abort(f"{v.kind} {v.index}: GLOBAL_POSITION_INT at 20 Hz refused (result {result})", status=4)
            v.fixes = []  # measure the rate actually received from here on
        # The rate actually received, and the parameters (requests repeated: links lose packets).
        start = self.clock.now()
        last_request = -math.inf
        while not all(len(x.fixes) >= 2 and x.fixes[-1] - x.fixes[0] >= 1.0 and
                      (x.bad_param or set(BRIDGE_PARAMETERS) <= set(x.params)) for x in self.vehicles):
            self.check_preflight_time("the telemetry and the parameters")
            if self.clock.now() - start > PARAM_DEADLINE:
                raise Abort("no telemetry or parameters from every defender", status=4)
            if self.clock.now() - last_request > 1.0:
                last_request = self.clock.now()
                for v in self.vehicles:
                    for name in BRIDGE_PARAMETERS:
                        if name not in v.params:
                            v.link.send(v.link.mav.param_request_read_encode(v.sysid, 1, name.encode(), -1))
            self.pump()
            time.sleep(0.002)
        for v in self.vehicles:
            if v.bad_param:
                raise BridgeInputError(v.bad_param)
        self.check_against_scenario()
        self.check_one_system_per_link()
        for v in self.vehicles:
            span = v.fixes[-1] - v.fixes[0]
            rate = (len(v.fixes) - 1) / span if span > 0 else 0.0
            if rate < 10.0:
                self.say(f"warning: defender {v.index} sends GLOBAL_POSITION_INT at {rate:.1f} Hz, 20 Hz asked")
            v.lead = setpoints.ResponseLead(ResponseParams.from_vehicle(v.params))
        for v in self.vehicles:
            if self.command(v, mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, GUIDED) != mavlink.MAV_RESULT_ACCEPTED:
                raise Abort(f"{v.kind} {v.index} ({v.link.url}): GUIDED refused", status=4)
        deadline = self.clock.now() + cfg.arm_deadline
        self.arming = True  # from here on every failure ends in the safe stop
        for v in self.vehicles:
            # Arm, retrying refusals (SITL refuses for about 43 s after boot), and take off at
            # once (ArduCopter disarms 10 s after arming on the ground): if the takeoff is
            # refused because the vehicle disarmed meanwhile (lost ACKs), arm again.
            while True:
                if self.clock.now() > deadline:
                    raise Abort(f"{v.kind} {v.index} ({v.link.url}): not airborne after {cfg.arm_deadline:g} s of "
                                f"arming attempts", status=4)
                if self.command(v, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, purpose="arming") != mavlink.MAV_RESULT_ACCEPTED:
                    self._sleep_vehicle(1.5)
                    continue
                if self.command(v, mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, cfg.altitude,
                                purpose="takeoff") == mavlink.MAV_RESULT_ACCEPTED:
                    break
                self._sleep_vehicle(0.5)
                if v.armed and v.relative_alt < 0.2:
                    raise Abort(f"{v.kind} {v.index} ({v.link.url}): takeoff refused", status=4)
            self.say(f"{v.kind} {v.index} (system {v.sysid}) armed and taking off")
        self.wait_for(lambda w, m: all(x.relative_alt >= 0.9 * cfg.altitude for x in self.vehicles),
                      vehicle_seconds=CLIMB_WAIT, wall_seconds=300.0, what="not every defender reached the altitude")
        self.say(f"every vehicle at {cfg.altitude:g} m")

    def _sleep_vehicle(self, seconds: float) -> None:
        end = self.clock.now() + seconds
        while self.clock.now() < end:
            self.check_preflight_time("arming")
            self.pump()
            time.sleep(0.002)

    # -- the mission
    def origin(self) -> tuple[float, float, float]:
        first = self.reference.position
        home_alt = first[2] - self.reference.relative_alt
        if self.cfg.origin is None:
            return (first[0], first[1], home_alt)
        return (self.cfg.origin[0], self.cfg.origin[1], home_alt)

    def measured(self, origin, fleet: list[Vehicle]) -> tuple[np.ndarray, np.ndarray]:
        r = np.array([frames.enu(*v.position, origin)[:2] for v in fleet]).reshape(-1, 2)
        vel = np.array([(v.velocity_ned[1], v.velocity_ned[0]) for v in fleet], dtype=float).reshape(-1, 2)  # NED to EN
        return r, vel

    def check_failsafes(self) -> None:
        wall = time.monotonic()
        gap = wall - self.last_check_wall
        self.last_check_wall = wall
        for v in self.vehicles:
            age = self.clock.age((v.kind, v.index), wall)
            v.max_age = max(v.max_age, age)
            if age <= self.cfg.telemetry_timeout:
                v.stale_since, v.stale_reading = None, 0.0
            elif v.stale_since is None:  # first seen: it counts from here
                v.stale_since, v.stale_reading = wall, 0.0
            else:
                # Time the bridge spent reading counts; a pause of its own starts the count
                # again (co-hosted vehicles may still owe what they sent during it).
                v.stale_reading = v.stale_reading + gap if gap < PAUSE_WALL else 0.0
                # A link that brings other traffic after its last fix (a GPS lost, the EKF gone)
                # fires now; one wholly silent since may be a lock-step SITL starved of CPU,
                # whose own time stopped with it (clock.py), or a dead vehicle: it fires once
                # it has been silent STALE_SILENT_WALL.
                track = self.clock.tracks.get((v.kind, v.index))
                silent = track is None or v.link.heard <= track.arrived
                confirmed = v.stale_reading >= STALE_CONFIRM_WALL or wall - v.stale_since >= STALE_HARD_WALL
                if confirmed and (not silent or wall - v.link.heard >= STALE_SILENT_WALL):
                    raise Abort(f"{v.kind} {v.index} ({v.link.url}): telemetry {age:.1f} s old", lost=v)
            if v.mode != GUIDED:
                raise Abort(f"{v.kind} {v.index} ({v.link.url}): left GUIDED for {MODE_NAMES.get(v.mode, v.mode)} "
                            f"(a pilot took over)", lost=v)

    def loop_scenario(self) -> sn.Scenario:
        """A fresh copy of the scenario (as read and checked at start) as the mission loop
        steps it: at the control rate."""
        s = copy.copy(self.scenario)
        simulation = s.simulation
        simulation.dt = 1.0 / self.cfg.rate
        s.simulation = simulation
        return s

    def mission(self) -> dict:
        cfg = self.cfg
        origin = self.origin()
        self.origin_used = origin
        for v in self.vehicles:  # where each one is now must be in the scenario's world
            away = float(np.hypot(*frames.geodetic_to_enu(*v.position, origin)[:2]))
            if away > self.world_radius:
                raise Abort(f"{v.name}: {away:.0f} m from the scenario's origin at the start, beyond its world "
                            f"({self.world_radius:.0f} m)")
        r, vel = self.measured(origin, self.defenders)
        s = self.loop_scenario()
        s.defender_positions, s.defender_velocities = r, vel
        if self.attackers:
            s.attacker_positions, s.attacker_velocities = self.measured(origin, self.attackers)
        sim = sn.Simulator(s)
        self.sim, self.mission_scenario = sim, s
        period = 1.0 / cfg.rate
        next_tick = self.clock.now()
        self.mission_start = (time.monotonic(), next_tick)
        phase = sim.phase
        lead = "first-order, --velocity-lag %g s" % self.velocity_lag if self.velocity_lag is not None else \
            "the ArduCopter response of each vehicle's parameters"
        self.say(f"mission: origin {origin[0]:.7f}, {origin[1]:.7f}; setpoints lead by {lead}; phase {phase.name}")
        self.flying = True
        period_busy = period_cpu = 0.0  # this period's work so far: its pumps and checks while waiting, then its step
        while True:
            worked, worked_cpu = time.perf_counter(), time.thread_time()
            self.pump()
            self.check_failsafes()
            now = self.clock.now()
            if now < next_tick:
                period_busy += time.perf_counter() - worked
                period_cpu += time.thread_time() - worked_cpu
                time.sleep(min(POLL_VEHICLE, next_tick - now) / max(self.clock.rate, 1e-3))
                continue
            self.max_lateness = max(self.max_lateness, now - next_tick)
            next_tick += period
            if next_tick < now:  # fell behind: do not burst
                self.late_periods += int((now - next_tick) / period) + 1
                next_tick = now + period
            r, vel = self.measured(origin, self.defenders)
            sim.set_defenders(r, vel)
            if self.attackers:
                sim.set_attackers(*self.measured(origin, self.attackers))
            running = sim.step()
            self.steps += 1
            self.mission_end = (time.monotonic(), now)
            u = sim.defender_controls
            if not running:  # the run has ended (an event judged on the measured state): no more setpoints
                self.record(sim, r, vel, u)
                self.close_period(period_busy + time.perf_counter() - worked, period_cpu + time.thread_time() - worked_cpu)
                return self.summary()
            commands = [(self.defenders, vel, u)]
            if self.attackers:  # attacker vehicles fly the attackers' flocking controller
                commands.append((self.attackers, self.measured(origin, self.attackers)[1], sim.attacker_controls))
            for fleet, velocities, controls in commands:
                for v in fleet:
                    limits = setpoints.VehicleLimits(speed=v.params["WPNAV_SPEED"] / 100.0,
                                                     accel=v.params["WPNAV_ACCEL"] / 100.0)
                    if self.velocity_lag is None:
                        sp = setpoints.lead_setpoint(v.lead, now, velocities[v.index], controls[v.index],
                                                     s.params.environment.drag, period, limits, v.relative_alt,
                                                     cfg.altitude)
                    else:
                        sp = setpoints.velocity_setpoint(velocities[v.index], controls[v.index],
                                                         s.params.environment.drag, period, limits, v.relative_alt,
                                                         cfg.altitude, lag=self.velocity_lag)
                    v.link.send(setpoints.set_position_target(v.link.mav, int(now * 1000), v.sysid, sp))
                    v.setpoints += 1
            self.record(sim, r, vel, u)
            self.close_period(period_busy + time.perf_counter() - worked, period_cpu + time.thread_time() - worked_cpu)
            period_busy = period_cpu = 0.0
            if sim.phase != phase:
                phase = sim.phase
                self.say(f"t = {sim.time:7.1f} s: phase {phase.name}")

    def close_period(self, busy: float, cpu: float) -> None:
        """A control period's work done: `busy` wall seconds of it, `cpu` seconds of the
        loop thread's CPU time (the wall time less what other processes took of the cores)."""
        self.busy += busy
        self.busy_cpu += cpu
        self.max_period_busy = max(self.max_period_busy, busy)

    def record(self, sim, r, vel, u) -> None:
        rec = self.records
        rec["time"].append(sim.time)
        rec["attacker_positions"].append(np.array(sim.attacker_positions))  # measured, with --attackers
        rec["attacker_velocities"].append(np.array(sim.attacker_velocities))
        rec["attacker_controls"].append(np.array(sim.attacker_controls))
        rec["defender_positions"].append(r)
        rec["defender_velocities"].append(vel)
        rec["defender_controls"].append(np.array(u))
        rec["acom"].append(np.array(sim.acom))
        rec["virtual_agent"].append(np.zeros(2))
        rec["ratios"].append(np.array(sim.ratios))
        rec["phase"].append(int(sim.phase.value))
        rec["strings"].append(np.array(sim.strings, dtype=np.uint8))
        links = np.full(len(r), -1, dtype=np.int16)  # every net's strings: defender -> the one it reaches
        for a, b in sim.string_pairs:
            links[a] = b
        rec["links"].append(links)
        rec["team"].append(np.array(sim.defender_teams, dtype=np.int16))

    # -- the safe stop
    def safe_stop(self, lost: Vehicle | None) -> None:
        """Zero velocity to every vehicle still ours, at once, then the final action; a dead
        link is skipped (its sends would be dropped anyway: Link.send never blocks or raises).
        Never raises: one vehicle's failure to be commanded must not keep it from the others."""
        self.stopping = True
        mode = FINAL_ACTIONS[self.cfg.final_action]
        ours = [v for v in self.vehicles if v is not lost and v.sysid and not v.link.lost]
        stamp = int(self.clock.now() * 1000)
        for message in (lambda v: setpoints.set_position_target(v.link.mav, stamp, v.sysid, np.zeros(3)),
                        lambda v: v.link.mav.command_long_encode(v.sysid, 1, mavlink.MAV_CMD_DO_SET_MODE, 0,
                                                                 mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, mode, 0, 0,
                                                                 0, 0, 0)):
            for v in ours:
                try:
                    v.link.send(message(v))
                except Exception as exc:  # (Link.send does not raise; this is the last line of defence)
                    self.say(f"warning: {v.name}: the safe stop could not be sent ({type(exc).__name__}: {exc})")
        dead = [v.name for v in self.vehicles if v.link.lost and v.sysid]
        self.say(f"safe stop: zero velocity sent, final action {self.cfg.final_action.upper()}"
                 + (f"; nothing sent to {', '.join(dead)} (link lost)" if dead else ""))

    def stop(self, reason: str, lost: Vehicle | None = None) -> dict:
        """The safe stop, then the summary of a mission that ended early (aborted()); never raises."""
        self.safe_stop(lost)
        return self.aborted(reason)

    def aborted(self, reason: str) -> dict:
        """The summary of a mission that stopped early: the loop's so far (before it started,
        a run of no steps on the scenario as given); the link health alone if even that fails."""
        try:
            summary = self.summary()
        except Exception as exc:
            summary = self.link_health()
            summary["warnings"] = [f"the summary could not be made ({type(exc).__name__}: {exc})"]
        return {**summary, "outcome": "aborted", "reason": reason}

    def summary(self) -> dict:
        """What `stringnet run` writes (stringnet.sim.simulate's summary: the core's, with the
        warnings and the derived parameters), for the loop flown so far, and the link health."""
        self.warn_if_late()
        s, sim = self.mission_scenario, self.sim
        if s is None:  # the loop never started: a run of no steps on the scenario as given
            s = self.loop_scenario()
            try:
                sim = sn.Simulator(s)
            except ValueError:  # a scenario the core refuses: only the link health to say
                return self.link_health()
        summary = sim.summary()
        derived = sn.derive(s)
        warnings = list(sn.broken_assumptions(s, derived))
        warnings += [line.removeprefix("warning: ") for line in self.log if line.startswith("warning: ")]
        wall = self.mission_end[0] - self.mission_start[0] if self.mission_end and self.mission_start else 0.0
        summary.update(steps=self.steps, wall_seconds=wall, warnings=warnings, given_up=list(sn.given_up(s, derived)),
                       derived=derived.as_dict(),
                       recording={"every": 1, "steps": len(self.records["time"]), "decimations": 0},
                       scenario=str(self.cfg.scenario))
        return {**summary, **self.link_health()}

    def warn_if_late(self) -> None:
        """Once, if the loop skipped more than LATE_SHARE of its periods: the core then stepped
        less time than the vehicles flew (the attackers slowed against real defenders)."""
        if self.late_warned or self.steps == 0 or self.late_periods <= LATE_SHARE * self.steps:
            return
        self.late_warned = True
        behind = (self.mission_end[1] - self.mission_start[1]) - (self.steps - 1) / self.cfg.rate
        self.say(f"warning: the loop fell behind: {self.late_periods} control periods skipped in {self.steps} "
                 f"steps (one step {self.max_lateness:.2f} s of vehicle time late), the core's time "
                 f"{behind:.1f} s behind the vehicles'; the host did not keep up (lower the speedup or the load)")

    def link_health(self) -> dict:
        """The oldest each vehicle's telemetry was at a mission check, in vehicle seconds; per
        vehicle what its link carried (packets received from it and lost on the way, by their
        sequence numbers; fixes taken and dropped as reordered; setpoints sent); and how
        closely the loop kept to its control periods."""
        links = {}
        for v in self.vehicles:
            lost, received = v.link.loss()
            links[f"{v.kind} {v.index}"] = {"url": v.link.url, "system": v.sysid, "received": received, "lost": lost,
                                            "fixes": v.fixes_taken, "reordered_fixes": v.reordered,
                                            "implausible_fixes": v.implausible, "setpoints": v.setpoints,
                                            "dropped": dict(v.link.dropped), "reads_cut_short": v.link.cut_short,
                                            "clock_pauses": getattr(self.clock.tracks.get((v.kind, v.index)),
                                                                    "pauses", 0)}
        started = self.mission_start[1] if self.mission_start else None
        elapsed = self.mission_end[1] - started if self.mission_end else 0.0
        return {"telemetry_max_age": {f"{v.kind} {v.index}": round(v.max_age, 3) if math.isfinite(v.max_age) else None
                                      for v in self.vehicles},
                "links": links,
                "control": {"rate": self.cfg.rate, "started_at": None if started is None else round(started, 3),
                            "vehicle_seconds": round(elapsed, 3), "late_periods": self.late_periods,
                            "max_lateness": round(self.max_lateness, 3),
                            "vehicle_seconds_per_wall_second": round(self.clock.rate, 3),
                            # The loop's own work per control period (pumping every link, the
                            # failsafe checks, the core's step, the setpoints, the record), in
                            # wall milliseconds: what bounds the rate and the speedup it keeps;
                            # and in CPU milliseconds of its thread: its own cost, whatever else
                            # runs on the host (the emulators, with --sim).
                            "steps": self.steps,
                            "busy_ms_per_period": round(1000.0 * self.busy / self.steps, 4) if self.steps else None,
                            "cpu_ms_per_period": round(1000.0 * self.busy_cpu / self.steps, 4) if self.steps else None,
                            "max_busy_ms": round(1000.0 * self.max_period_busy, 4)}}

    def write_outputs(self, summary: dict) -> None:
        """summary.json, and once the loop has run trajectory.npz and the figures, into --out,
        each written whole or not at all (stringnet.outdir.write_atomic); one that cannot be
        written is a warning naming it, and the others are still written. Then one line
        saying what was written where (the tlog too, unless it failed). Never raises."""
        out = self.cfg.out
        written = []
        if out is not None:
            for name, write in self._outputs(summary):
                try:
                    write_atomic(out / name, write, "--out")
                    written.append(name)
                except Exception as exc:  # OutputError (a full disk, say), or a figure that fails
                    self.say(f"warning: {exc}" if isinstance(exc, OSError) else
                             f"warning: --out {out}: {name} not written ({type(exc).__name__}: {exc})")
        parts = [f"{', '.join(written)} to {out}"] if written else []
        if self.tlog is not None:
            self.tlog.close()  # all of it on disk (or its failure said) before saying so
            if self.tlog.error is None:
                parts.append(f"all MAVLink traffic to {self.cfg.tlog}")
        if parts:
            self.say("wrote " + "; ".join(parts))

    def _outputs(self, summary: dict):
        """(file name, function writing it to a given path) of each output."""
        text = json.dumps(summary, indent=2, default=float) + "\n"
        yield "summary.json", lambda path: path.write_text(text)
        if not self.records["time"]:
            return
        arrays = {k: np.asarray(v) for k, v in self.records.items()}
        result = sn.SimulationResult(**arrays, summary={**summary, "roles": list(summary.get("roles", [])) or
                                                          list(range(len(self.defenders)))})
        from stringnet.plot import plot_metrics, plot_paths

        yield "trajectory.npz", result.save_npz
        yield "paths.png", lambda path: plot_paths(result, self.scenario, path)
        yield "metrics.png", lambda path: plot_metrics(result, self.scenario, path)

    def close(self) -> None:
        """Never raises: it runs after whatever ended the mission, whatever state the links are in."""
        for v in self.vehicles:
            v.link.close()
        if self.tlog is not None:
            self.tlog.close()

    def start_emulators(self) -> list[subprocess.Popen]:
        """--sim: one emulator per defender on loopback, homes at the scenario's defender
        starts, system ids from --sysids or 1, 2, ...: the links are bound to them."""
        cfg = self.cfg
        self.cfg, procs = start_emulators(cfg, self.scenario)
        return procs


def world_radius(scenario: sn.Scenario) -> float:
    """How far from the scenario's origin a vehicle may be: the farthest point of the
    scenario (the agents' starts, P's and S's edges, the obstacles' corners), plus WORLD_MARGIN."""
    far = [np.hypot(*p) for p in (*np.asarray(scenario.attacker_positions), *np.asarray(scenario.defender_positions))]
    far += [np.hypot(*d.center) + d.radius for d in (scenario.protected_area, scenario.safe_area)]
    far += [np.hypot(abs(o.center[0]) + o.width / 2, abs(o.center[1]) + o.height / 2) for o in scenario.obstacles]
    return float(max(far)) + WORLD_MARGIN


def command_attempts(lost: int, received: int) -> int:
    """How often to send a command: enough that, at the loss measured on the vehicle's packets
    (sequence gaps; taken to be the same both ways, so a command and its ACK both get through
    with (1 - p)^2), every attempt fails with a chance under COMMAND_MISS; at least
    MIN_ATTEMPTS, at most MAX_ATTEMPTS. p is estimated high, (lost + 1) / (lost + received + 1),
    while few packets have been counted."""
    p = (lost + 1) / (lost + received + 1)
    through = (1.0 - p) ** 2
    if through <= 0.0:  # nothing heard at all
        return MIN_ATTEMPTS
    needed = math.ceil(math.log(COMMAND_MISS) / math.log(1.0 - through))
    return max(MIN_ATTEMPTS, min(MAX_ATTEMPTS, needed))


def _end_on_signals(bridge: "Bridge") -> dict:
    """SIGTERM (exit 143) and Ctrl-C (130, unless the shell made the bridge ignore it) end the
    mission until its safe stop begins; one arriving later is said and the stop, the outputs
    and the first cause's exit status go on (a stop cut short leaves vehicles flying their
    last setpoint, and the outputs unwritten). Returns the handlers it replaced."""
    def on_signal(signum, frame):
        if bridge.stopping:
            bridge.say(f"{signal.Signals(signum).name} during the safe stop: the stop goes on")
        elif signum == signal.SIGTERM:
            raise SystemExit(143)
        else:
            raise KeyboardInterrupt

    previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, on_signal)}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, on_signal)
    return previous


def run_bridge(cfg: BridgeConfig) -> int:
    """Run the bridge; returns the exit status (0 done, 2 bad input, 3 aborted, 4 refused,
    130 Ctrl-C, 143 SIGTERM, 1 an exception). Every check that needs no vehicle comes first
    (Bridge()); once an arm command has been sent, whatever ends the mission ends it in the
    safe stop, and summary.json says why."""
    emulators: list[subprocess.Popen] = []
    bridge, previous = None, {}
    try:
        bridge = Bridge(cfg)
        if cfg.sim:
            emulators = bridge.start_emulators()
        cfg = bridge.cfg
        warning = unsigned_warning([*cfg.defenders, *cfg.attackers], cfg.signing_key is not None)
        if warning:
            print(warning, file=sys.stderr, flush=True)
            bridge.log.append(warning)  # and in the summary's warnings
        # Ours until the emulators are reaped: a signal while the outputs are written or the
        # emulators wait must not end the process half-way.
        previous = _end_on_signals(bridge)
        status, summary = 0, {}
        # (each handler marks the stop begun first: a signal arriving while it says why is then not fatal)
        try:
            bridge.open()
            bridge.preflight()
            summary = bridge.mission()
            summary["reason"] = summary.get("reason", "")
            bridge.say(f"outcome: {summary['outcome']} at t = {summary['t_final']:.1f} s ({summary['reason']})")
            bridge.safe_stop(None)
        except Abort as exc:
            bridge.stopping = True
            bridge.say(f"abort: {exc.reason}")
            summary, status = bridge.stop(exc.reason, exc.lost), exc.status
        except KeyboardInterrupt:
            bridge.stopping = True
            summary, status = bridge.stop("Ctrl-C"), 130
        except SystemExit as exc:
            bridge.stopping = True
            summary, status = bridge.stop("SIGTERM"), int(exc.code or 143)
        except BridgeInputError as exc:
            if not bridge.arming:
                raise  # nothing has armed: one line and exit 2
            bridge.stopping = True
            bridge.say(f"abort: {exc}")
            summary, status = bridge.stop(str(exc)), 2
        except Exception:
            bridge.stopping = True
            traceback.print_exc()
            summary = bridge.stop("exception: " + traceback.format_exc().strip().splitlines()[-1])
            status = 1
        bridge.write_outputs(summary)
        return status
    except (BridgeInputError, ValueError) as exc:
        print(f"stringnet bridge: {exc}", file=sys.stderr)
        return 2
    finally:
        if bridge is not None:
            bridge.stopping = True  # nothing left to end early: the links close and the emulators go
            bridge.close()
        for p in emulators:
            p.terminate()
        for p in emulators:
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def emulator_port(taken: set[int]) -> int:
    """A free loopback UDP port for an emulator, below the kernel's ephemeral range: a
    port the kernel handed out and took back could be handed out again, to one of the
    bridge's own links, before the emulator (a process still starting) binds it."""
    import random
    import socket

    try:
        low = int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        low = 32768  # Linux's default range starts there; so does the IANA's dynamic one at 49152
    for _ in range(200):
        port = random.randrange(10000, max(low, 10001))
        if port in taken:
            continue
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            try:
                probe.bind(("127.0.0.1", port))
            except OSError:
                continue
        return port
    raise BridgeInputError("no free loopback UDP port for the emulators below the ephemeral range")


def start_emulators(cfg: BridgeConfig, scenario: sn.Scenario) -> tuple[BridgeConfig, list[subprocess.Popen]]:
    """One emulator per defender of `scenario` on loopback, homes at its defender starts,
    system ids from --sysids or 1, 2, ...: the links are bound to them."""
    lat0, lon0 = cfg.origin or DEFAULT_ORIGIN
    origin = (lat0, lon0, 0.0)
    urls, procs = [], []
    for k, (x, y) in enumerate(np.asarray(scenario.defender_positions)):
        port = emulator_port({int(url.rsplit(":", 1)[1]) for url in urls})
        lat, lon, _ = frames.enu_to_geodetic(np.array([x, y, 0.0]), origin)
        sysid = cfg.sysids[k] if cfg.sysids and k < len(cfg.sysids) else k + 1
        cmd = [sys.executable, "-m", "stringnet", "vehicle", "--listen", f"udpin:127.0.0.1:{port}", "--sysid", str(sysid),
               "--home", f"{lat:.9f},{lon:.9f},0", "--speedup", f"{cfg.speedup:g}", "--response", cfg.sim_response, "--parent", str(os.getpid())]
        if cfg.signing_key:
            cmd += ["--signing-key", str(cfg.signing_key)]
        if k < len(cfg.sim_faults) and cfg.sim_faults[k]:
            cmd += cfg.sim_faults[k].split()
        procs.append(subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        urls.append(f"udpout:127.0.0.1:{port}")
    sysids = cfg.sysids or [*range(1, len(urls) + 1), *[None] * len(cfg.attackers)]
    cfg = BridgeConfig(**{**cfg.__dict__, "defenders": urls, "origin": (lat0, lon0), "sim": False, "sysids": sysids})
    return cfg, procs

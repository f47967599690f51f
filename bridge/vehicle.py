"""A MAVLink vehicle emulator that behaves like ArduCopter in GUIDED mode.

It reproduces what ``ARDUCOPTER_FACTS.md`` records of ArduCopter SITL: custom modes
(GUIDED 4, LOITER 5, RTL 6, LAND 9, BRAKE 17), a COMMAND_ACK for every command, arming
refused during a warm-up (about 43 s of vehicle time), SET_POSITION_TARGET_LOCAL_NED
ignored outside GUIDED, a stop after GUID_TIMEOUT (3 s) without a setpoint, a disarm
DISARM_DELAY (10 s) after arming without a takeoff, a hold on a frame or mask it does
not accept, horizontal velocity tracking as ArduCopter's GUIDED does it
(bridge/response.py: the delay, the jerk-limited ramp, the WPNAV_ACCEL ceiling, the small
overshoot, modelled from its own parameters; ``response="first-order"`` keeps the earlier
first-order lag), and GLOBAL_POSITION_INT and LOCAL_POSITION_NED relative to its own home.
It answers PARAM_REQUEST_READ and, like ArduCopter, sends PARAM_VALUE when a parameter
changes (the ``param_at`` fault knob). Time is vehicle
time: at ``speedup`` K it runs K times faster than the wall clock.

``Copter`` is the vehicle itself (no I/O, stepped by the caller); ``serve`` puts one on a
pymavlink connection (UDP either way, a TCP client, or ``tcpin:`` listening for one as
SITL's SERIAL0 does), with fault knobs for tests and a record of the commands it received.
``stringnet vehicle`` says what it listens on when it starts, then one line per state
change (``Narrator``), stamped with its vehicle time.

Packet loss (``--loss``) is seeded (``--loss-seed``, default the system id), one random
stream for each direction, so the n-th packet either way is dropped or not whatever the
timing; an outgoing packet is lost after it has its sequence number, as on a radio, so
the other end can count the gaps.

With ``lockstep`` (``--lockstep``) its time runs as ArduCopter SITL's does: a process
starved of CPU does not make up the wall time it missed (SITL's physics runs in lock-step
with its own clock), so its vehicle time falls behind; by default the emulator steps
through the time it missed, as a real vehicle lives through it.
"""

from __future__ import annotations

import json
import math
import os
import random
import sys
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from .frames import enu_to_geodetic, ned_to_enu
from .response import PARAMETERS, RESPONSES, FirstOrderResponse, GuidedResponse, ResponseParams

GUIDED, LOITER, RTL, LAND, BRAKE, STABILIZE = 4, 5, 6, 9, 17, 0
MODES = {"STABILIZE": STABILIZE, "GUIDED": GUIDED, "LOITER": LOITER, "RTL": RTL, "LAND": LAND, "BRAKE": BRAKE}
ACCEPTED_FRAMES = {mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_LOCAL_OFFSET_NED, mavlink.MAV_FRAME_BODY_NED,
                   mavlink.MAV_FRAME_BODY_OFFSET_NED}
ACCEL_IGNORE = (mavlink.POSITION_TARGET_TYPEMASK_AX_IGNORE | mavlink.POSITION_TARGET_TYPEMASK_AY_IGNORE
                | mavlink.POSITION_TARGET_TYPEMASK_AZ_IGNORE)


@dataclass
class CopterParams:
    """The parameters the emulator answers PARAM_REQUEST_READ with (ArduCopter's names, units)."""

    values: dict = field(default_factory=lambda: {
        "WPNAV_SPEED": 1000.0, "WPNAV_SPEED_UP": 250.0, "WPNAV_SPEED_DN": 150.0, "WPNAV_ACCEL": 250.0,
        "PSC_JERK_XY": 5.0, "PSC_POSXY_P": 1.0, "PSC_VELXY_P": 2.0, "PSC_VELXY_I": 1.0,
        "GUID_TIMEOUT": 3.0, "DISARM_DELAY": 10.0, "LAND_SPEED": 50.0, "RTL_ALT": 1500.0})

    def usable(self) -> dict:
        """The values the copter flies on: one it reports but that breaks its documented
        range (a faulty or forged value, a fault knob) is replaced by the default."""
        defaults = CopterParams().values
        return {k: (v if k not in PARAMETERS or PARAMETERS[k].check(v) is None else defaults[k])
                for k, v in self.values.items()}


VELOCITY_LAG = 0.4  # s, the first-order model's velocity time constant (--response first-order)
VERTICAL_LAG = 0.4  # s, the vertical velocity's time constant (climbs and descents)
TAKEOFF_REACHED = 0.95  # of the takeoff altitude: the climb is said to have reached it
LINK_QUIET_WALL = 3.0  # wall seconds without a message before the link is said to be quiet
                       # (a ground station sends HEARTBEAT every wall second)
MODE_NAMES = {number: name for name, number in MODES.items()}


class Copter:
    """ArduCopter-like kinematics and mode logic in vehicle time (seconds since boot)."""

    def __init__(self, sysid: int, home: tuple[float, float, float], warmup: float = 43.0, lag: float = VELOCITY_LAG,
                 params: CopterParams | None = None, response: str = "arducopter"):
        if response not in RESPONSES:
            raise ValueError(f"--response {response}: must be one of {', '.join(RESPONSES)}")
        self.sysid = sysid
        self.home = home
        self.warmup = warmup
        self.lag = lag
        self.response_kind = response
        self.param_set = params or CopterParams()
        self.params = self.param_set.values
        flown = self.param_set.usable()
        if response == "first-order":
            self.response = FirstOrderResponse(lag, flown["WPNAV_ACCEL"] / 100.0)
        else:
            self.response = GuidedResponse(ResponseParams.from_vehicle(flown))
        self.t = 0.0
        self.mode = STABILIZE
        self.armed = False
        self.armed_at = 0.0
        self.took_off = False
        self.takeoff_alt: float | None = None
        self.pos = np.zeros(3)  # NED from home [m]
        self.vel = np.zeros(3)
        self.setpoint = np.zeros(3)
        self.setpoint_at = -math.inf
        self.hold = False
        self.statustext: list[str] = []

    # -- state as ArduCopter reports it
    @property
    def altitude(self) -> float:
        return -self.pos[2]

    @property
    def on_ground(self) -> bool:
        return self.altitude <= 0.05

    def base_mode(self) -> int:
        flags = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        return flags | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)

    def global_position(self) -> tuple[float, float, float]:
        enu = ned_to_enu(self.pos)
        return enu_to_geodetic(enu, self.home)

    # -- commands
    def set_mode(self, mode: int) -> bool:
        if mode not in MODES.values():
            return False
        self.mode = mode
        self.hold = False
        if mode == GUIDED:
            self.setpoint = np.zeros(3)
            self.setpoint_at = -math.inf
        return True

    def arm(self, arm: bool) -> tuple[bool, str]:
        if not arm:
            self.armed = False
            return True, ""
        if self.t < self.warmup:
            return False, "PreArm: Need Position Estimate"
        if self.mode not in (GUIDED, LOITER, STABILIZE):
            return False, "Arm: Mode not armable"
        self.armed, self.armed_at, self.took_off = True, self.t, False
        return True, ""

    def takeoff(self, altitude: float) -> bool:
        if self.armed and self.mode == GUIDED and self.took_off and altitude > 0 and self.takeoff_alt is not None:
            self.takeoff_alt = altitude  # a repeated takeoff (its ACK was lost): the same climb
            return True
        if not (self.armed and self.mode == GUIDED and self.on_ground and altitude > 0):
            return False
        self.takeoff_alt, self.took_off = altitude, True
        return True

    def velocity_command(self, frame: int, type_mask: int, v_ned: np.ndarray) -> None:
        if self.mode != GUIDED:
            return  # silently ignored outside GUIDED
        force = bool(type_mask & mavlink.POSITION_TARGET_TYPEMASK_FORCE_SET)
        insane = not np.all(np.isfinite(v_ned)) or float(np.linalg.norm(v_ned)) > 100.0
        if frame not in ACCEPTED_FRAMES or (force and (type_mask & ACCEL_IGNORE) != ACCEL_IGNORE) or insane:
            self.hold, self.setpoint = True, np.zeros(3)
            return
        self.hold = False
        self.takeoff_alt = None
        self.setpoint = np.asarray(v_ned, dtype=float)
        self.setpoint_at = self.t

    # -- motion
    def _desired_velocity(self) -> np.ndarray:
        p = self.params
        if not self.armed or (self.on_ground and not self.took_off):
            return np.zeros(3)
        if self.mode == GUIDED:
            if self.takeoff_alt is not None:
                # Climb, then settle on the altitude without overshoot (overdamped with the lag).
                return np.array([0.0, 0.0, -min(p["WPNAV_SPEED_UP"] / 100.0, 0.5 * (self.takeoff_alt - self.altitude))])
            if self.hold or self.t - self.setpoint_at > p["GUID_TIMEOUT"]:
                return np.zeros(3)
            return self.setpoint
        if self.mode == LAND:
            return np.array([0.0, 0.0, p["LAND_SPEED"] / 100.0])
        if self.mode == RTL:
            horizontal = -self.pos[:2]
            dist = float(np.linalg.norm(horizontal))
            if self.altitude < p["RTL_ALT"] / 100.0 - 0.1 and dist > 2.0:
                return np.array([0.0, 0.0, -p["WPNAV_SPEED_UP"] / 100.0])
            if dist > 0.5:
                speed = min(p["WPNAV_SPEED"] / 100.0, dist)
                return np.array([*(horizontal / dist * speed), 0.0])
            return np.array([0.0, 0.0, p["LAND_SPEED"] / 100.0])
        return np.zeros(3)  # LOITER, BRAKE, STABILIZE: hold position

    def step(self, dt: float) -> None:
        """Advance vehicle time by dt: the horizontal velocity follows the desired one
        through the response model, the vertical one through a first-order lag under
        twice WPNAV_ACCEL."""
        p = self.params
        self.t += dt
        desired = self._desired_velocity()
        self.response.command(desired[:2])
        horizontal = self.response.advance(dt)
        vertical_limit = 2.0 * self.param_set.usable()["WPNAV_ACCEL"] / 100.0 * dt
        climb = float(np.clip((desired[2] - self.vel[2]) * -math.expm1(-dt / VERTICAL_LAG), -vertical_limit,
                              vertical_limit))
        self.vel = np.array([horizontal[0], horizontal[1], self.vel[2] + climb])
        self.pos = self.pos + self.vel * dt
        if self.pos[2] > 0.0:  # the ground
            self.pos[2], self.vel[2] = 0.0, min(self.vel[2], 0.0)
        if self.armed and self.on_ground:
            if self.mode in (LAND, RTL) and self.took_off:
                self.armed = False  # landed
            elif not self.took_off and self.t - self.armed_at > p["DISARM_DELAY"]:
                self.armed = False  # ArduCopter disarms an armed copter that did not take off


class Narrator:
    """One line through `say` per state change of a served copter, stamped with its vehicle
    time: mode, armed or disarmed, the takeoff altitude reached, landed; the link's first
    message, a quiet link (nothing for LINK_QUIET_WALL) and its return, a TCP client
    accepted; and what the fault knobs do (`fault`)."""

    def __init__(self, say):
        self.say = say
        self.state = None
        self.heard_at: float | None = None  # wall time of the last message received
        self.quiet = False
        self.client = False

    def line(self, copter: Copter, text: str) -> None:
        self.say(f"t = {copter.t:7.2f} s: {text}")

    def reset(self, copter: Copter) -> None:
        self.state = self._state(copter)

    @staticmethod
    def _state(c: Copter):
        return (c.mode, c.armed, c.on_ground, c.takeoff_alt is not None and c.altitude >= TAKEOFF_REACHED * c.takeoff_alt)

    def copter(self, c: Copter, cause: str = "") -> None:
        state = self._state(c)
        if state == self.state:
            return
        if self.state is None:
            self.state = state
            return
        (mode, armed, ground, reached), self.state = self.state, state
        why = f" ({cause})" if cause else ""
        if c.mode != mode:
            self.line(c, f"mode {MODE_NAMES.get(c.mode, c.mode)}{why}")
        if c.armed and not armed:
            self.line(c, "armed")
        if state[3] and not reached:
            self.line(c, f"reached the takeoff altitude: {c.altitude:.1f} m of {c.takeoff_alt:g} m")
        if c.on_ground and not ground:
            self.line(c, "landed")
        if armed and not c.armed:
            self.line(c, "disarmed")

    def fault(self, copter: Copter, text: str) -> None:
        self.line(copter, text)

    def heard(self, copter: Copter, msg, wall: float) -> None:
        if self.heard_at is None:
            self.line(copter, f"link: first message, from system {msg.get_srcSystem()}")
        elif self.quiet:
            self.line(copter, f"link: receiving again, from system {msg.get_srcSystem()}")
        self.heard_at, self.quiet = wall, False

    def link(self, copter: Copter, conn, wall: float) -> None:
        if not self.quiet and self.heard_at is not None and wall - self.heard_at > LINK_QUIET_WALL:
            self.quiet = True
            self.line(copter, f"link: nothing received for {LINK_QUIET_WALL:g} s of wall time")
        if isinstance(conn, mavutil.mavtcpin) and not self.client and conn.port is not None:
            self.client = True
            try:
                peer = f" from {conn.port.getpeername()[0]}"
            except OSError:  # gone again already
                peer = ""
            self.line(copter, f"link: client connected{peer}")


def serve(conn, copter: Copter, speedup: float = 1.0, rate: float = 200.0, loss: float = 0.0, latency: float = 0.0,
          silent_at: float | None = None, mode_change_at: tuple[float, int] | None = None, duration: float | None = None,
          seed: int = 0, stop=None, reboot_at: float | None = None,
          param_at: tuple[float, str, float] | None = None, record=None, say=None, lockstep: bool = False) -> None:
    """Run `copter` on a pymavlink connection until `stop()` is true or `duration` of
    vehicle time has passed. Faults: `loss` drops that fraction of the packets each way,
    `latency` delays outgoing packets (vehicle seconds), `silent_at` stops all output from
    that vehicle time, `mode_change_at` = (time, mode) changes mode as a pilot would,
    `reboot_at` reboots the vehicle (its clock starts again from zero, on the ground),
    `param_at` = (time, name, value) sets a parameter and announces it with PARAM_VALUE,
    as ArduCopter does when a ground station changes one. `record`, a text file, gets one
    JSON line per setpoint or command the vehicle took: the wall time it was read
    (time.monotonic), the vehicle time, and what it was. `say`, if given, gets the
    Narrator's lines. Loss is seeded with `seed`, one stream each way (the module docstring).
    `lockstep`: wall time missed while starved is not made up (the module docstring)."""
    lose_in, lose_out = random.Random(f"{seed}:in"), random.Random(f"{seed}:out")
    narrator = Narrator(say or (lambda line: None))
    narrator.reset(copter)
    silent = False
    mav = conn.mav
    mav.srcSystem, mav.srcComponent = copter.sysid, 1
    intervals = {mavlink.MAVLINK_MSG_ID_HEARTBEAT: 1.0, mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 0.25}
    last_sent: dict[int, float] = {}
    outbox: deque = deque()
    rate = max(rate, 20.0 * speedup)  # vehicle steps of at most 0.05 s
    wall0, dt = time.monotonic(), 1.0 / rate
    next_wall = wall0

    def send(msg) -> None:
        outbox.append((copter.t + latency, msg))

    def telemetry() -> None:
        boot_ms = int(copter.t * 1000) & 0xFFFFFFFF
        for msg_id, interval in intervals.items():
            if copter.t - last_sent.get(msg_id, -math.inf) < interval - 1e-9:
                continue
            last_sent[msg_id] = copter.t
            if msg_id == mavlink.MAVLINK_MSG_ID_HEARTBEAT:
                send(mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                          copter.base_mode(), copter.mode, mavlink.MAV_STATE_ACTIVE))
            elif msg_id == mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
                lat, lon, h = copter.global_position()
                v = copter.vel
                send(mav.global_position_int_encode(boot_ms, int(round(lat * 1e7)), int(round(lon * 1e7)),
                                                    int(round(h * 1000)), int(round(copter.altitude * 1000)),
                                                    int(round(v[0] * 100)), int(round(v[1] * 100)), int(round(v[2] * 100)),
                                                    65535))
            elif msg_id == mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
                p, v = copter.pos, copter.vel
                send(mav.local_position_ned_encode(boot_ms, *map(float, p), *map(float, v)))

    def param_value(name: str) -> None:
        names = list(copter.params)
        send(mav.param_value_encode(name.encode(), float(copter.params[name]), mavlink.MAV_PARAM_TYPE_REAL32,
                                    len(names), names.index(name)))

    def ack(command: int, ok: bool) -> None:
        send(mav.command_ack_encode(command, mavlink.MAV_RESULT_ACCEPTED if ok else mavlink.MAV_RESULT_FAILED))

    def whole(x: float, lo: int, hi: int) -> int | None:
        """A command parameter that must be an integer in [lo, hi]: NaN, infinities and
        fractions are None (the command is DENIED, as ArduPilot does, and the vehicle flies on)."""
        return int(x) if math.isfinite(x) and x == int(x) and lo <= x <= hi else None

    def command_long(msg) -> None:
        c = msg.command
        deny = mav.command_ack_encode(c, mavlink.MAV_RESULT_DENIED)
        if c == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
            msg_id = whole(msg.param1, 0, (1 << 24) - 1)
            if msg_id is None or not math.isfinite(msg.param2):
                return send(deny)
            intervals[msg_id] = msg.param2 / 1e6 if msg.param2 > 0 else math.inf
            ack(c, True)
        elif c == mavlink.MAV_CMD_DO_SET_MODE:
            base, custom = whole(msg.param1, 0, 255), whole(msg.param2, 0, (1 << 32) - 1)
            if base is None or custom is None:
                return send(deny)
            ack(c, bool(base & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) and copter.set_mode(custom))
        elif c == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            if not math.isfinite(msg.param1):
                return send(deny)
            ok, text = copter.arm(msg.param1 > 0.5)
            if text:
                send(mav.statustext_encode(mavlink.MAV_SEVERITY_CRITICAL, text.encode()))
            ack(c, ok)
        elif c == mavlink.MAV_CMD_NAV_TAKEOFF:
            if not math.isfinite(msg.param7):
                return send(deny)
            ack(c, copter.takeoff(float(msg.param7)))
        else:
            send(mav.command_ack_encode(c, mavlink.MAV_RESULT_UNSUPPORTED))

    while not (stop and stop()) and (duration is None or copter.t < duration):
        # Receive everything waiting.
        while True:
            msg = conn.recv_match(blocking=False)
            if msg is None:
                break
            if loss and lose_in.random() < loss:
                continue
            kind = msg.get_type()
            target = getattr(msg, "target_system", copter.sysid)
            if target not in (0, copter.sysid) or kind == "BAD_DATA":
                continue
            narrator.heard(copter, msg, time.monotonic())
            if record is not None and kind in ("COMMAND_LONG", "SET_POSITION_TARGET_LOCAL_NED"):
                taken = {"wall": time.monotonic(), "t": copter.t, "type": kind}
                if kind == "COMMAND_LONG":
                    taken.update(command=msg.command, params=[msg.param1, msg.param2])
                else:
                    taken.update(v=[msg.vx, msg.vy, msg.vz])
                record.write(json.dumps(taken) + "\n")
            if kind == "COMMAND_LONG":
                command_long(msg)
                narrator.copter(copter)
            elif kind == "SET_POSITION_TARGET_LOCAL_NED":
                copter.velocity_command(msg.coordinate_frame, msg.type_mask, np.array([msg.vx, msg.vy, msg.vz]))
            elif kind == "PARAM_REQUEST_READ":
                name = msg.param_id.rstrip("\x00") if isinstance(msg.param_id, str) else msg.param_id.decode().rstrip("\x00")
                if name in copter.params:
                    param_value(name)
        # Advance vehicle time with the wall clock; telemetry at the requested intervals
        # of vehicle time, emitted step by step so a loaded host does not thin it out.
        now = time.monotonic()
        narrator.link(copter, conn, now)
        if lockstep:  # what it missed is lost: its clock stood still meanwhile
            next_wall = max(next_wall, now - dt)
        while next_wall <= now:
            copter.step(dt * speedup)
            next_wall += dt
            narrator.copter(copter)
            if mode_change_at and copter.t >= mode_change_at[0]:
                copter.set_mode(mode_change_at[1])
                narrator.copter(copter, "--mode-at: a pilot's change")
                mode_change_at = None
            if reboot_at is not None and copter.t >= reboot_at:
                narrator.fault(copter, "rebooting (--reboot-at): its clock starts again from 0, on the ground")
                copter.__init__(copter.sysid, copter.home, copter.warmup, copter.lag, copter.param_set,
                                copter.response_kind)
                narrator.reset(copter)
                last_sent.clear()
                reboot_at = None
            if param_at is not None and copter.t >= param_at[0]:
                copter.params[param_at[1]] = param_at[2]
                narrator.fault(copter, f"{param_at[1]} = {param_at[2]:g} (--param-at), PARAM_VALUE sent")
                param_value(param_at[1])
                param_at = None
            if silent_at is not None and copter.t >= silent_at and not silent:
                silent = True
                narrator.fault(copter, "silent from now (--silent-at): sends nothing")
            telemetry()
        while outbox and outbox[0][0] <= copter.t:
            _, msg = outbox.popleft()
            if silent:
                continue
            try:
                packet = msg.pack(conn.mav)  # its sequence number is used even if the packet is lost
                conn.mav.seq = (conn.mav.seq + 1) % 256
                if not (loss and lose_out.random() < loss):
                    conn.write(packet)
            except OSError:
                pass  # nobody listening yet
        time.sleep(max(0.0, min(dt, next_wall - time.monotonic())))


def main(args) -> int:
    """`stringnet vehicle`: serve one emulated copter until terminated."""
    import signal as _signal

    from .link import BridgeInputError, LinkLost, check_address, check_url, read_signing_key, reason
    from pymavlink import mavutil

    try:
        check_url(args.listen, schemes=("udpin", "udpout", "tcpin", "tcp"))
        home = parse_home(args.home)
        mode_at = None
        if args.mode_at:
            t, name = parse_at(args.mode_at, "--mode-at", "T:MODE")
            if name.upper() not in MODES:
                raise ValueError(f"--mode-at {args.mode_at!r}: MODE must be one of {', '.join(MODES)}")
            mode_at = (t, MODES[name.upper()])
        params = CopterParams()
        for item in args.param or []:
            name, value = parse_param(item, "--param")
            params.values[name] = value
        param_at = None
        if args.param_at:
            t, item = parse_at(args.param_at, "--param-at", "T:NAME=VALUE")
            param_at = (t, *parse_param(item, "--param-at"))
        key = read_signing_key(args.signing_key) if args.signing_key else None
        if args.parent is not None and args.parent != os.getppid():
            raise ValueError(f"--parent {args.parent}: not this process's parent (that is {os.getppid()})")
        copter = Copter(args.sysid, home, warmup=args.warmup, lag=args.lag, params=params, response=args.response)
        record = open(args.record, "w", buffering=1) if args.record else None  # line by line: a SIGKILL loses no line
    except OSError as exc:
        print(f"stringnet vehicle: bad argument: --record {args.record}: {exc.strerror}", file=sys.stderr)
        return 2
    except (ValueError, KeyError, BridgeInputError) as exc:
        print(f"stringnet vehicle: bad argument: {exc}", file=sys.stderr)
        return 2
    try:
        check_address(args.listen)  # an address that no interface has, a name that does not resolve
        conn = mavutil.mavlink_connection(args.listen, source_system=args.sysid, source_component=1,
                                          dialect="ardupilotmega")
    except (LinkLost, OSError) as exc:
        why = str(exc) if isinstance(exc, LinkLost) else f"cannot listen there ({reason(exc)})"
        print(f"stringnet vehicle: bad argument: --listen {args.listen}: {why}", file=sys.stderr)
        return 2
    if key is not None:
        conn.setup_signing(key, sign_outgoing=True, allow_unsigned_callback=lambda mav, msg_id: False)
    stopping = []
    _signal.signal(_signal.SIGTERM, lambda *a: stopping.append("SIGTERM"))

    def stop() -> bool:
        # An orphan is re-parented: its parent's id is then another's (a SIGKILLed bridge).
        if args.parent is not None and not stopping and os.getppid() != args.parent:
            stopping.append(f"its parent, process {args.parent}, is gone")
        return bool(stopping)

    def say(line: str) -> None:
        try:
            print(f"system {args.sysid}, {line}", flush=True)
        except OSError:  # nobody reads the log any more: the vehicle flies on
            pass

    seed = args.sysid if args.loss_seed is None else args.loss_seed
    faults = f", {args.loss:.0%} packet loss each way (seed {seed})" if args.loss else ""
    print(f"stringnet vehicle: system {args.sysid} listening on {args.listen}, home {home[0]:.7f},{home[1]:.7f},"
          f"{home[2]:g}, speedup {args.speedup:g}{faults}", flush=True)
    try:
        serve(conn, copter, speedup=args.speedup, loss=args.loss, latency=args.latency,
              silent_at=args.silent_at, mode_change_at=mode_at, seed=seed, stop=stop,
              reboot_at=args.reboot_at, param_at=param_at, record=record, say=say, lockstep=args.lockstep)
        say(f"t = {copter.t:7.2f} s: stopped ({stopping[0]})")
    except KeyboardInterrupt:
        say(f"t = {copter.t:7.2f} s: stopped (Ctrl-C)")
    finally:
        conn.close()
        if record is not None:
            record.close()
    return 0


MAX_HOME_ALTITUDE = 10_000.0  # m, either way: past Everest, and well inside GLOBAL_POSITION_INT's int32 mm


def parse_home(text: str) -> tuple[float, float, float]:
    """--home LAT,LON[,ALT] (degrees, metres), e.g. -35.36,149.16,584."""
    try:
        parts = [float(x) for x in text.split(",")]
    except ValueError:
        parts = []
    if (len(parts) not in (2, 3) or not all(math.isfinite(x) for x in parts) or abs(parts[0]) > 90
            or abs(parts[1]) > 180 or (len(parts) == 3 and abs(parts[2]) > MAX_HOME_ALTITUDE)):
        raise ValueError(f"--home {text!r}: must be LAT,LON[,ALT] (degrees within +-90, +-180; metres within "
                         f"+-{MAX_HOME_ALTITUDE:g})")
    return (parts[0], parts[1], parts[2] if len(parts) == 3 else 0.0)


def parse_at(text: str, option: str, form: str) -> tuple[float, str]:
    """T:REST of a fault knob: T a finite number of vehicle seconds >= 0, and the rest."""
    t, sep, rest = text.partition(":")
    try:
        at = float(t)
    except ValueError:
        at = math.nan
    if not sep or not (math.isfinite(at) and at >= 0):
        raise ValueError(f"{option} {text!r}: must be {form} with T a number of vehicle seconds >= 0")
    return at, rest


def parse_param(text: str, option: str) -> tuple[str, float]:
    """NAME=VALUE of a parameter the emulator has (VALUE may be nan or inf: a fault knob)."""
    name, sep, value = text.partition("=")
    if not sep or name not in CopterParams().values:
        raise ValueError(f"{option} {text!r}: must be NAME=VALUE with NAME one of {', '.join(CopterParams().values)}")
    try:
        return name, float(value)
    except ValueError:
        raise ValueError(f"{option} {text!r}: VALUE must be a number") from None

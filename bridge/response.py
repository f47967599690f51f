"""How an ArduCopter in GUIDED follows a horizontal velocity setpoint.

The model follows ArduCopter's own chain (AC_PosControl with AP_Math/control.cpp), in
three stages, each stepped every MODEL_STEP of vehicle time:

1. Transport: a setpoint acts INPUT_DELAY after it was sent (MAVLink, the 400 Hz loop
   picking it up; fitted).
2. The command shaper, which ArduCopter runs on the setpoint before any feedback: its
   target velocity v_t moves with an acceleration a_t that is jerk-limited (PSC_JERK_XY)
   towards a square-root controller of the velocity error (gain PSC_JERK_XY /
   WPNAV_ACCEL), whose size is limited to WPNAV_ACCEL with braking along v_t first (the
   corner limiter). The target position p_t integrates v_t. This stage is what makes the
   63 % time grow with the step: a 2 m/s step is mostly ramp, a 10 m/s step mostly
   acceleration ceiling.
3. Tracking: the vehicle's position and velocity loops (PSC_POSXY_P, PSC_VELXY_P and _I)
   with a_t as feed-forward, through an attitude lag, against the airframe's drag (linear
   and quadratic in speed). The position loop pulling the vehicle back onto p_t after a
   lagging ramp is the small overshoot of the measurements.

What the parameters do not give (INPUT_DELAY, ATTITUDE_LAG, the drag, the corner
limiter's pre-limit) was fitted to shared/sitl/guided_velocity_steps.csv (ArduCopter SITL
4.7.0-dev, copter.parm defaults); tests/test_bridge_response.py replays it and states the
error per segment. ``FirstOrderResponse`` is the earlier, simpler model: a first-order
lag under the acceleration limit.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

MODEL_STEP = 0.01  # s of vehicle time per model step (the fit used this step)

# Fitted to the measured SITL response (see the module docstring).
INPUT_DELAY = 0.094         # s from sending a setpoint to the shaper using it
ATTITUDE_LAG = 0.0095       # s, time constant from the commanded to the achieved acceleration
DRAG_LINEAR = 0.0151        # 1/s
DRAG_QUADRATIC = 0.0323     # 1/m: drag acceleration = (DRAG_LINEAR + DRAG_QUADRATIC |v|) v
CORNER_PRELIMIT = 1.225     # the shaper's demand is first limited to this many WPNAV_ACCEL


@dataclass(frozen=True)
class VehicleParameter:
    """A parameter the bridge or the emulator reads: its scale to SI units and the range
    ArduPilot documents for it."""

    name: str
    scale: float
    low: float
    high: float
    unit: str

    def check(self, value) -> str | None:
        """None if `value` is usable, else the rule it breaks (for a one-line message)."""
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            return f"must be a finite number in [{self.low:g}, {self.high:g}] {self.unit}"
        if value <= 0 or not self.low <= value <= self.high:
            return f"must be in [{self.low:g}, {self.high:g}] {self.unit}"
        return None


# Ranges as ArduPilot's parameter documentation gives them (AC_WPNav, AC_PosControl).
PARAMETERS = {p.name: p for p in (
    VehicleParameter("WPNAV_SPEED", 0.01, 10.0, 2000.0, "cm/s"),
    VehicleParameter("WPNAV_ACCEL", 0.01, 50.0, 500.0, "cm/s^2"),
    VehicleParameter("PSC_JERK_XY", 1.0, 1.0, 20.0, "m/s^3"),
    VehicleParameter("PSC_POSXY_P", 1.0, 0.1, 10.0, "1/s"),
    VehicleParameter("PSC_VELXY_P", 1.0, 0.1, 10.0, "1/s"),
    VehicleParameter("PSC_VELXY_I", 1.0, 0.01, 10.0, "1/s^2"),
)}
# What the bridge reads before arming: the limits and what its compensation models.
BRIDGE_PARAMETERS = ("WPNAV_SPEED", "WPNAV_ACCEL", "PSC_JERK_XY")
# ArduCopter's defaults (copter.parm), as the SITL measurements read them back.
ARDUCOPTER_DEFAULTS = {"WPNAV_SPEED": 1000.0, "WPNAV_ACCEL": 250.0, "PSC_JERK_XY": 5.0, "PSC_POSXY_P": 1.0,
                       "PSC_VELXY_P": 2.0, "PSC_VELXY_I": 1.0}


@dataclass(frozen=True)
class ResponseParams:
    """The model's constants in SI units."""

    accel_max: float = 2.5  # m/s^2 (WPNAV_ACCEL)
    jerk_max: float = 5.0   # m/s^3 (PSC_JERK_XY)
    pos_p: float = 1.0      # 1/s (PSC_POSXY_P)
    vel_p: float = 2.0      # 1/s (PSC_VELXY_P)
    vel_i: float = 1.0      # 1/s^2 (PSC_VELXY_I)
    input_delay: float = INPUT_DELAY

    @classmethod
    def from_vehicle(cls, values: dict) -> "ResponseParams":
        """From ArduCopter parameters (their names and units); a missing one takes its default."""
        def si(name):
            return float(values.get(name, ARDUCOPTER_DEFAULTS[name])) * PARAMETERS[name].scale

        return cls(accel_max=si("WPNAV_ACCEL"), jerk_max=si("PSC_JERK_XY"), pos_p=si("PSC_POSXY_P"),
                   vel_p=si("PSC_VELXY_P"), vel_i=si("PSC_VELXY_I"))

    @property
    def shaper_gain(self) -> float:
        """The shaper's velocity-error gain [1/s]: ArduCopter takes PSC_JERK_XY / WPNAV_ACCEL."""
        return self.jerk_max / self.accel_max


# -- 2-vectors as tuples: the emulator steps this hundreds of times a vehicle second.
def _length(v) -> float:
    return math.hypot(v[0], v[1])


def _limit(v, size: float):
    n = _length(v)
    return (v[0] * size / n, v[1] * size / n) if n > size else (v[0], v[1])


def _sqrt_controller(error, gain: float, limit: float, dt: float):
    """ArduPilot's square-root controller on a 2-vector: linear near zero, then the
    rate that stops in `limit` units per second squared, never past the error in dt."""
    n = _length(error)
    if n == 0.0:
        return (0.0, 0.0)
    linear = limit / (gain * gain)
    rate = math.sqrt(2.0 * limit * (n - linear / 2.0)) if n > linear else n * gain
    rate = min(rate, n / dt)
    return (error[0] * rate / n, error[1] * rate / n)


def _corner_limit(vel, accel, accel_max: float):
    """The size limit with braking first: along v, braking takes what it needs and the
    cross-track part the rest; otherwise cross-track goes first."""
    speed = _length(vel)
    if speed == 0.0:
        return _limit(accel, accel_max)
    accel = _limit(accel, CORNER_PRELIMIT * accel_max)
    unit = (vel[0] / speed, vel[1] / speed)
    along = accel[0] * unit[0] + accel[1] * unit[1]
    cross = (accel[0] - unit[0] * along, accel[1] - unit[1] * along)
    if along > 0.0:
        cross = _limit(cross, accel_max)
        along = min(along, math.sqrt(max(0.0, accel_max ** 2 - _length(cross) ** 2)))
    else:
        along = max(along, -accel_max)
        cross = _limit(cross, math.sqrt(max(0.0, accel_max ** 2 - along ** 2)))
    return (cross[0] + unit[0] * along, cross[1] + unit[1] * along)


class Shaper:
    """ArduCopter's command shaper (stage 2): the vehicle's own target velocity and
    acceleration. It depends on the setpoints only, so the bridge can run a copy."""

    def __init__(self, params: ResponseParams, velocity=(0.0, 0.0)):
        self.params = params
        self.reset(velocity)

    def reset(self, velocity=(0.0, 0.0), accel=(0.0, 0.0)) -> None:
        self.vel = (float(velocity[0]), float(velocity[1]))
        self.accel = (float(accel[0]), float(accel[1]))

    def copy(self) -> "Shaper":
        twin = Shaper(self.params)
        twin.vel, twin.accel = self.vel, self.accel
        return twin

    def step(self, setpoint, dt: float = MODEL_STEP) -> None:
        p = self.params
        error = (setpoint[0] - self.vel[0], setpoint[1] - self.vel[1])
        wanted = _corner_limit(self.vel, _sqrt_controller(error, p.shaper_gain, p.jerk_max, dt), p.accel_max)
        change = _limit((wanted[0] - self.accel[0], wanted[1] - self.accel[1]), p.jerk_max * dt)
        self.accel = (self.accel[0] + change[0], self.accel[1] + change[1])
        self.vel = (self.vel[0] + self.accel[0] * dt, self.vel[1] + self.accel[1] * dt)


class DelayLine:
    """Setpoints that act `delay` after they were given, in model time."""

    def __init__(self, delay: float):
        self.delay = delay
        self.queue: deque = deque()
        self.current = (0.0, 0.0)

    def push(self, t: float, setpoint) -> None:
        self.queue.append((t + self.delay, (float(setpoint[0]), float(setpoint[1]))))

    def at(self, t: float):
        """The setpoint acting at model time t."""
        while self.queue and self.queue[0][0] <= t + 1e-9:
            self.current = self.queue.popleft()[1]
        return self.current


class GuidedResponse:
    """The whole chain (transport, shaper, tracking) for the horizontal NED velocity."""

    def __init__(self, params: ResponseParams | None = None):
        self.params = params or ResponseParams()
        self.shaper = Shaper(self.params)
        self.line = DelayLine(self.params.input_delay)
        self.t = 0.0
        self._pending_time = 0.0    # vehicle time not yet stepped (steps are MODEL_STEP long)
        self.target_pos = (0.0, 0.0)
        self.pos = (0.0, 0.0)       # relative: only its difference to target_pos matters
        self.vel = (0.0, 0.0)
        self.accel = (0.0, 0.0)
        self.integral = (0.0, 0.0)
        self.demand = (0.0, 0.0)    # the loops' acceleration demand of the step before

    def command(self, setpoint) -> None:
        """The horizontal velocity wanted from now on (NED, m/s)."""
        if not self.line.queue or self.line.queue[-1][1] != (float(setpoint[0]), float(setpoint[1])):
            self.line.push(self.t, setpoint)

    def advance(self, dt: float) -> tuple[float, float]:
        """Run the model for dt of vehicle time; the velocity at the end."""
        self._pending_time += dt
        while self._pending_time >= MODEL_STEP - 1e-12:
            self._pending_time -= MODEL_STEP
            self._step(MODEL_STEP)
        return self.vel

    def _step(self, dt: float) -> None:
        p = self.params
        s = self.shaper
        s.step(self.line.at(self.t), dt)
        a_t, v_t = s.accel, s.vel
        # The target position integrates the shaped velocity (v_t is already the new one).
        old_v = (v_t[0] - a_t[0] * dt, v_t[1] - a_t[1] * dt)
        self.target_pos = (self.target_pos[0] + old_v[0] * dt + 0.5 * a_t[0] * dt * dt,
                           self.target_pos[1] + old_v[1] * dt + 0.5 * a_t[1] * dt * dt)
        wanted_v = (v_t[0] + p.pos_p * (self.target_pos[0] - self.pos[0]),
                    v_t[1] + p.pos_p * (self.target_pos[1] - self.pos[1]))
        error = (wanted_v[0] - self.vel[0], wanted_v[1] - self.vel[1])
        self.integral = (self.integral[0] + error[0] * dt, self.integral[1] + error[1] * dt)
        # The attitude loops act on the demand of the step before (one loop cycle late).
        demand, self.demand = self.demand, (a_t[0] + p.vel_p * error[0] + p.vel_i * self.integral[0],
                                            a_t[1] + p.vel_p * error[1] + p.vel_i * self.integral[1])
        follow = 1.0 - math.exp(-dt / ATTITUDE_LAG)
        self.accel = (self.accel[0] + follow * (demand[0] - self.accel[0]),
                      self.accel[1] + follow * (demand[1] - self.accel[1]))
        drag = DRAG_LINEAR + DRAG_QUADRATIC * _length(self.vel)
        net = (self.accel[0] - drag * self.vel[0], self.accel[1] - drag * self.vel[1])
        self.pos = (self.pos[0] + self.vel[0] * dt, self.pos[1] + self.vel[1] * dt)
        self.vel = (self.vel[0] + net[0] * dt, self.vel[1] + net[1] * dt)
        self.t += dt


class FirstOrderResponse:
    """The earlier model: v' = (v_sp - v) / lag, its change limited to WPNAV_ACCEL."""

    def __init__(self, lag: float, accel_max: float):
        if not (lag > 0 and math.isfinite(lag)):
            raise ValueError(f"--lag {lag!r}: must be a positive number of seconds")
        self.lag, self.accel_max = lag, accel_max
        self.setpoint = (0.0, 0.0)
        self.vel = (0.0, 0.0)

    def command(self, setpoint) -> None:
        self.setpoint = (float(setpoint[0]), float(setpoint[1]))

    def advance(self, dt: float) -> tuple[float, float]:
        share = 1.0 - math.exp(-dt / self.lag)
        change = _limit(((self.setpoint[0] - self.vel[0]) * share, (self.setpoint[1] - self.vel[1]) * share),
                        self.accel_max * dt)
        self.vel = (self.vel[0] + change[0], self.vel[1] + change[1])
        return self.vel


RESPONSES = ("arducopter", "first-order")

"""From a defender's commanded acceleration to a MAVLink velocity setpoint.

The controller gives an acceleration u for the defender model r' = v, v' = u - C_d v.
Held for one control period T from the measured velocity v, that model reaches

    v(T) = v e^(-C_d T) + u (1 - e^(-C_d T)) / C_d.

A vehicle does not jump to a velocity setpoint: it approaches it, about as a first-order
lag with its own time constant tau (v' = (v_sp - v) / tau), and over one period covers
only the fraction 1 - e^(-T/tau) of the way. Sending v(T) itself would give it about
T / tau of the commanded acceleration, so the setpoint leads by the inverse fraction:

    v_sp = v + (v(T) - v) / (1 - e^(-T/tau)),

with which that lag ends the period at the model's v(T) (the change is capped at what
the vehicle's acceleration limit can use, WPNAV_ACCEL * (T + tau)). tau = 0 sends v(T). The horizontal
setpoint is clamped to the vehicle's speed limit; the vertical one holds the altitude, a
proportional term on the altitude error clamped to the climb and descent limits.

That first-order lead is what ``--velocity-lag`` asks for. By default the bridge instead
leads by the response ArduCopter actually has (``ResponseLead``, bridge/response.py): a
setpoint acts INPUT_DELAY after it is sent, through the vehicle's own jerk-limited shaper.
The shaper depends on the setpoints alone, so the bridge runs a copy of it. Each period:

1. prediction over the delay: the copy is advanced through the setpoints still on their
   way, to the target velocity v_d the vehicle will have when this setpoint starts to act;
2. the model's velocity one period on from there, v_goal = v_d e^(-C_d T) + u (1 - e^(-C_d T)) / C_d;
3. the shaper's acceleration that ends the period at v_goal: the mean acceleration needed,
   what the jerk limit lets the shaper's acceleration reach in a period (a linear ramp from
   its present value), capped at WPNAV_ACCEL;
4. the setpoint that makes the shaper ask for that acceleration: ArduCopter's square-root
   controller is linear below WPNAV_ACCEL, so the velocity error is the acceleration over its
   gain PSC_JERK_XY / WPNAV_ACCEL, added to the shaper's velocity at mid-period.

The copy is re-anchored on the measured velocity when they part by more than
RESYNC_ERROR (a setpoint lost on the way, a GUID_TIMEOUT, a mode the bridge did not fly).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from .frames import enu_to_ned
from .response import MODEL_STEP, ResponseParams, Shaper

RESYNC_ERROR = 1.0  # m/s between the shaper copy and the measured velocity that re-anchors the copy

# Velocity only: ignore position, acceleration, yaw and yaw rate (3527).
VELOCITY_TYPE_MASK = (
    mavlink.POSITION_TARGET_TYPEMASK_X_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_Y_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_Z_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_AX_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_AY_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_AZ_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE
    | mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
)


@dataclass
class VehicleLimits:
    """A vehicle's GUIDED limits, as read from its parameters (WPNAV_SPEED and
    WPNAV_SPEED_UP/DN in cm/s, WPNAV_ACCEL in cm/s^2); defaults are ArduCopter's."""

    speed: float = 10.0      # m/s, horizontal
    climb: float = 2.5       # m/s
    descent: float = 1.5     # m/s
    accel: float = 2.5       # m/s^2

    def validate(self) -> None:
        for name in ("speed", "climb", "descent", "accel"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"VehicleLimits.{name} = {value!r}: must be a positive number")


def velocity_setpoint(v_enu: np.ndarray, u_enu: np.ndarray, drag: float, period: float, limits: VehicleLimits,
                      altitude: float, target_altitude: float, k_altitude: float = 1.0, lag: float = 0.0) -> np.ndarray:
    """The NED velocity [m/s] to command for one period: horizontal from the model, led by
    the vehicle's velocity time constant `lag` [s], vertical from the altitude error."""
    if not (drag > 0 and period > 0):
        raise ValueError("drag and period must be positive")
    if not (lag >= 0 and math.isfinite(lag)):
        raise ValueError(f"lag = {lag!r}: must be a finite number of seconds >= 0")
    decay = math.exp(-drag * period)
    u = np.asarray(u_enu, dtype=float)[:2]
    v0 = np.asarray(v_enu, dtype=float)[:2]
    v = v0 * decay + u * (1.0 - decay) / drag
    if lag > 0:
        lead = (v - v0) / -math.expm1(-period / lag)  # about tau / T times the model's change
        # No more than the vehicle's own acceleration limit can use: a setpoint that is lost
        # on the way leaves the vehicle heading for this one a period longer.
        cap = limits.accel * (period + lag)
        size = float(np.hypot(*lead))
        v = v0 + (lead if size <= cap else lead * (cap / size))
    speed = float(np.hypot(*v))
    if speed > limits.speed:
        v = v * (limits.speed / speed)
    climb = float(np.clip(k_altitude * (target_altitude - altitude), -limits.descent, limits.climb))
    return enu_to_ned(np.array([v[0], v[1], climb]))


def set_position_target(mav, time_boot_ms: int, target_system: int, v_ned: np.ndarray):
    """SET_POSITION_TARGET_LOCAL_NED with velocity only, in MAV_FRAME_LOCAL_NED."""
    return mav.set_position_target_local_ned_encode(
        int(time_boot_ms) & 0xFFFFFFFF, target_system, 1, mavlink.MAV_FRAME_LOCAL_NED, VELOCITY_TYPE_MASK,
        0.0, 0.0, 0.0, float(v_ned[0]), float(v_ned[1]), float(v_ned[2]), 0.0, 0.0, 0.0, 0.0, 0.0)


class ResponseLead:
    """One vehicle's ArduCopter-response lead (module docstring, steps 1-4), in ENU.

    The prediction (step 1) starts where the copy is and takes the same model steps
    through the same setpoints as the copy will take next period, up to its last whole
    step: it keeps its state there, and the next period carries the copy on from it
    instead of stepping that stretch again (the loop's largest cost per vehicle)."""

    def __init__(self, params: ResponseParams):
        self.params = params
        self.shaper = Shaper(params)
        self.in_flight: deque = deque()  # (vehicle time it acts, setpoint) of setpoints sent
        self.acting = (0.0, 0.0)
        self.t: float | None = None
        # The prediction's state after its last whole model step: (time it started, time
        # of that step's start, the shaper's velocity and acceleration after it, the
        # setpoint acting, how many of in_flight it had taken).
        self._carried: tuple | None = None

    @staticmethod
    def _advance(shaper: Shaper, queue: deque, acting, t0: float, t1: float, keep: bool = False):
        """Step `shaper` from t0 to t1 through the setpoints in `queue` (consumed); with
        `keep`, also (start of the last whole step, the shaper's velocity and acceleration
        after it, the setpoint acting, setpoints consumed by then), or None without one."""
        t, used, kept = t0, 0, None
        while t < t1 - 1e-9:
            while queue and queue[0][0] <= t + 1e-9:
                acting = queue.popleft()[1]
                used += 1
            dt = min(MODEL_STEP, t1 - t)
            shaper.step(acting, dt)
            if keep and dt == MODEL_STEP:
                kept = (t, shaper.vel, shaper.accel, acting, used)
            t += dt
        return acting, kept

    def _catch_up(self, now: float) -> None:
        """The copy from self.t to now, from the last prediction's state where it reaches
        as far as the copy's own steps would (the same steps on the same setpoints)."""
        carried, self._carried = self._carried, None
        if carried is not None:
            start, before, vel, accel, acting, used = carried
            # The copy's own step from `before` would be whole too: it reaches that state.
            if start == self.t and before < now - 1e-9 and min(MODEL_STEP, now - before) == MODEL_STEP:
                for _ in range(used):
                    self.in_flight.popleft()
                self.shaper.vel, self.shaper.accel, self.acting = vel, accel, acting
                self.acting, _ = self._advance(self.shaper, self.in_flight, self.acting, before + MODEL_STEP, now)
                return
        self.acting, _ = self._advance(self.shaper, self.in_flight, self.acting, self.t, now)

    def setpoint(self, now: float, v_enu, u_enu, drag: float, period: float) -> tuple[float, float]:
        """The horizontal ENU velocity setpoint to send at vehicle time `now`."""
        p = self.params
        v_meas = (float(v_enu[0]), float(v_enu[1]))
        if self.t is None or now < self.t:
            self.shaper.reset(v_meas)
            self.in_flight.clear()
            self.acting, self.t, self._carried = v_meas, now, None
        self._catch_up(now)
        self.t = now
        if math.hypot(self.shaper.vel[0] - v_meas[0], self.shaper.vel[1] - v_meas[1]) > RESYNC_ERROR:
            self.shaper.reset(v_meas)
        # 1. Where the vehicle's target will be when this setpoint starts to act.
        ahead = self.shaper.copy()
        _, kept = self._advance(ahead, deque(self.in_flight), self.acting, now, now + p.input_delay, keep=True)
        self._carried = None if kept is None else (now, *kept)
        (vdx, vdy), (a0x, a0y) = ahead.vel, ahead.accel
        # 2. The defender model's velocity one period on from there.
        decay = math.exp(-drag * period)
        gx = vdx * decay + float(u_enu[0]) * (1.0 - decay) / drag
        gy = vdy * decay + float(u_enu[1]) * (1.0 - decay) / drag
        # 3. The shaper acceleration that ends the period there, within its jerk and ceiling.
        reach = p.jerk_max * period  # how far its acceleration moves in one period
        nx, ny = (gx - vdx) / period - a0x, (gy - vdy) / period - a0y  # the mean acceleration's change wanted
        size = math.hypot(nx, ny)
        half = reach / 2.0  # a full-period ramp moves the mean by half its end value
        if size == 0.0:
            cx, cy = nx, ny
        else:  # below half, a ramp of length D/jerk then held: mean change D (1 - D / (2 reach)) = size
            d = reach if size >= half else reach * (1.0 - math.sqrt(1.0 - size / half))
            cx, cy = nx / size * d, ny / size * d
        ax, ay = a0x + cx, a0y + cy
        accel_size = math.hypot(ax, ay)
        if accel_size > p.accel_max:
            ax, ay = ax * (p.accel_max / accel_size), ay * (p.accel_max / accel_size)
        # 4. The setpoint whose error makes the shaper's linear square-root controller ask that.
        sp = (vdx + (gx - vdx) / 2.0 + ax / p.shaper_gain, vdy + (gy - vdy) / 2.0 + ay / p.shaper_gain)
        self.in_flight.append((now + p.input_delay, sp))
        return sp


def lead_setpoint(lead: ResponseLead, now: float, v_enu, u_enu, drag: float, period: float, limits: VehicleLimits,
                  altitude: float, target_altitude: float, k_altitude: float = 1.0) -> np.ndarray:
    """The NED velocity [m/s] to command: horizontal from `lead`, clamped to the speed
    limit; vertical from the altitude error, as velocity_setpoint does."""
    if not (drag > 0 and period > 0):
        raise ValueError("drag and period must be positive")
    vx, vy = lead.setpoint(now, v_enu, u_enu, drag, period)
    speed = math.hypot(vx, vy)
    if speed > limits.speed:
        vx, vy = vx * (limits.speed / speed), vy * (limits.speed / speed)
        lead.in_flight[-1] = (lead.in_flight[-1][0], (vx, vy))
    climb = min(max(k_altitude * (target_altitude - altitude), -limits.descent), limits.climb)
    return np.array([vy, vx, -climb])  # NED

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from .frames import enu_to_ned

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

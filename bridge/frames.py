"""The one place where frames are converted.

The scenario's plane is East-North (ENU, metres) about an origin (lat0, lon0, h0).
MAVLink vehicles report WGS-84 latitude/longitude (GLOBAL_POSITION_INT, 1e-7 degree,
altitude in millimetres) and take velocities in North-East-Down (MAV_FRAME_LOCAL_NED).

Geodetic <-> ENU goes through Earth-centred Earth-fixed coordinates on the WGS-84
ellipsoid, so it is exact up to floating-point rounding (well under a millimetre at
tens of kilometres). What limits the positions the bridge sees is GLOBAL_POSITION_INT's
quantisation: 1e-7 degree is at most 11.1 mm north and 11.1 cos(lat) mm east, i.e. a
planar error below 8 mm per fix after rounding to the nearest unit.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["WGS84_A", "WGS84_F", "geodetic_to_ecef", "ecef_to_geodetic", "geodetic_to_enu", "enu", "enu_to_geodetic",
           "enu_to_ned", "ned_to_enu", "QUANTISATION_ERROR_M"]

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
_E2 = WGS84_F * (2.0 - WGS84_F)
# Half a unit of 1e-7 degree on a meridian, in metres: the worst planar error is sqrt(2) of it.
QUANTISATION_ERROR_M = math.sqrt(2.0) * 0.5e-7 * math.pi / 180.0 * 6399593.6


def _ecef(lat_deg: float, lon_deg: float, h: float) -> tuple[float, float, float]:
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = WGS84_A / math.sqrt(1.0 - _E2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
            (n * (1.0 - _E2) + h) * math.sin(lat))


def geodetic_to_ecef(lat_deg: float, lon_deg: float, h: float = 0.0) -> np.ndarray:
    return np.array(_ecef(lat_deg, lon_deg, h))


def ecef_to_geodetic(xyz: np.ndarray) -> tuple[float, float, float]:
    """Latitude and longitude [deg] and ellipsoidal height [m]; a few fixed-point
    iterations on the latitude converge to rounding for any point near the surface."""
    x, y, z = (float(v) for v in xyz)
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - _E2))
    for _ in range(8):
        n = WGS84_A / math.sqrt(1.0 - _E2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - _E2 * n / (n + h)))
    n = WGS84_A / math.sqrt(1.0 - _E2 * math.sin(lat) ** 2)
    h = p / math.cos(lat) - n
    return math.degrees(lat), math.degrees(lon), h


def _axes(lat_deg: float, lon_deg: float) -> tuple:
    """The East, North and Up unit vectors at (lat, lon), in ECEF."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return ((-so, co, 0.0), (-sl * co, -sl * so, cl), (cl * co, cl * so, sl))


def _rotation(lat_deg: float, lon_deg: float) -> np.ndarray:
    """Rows: the East, North and Up unit vectors at (lat, lon), in ECEF."""
    return np.array(_axes(lat_deg, lon_deg))


def enu(lat_deg: float, lon_deg: float, h: float, origin: tuple[float, float, float]) -> tuple[float, float, float]:
    """geodetic_to_enu as a tuple of floats, in scalar arithmetic: the bridge converts
    every fix of every vehicle (numpy's small arrays cost more than the arithmetic)."""
    x, y, z = _ecef(lat_deg, lon_deg, h)
    x0, y0, z0 = _ecef(*origin)
    dx, dy, dz = x - x0, y - y0, z - z0
    east, north, up = _axes(origin[0], origin[1])  # east has no z part
    return (east[0] * dx + east[1] * dy, north[0] * dx + north[1] * dy + north[2] * dz,
            up[0] * dx + up[1] * dy + up[2] * dz)


def geodetic_to_enu(lat_deg: float, lon_deg: float, h: float, origin: tuple[float, float, float]) -> np.ndarray:
    """(east, north, up) [m] of a point relative to origin = (lat0, lon0, h0)."""
    return np.array(enu(lat_deg, lon_deg, h, origin))


def enu_to_geodetic(enu: np.ndarray, origin: tuple[float, float, float]) -> tuple[float, float, float]:
    lat0, lon0, h0 = origin
    xyz = geodetic_to_ecef(lat0, lon0, h0) + _rotation(lat0, lon0).T @ np.asarray(enu, dtype=float)
    return ecef_to_geodetic(xyz)


def enu_to_ned(v: np.ndarray) -> np.ndarray:
    """(east, north, up) -> (north, east, down); works on (..., 3) arrays."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)


def ned_to_enu(v: np.ndarray) -> np.ndarray:
    """(north, east, down) -> (east, north, up); its own inverse's mirror."""
    v = np.asarray(v, dtype=float)
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)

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


def geodetic_to_ecef(lat_deg: float, lon_deg: float, h: float = 0.0) -> np.ndarray:
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = WGS84_A / math.sqrt(1.0 - _E2 * math.sin(lat) ** 2)
    return np.array([(n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
                     (n * (1.0 - _E2) + h) * math.sin(lat)])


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


def _rotation(lat_deg: float, lon_deg: float) -> np.ndarray:
    """Rows: the East, North and Up unit vectors at (lat, lon), in ECEF."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-so, co, 0.0], [-sl * co, -sl * so, cl], [cl * co, cl * so, sl]])


def enu(lat_deg: float, lon_deg: float, h: float, origin: tuple[float, float, float]) -> tuple[float, float, float]:
    """geodetic_to_enu as a tuple of floats, in scalar arithmetic: the bridge converts
    every fix of every vehicle (numpy's small arrays cost more than the arithmetic)."""
    lat0, lon0, h0 = origin
    la, lo, la0, lo0 = math.radians(lat_deg), math.radians(lon_deg), math.radians(lat0), math.radians(lon0)
    sl, cl, so, co = math.sin(la), math.cos(la), math.sin(lo), math.cos(lo)
    sl0, cl0, so0, co0 = math.sin(la0), math.cos(la0), math.sin(lo0), math.cos(lo0)
    n = WGS84_A / math.sqrt(1.0 - _E2 * sl * sl)
    n0 = WGS84_A / math.sqrt(1.0 - _E2 * sl0 * sl0)
    dx = (n + h) * cl * co - (n0 + h0) * cl0 * co0
    dy = (n + h) * cl * so - (n0 + h0) * cl0 * so0
    dz = (n * (1.0 - _E2) + h) * sl - (n0 * (1.0 - _E2) + h0) * sl0
    return (-so0 * dx + co0 * dy, -sl0 * co0 * dx - sl0 * so0 * dy + cl0 * dz, cl0 * co0 * dx + cl0 * so0 * dy + sl0 * dz)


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

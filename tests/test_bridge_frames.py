"""The bridge's frame conversions and setpoints (the first pieces of the MAVLink bridge)."""

import io
import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from stringnet.bridge import frames, setpoints


def test_geodetic_round_trip_and_local_scale():
    origin = (42.2936, -83.7166, 260.0)  # Ann Arbor
    rng = np.random.default_rng(1)
    for enu in rng.uniform(-5000, 5000, (50, 3)) * [1, 1, 0.02]:
        lat, lon, h = frames.enu_to_geodetic(enu, origin)
        np.testing.assert_allclose(frames.geodetic_to_enu(lat, lon, h, origin), enu, atol=1e-6)
    # One arc-second is M dphi north and N cos(lat) dlambda east, with the meridian and
    # prime-vertical radii M and N of the ellipsoid at this latitude.
    north = frames.geodetic_to_enu(origin[0] + 1 / 3600, origin[1], origin[2], origin)
    east = frames.geodetic_to_enu(origin[0], origin[1] + 1 / 3600, origin[2], origin)
    assert north[1] == pytest.approx(30.87, abs=0.02) and abs(north[0]) < 1e-9
    e2 = frames.WGS84_F * (2 - frames.WGS84_F)
    s2 = math.sin(math.radians(origin[0])) ** 2
    N = frames.WGS84_A / math.sqrt(1 - e2 * s2)
    M = frames.WGS84_A * (1 - e2) / (1 - e2 * s2) ** 1.5
    arcsec = math.radians(1 / 3600)
    assert north[1] == pytest.approx((M + origin[2]) * arcsec, rel=1e-6)
    assert east[0] == pytest.approx((N + origin[2]) * math.cos(math.radians(origin[0])) * arcsec, rel=1e-6)
    # The message's 1e-7 degree quantisation is the stated bound.
    step = frames.geodetic_to_enu(origin[0] + 0.5e-7, origin[1] + 0.5e-7, origin[2], origin)
    assert np.hypot(step[0], step[1]) <= frames.QUANTISATION_ERROR_M < 0.008


def test_enu_ned_is_the_one_swap():
    v = np.array([[1.0, 2.0, 3.0], [-4.0, 5.0, -6.0]])
    np.testing.assert_array_equal(frames.enu_to_ned(v), [[2.0, 1.0, -3.0], [5.0, -4.0, 6.0]])
    np.testing.assert_array_equal(frames.ned_to_enu(frames.enu_to_ned(v)), v)


def test_velocity_setpoint_integrates_the_model_and_clamps():
    limits = setpoints.VehicleLimits(speed=5.0)
    c, T = 1.5, 0.1
    v, u = np.array([2.0, -1.0]), np.array([3.0, 4.0])
    ned = setpoints.velocity_setpoint(v, u, c, T, limits, altitude=10.0, target_altitude=10.0)
    expected = v * math.exp(-c * T) + u * (1 - math.exp(-c * T)) / c
    np.testing.assert_allclose(ned, [expected[1], expected[0], 0.0])
    fast = setpoints.velocity_setpoint([20.0, 0.0], [50.0, 0.0], c, T, limits, 10.0, 10.0)
    assert np.hypot(fast[0], fast[1]) == pytest.approx(5.0)
    climb = setpoints.velocity_setpoint([0.0, 0.0], [0.0, 0.0], c, T, limits, altitude=0.0, target_altitude=20.0)
    assert climb[2] == pytest.approx(-limits.climb)  # NED: up is negative
    with pytest.raises(ValueError, match="VehicleLimits.speed"):
        setpoints.VehicleLimits(speed=-1.0).validate()


def test_the_lead_makes_a_lagging_vehicle_follow_the_commanded_acceleration():
    # A vehicle whose velocity approaches its setpoint as a first-order lag (tau = 0.4 s),
    # given setpoints at 10 Hz from its measured velocity, against the model v' = u - C_d v
    # solved exactly for the same piecewise-constant u.
    c, T, tau, limits = 0.5, 0.1, 0.4, setpoints.VehicleLimits(speed=50.0)

    def fly(lead):
        v_vehicle, v_model, worst = np.zeros(2), np.zeros(2), 0.0
        for k in range(100):
            u = np.array([1.5, 0.0]) if k < 50 else np.array([-1.0, 1.0])
            sp = setpoints.velocity_setpoint(v_vehicle, u, c, T, limits, 10.0, 10.0, lag=lead)
            target = np.array([sp[1], sp[0]])  # NED back to ENU
            for _ in range(100):  # the lag, integrated finely over the period
                v_vehicle = v_vehicle + (target - v_vehicle) * (T / 100) / tau
            v_model = v_model * math.exp(-c * T) + u * (1 - math.exp(-c * T)) / c
            worst = max(worst, float(np.linalg.norm(v_vehicle - v_model)))
        return worst

    led, plain = fly(tau), fly(0.0)
    assert led < 0.01 and plain > 1.0, (led, plain)  # 1.8 m/s behind without the lead
    with pytest.raises(ValueError, match="lag"):
        setpoints.velocity_setpoint([0.0, 0.0], [0.0, 0.0], c, T, limits, 10.0, 10.0, lag=-0.1)
    # An acceleration beyond the vehicle's limit: the lead stops at what the limit can use.
    sp = setpoints.velocity_setpoint([1.0, 0.0], [30.0, 40.0], c, T, limits, 10.0, 10.0, lag=tau)
    change = np.array([sp[1] - 1.0, sp[0]])
    assert np.linalg.norm(change) == pytest.approx(limits.accel * (T + tau))
    assert change[1] / change[0] == pytest.approx((40.0 - 0.0) / (30.0 - c * 1.0), rel=0.05)  # its direction kept


def test_the_setpoint_message_is_velocity_only_in_local_ned():
    assert setpoints.VELOCITY_TYPE_MASK == 3527
    mav = mavlink.MAVLink(io.BytesIO(), srcSystem=255, srcComponent=190)
    msg = setpoints.set_position_target(mav, 1234, 3, np.array([1.0, -2.0, 0.5]))
    decoded = mavlink.MAVLink(io.BytesIO()).decode(bytearray(msg.pack(mav)))
    assert decoded.get_type() == "SET_POSITION_TARGET_LOCAL_NED"
    assert decoded.coordinate_frame == mavlink.MAV_FRAME_LOCAL_NED and decoded.type_mask == 3527
    assert (decoded.vx, decoded.vy, decoded.vz, decoded.target_system) == (1.0, -2.0, 0.5, 3)



@pytest.mark.parametrize("lat0, lon0", [(45.0, 10.0), (-35.363262, 149.165237), (0.0, -120.0)])
def test_displacements_match_the_ellipsoids_radii_of_curvature(lat0, lon0):
    """Checked against independent formulas, not the module's own inverse: straight up is +up
    (the ellipsoid's normal); a small step north at height h is dlat = d / (M + h) and east
    dlon = d / ((N + h) cos lat), with the meridian radius M = a (1 - e^2) / W^3 and the
    prime-vertical N = a / W, W = sqrt(1 - e^2 sin^2 lat)."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    w = math.sqrt(1 - e2 * math.sin(math.radians(lat0)) ** 2)
    h = 12.0
    M, N = a * (1 - e2) / w**3 + h, a / w + h
    origin = (lat0, lon0, h)
    up = frames.geodetic_to_enu(lat0, lon0, 112.0, origin)
    np.testing.assert_allclose(up, [0.0, 0.0, 100.0], atol=1e-6)
    d = 1.0  # m: the curvature's drop over 1 m is 1 / (2 R), under 0.1 um
    north = frames.geodetic_to_enu(lat0 + math.degrees(d / M), lon0, 12.0, origin)
    np.testing.assert_allclose(north, [0.0, d, 0.0], atol=1e-6)
    east = frames.geodetic_to_enu(lat0, lon0 + math.degrees(d / (N * math.cos(math.radians(lat0)))), 12.0, origin)
    np.testing.assert_allclose(east, [d, 0.0, 0.0], atol=1e-6)

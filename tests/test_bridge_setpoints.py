"""The default setpoint lead (setpoints.ResponseLead) against the response it models
(response.GuidedResponse, fitted to ArduCopter SITL), and the pieces of that model by hand.

In closed loop at 10 Hz, a vehicle flown by the lead's setpoints tracks the defender
model's velocity v' = u - C_d v for the same piecewise-constant u; sent the model's v(T)
itself (no lead) it lags well behind."""

import math

import numpy as np
import pytest

from stringnet.bridge import response, setpoints
from stringnet.bridge.response import (MODEL_STEP, PARAMETERS, FirstOrderResponse, GuidedResponse, ResponseParams,
                                       Shaper)

DRAG, PERIOD = 0.5, 0.1
LIMITS = setpoints.VehicleLimits(speed=10.0, accel=2.5)


def inputs(k):
    """The defenders' commanded acceleration at period k: a push, a turn, a stop."""
    if k < 40:
        return np.array([1.5, 0.0])
    if k < 80:
        return np.array([-0.5, 1.5])
    return np.array([0.0, 0.0]) - 0.5 * np.array([0.0, 1.0]) * (k < 100)


def fly(lead: bool, periods=140, params=None):
    """(worst, RMS) velocity error of the vehicle against the defender model, after the
    first second, and the vehicle's last velocity."""
    params = params or ResponseParams()
    vehicle, model = GuidedResponse(params), np.zeros(2)
    lead_ = setpoints.ResponseLead(params)
    errors = []
    for k in range(periods):
        now = k * PERIOD
        v_enu = np.array([vehicle.vel[1], vehicle.vel[0]])  # the vehicle's NED, as ENU
        u = inputs(k)
        if lead:
            sp = setpoints.lead_setpoint(lead_, now, v_enu, u, DRAG, PERIOD, LIMITS, 10.0, 10.0)
        else:
            sp = setpoints.velocity_setpoint(v_enu, u, DRAG, PERIOD, LIMITS, 10.0, 10.0)
        vehicle.command(sp[:2])
        vehicle.advance(PERIOD)
        model = model * math.exp(-DRAG * PERIOD) + u * (1 - math.exp(-DRAG * PERIOD)) / DRAG
        if k >= 10:
            errors.append(float(np.hypot(vehicle.vel[1] - model[0], vehicle.vel[0] - model[1])))
    return max(errors), float(np.sqrt(np.mean(np.square(errors)))), vehicle


def test_the_lead_makes_the_modelled_arducopter_follow_the_defender_model():
    led_worst, led_rms, _ = fly(lead=True)
    plain_worst, plain_rms, _ = fly(lead=False)
    # Measured: 0.27 m/s RMS and 0.69 at worst (at the steps of u) with the lead; 1.26 and
    # 2.0 sending v(T) itself.
    assert led_rms < 0.35 and led_worst < 0.9, (led_rms, led_worst)
    assert plain_rms > 3.0 * led_rms and plain_worst > 1.5, (plain_rms, plain_worst)


def test_the_lead_follows_the_vehicles_own_limits():
    # A vehicle with a lower acceleration ceiling and a softer jerk limit, modelled from its
    # parameters (their units: cm/s^2, m/s^3): the lead still tracks it (measured 0.37 RMS).
    soft = ResponseParams.from_vehicle({"WPNAV_ACCEL": 200.0, "PSC_JERK_XY": 3.0, "PSC_VELXY_P": 3.0})
    assert (soft.accel_max, soft.jerk_max, soft.vel_p, soft.pos_p) == (2.0, 3.0, 3.0, 1.0)
    assert soft.shaper_gain == pytest.approx(1.5)
    _, rms, _ = fly(lead=True, params=soft)
    assert rms < 0.45, rms


def test_the_lead_speed_clamp_is_what_the_copy_expects_the_vehicle_to_do():
    lead = setpoints.ResponseLead(ResponseParams())
    sp = setpoints.lead_setpoint(lead, 0.0, [9.9, 0.0], [30.0, 0.0], DRAG, PERIOD, LIMITS, 10.0, 10.0)
    assert math.hypot(sp[0], sp[1]) == pytest.approx(LIMITS.speed)
    assert lead.in_flight[-1][1] == pytest.approx((sp[1], sp[0]))  # ENU, as clamped
    climb = setpoints.lead_setpoint(lead, 0.1, [0.0, 0.0], [0.0, 0.0], DRAG, PERIOD, LIMITS, 4.0, 10.0)
    assert climb[2] == pytest.approx(-LIMITS.climb)  # up is negative in NED
    with pytest.raises(ValueError, match="drag and period must be positive"):
        setpoints.lead_setpoint(lead, 0.2, [0.0, 0.0], [0.0, 0.0], 0.0, PERIOD, LIMITS, 10.0, 10.0)


def test_the_copy_re_anchors_on_the_measured_velocity_when_they_part():
    lead = setpoints.ResponseLead(ResponseParams())
    lead.setpoint(0.0, [0.0, 0.0], [1.0, 0.0], DRAG, PERIOD)
    assert lead.shaper.vel == (0.0, 0.0) and len(lead.in_flight) == 1
    # The vehicle is measured at 3 m/s east (a setpoint lost, GUID_TIMEOUT, another mode):
    # more than RESYNC_ERROR from the copy, which starts again from it.
    lead.setpoint(0.1, [3.0, 0.0], [0.0, 0.0], DRAG, PERIOD)
    assert lead.shaper.vel[0] == pytest.approx(3.0) and setpoints.RESYNC_ERROR < 3.0
    # Time going back (a new mission clock): everything is reset on the measured velocity.
    lead.setpoint(0.0, [1.0, 1.0], [0.0, 0.0], DRAG, PERIOD)
    assert lead.shaper.vel == (1.0, 1.0) and len(lead.in_flight) == 1


def test_the_square_root_controller_by_hand():
    # Linear below limit / gain^2 (gain * error), then the rate that stops within the limit.
    gain, limit, dt = 2.0, 2.5, 0.01
    assert response._sqrt_controller((0.0, 0.0), gain, limit, dt) == (0.0, 0.0)
    assert response._sqrt_controller((0.3, 0.0), gain, limit, dt) == pytest.approx((0.6, 0.0))
    big = response._sqrt_controller((0.0, 4.0), gain, limit, dt)
    assert big == pytest.approx((0.0, math.sqrt(2.0 * limit * (4.0 - limit / gain ** 2 / 2.0))))
    assert response._sqrt_controller((1e-5, 0.0), 1e6, limit, dt)[0] == pytest.approx(1e-5 / dt)  # never past it


def test_the_corner_limiter_brakes_first():
    # Along a velocity, braking takes what it needs; across it, the rest.
    assert response._corner_limit((0.0, 0.0), (3.0, 4.0), 2.5) == pytest.approx((1.5, 2.0))
    braking = response._corner_limit((5.0, 0.0), (-2.0, 1.0), 2.5)
    assert braking == pytest.approx((-2.0, 1.0))
    braking = response._corner_limit((5.0, 0.0), (-2.0, 2.0), 2.5)  # the cross part gets what is left
    assert braking == pytest.approx((-2.0, 1.5))
    speeding = response._corner_limit((5.0, 0.0), (2.5, 1.0), 2.5)
    assert speeding[1] == pytest.approx(1.0) and speeding[0] == pytest.approx(math.sqrt(2.5 ** 2 - 1.0))
    capped = response._corner_limit((5.0, 0.0), (100.0, 0.0), 2.5)
    assert capped == pytest.approx((2.5, 0.0))
    assert math.hypot(*response._corner_limit((5.0, 0.0), (-100.0, 100.0), 2.5)) == pytest.approx(2.5)


def test_the_shaper_ramps_at_the_jerk_limit_to_the_acceleration_ceiling():
    p = ResponseParams()
    s = Shaper(p)
    accel = []
    for _ in range(100):  # 1 s towards 10 m/s
        s.step((10.0, 0.0), MODEL_STEP)
        accel.append(s.accel[0])
    assert accel[0] == pytest.approx(p.jerk_max * MODEL_STEP)
    assert accel[29] == pytest.approx(p.jerk_max * 30 * MODEL_STEP)  # the ramp: 5 m/s^3
    assert max(accel) == pytest.approx(p.accel_max)  # then the ceiling
    twin = s.copy()
    twin.step((0.0, 0.0))
    assert s.vel != twin.vel and twin.params is p  # a copy, not the same


def test_the_response_delays_a_setpoint_by_the_input_delay():
    r = GuidedResponse()
    r.command((2.0, 0.0))
    r.command((2.0, 0.0))
    assert len(r.line.queue) == 1  # the same setpoint again is not queued twice
    r.advance(response.INPUT_DELAY - MODEL_STEP)
    assert r.shaper.vel == (0.0, 0.0)
    r.advance(3 * MODEL_STEP)
    assert r.shaper.vel[0] > 0.0
    r.advance(5.0)
    assert r.vel[0] == pytest.approx(2.0, abs=0.05) and abs(r.vel[1]) < 1e-6


def test_the_first_order_response_lags_under_its_acceleration_limit():
    with pytest.raises(ValueError, match="--lag 0"):
        FirstOrderResponse(0.0, 2.5)
    r = FirstOrderResponse(0.4, 2.5)
    r.command((0.1, 0.0))
    v = r.advance(0.4)
    assert v[0] == pytest.approx(0.1 * (1 - math.exp(-1.0)))
    r = FirstOrderResponse(0.4, 2.5)
    r.command((10.0, 0.0))
    assert r.advance(0.1)[0] == pytest.approx(0.25)  # 2.5 m/s^2 for 0.1 s


@pytest.mark.parametrize("name, value, rule", [
    ("WPNAV_ACCEL", math.nan, "must be a finite number in [50, 500] cm/s^2"),
    ("WPNAV_ACCEL", 49.0, "must be in [50, 500] cm/s^2"),
    ("WPNAV_ACCEL", 501.0, "must be in [50, 500] cm/s^2"),
    ("WPNAV_SPEED", 0.0, "must be in [10, 2000] cm/s"),
    ("PSC_JERK_XY", "5", "must be a finite number in [1, 20] m/s^3"),
])
def test_a_parameter_outside_its_documented_range_is_named(name, value, rule):
    assert PARAMETERS[name].check(value) == rule
    assert PARAMETERS[name].check(PARAMETERS[name].low) is None and PARAMETERS[name].check(PARAMETERS[name].high) is None


def first_setpoint(v_goal):
    """The lead's first setpoint from rest, for a u that takes the defender model to
    v_goal east in one period; and the lead."""
    lead = setpoints.ResponseLead(ResponseParams())
    u = v_goal * DRAG / (1.0 - math.exp(-DRAG * PERIOD))
    return lead.setpoint(0.0, [0.0, 0.0], [u, 0.0], DRAG, PERIOD), lead


@pytest.mark.parametrize("v_goal", [0.01, 0.1])
def test_the_leads_steps_3_and_4_by_hand(v_goal):
    """From rest the copy predicts rest (v_d = a_0 = 0). Step 3: the mean acceleration wanted
    is v_goal / T; a ramp at PSC_JERK_XY reaches `reach` = jerk T in a period and moves the
    mean by half its end value, so below reach / 2 the ramp is cut short (D (1 - D / (2
    reach)) = wanted), above it the whole ramp. Step 4: the setpoint is the velocity at
    mid-period plus that acceleration over the shaper's gain."""
    p = ResponseParams()
    sp, lead = first_setpoint(v_goal)
    wanted, reach = v_goal / PERIOD, p.jerk_max * PERIOD
    accel = reach * (1.0 - math.sqrt(1.0 - wanted / (reach / 2.0))) if wanted < reach / 2.0 else reach
    assert sp[0] == pytest.approx(v_goal / 2.0 + accel / p.shaper_gain) and sp[1] == pytest.approx(0.0)
    assert lead.in_flight[-1] == (pytest.approx(p.input_delay), (pytest.approx(sp[0]), pytest.approx(0.0)))


def test_the_lead_caps_the_acceleration_at_wpnav_accel():
    # Held at a big u, the copy's acceleration climbs a ramp a period and stops at the ceiling:
    # then each setpoint leads the copy's mid-period velocity by accel_max / gain.
    p = ResponseParams()
    lead = setpoints.ResponseLead(p)
    for k in range(20):
        sp = lead.setpoint(k * PERIOD, list(lead.shaper.vel), [20.0, 0.0], DRAG, PERIOD)
    ahead = lead.shaper.copy()
    lead._advance(ahead, type(lead.in_flight)(list(lead.in_flight)[:-1]), lead.acting, k * PERIOD,
                  k * PERIOD + p.input_delay)
    v_goal = ahead.vel[0] * math.exp(-DRAG * PERIOD) + 20.0 * (1 - math.exp(-DRAG * PERIOD)) / DRAG
    assert sp[0] - (ahead.vel[0] + (v_goal - ahead.vel[0]) / 2.0) == pytest.approx(p.accel_max / p.shaper_gain)


def test_the_prediction_runs_the_copy_through_the_setpoints_still_on_their_way():
    p = ResponseParams()
    lead = setpoints.ResponseLead(p)
    lead.setpoint(0.0, [0.0, 0.0], [2.0, 0.0], DRAG, PERIOD)
    lead.setpoint(0.05, [0.0, 0.0], [2.0, 0.0], DRAG, PERIOD)  # within the delay: the copy has not moved
    assert lead.shaper.vel == (0.0, 0.0) and len(lead.in_flight) == 2
    lead.setpoint(0.2, [0.0, 0.0], [2.0, 0.0], DRAG, PERIOD)  # both acted: the copy moved, the queue is the newest
    assert lead.shaper.vel[0] > 0.0 and [t for t, _ in lead.in_flight] == [pytest.approx(0.2 + p.input_delay)]
    # The copy stepped exactly to `now` (its last step shorter than MODEL_STEP), through the
    # setpoints in flight: what a second copy, stepped there by hand, holds.
    twin = setpoints.ResponseLead(p)
    twin.setpoint(0.0, [0.0, 0.0], [2.0, 0.0], DRAG, PERIOD)
    twin.setpoint(0.05, [0.0, 0.0], [2.0, 0.0], DRAG, PERIOD)
    by_hand = twin.shaper.copy()
    queue = list(twin.in_flight)
    t, acting = 0.05, twin.acting
    while t < 0.2 - 1e-9:
        while queue and queue[0][0] <= t + 1e-9:
            acting = queue.pop(0)[1]
        step = min(MODEL_STEP, 0.2 - t)
        by_hand.step(acting, step)
        t += step
    assert lead.shaper.vel == pytest.approx(by_hand.vel, abs=1e-12) and lead.shaper.accel == pytest.approx(by_hand.accel)


def test_velocity_setpoint_refuses_what_it_cannot_integrate_and_uses_the_plane_only():
    for drag, period in ((0.0, PERIOD), (DRAG, 0.0)):
        with pytest.raises(ValueError, match="drag and period must be positive"):
            setpoints.velocity_setpoint([0.0, 0.0], [0.0, 0.0], drag, period, LIMITS, 10.0, 10.0)
    flat = setpoints.velocity_setpoint([1.0, 2.0, 9.0], [0.5, 0.0, 9.0], DRAG, PERIOD, LIMITS, 10.0, 10.0)
    plane = setpoints.velocity_setpoint([1.0, 2.0], [0.5, 0.0], DRAG, PERIOD, LIMITS, 10.0, 10.0)
    assert flat.tolist() == plane.tolist()
    lead = setpoints.ResponseLead(ResponseParams())
    sp = setpoints.lead_setpoint(lead, 0.0, [0.0, 0.0, 5.0], [1.0, 0.0, 5.0], DRAG, PERIOD, LIMITS, 9.5, 10.0)
    assert sp[2] == pytest.approx(-0.5)  # the altitude error at the default gain of 1 (up is negative)
    down = setpoints.lead_setpoint(lead, 0.1, [0.0, 0.0], [0.0, 0.0], DRAG, PERIOD, LIMITS, 12.0, 10.0)
    assert down[2] == pytest.approx(LIMITS.descent)  # 2 m too high: down at the descent limit


@pytest.mark.parametrize("field", ["speed", "climb", "descent", "accel"])
def test_vehicle_limits_name_the_field_that_is_not_a_positive_number(field):
    setpoints.VehicleLimits().validate()
    setpoints.VehicleLimits(**{field: 0.5}).validate()
    for bad in (0.0, -1.0, math.inf, "1"):
        with pytest.raises(ValueError, match=rf"^VehicleLimits\.{field} = .*: must be a positive number$"):
            setpoints.VehicleLimits(**{field: bad}).validate()


def test_the_setpoint_message_carries_its_stamp_and_nothing_but_the_velocity():
    import io

    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    mav = mavlink.MAVLink(io.BytesIO(), srcSystem=255, srcComponent=190)
    msg = setpoints.set_position_target(mav, (1 << 32) + 1234, 3, np.array([1.0, -2.0, 0.5]))
    d = mavlink.MAVLink(io.BytesIO()).decode(bytearray(msg.pack(mav)))
    assert (d.time_boot_ms, d.target_system, d.target_component) == (1234, 3, 1)  # stamps wrap at 2^32 ms
    assert (d.x, d.y, d.z, d.afx, d.afy, d.afz, d.yaw, d.yaw_rate) == (0.0,) * 8


def test_a_fresh_response_at_rest_stays_at_rest():
    for model in (GuidedResponse(), FirstOrderResponse(0.4, 2.5)):
        for _ in range(100):
            model.advance(0.01)
        assert model.vel == (0.0, 0.0), type(model).__name__
    r = GuidedResponse()
    r.advance(1.0)
    assert (r.t, r.pos, r.target_pos) == (pytest.approx(1.0), (0.0, 0.0), (0.0, 0.0))


def test_the_response_is_the_same_whichever_way_it_flies_and_however_it_is_stepped():
    """North, east and diagonal steps of the same size give the same speeds (no axis mixes
    into the other); advancing in uneven pieces gives what one advance gives."""
    speeds = []
    for setpoint in ((3.0, 0.0), (0.0, 3.0), (3.0 / math.sqrt(2), 3.0 / math.sqrt(2))):
        r = GuidedResponse()
        r.command(setpoint)
        trace = [math.hypot(*r.advance(0.1)) for _ in range(40)]
        along = (r.vel[0] * setpoint[0] + r.vel[1] * setpoint[1]) / 3.0
        speeds.append(trace)
        assert along == pytest.approx(math.hypot(*r.vel), abs=1e-9)  # it flies where it is sent
    assert speeds[0] == pytest.approx(speeds[1], abs=1e-9) and speeds[0] == pytest.approx(speeds[2], abs=1e-9)
    whole, pieces = GuidedResponse(), GuidedResponse()
    whole.command((2.0, 1.0))
    pieces.command((2.0, 1.0))
    whole.advance(1.0)
    for _ in range(333):
        pieces.advance(0.003)
    pieces.advance(0.001)
    assert pieces.vel == pytest.approx(whole.vel, abs=1e-9) and pieces.t == pytest.approx(whole.t)


def test_a_shaper_reset_keeps_each_axis():
    s = Shaper(ResponseParams())
    s.reset((1.0, 2.0), (0.5, -0.5))
    assert (s.vel, s.accel) == ((1.0, 2.0), (0.5, -0.5))

"""The setpoint lead (setpoints.ResponseLead, lead_setpoint) and velocity_setpoint in the
cases the mutation check (tests/mutation/run, issue 22) found untested.

The lead's copy of the shaper is the vehicle's own (bridge/response.py): flown in closed
loop against the modelled ArduCopter, it holds at every period what the vehicle's shaper
holds, its prediction spans exactly the input delay, and steps 2-4 of the module
docstring hold from a copy in motion as they do from rest. Everything runs in vehicle
time: no wall clock."""

import math

import numpy as np
import pytest

from stringnet.bridge import setpoints
from stringnet.bridge.response import INPUT_DELAY, MODEL_STEP, GuidedResponse, ResponseParams, Shaper

DRAG, PERIOD = 0.5, 0.1
LIMITS = setpoints.VehicleLimits(speed=10.0, accel=2.5)


@pytest.mark.parametrize("delay", [INPUT_DELAY, 10 * MODEL_STEP])
def test_in_closed_loop_the_copy_is_the_vehicles_own_shaper(delay):
    # The vehicle (GuidedResponse) and the lead see the same setpoints at the same vehicle
    # times, and both step on the MODEL_STEP grid: at every period the copy holds the
    # vehicle's shaper state (to rounding). With a delay of a whole period each setpoint
    # falls due at the very start of a step, where the model's summed time and the period's
    # k * T differ by rounding only: both must take it in that step.
    p = ResponseParams(input_delay=delay)
    vehicle, lead = GuidedResponse(p), setpoints.ResponseLead(p)
    peak = 0.0
    for k in range(40):
        now = k * PERIOD
        u = np.array([0.8, 0.4]) if k < 25 else np.array([-0.6, 0.0])
        sp = lead.setpoint(now, vehicle.vel, u, DRAG, PERIOD)  # (axes as the vehicle's: the shaper is isotropic)
        assert lead.shaper.vel == pytest.approx(vehicle.shaper.vel, abs=1e-9), k
        assert lead.shaper.accel == pytest.approx(vehicle.shaper.accel, abs=1e-9), k
        vehicle.command(sp)
        vehicle.advance(PERIOD)
        peak = max(peak, math.hypot(*vehicle.vel))
    assert peak > 1.0  # it flew (the model reaches 1.27 m/s after 2.5 s of that u)


def steps_2_to_4(p, v_d, a_0, u):
    """The setpoint of the module docstring's steps 2-4, from the predicted target velocity
    v_d and acceleration a_0 of the copy when this setpoint starts to act."""
    v_d, a_0 = np.asarray(v_d), np.asarray(a_0)
    decay = math.exp(-DRAG * PERIOD)
    v_goal = v_d * decay + np.asarray(u) * (1.0 - decay) / DRAG  # 2.
    reach = p.jerk_max * PERIOD  # 3. the acceleration's ramp in a period, capped at accel_max
    needed = (v_goal - v_d) / PERIOD - a_0
    size = float(np.hypot(*needed))
    ramp = reach if size >= reach / 2.0 else reach * (1.0 - math.sqrt(1.0 - size / (reach / 2.0)))
    accel = a_0 + needed / size * ramp
    accel *= min(1.0, p.accel_max / float(np.hypot(*accel)))
    return v_d + (v_goal - v_d) / 2.0 + accel / p.shaper_gain  # 4.


def test_the_prediction_runs_the_copy_exactly_through_the_input_delay():
    # A first setpoint from rest, then the next period: the first is due at INPUT_DELAY =
    # 0.094 s, so at 0.1 s the copy has not used it yet (the vehicle's shaper takes a setpoint
    # at the start of a model step). The prediction runs a copy from 0.1 s to 0.194 s through
    # it: nine model steps and one of 0.004 s, ending with a target velocity and an acceleration
    # under way, from which steps 2-4 give the setpoint.
    p = ResponseParams()
    lead = setpoints.ResponseLead(p)
    u = np.array([2.0, 1.0])
    first = lead.setpoint(0.0, [0.0, 0.0], u, DRAG, PERIOD)
    second = lead.setpoint(0.1, [0.0, 0.0], u, DRAG, PERIOD)
    assert lead.shaper.vel == (0.0, 0.0)  # the first not yet taken at 0.1 s
    ahead = Shaper(p)
    for _ in range(9):
        ahead.step(first, MODEL_STEP)
    ahead.step(first, INPUT_DELAY - 9 * MODEL_STEP)
    assert ahead.accel[0] > 0.0 and ahead.vel[0] > 0.0
    assert second == pytest.approx(steps_2_to_4(p, ahead.vel, ahead.accel, u), rel=1e-9)


def test_a_vehicle_at_rest_asked_for_nothing_is_sent_rest():
    # Hovering (u = 0, at rest): the copy predicts rest, the model stays there, no change of
    # acceleration is wanted: the setpoint is exactly zero, period after period.
    lead = setpoints.ResponseLead(ResponseParams())
    for k in range(5):
        sp = setpoints.lead_setpoint(lead, k * PERIOD, [0.0, 0.0], [0.0, 0.0], DRAG, PERIOD, LIMITS, 10.0, 10.0)
        assert sp.tolist() == [0.0, 0.0, 0.0]
    assert lead.in_flight and all(s == (0.0, 0.0) for _, s in lead.in_flight)  # and so are those on their way


def test_the_same_vehicle_time_again_keeps_the_setpoints_on_their_way():
    # A period whose vehicle time has not moved (no newer fix) is not time going back: the
    # setpoint already sent is still on its way and the copy is not started again.
    lead = setpoints.ResponseLead(ResponseParams())
    lead.setpoint(0.0, [0.0, 0.0], [1.0, 0.0], DRAG, PERIOD)
    lead.setpoint(0.0, [0.5, 0.0], [1.0, 0.0], DRAG, PERIOD)
    assert len(lead.in_flight) == 2 and lead.shaper.vel == (0.0, 0.0)


def test_the_copy_is_re_anchored_only_when_more_than_resync_error_from_the_measurement():
    # The module docstring: "when they part by more than RESYNC_ERROR". At rest, the first
    # setpoint (zero) still on its way: a vehicle measured exactly RESYNC_ERROR away leaves
    # the copy where it is, one a little farther re-anchors it there.
    for measured, anchored in ((setpoints.RESYNC_ERROR, False), (setpoints.RESYNC_ERROR + 1e-6, True)):
        lead = setpoints.ResponseLead(ResponseParams())
        lead.setpoint(0.0, [0.0, 0.0], [0.0, 0.0], DRAG, PERIOD)
        lead.setpoint(0.05, [measured, 0.0], [0.0, 0.0], DRAG, PERIOD)
        assert lead.shaper.vel == ((measured, 0.0) if anchored else (0.0, 0.0)), measured


def test_lead_setpoint_refuses_a_period_that_is_not_positive():
    lead = setpoints.ResponseLead(ResponseParams())
    for period in (0.0, -PERIOD):
        with pytest.raises(ValueError, match="drag and period must be positive"):
            setpoints.lead_setpoint(lead, 0.0, [0.0, 0.0], [1.0, 0.0], DRAG, period, LIMITS, 10.0, 10.0)
    assert lead.t is None and not lead.in_flight  # refused before anything was sent


def test_both_setpoints_hold_the_altitude_at_the_same_default_gain_of_one_per_second():
    # 0.5 m below the target altitude: a climb of 0.5 m/s, up being negative in NED.
    plain = setpoints.velocity_setpoint([0.0, 0.0], [0.0, 0.0], DRAG, PERIOD, LIMITS, 9.5, 10.0)
    led = setpoints.lead_setpoint(setpoints.ResponseLead(ResponseParams()), 0.0, [0.0, 0.0], [0.0, 0.0], DRAG, PERIOD,
                                  LIMITS, 9.5, 10.0)
    assert plain[2] == pytest.approx(-0.5) and led[2] == pytest.approx(-0.5)


@pytest.mark.parametrize("period", [PERIOD, 0.05, 0.2, 0.137])
def test_carrying_the_prediction_on_gives_the_setpoints_of_stepping_the_copy_again(period):
    # The copy carried on from the last prediction's state (the loop's saving) against a
    # lead that steps its copy from scratch every period: the same setpoints, period after
    # period, with the measured velocity wandering off and back (re-anchoring the copy),
    # jittered periods, a repeated vehicle time and periods shorter than the input delay.
    rng = np.random.default_rng(7)
    carried, fresh = setpoints.ResponseLead(ResponseParams()), setpoints.ResponseLead(ResponseParams())
    now, used = 0.0, 0
    for k in range(300):
        v = rng.normal(size=2) * (3.0 if k % 40 == 13 else 0.1) + np.array([1.0, -0.5])
        u = rng.normal(size=2)
        fresh._carried = None  # nothing carried: its copy takes every step itself
        used += carried._carried is not None and carried._carried[1] < now - 1e-9
        a = carried.setpoint(now, v, u, DRAG, period)
        b = fresh.setpoint(now, v, u, DRAG, period)
        assert a == pytest.approx(b, abs=1e-12), k
        assert carried.shaper.vel == pytest.approx(fresh.shaper.vel, abs=1e-12), k
        now += 0.0 if k % 50 == 7 else period * (1.0 + 0.1 * rng.uniform(-1.0, 1.0))
    # Carried on most periods; a period shorter than the delay ends before the carried state.
    assert used > 100 if period > INPUT_DELAY else used == 0

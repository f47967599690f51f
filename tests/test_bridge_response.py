"""The emulator's GUIDED response model against ArduCopter SITL's measured response.

shared/sitl/guided_velocity_steps.csv (next to the repository) holds one SITL quad's
commanded and measured NED velocities every 20 ms: steps of 2, 5 and 10 m/s, a diagonal
11.2 m/s change, and 3 m/s sines of 20, 10, 5 and 2.5 s periods. The whole file is
replayed through the model (its state carried from one segment to the next, as the
vehicle's was) and the RMS velocity error is asserted per segment.

Achieved (MODEL_STEP 0.01 s): steps 0.021-0.065 m/s, the 10 m/s step 0.140, the diagonal
change 0.106; sines 20 s 0.039, 10 s 0.073, 5 s 0.127 m/s. The 2.5 s sine asks for
7.5 m/s^2 of a vehicle that gives 2.5 (acceleration-saturated): 0.174 m/s.
"""

from pathlib import Path

import numpy as np
import pytest

from stringnet.bridge.response import GuidedResponse, ResponseParams

CSV = Path(__file__).resolve().parents[2] / "shared" / "sitl" / "guided_velocity_steps.csv"
STEP_AND_SLOW_SINE_LIMIT = 0.15  # m/s, the aim of issue 10 for every step and the slower sines
SATURATED_SINE_LIMIT = 0.25      # m/s, the 2.5 s sine, where the vehicle is acceleration-bound
SATURATED_PERIOD = 2.5           # s: a 3 m/s sine of this period asks 7.5 m/s^2
MIN_HOLD = 1.0                   # s: a command held this long is a step, shorter ones make a sine


def segments(t, cmd):
    """(name, start, end) of every commanded segment: each held command, then each run of
    sine periods (told apart by the spacing of their upward zero crossings)."""
    change = np.flatnonzero(np.any(np.diff(cmd, axis=0) != 0, axis=1)) + 1
    bounds = np.r_[0, change, len(t)]
    out, sine_start = [], None
    for a, b in zip(bounds[:-1], bounds[1:]):
        held = t[b - 1] - t[a] >= MIN_HOLD
        if held:
            if sine_start is not None:
                out += sine_segments(t, cmd, sine_start, a)
                sine_start = None
            before = cmd[a - 1] if a > 0 else cmd[a]
            out.append((f"step ({before[0]:g}, {before[1]:g}) -> ({cmd[a][0]:g}, {cmd[a][1]:g}) m/s", a, b))
        elif sine_start is None:
            sine_start = a
    if sine_start is not None:
        out += sine_segments(t, cmd, sine_start, len(t))
    return out


def sine_segments(t, cmd, a, b):
    x = cmd[a:b, 0]
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0)) + a + 1
    edges = np.r_[a, up, b]
    periods = np.diff(t[np.r_[a, up]])
    out, start = [], a
    for k in range(1, len(periods) + 1):
        last = k == len(periods) or abs(periods[k] - periods[k - 1]) > 0.2 * periods[k - 1]
        if last:
            period = periods[k - 1]
            end = edges[k] if k < len(periods) else b
            out.append((f"sine {period:.1f} s period", start, end))
            start = end
    if start < b:
        out[-1] = (out[-1][0], out[-1][1], b)
    return out


def replay(t, cmd):
    model = GuidedResponse(ResponseParams())
    out = np.zeros_like(cmd)
    for i in range(len(t)):
        if i:
            model.advance(t[i] - t[i - 1])
        out[i] = model.vel
        model.command(cmd[i])
    return out


def test_the_model_replays_the_measured_sitl_response():
    if not CSV.exists():
        pytest.skip(f"{CSV} is absent (the measured SITL response lives next to the repository)")
    data = np.genfromtxt(CSV, delimiter=",", names=True)
    t = data["t_boot"]
    cmd = np.c_[data["cmd_vx"], data["cmd_vy"]]
    measured = np.c_[data["vx"], data["vy"]]
    error = replay(t, cmd) - measured
    failures = []
    print()
    for name, a, b in segments(t, cmd):
        rms = float(np.sqrt(np.mean(np.sum(error[a:b] ** 2, axis=1))))
        saturated = name.startswith("sine") and float(name.split()[1]) <= SATURATED_PERIOD
        limit = SATURATED_SINE_LIMIT if saturated else STEP_AND_SLOW_SINE_LIMIT
        print(f"{name:40s} {t[b - 1] - t[a]:6.1f} s  RMS {rms:.3f} m/s (limit {limit:g})")
        if rms >= limit:
            failures.append(f"{name}: {rms:.3f} m/s")
    assert not failures, failures

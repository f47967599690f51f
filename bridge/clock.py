"""The mission clock: one reference vehicle's time_boot_ms, and how old each vehicle's
telemetry is in its own vehicle time.

Each vehicle's clock is modelled as t = base + rate * w, w being this host's monotonic
clock, with its own rate (SITL instances at one --speedup run at 9.86-10.0x). The rate
is the least-squares slope of the vehicle's fixes over RATE_WINDOW. Delivery only ever
delays a fix, so every fix received at wall time w has t <= base + rate * w: the
least-delayed fix of the last BASE_WINDOW, the one that maximises t_i - rate * w_i, is
the anchor the clock is extrapolated from. A late burst (a paused process catching up)
therefore does not drag mission time back, and mission time never decreases.

A vehicle's telemetry age is its extrapolated clock minus the stamp of its newest fix:
short of the truth by the delivery delay of the anchor. Fixes that keep arriving but
later and later (a link that buffers) age like silence, as they must.

A vehicle whose clock stood still while this host's ran is another matter: ArduCopter SITL
runs in lock-step, so an instance starved of CPU (or paused with the whole host) stops
its own time, and then goes on from where it stopped; it flew nothing meanwhile. Its first
fix after a silence of PAUSED_CLOCK_WALL or more (no fix at all arrived, taken or not)
whose stamp moved on by less than half of what the rate gives for the silence re-anchors
its line there: its fixes are not taken for stale ones for the rest of the anchor window.
(A burst of delayed fixes moves the anchor on to its newest as it is read, as before.)
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

RATE_WINDOW = 10.0  # wall seconds of fixes a rate is measured over
RATE_MIN_SPAN = 0.2  # wall seconds of fixes before a rate is measured at all
BASE_WINDOW = 3.0  # wall seconds of fixes the anchor is chosen from
REFIT_EVERY = 0.5  # wall seconds between two refits of the rate and the anchor
PAUSED_CLOCK_WALL = 0.1  # wall seconds without a fix after which a vehicle's clock may have stood still


@dataclass
class Track:
    """One vehicle's fixes (wall, vehicle time) of the last RATE_WINDOW, its rate and its anchor."""

    fixes: deque = field(default_factory=deque)
    rate: float | None = None  # vehicle seconds per wall second, once measured
    anchor: tuple[float, float] | None = None  # (wall, t) of the least-delayed recent fix
    newest_t: float | None = None  # the latest stamp received
    fitted_wall: float = -math.inf
    arrived: float = -math.inf  # wall time the latest fix arrived, taken or not
    pauses: int = 0  # times its clock was found to have stood still (re-anchored)

    def add(self, t: float, wall: float, fallback_rate: float, silence: float = 0.0) -> None:
        fixes = self.fixes
        if self.anchor is not None and fixes and silence >= PAUSED_CLOCK_WALL:
            rate = self.rate_or(fallback_rate)
            if t - fixes[-1][1] < 0.5 * rate * silence:  # its clock stood still: its line starts again here
                fixes.clear()
                self.anchor, self.fitted_wall = (wall, t), wall
                self.pauses += 1
        fixes.append((wall, t))
        while wall - fixes[0][0] > RATE_WINDOW:
            fixes.popleft()
        self.newest_t = t
        span = wall - fixes[0][0]
        # Refit every fix while the window fills (the rate settles), then every REFIT_EVERY.
        if self.anchor is None or span < 2.0 or wall - self.fitted_wall > REFIT_EVERY:
            self._refit(wall, span, fallback_rate)
        else:
            aw, at = self.anchor
            if t - at > self.rate_or(fallback_rate) * (wall - aw):  # delayed less than the anchor
                self.anchor = (wall, t)

    def _refit(self, wall: float, span: float, fallback_rate: float) -> None:
        if span >= RATE_MIN_SPAN:
            w, v = np.array(self.fixes).T
            w, v = w - w.mean(), v - v.mean()
            slope = float(w @ v / (w @ w))
            if slope > 0 and math.isfinite(slope):
                self.rate = slope
        rate = self.rate_or(fallback_rate)
        recent = [f for f in self.fixes if wall - f[0] <= BASE_WINDOW]
        self.anchor = max(recent, key=lambda f: f[1] - rate * (f[0] - wall))
        self.fitted_wall = wall

    def rate_or(self, fallback: float) -> float:
        return self.rate if self.rate is not None else fallback

    def estimate(self, wall: float, fallback_rate: float) -> float:
        """This vehicle's clock at `wall`."""
        aw, at = self.anchor
        return at + self.rate_or(fallback_rate) * (wall - aw)


class MissionClock:
    def __init__(self):
        self.tracks: dict[object, Track] = {}
        self.reference: object = None
        self._last = (-math.inf, -math.inf)  # (wall, mission time) last reported

    @property
    def rate(self) -> float:
        """The reference vehicle's rate (1 until measured): vehicle seconds per wall second."""
        track = self.tracks.get(self.reference)
        return track.rate if track is not None and track.rate is not None else 1.0

    @property
    def started(self) -> bool:
        return self.reference is not None and self.tracks[self.reference].anchor is not None

    def observe(self, key, t: float, wall: float, reference: bool = False) -> None:
        """A fix stamped `t` (that vehicle's seconds since boot) received at `wall`."""
        if reference:
            self.reference = key
        track = self.tracks.setdefault(key, Track())
        silence, track.arrived = wall - track.arrived, wall
        if track.newest_t is not None and t < track.newest_t:
            return  # overtaken on the way by a newer fix: it says nothing new
        track.add(t, wall, self.rate, silence)

    def now(self, wall: float | None = None) -> float:
        """Mission time [s]: the reference vehicle's clock now (a scaled wall clock before its first fix)."""
        wall = time.monotonic() if wall is None else wall
        if not self.started:
            return self.rate * wall
        value = self.tracks[self.reference].estimate(wall, self.rate)
        last_wall, last_value = self._last
        if wall >= last_wall:  # an anchor leaving its window must not step the clock back
            value = max(value, last_value)
            self._last = (wall, value)
        return value

    def offset(self, key) -> float:
        """Mission time minus vehicle `key`'s time [s], at its anchor fix."""
        aw, at = self.tracks[key].anchor
        return self.tracks[self.reference].estimate(aw, self.rate) - at

    def age(self, key, wall: float | None = None) -> float:
        """How old vehicle `key`'s newest fix is now, in its vehicle seconds (infinite before its first)."""
        track = self.tracks.get(key)
        if track is None or track.anchor is None:
            return math.inf
        wall = time.monotonic() if wall is None else wall
        return max(0.0, track.estimate(wall, self.rate) - track.newest_t)

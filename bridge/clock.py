"""The mission clock: one reference vehicle's time_boot_ms, with every other vehicle's
time mapped onto it by a measured offset.

Each vehicle's clock is modelled as t = base + rate * w, w being this host's monotonic
clock. Delivery only ever delays a fix, so every fix received at wall time w satisfies
t <= base + rate * w, and the least-delayed fix of a recent window gives the estimate:
the fix that maximises t_i - rate * w_i (the upper envelope of the fixes). The rate, in vehicle
seconds per wall second (a SITL's speedup), is the least-squares slope of the reference
vehicle's fixes over a longer window, shared by all. So a late burst (a paused process
catching up) never drags the clock back, and a vehicle's telemetry age is rate * (the
wall time since its last fix was sent, at the earliest it can have been).
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

RATE_WINDOW = 10.0  # wall seconds of reference fixes the rate is measured over
RATE_MIN_SPAN = 0.2  # wall seconds of fixes before the rate is measured at all
BASE_WINDOW = 3.0  # wall seconds of fixes the least-delayed one is taken from
REFIT_EVERY = 0.5  # wall seconds between two recomputations of the envelope


@dataclass
class Track:
    """One vehicle's recent fixes (wall, vehicle time) and its least-delayed one, the anchor
    its clock is extrapolated from (kept near the present, so a change of rate moves the
    estimate by no more than that change times BASE_WINDOW)."""

    fixes: deque = field(default_factory=deque)
    anchor: tuple[float, float] | None = None  # (wall, t)
    last_t: float | None = None
    fitted_wall: float = -float("inf")
    fitted_rate: float = 0.0

    def refit(self, rate: float, wall: float) -> None:
        while self.fixes and wall - self.fixes[0][0] > BASE_WINDOW:
            self.fixes.popleft()
        self.anchor = max(self.fixes, key=lambda f: f[1] - rate * (f[0] - wall))
        self.fitted_wall, self.fitted_rate = wall, rate

    def offer(self, w: float, t: float, rate: float) -> None:
        """A new fix becomes the anchor when it was delayed less than the anchor."""
        aw, at = self.anchor
        if t - at > rate * (w - aw):
            self.anchor = (w, t)

    def estimate(self, rate: float, wall: float) -> float:
        aw, at = self.anchor
        return at + rate * (wall - aw)


class MissionClock:
    def __init__(self):
        self.rate = 1.0
        self.tracks: dict[object, Track] = {}
        self.reference: object = None
        self.reference_fixes: deque = deque()  # (wall, t) over RATE_WINDOW
        self.rate_fitted_wall = -float("inf")

    @property
    def started(self) -> bool:
        return self.reference is not None and self.tracks[self.reference].anchor is not None

    def observe(self, key, t: float, wall: float, reference: bool = False) -> None:
        """A fix stamped `t` (that vehicle's seconds since boot) received at `wall`."""
        track = self.tracks.setdefault(key, Track())
        if reference:
            self.reference = key
            self._fit_rate(t, wall)
        track.fixes.append((wall, t))
        track.last_t = t
        if wall - track.fitted_wall > REFIT_EVERY or track.anchor is None:
            track.refit(self.rate, wall)
        else:
            track.offer(wall, t, self.rate)

    def _fit_rate(self, t: float, wall: float) -> None:
        # A least-squares line through the reference's fixes: the delivery delays' mean
        # shifts it but leaves its slope alone, and their scatter averages out.
        fixes = self.reference_fixes
        fixes.append((wall, t))
        while wall - fixes[0][0] > RATE_WINDOW:
            fixes.popleft()
        span = wall - fixes[0][0]
        if span < RATE_MIN_SPAN or (span > 2.0 and wall - self.rate_fitted_wall < REFIT_EVERY):
            return
        w, v = np.array(fixes).T
        w, v = w - w.mean(), v - v.mean()
        slope = float(w @ v / (w @ w))
        if slope > 0 and math.isfinite(slope):
            self.rate, self.rate_fitted_wall = slope, wall

    def now(self, wall: float | None = None) -> float:
        """Mission time [s]: the reference vehicle's clock now (a scaled wall clock before its first fix)."""
        wall = time.monotonic() if wall is None else wall
        return self.tracks[self.reference].estimate(self.rate, wall) if self.started else self.rate * wall

    def offset(self, key, wall: float | None = None) -> float:
        """Mission time minus vehicle `key`'s time [s]."""
        wall = time.monotonic() if wall is None else wall
        return self.now(wall) - self.tracks[key].estimate(self.rate, wall)

    def age(self, key, wall: float | None = None) -> float:
        """How old vehicle `key`'s last fix is now, in vehicle seconds (infinite before its first)."""
        track = self.tracks.get(key)
        if track is None or track.anchor is None:
            return float("inf")
        wall = time.monotonic() if wall is None else wall
        return track.estimate(self.rate, wall) - track.last_t

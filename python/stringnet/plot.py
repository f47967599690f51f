"""Figures of a run: the paper's "herding paths", "inputs and critical distances" and an
animation of the run.

Each plot function returns its matplotlib Figure (a notebook shows and adjusts it) and
writes the file only when given a path; a written figure is released from pyplot (it
stays usable), so long sessions do not pile figures up.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from . import _core
from .sim import PHASE_NAMES, RATIO_NAMES, SimulationResult

__all__ = ["plot_paths", "plot_metrics", "RunAnimation", "animate", "mp4_available", "net_snapshots"]

RATIO_LABELS = {
    "dd": r"$\Delta_d^d$ defender-defender",
    "ad": r"$\Delta_a^d$ attacker-defender",
    "aa": r"$\Delta_a^a$ attacker-attacker",
    "ao": r"$\Delta_a^o$ attacker-obstacle",
    "do": r"$\Delta_d^o$ defender-obstacle",
    "as": r"$\Delta_a^s$ attacker-string",
}
PHASE_COLORS = {"gathering": "#fff3cd", "formation": "#d1ecf1", "herding": "#d4edda"}
ATTACKER_COLOR, DEFENDER_COLOR, STRING_COLOR = "#c9302c", "#286090", "#f0ad4e"
ZERO_THROUGHOUT = "(0 throughout)"


def _pyplot():
    import matplotlib

    # Headless by default; a backend the caller already chose (a notebook's) is kept.
    if "matplotlib.pyplot" not in sys.modules and "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _recorded(result: SimulationResult, what: str) -> None:
    """A figure needs the run's steps: an unrecorded result (simulate(..., record=False),
    a campaign's) has none, which is a ValueError saying so, not an IndexError."""
    if len(result.time) == 0:
        raise ValueError(f"{what}: the result has no recorded steps; run it with simulate(scenario, record=True)")


def _write(fig, path: str | Path | None):
    """Save when asked, and release the figure from pyplot then (it stays drawable)."""
    if path is not None:
        fig.savefig(path, bbox_inches="tight")
        _pyplot().close(fig)
    return fig


def net_snapshots(result: SimulationResult, count: int = 4) -> list[int]:
    """Recorded steps at which to draw the net: the first step of each phase after
    gathering starts, and the last step, thinned to at most `count`."""
    phase = result.phase
    changes = [int(k) for k in np.flatnonzero(np.diff(phase.astype(int)) != 0) + 1 if phase[k] >= 1]
    steps = sorted(set(changes + [len(phase) - 1]))
    if len(steps) > count:
        steps = steps[-count:]
    return steps


def _net_segments(result: SimulationResult, k: int) -> list[np.ndarray]:
    roles = result.summary["roles"]
    nd = len(roles)
    pos = result.defender_positions[k]
    return [pos[[roles[e], roles[(e + 1) % nd]]] for e in range(nd) if result.strings[k, e]]


def _gathering_arc(result: SimulationResult) -> tuple[np.ndarray, np.ndarray] | None:
    """The gathering formation the defenders chose: its semicircle and slots, the paper's
    theta_df^{g*} + pi k / (N_d - 1); None before the attackers are sensed."""
    summary = result.summary
    derived = summary.get("derived") or {}
    n_d = len(summary.get("roles") or [])
    if summary.get("phase_times", {}).get("detected") is None or n_d < 2 or "rho_df_s" not in derived:
        return None
    center, radius = np.asarray(summary["gathering_center"]), derived["rho_df_s"]
    theta_g = summary["path_heading"] - np.pi / 2
    arc = theta_g + np.linspace(0.0, np.pi, 60)
    slots = theta_g + np.pi * np.arange(n_d) / (n_d - 1)

    def ring(angles):
        return center + radius * np.column_stack([np.cos(angles), np.sin(angles)])

    return ring(arc), ring(slots)


def _polyline(summary: dict, key: str) -> np.ndarray:
    return np.asarray(summary.get(key) or np.empty((0, 2)), dtype=float).reshape(-1, 2)


def _action_frame(result: SimulationResult, scenario: _core.Scenario, margin: float = 0.05):
    """Axis limits round the action: every track, P, S, the plan, and the obstacles
    within a tenth of its size of those, with `margin` of its larger side each way. The
    sensing circle is left out: it would leave most of the figure empty."""
    points = [result.attacker_positions.reshape(-1, 2), result.defender_positions.reshape(-1, 2)]
    for area in (scenario.protected_area, scenario.safe_area):
        points.append(np.asarray(area.center) + area.radius * np.array([[-1, -1], [1, 1]]))
    summary = result.summary
    points += [_polyline(summary, "expected_path"), _polyline(summary.get("herding_route") or {}, "path")]
    points += [np.asarray(route, dtype=float).reshape(-1, 2) for route in summary.get("defender_routes") or []]
    plan = _gathering_arc(result)
    if plan is not None:
        points.append(plan[0])
    points = np.concatenate(points)
    lo, hi = points.min(axis=0), points.max(axis=0)
    near = 0.1 * (hi - lo).max()
    for rect in scenario.obstacles:
        half = np.array([rect.width, rect.height]) / 2
        r_lo, r_hi = np.asarray(rect.center) - half, np.asarray(rect.center) + half
        if np.all(r_lo <= hi + near) and np.all(r_hi >= lo - near):
            lo, hi = np.minimum(lo, r_lo), np.maximum(hi, r_hi)
    pad = margin * (hi - lo).max()
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)


def _frame_axes(ax, frame):
    (x0, x1), (y0, y1) = frame
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")  # the limits stay as framed; the box fits them
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _figure_size(frame, width: float, legend_rows: int) -> tuple[float, float]:
    """Inches for axes `width` wide that show `frame` at equal scale, the legend below."""
    (x0, x1), (y0, y1) = frame
    axes_height = float(np.clip(width * (y1 - y0) / (x1 - x0), 0.45 * width, 1.3 * width))
    return width + 1.0, axes_height + 1.0 + 0.22 * legend_rows


def _legend_below(ax, entries: dict, columns: int):
    """The legend under the axes, clear of the tick labels and the x label whatever the
    axes' height; a tuple of handles is drawn side by side in one entry."""
    from matplotlib.legend_handler import HandlerTuple
    from matplotlib.transforms import offset_copy

    below = offset_copy(ax.transAxes, fig=ax.figure, y=-0.5, units="inches")
    return ax.legend(entries.values(), entries.keys(), loc="upper center", bbox_to_anchor=(0.5, 0.0),
                     bbox_transform=below, ncol=columns, fontsize=8, frameon=False,
                     handler_map={tuple: HandlerTuple(ndivide=None)})


def _sensing_hint(ax, scenario: _core.Scenario, frame):
    """The sensing circle is drawn clipped to the frame; when none of it is inside, an
    arrow at the frame's edge points the way to it."""
    center, radius = np.asarray(scenario.protected_area.center), scenario.sensing_radius
    t = np.linspace(0, 2 * np.pi, 720)
    circle = center + radius * np.column_stack([np.cos(t), np.sin(t)])
    (x0, x1), (y0, y1) = frame
    inside = (circle[:, 0] >= x0) & (circle[:, 0] <= x1) & (circle[:, 1] >= y0) & (circle[:, 1] <= y1)
    if inside.any():
        return
    mid, half = np.array([x0 + x1, y0 + y1]) / 2, np.array([x1 - x0, y1 - y0]) / 2
    away = mid - center if np.linalg.norm(mid - center) > 0 else np.array([1.0, 0.0])
    away /= np.linalg.norm(away)
    # How far the ray from the frame's middle along `away` goes before it leaves the frame.
    reach = min(h / abs(u) for h, u in zip(half, away) if u != 0)
    tip = mid + 0.97 * reach * away
    ax.annotate(f"sensing zone edge\n{radius:.0f} m from P", tip, xytext=mid + 0.75 * reach * away, fontsize=8,
                color=ATTACKER_COLOR, ha="center", va="center",
                arrowprops=dict(arrowstyle="->", color=ATTACKER_COLOR, lw=0.8))


def _draw_world(ax, scenario: _core.Scenario, frame):
    from matplotlib.patches import Circle, Rectangle

    p, s = scenario.protected_area, scenario.safe_area
    ax.add_patch(Circle(p.center, p.radius, color="#d9534f", alpha=0.35, label="protected area P"))
    ax.add_patch(Circle(s.center, s.radius, color="#5cb85c", alpha=0.25, label="safe area S"))
    ax.add_patch(Circle(p.center, scenario.sensing_radius, fill=False, ls=":", color="#d9534f", lw=0.8,
                        label=f"sensing zone ({scenario.sensing_radius:.0f} m round P)"))
    _sensing_hint(ax, scenario, frame)
    for k, rect in enumerate(scenario.obstacles):
        corner = np.asarray(rect.center) - [rect.width / 2, rect.height / 2]
        ax.add_patch(Rectangle(corner, rect.width, rect.height, color="0.35", label="obstacle" if k == 0 else None))
        contour = _core.Superellipse.around(rect, scenario.params.attackers.obstacle.clearance)
        t = np.linspace(0, 2 * np.pi, 400)
        scale = (1 + contour.level) ** (1 / (2 * contour.n))
        c, sn = np.cos(t), np.sin(t)
        x = contour.center[0] + contour.a * scale * np.sign(c) * np.abs(c) ** (1 / contour.n)
        y = contour.center[1] + contour.b * scale * np.sign(sn) * np.abs(sn) ** (1 / contour.n)
        ax.plot(x, y, color="0.35", lw=0.6, ls="--", label="attackers' obstacle contour" if k == 0 else None)


def _draw_plan(ax, result: SimulationResult):
    """The gathering formation the defenders chose and the herding route planned for the
    net's centre."""
    plan = _gathering_arc(result)
    if plan is not None:
        arc, slots = plan
        ax.plot(arc[:, 0], arc[:, 1], color="#7a4fa0", lw=0.9, ls="--", label="gathering formation")
        ax.plot(slots[:, 0], slots[:, 1], "D", color="#7a4fa0", ms=3, mfc="none", label="gathering slots")
    route = _polyline(result.summary.get("herding_route") or {}, "path")
    if len(route) > 1:
        ax.plot(route[:, 0], route[:, 1], color="#e08a00", lw=1.1, ls="--", label="herding route (net's centre)")


def _snapshot_caption(result: SimulationResult, k: int) -> str:
    if k == len(result.time) - 1:
        return f"t = {result.time[k]:.0f} s, {result.summary['outcome']}"
    starts = k > 0 and result.phase[k] != result.phase[k - 1]
    return f"t = {result.time[k]:.0f} s" + (f", {PHASE_NAMES[result.phase[k]]} starts" if starts else "")


def _densify(px: np.ndarray, step: float) -> np.ndarray:
    """A polyline's vertices and points along its segments at most `step` apart."""
    if len(px) < 2:
        return px
    seg = np.diff(px, axis=0)
    n = np.minimum(np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step)), 10_000).astype(int)
    start = np.repeat(np.arange(len(seg)), n)
    frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    return np.vstack([px[start] + frac[:, None] * seg[start], px[-1:]])


def _ink(ax, scenario: _core.Scenario) -> np.ndarray:
    """Display pixels that labels must leave visible: every line drawn so far, its
    segments filled in, the obstacles, P and S."""
    to_px = ax.transData.transform
    clouds = [np.empty((0, 2))]
    for line in ax.get_lines():
        xy = np.column_stack([np.asarray(v, dtype=float).ravel() for v in line.get_data()])
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy):
            clouds.append(_densify(to_px(xy), 2.0) if line.get_linestyle() not in ("None", "", " ") else to_px(xy))

    def grid(center, half):  # every 3 px over a box given in data units
        (lx, ly), (hx, hy) = to_px(np.asarray(center) - half), to_px(np.asarray(center) + half)
        gx, gy = np.meshgrid(np.arange(lx, hx + 3, 3.0), np.arange(ly, hy + 3, 3.0))
        return np.column_stack([gx.ravel(), gy.ravel()])

    for rect in scenario.obstacles:
        clouds.append(grid(rect.center, np.array([rect.width, rect.height]) / 2))
    for disc in (scenario.protected_area, scenario.safe_area):
        square = grid(disc.center, disc.radius)
        inside = np.linalg.norm(ax.transData.inverted().transform(square) - disc.center, axis=1) <= disc.radius
        clouds.append(square[inside])
    box = ax.get_window_extent()
    pts = np.concatenate(clouds)
    pts = pts[(pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)]
    return np.unique(np.round(pts), axis=0)


def _place_labels(ax, anchors: list[np.ndarray], captions: list[str], ink: np.ndarray) -> list:
    """Put each caption near its anchor (a data point) where it covers the fewest inked
    pixels and none of the captions placed before, joined to the anchor by a thin leader.
    Needs the figure's layout final (the search is in display pixels)."""
    fig = ax.figure
    px_per_pt = fig.dpi / 72
    frame = ax.get_window_extent()
    angles = np.deg2rad(np.arange(0, 360, 22.5))
    distances = px_per_pt * np.array([14, 24, 36, 52, 72, 96, 125])
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    placed = [np.asarray(text.get_window_extent().extents) for text in ax.texts]  # (x0, y0, x1, y1) pixels
    labels = []
    for anchor, caption in zip(anchors, captions):
        label = ax.text(*anchor, caption, ha="center", va="center", fontsize=8, color="0.1", zorder=7,
                        bbox=dict(boxstyle="round,pad=0.25", fc="white", ec="0.6", lw=0.5, alpha=0.9))
        label.set_in_layout(False)
        extent = label.get_window_extent()
        half = np.array([extent.width, extent.height]) / 2 + 0.25 * 8 * px_per_pt + 2  # the round box, 2 px air
        a = ax.transData.transform(anchor)
        centers = (a + distances[:, None, None] * directions[None] + directions[None] * half).reshape(-1, 2)
        lo, hi = centers - half, centers + half
        covered = ((ink[None, :, 0] >= lo[:, None, 0]) & (ink[None, :, 0] <= hi[:, None, 0])
                   & (ink[None, :, 1] >= lo[:, None, 1]) & (ink[None, :, 1] <= hi[:, None, 1])).sum(axis=1)
        cost = covered + 0.02 * np.repeat(distances, len(angles))  # nearer wins a tie
        outside = (lo[:, 0] < frame.x0) | (lo[:, 1] < frame.y0) | (hi[:, 0] > frame.x1) | (hi[:, 1] > frame.y1)
        cost = cost + 1e6 * outside
        for other in placed:
            clash = (lo[:, 0] < other[2]) & (hi[:, 0] > other[0]) & (lo[:, 1] < other[3]) & (hi[:, 1] > other[1])
            cost = cost + 1e6 * clash
        best = int(np.argmin(cost))
        center = centers[best]
        placed.append(np.concatenate([lo[best], hi[best]]))
        to_data = ax.transData.inverted().transform
        label.set_position(to_data(center))
        end = np.clip(a, lo[best], hi[best])  # the box's point nearest the anchor
        leader = to_data(np.array([a, end]))
        ax.plot(leader[:, 0], leader[:, 1], color="0.3", lw=0.6, zorder=6)
        ax.plot(*anchor, "o", color="0.3", ms=2, zorder=6)
        ink = np.vstack([ink, _densify(np.array([a, end]), 2.0)])
        labels.append(label)
    return labels


def plot_paths(result: SimulationResult, scenario: _core.Scenario, path: str | Path | None = None):
    """Obstacles, P, S, every trajectory, the plan (expected path, the defenders' routes,
    the gathering formation, the herding route) and the net at a few labelled instants,
    framed round the action. Returns the Figure; writes it to `path` if given."""
    _recorded(result, "plot_paths")
    plt = _pyplot()
    fig, ax = plt.subplots(dpi=120, layout="constrained")
    frame = _action_frame(result, scenario)
    _draw_world(ax, scenario, frame)
    ra, rd = result.attacker_positions, result.defender_positions
    for i in range(ra.shape[1]):
        ax.plot(ra[:, i, 0], ra[:, i, 1], color=ATTACKER_COLOR, lw=0.9, label="attacker tracks" if i == 0 else None)
    for j in range(rd.shape[1]):
        ax.plot(rd[:, j, 0], rd[:, j, 1], color=DEFENDER_COLOR, lw=0.9, label="defender tracks" if j == 0 else None)
    expected = _polyline(result.summary, "expected_path")
    if len(expected):
        ax.plot(expected[:, 0], expected[:, 1], color="0.5", lw=0.8, ls="-.", label="expected path")
    for n, route in enumerate(result.summary.get("defender_routes") or []):
        route = np.asarray(route, dtype=float).reshape(-1, 2)
        if len(route) > 1:
            ax.plot(route[:, 0], route[:, 1], color=DEFENDER_COLOR, lw=0.8, ls=":", alpha=0.8,
                    label="planned routes to the slots" if n == 0 else None)
    _draw_plan(ax, result)
    snapshots = net_snapshots(result)
    strings_labelled = False
    snapshot_marks = []
    for k in snapshots:
        for seg in _net_segments(result, k):
            ax.plot(seg[:, 0], seg[:, 1], color=STRING_COLOR, lw=1.6, zorder=3,
                    label=None if strings_labelled else "strings (the net at the labelled times)")
            strings_labelled = True
        if k != len(result.time) - 1:  # the last step has the end markers
            snapshot_marks.append((ax.plot(rd[k, :, 0], rd[k, :, 1], "s", color=DEFENDER_COLOR, ms=3.5, zorder=4)[0],
                                   ax.plot(ra[k, :, 0], ra[k, :, 1], "o", color=ATTACKER_COLOR, ms=3, zorder=4)[0]))
    for side, marker, color, r in (("attackers", "o", ATTACKER_COLOR, ra), ("defenders", "s", DEFENDER_COLOR, rd)):
        ax.plot(r[0, :, 0], r[0, :, 1], marker, color=color, mfc="white", ms=5, zorder=5, label=f"{side}' start")
        ax.plot(r[-1, :, 0], r[-1, :, 1], marker, color=color, mec="k", mew=0.5, ms=5, zorder=5, label=f"{side}' end")
    handles, labels = ax.get_legend_handles_labels()
    entries = dict(zip(labels, handles))
    if snapshot_marks:
        entries["defenders, attackers at a labelled time"] = snapshot_marks[0]
    _frame_axes(ax, frame)
    ax.grid(alpha=0.3)
    ax.set_title(f"Herding paths: {result.summary['outcome']} at t = {result.summary['t_final']:.1f} s")
    columns = 3
    _legend_below(ax, entries, columns)
    fig.set_size_inches(*_figure_size(frame, 7.0, -(-len(entries) // columns)))
    # The labels are placed in display pixels: fix the layout first.
    fig.canvas.draw()
    fig.set_layout_engine("none")
    anchors = [rd[k].mean(axis=0) for k in snapshots]
    _place_labels(ax, anchors, [_snapshot_caption(result, k) for k in snapshots], _ink(ax, scenario))
    return _write(fig, path)


def _shade_phases(ax, result: SimulationResult) -> list[str]:
    """Shade each phase's span; return the shaded phases' names in order."""
    t, phase = result.time, result.phase
    shaded = []
    start = 0
    for k in range(1, len(t) + 1):
        if k == len(t) or phase[k] != phase[start]:
            name = PHASE_NAMES[phase[start]]
            if name in PHASE_COLORS:
                ax.axvspan(t[start], t[k - 1], color=PHASE_COLORS[name], alpha=0.6, lw=0)
                shaded += [] if name in shaded else [name]
            start = k
    return shaded


def plot_metrics(result: SimulationResult, scenario: _core.Scenario, path: str | Path | None = None):
    """Control norms and the six critical ratios over time, with the line at 1 and the
    phases shaded; the legends sit beside the axes. Returns the Figure; writes it to
    `path` if given."""
    _recorded(result, "plot_metrics")
    from matplotlib.patches import Patch

    plt = _pyplot()
    fig, (ax_u, ax_r) = plt.subplots(2, 1, figsize=(10, 6.5), dpi=120, sharex=True, layout="constrained")
    t = result.time
    shaded = _shade_phases(ax_u, result)
    _shade_phases(ax_r, result)
    beside = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=9)
    ua, ud = result.attacker_control_norms, result.defender_control_norms
    for i in range(ua.shape[1]):
        ax_u.plot(t, ua[:, i], color=ATTACKER_COLOR, lw=0.7, alpha=0.8,
                  label=r"$\|u_a\|$, each attacker" if i == 0 else None)
    for j in range(ud.shape[1]):
        ax_u.plot(t, ud[:, j], color=DEFENDER_COLOR, lw=0.7, alpha=0.8,
                  label=r"$\|u_d\|$, each defender" if j == 0 else None)
    u_ma, u_md = scenario.params.attackers.max_accel, scenario.params.defenders.max_accel
    ax_u.axhline(u_ma, color=ATTACKER_COLOR, ls="--", lw=0.9, label=r"$u_{ma}$, attackers' bound")
    ax_u.axhline(u_md, color=DEFENDER_COLOR, ls="--", lw=0.9, label=r"$u_{md}$, defenders' bound")
    top = max(u_ma, u_md, float(np.nanmax(ua)) if ua.size else 0.0, float(np.nanmax(ud)) if ud.size else 0.0)
    ax_u.set_ylim(0, 1.08 * top)  # the bounds' lines clear of the frame
    ax_u.set_ylabel(r"control norm [m/s$^2$]")
    inputs = ax_u.legend(**beside)
    if shaded:
        ax_u.add_artist(inputs)
        ax_u.legend([Patch(color=PHASE_COLORS[name], alpha=0.6) for name in shaded], shaded, title="phase",
                    loc="lower left", bbox_to_anchor=(1.01, 0.0), borderaxespad=0.0, fontsize=9, title_fontsize=9)
    ax_u.set_title("Inputs and critical distances")
    for k, name in enumerate(RATIO_NAMES):
        ratio = result.ratios[:, k]
        if ratio.size and np.all(ratio == 0):
            # A line along the axis would be hidden: draw it bold, and say so.
            ax_r.plot(t, ratio, lw=2.2, ls=(0, (1, 1.5)), zorder=3, label=f"{RATIO_LABELS[name]} {ZERO_THROUGHOUT}")
        else:
            ax_r.plot(t, ratio, lw=0.9, label=RATIO_LABELS[name])
    ax_r.axhline(1.0, color="k", lw=1.0, ls="--", label="collision (1)")
    top = max(1.1, float(np.nanmax(result.ratios)) * 1.05 if result.ratios.size else 1.1)
    ax_r.set_ylim(-0.03 * top, top)  # room below 0 so a zero line shows
    ax_r.set_ylabel("critical ratio")
    ax_r.set_xlabel("time [s]")
    ax_r.legend(**beside)
    for ax in (ax_u, ax_r):
        ax.grid(alpha=0.3)
    return _write(fig, path)


def mp4_available() -> bool:
    """Whether matplotlib finds ffmpeg, which an MP4 needs (a GIF never does)."""
    from matplotlib import animation

    return animation.writers.is_available("ffmpeg")


def _writer(path: Path, fps: int):
    from matplotlib.animation import FFMpegWriter, PillowWriter

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not mp4_available():
            raise RuntimeError(f"{path}: an MP4 needs ffmpeg, which matplotlib does not find; write a .gif")
        return FFMpegWriter(fps=fps, bitrate=1800)
    raise ValueError(f"{path}: the animation is written as .gif or .mp4, not {suffix or 'no suffix'}")


class RunAnimation:
    """A run frame by frame, framed like paths.png: P, S, obstacles, each agent with the
    last `trail` seconds of its track, the strings, the phase in the title and the outcome
    on the last frame. `draw(n)` shows frame n; `save(path)` writes a .gif (Pillow,
    always available) or an .mp4 (ffmpeg); `figure` is the matplotlib Figure."""

    def __init__(self, result: SimulationResult, scenario: _core.Scenario, frames: int = 150, trail: float = 30.0,
                 hold: int = 15):
        _recorded(result, "RunAnimation")
        plt = _pyplot()
        self.result = result
        count = min(frames, len(result.time))
        steps = np.linspace(0, len(result.time) - 1, count).astype(int)
        # The last frame held `hold` frames longer, so the outcome can be read.
        self.steps = np.concatenate([steps, np.full(hold if count else 0, len(result.time) - 1, dtype=int)])
        self.trail = trail
        frame = _action_frame(result, scenario)
        self.figure, ax = plt.subplots(figsize=_figure_size(frame, 6.0, 3), dpi=100, layout="constrained")
        _draw_world(ax, scenario, frame)
        _frame_axes(ax, frame)
        ax.grid(alpha=0.3)
        na, nd = result.attacker_positions.shape[1], result.defender_positions.shape[1]
        self._trails_a = [ax.plot([], [], color=ATTACKER_COLOR, lw=1.2, alpha=0.75)[0] for _ in range(na)]
        self._trails_d = [ax.plot([], [], color=DEFENDER_COLOR, lw=1.2, alpha=0.75)[0] for _ in range(nd)]
        self._nets = [ax.plot([], [], color=STRING_COLOR, lw=1.5, label="strings" if e == 0 else None)[0]
                      for e in range(nd)]
        self._attackers, = ax.plot([], [], "o", color=ATTACKER_COLOR, ms=3.5, label="attackers", zorder=5)
        self._defenders, = ax.plot([], [], "s", color=DEFENDER_COLOR, ms=4, label="defenders", zorder=5)
        trails = (self._trails_a[0], self._trails_d[0]) if na and nd else ()
        _legend_below(ax, self._legend_entries(ax, trails), columns=3)
        # A fixed place: the still background hides the ticks that automatic placement reads.
        self._title = ax.set_title(self.title(len(result.time) - 1), y=1.0)
        # Lay the figure out once: constrained layout on every frame costs more than drawing it.
        self.figure.canvas.draw()
        self.figure.set_layout_engine("none")

    def _legend_entries(self, ax, trails: tuple) -> dict:
        handles, labels = ax.get_legend_handles_labels()
        entries = dict(zip(labels, handles))
        if trails:
            entries[f"last {self.trail:g} s of track"] = trails
        return entries

    def __len__(self) -> int:
        return len(self.steps)

    def title(self, k: int) -> str:
        """The title at recorded step k: the time and phase, or the outcome at the end."""
        r = self.result
        if k == len(r.time) - 1:
            return f"{r.summary['outcome']} at t = {r.summary['t_final']:.1f} s"
        return f"t = {r.time[k]:.0f} s, {PHASE_NAMES[r.phase[k]]}"

    def draw(self, n: int) -> list:
        """Show frame n (0 <= n < len(self)); returns the artists it moved."""
        r, k = self.result, int(self.steps[n])
        ra, rd = r.attacker_positions, r.defender_positions
        first = int(np.searchsorted(r.time, r.time[k] - self.trail))
        for i, line in enumerate(self._trails_a):
            line.set_data(ra[first:k + 1, i, 0], ra[first:k + 1, i, 1])
        for j, line in enumerate(self._trails_d):
            line.set_data(rd[first:k + 1, j, 0], rd[first:k + 1, j, 1])
        self._attackers.set_data(ra[k, :, 0], ra[k, :, 1])
        self._defenders.set_data(rd[k, :, 0], rd[k, :, 1])
        roles, nd = r.summary["roles"], rd.shape[1]
        for e, line in enumerate(self._nets):
            if r.strings[k, e]:
                seg = rd[k, [roles[e], roles[(e + 1) % nd]]]
                line.set_data(seg[:, 0], seg[:, 1])
            else:
                line.set_data([], [])
        self._title.set_text(self.title(k))
        return self._moving

    @property
    def _moving(self) -> list:
        return [*self._trails_a, *self._trails_d, *self._nets, self._attackers, self._defenders, self._title]

    @contextmanager
    def _still_background(self):
        """Render what never moves (axes, ticks, legend, world) once and show it as an
        image behind the moving artists: a frame then draws a few lines, not the figure."""
        fig, ax = self.figure, self.figure.axes[0]
        moving = self._moving
        for artist in moving:
            artist.set_visible(False)
        fig.canvas.draw()
        still = np.asarray(fig.canvas.buffer_rgba()).copy()
        for artist in moving:
            artist.set_visible(True)
        hidden = [a for a in [fig.patch, *ax.get_children()]
                  if a.get_visible() and a not in moving and a is not ax.patch]
        hidden.append(ax.patch)  # its outline still clips the moving artists, invisible
        for artist in hidden:
            artist.set_visible(False)
        image = fig.figimage(still, origin="upper", zorder=-1)
        try:
            yield
        finally:
            image.remove()
            for artist in hidden:
                artist.set_visible(True)

    def save(self, path: str | Path, fps: int = 15) -> Path:
        """Write every frame, by the suffix: .gif (Pillow) or .mp4 (ffmpeg)."""
        path = Path(path)
        writer = _writer(path, fps)
        with self._still_background(), writer.saving(self.figure, path, dpi=self.figure.dpi):
            for n in range(len(self)):  # one draw a frame (FuncAnimation.save draws twice)
                self.draw(n)
                writer.grab_frame()
        return path

    def close(self) -> None:
        _pyplot().close(self.figure)


def animate(result: SimulationResult, scenario: _core.Scenario, path: str | Path, frames: int = 150, fps: int = 15,
            trail: float = 30.0) -> Path:
    """Write the run's animation to `path`, a .gif or (with ffmpeg) an .mp4; returns it."""
    movie = RunAnimation(result, scenario, frames=frames, trail=trail)
    try:
        return movie.save(path, fps=fps)
    finally:
        movie.close()

"""Figures of a run: the paper's "herding paths" as snapshot panels, an overview of the
whole run, "inputs and critical ratios" and an animation of the run.

Each plot function returns its matplotlib Figure (a notebook shows and adjusts it) and
writes the file only when given a path (png, pdf or svg by its suffix, at `dpi`); a
written figure is released from pyplot (it stays usable), so long sessions do not pile
figures up. The colours are Okabe and Ito's colour-blind-safe set, and every kind of
thing also differs by marker or line style, so the figures read in greyscale too.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from . import _core
from .sim import PHASE_NAMES, RATIO_NAMES, SimulationResult

__all__ = ["plot_paths", "plot_overview", "plot_metrics", "RunAnimation", "animate", "mp4_available",
           "net_snapshots", "snapshot_moments", "camera_views"]

RATIO_LABELS = {
    "dd": r"$\Delta_d^d$ defender-defender",
    "ad": r"$\Delta_a^d$ attacker-defender",
    "aa": r"$\Delta_a^a$ attacker-attacker",
    "ao": r"$\Delta_a^o$ attacker-obstacle",
    "do": r"$\Delta_d^o$ defender-obstacle",
    "as": r"$\Delta_a^s$ attacker-string",
}
PHASE_COLORS = {"gathering": "#fff3cd", "formation": "#d1ecf1", "herding": "#d4edda"}
# Okabe & Ito's palette: attackers vermilion circles, defenders blue squares, the strings
# black, the herding route reddish purple, the defenders' planned routes and the gathering
# formation sky blue, P orange (hatched), S bluish green, obstacles grey.
ATTACKER_COLOR, DEFENDER_COLOR, STRING_COLOR = "#D55E00", "#0072B2", "#000000"
ROUTE_COLOR, PLAN_COLOR, P_COLOR, S_COLOR = "#CC79A7", "#56B4E9", "#E69F00", "#009E73"
OBSTACLE_COLOR, EXPECTED_COLOR = "0.45", "0.4"
FIGURE_FORMATS = ("png", "pdf", "svg")
ZERO_THROUGHOUT = "(0 throughout)"
# The ratios' lines: Okabe & Ito's colours again, and a dash pattern each for greyscale.
RATIO_STYLES = {"dd": ("#0072B2", "-"), "ad": ("#D55E00", "-"), "aa": ("#009E73", (0, (5, 1.5))),
                "ao": ("#E69F00", (0, (3, 1, 1, 1))), "do": ("#56B4E9", (0, (1, 1.5))), "as": ("#000000", (0, (6, 2, 1, 2)))}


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


def _write(fig, path: str | Path | None, dpi: float = 150):
    """Save when asked (png, pdf or svg by the suffix), and release the figure from pyplot
    then (it stays drawable)."""
    if path is not None:
        suffix = Path(path).suffix.lower().lstrip(".")
        if suffix not in FIGURE_FORMATS:
            raise ValueError(f"{path}: a figure is written as {', '.join(FIGURE_FORMATS)}, not {suffix or 'no suffix'}")
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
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


# Each team's net in its own colour (the one net in STRING_COLOR): Paul Tol's muted
# indigo, wine, green and olive, clear of the palette above.
TEAM_COLORS = ("#332288", "#882255", "#117733", "#999933")


def team_color(team: int) -> str:
    """The colour of team `team`'s strings (team 0, the one net: STRING_COLOR)."""
    return TEAM_COLORS[(team - 1) % len(TEAM_COLORS)] if team >= 1 else STRING_COLOR


def _safe_areas(scenario: _core.Scenario) -> list:
    """S and the extra safe areas ([[safe_areas]])."""
    return [scenario.safe_area, *scenario.extra_safe_areas]


def _net_segments(result: SimulationResult, k: int, teams: bool = False) -> list:
    """The strings at recorded step k, as (2, 2) arrays; with `teams`, (segment, team) pairs."""
    pos, links = result.defender_positions[k], result.links[k]
    out = [(pos[[j, int(links[j])]], int(result.team[k, j])) for j in range(len(links)) if links[j] >= 0]
    return out if teams else [seg for seg, _ in out]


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
    for area in (scenario.protected_area, *_safe_areas(scenario)):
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
                color="0.3", ha="center", va="center", arrowprops=dict(arrowstyle="->", color="0.3", lw=0.8))


def _draw_world(ax, scenario: _core.Scenario, frame, hint: bool = True, contours: bool = True):
    from matplotlib.patches import Circle, Rectangle

    p = scenario.protected_area
    ax.add_patch(Circle(p.center, p.radius, fc=P_COLOR, ec=P_COLOR, alpha=0.45, hatch="///", lw=1.0,
                        label="protected area P"))
    for k, area in enumerate(_safe_areas(scenario)):
        ax.add_patch(Circle(area.center, area.radius, fc=S_COLOR, ec=S_COLOR, alpha=0.25, lw=1.0,
                            label=None if k else ("safe areas" if scenario.extra_safe_areas else "safe area S")))
    ax.add_patch(Circle(p.center, scenario.sensing_radius, fill=False, ls=":", color="0.3", lw=0.8,
                        label=f"sensing zone ({scenario.sensing_radius:.0f} m round P)"))
    if hint:
        _sensing_hint(ax, scenario, frame)
    for k, rect in enumerate(scenario.obstacles):
        corner = np.asarray(rect.center) - [rect.width / 2, rect.height / 2]
        ax.add_patch(Rectangle(corner, rect.width, rect.height, color=OBSTACLE_COLOR, label="obstacle" if k == 0 else None))
        contour = _core.Superellipse.around(rect, scenario.params.attackers.obstacle.clearance)
        t = np.linspace(0, 2 * np.pi, 400)
        scale = (1 + contour.level) ** (1 / (2 * contour.n))
        c, sn = np.cos(t), np.sin(t)
        x = contour.center[0] + contour.a * scale * np.sign(c) * np.abs(c) ** (1 / contour.n)
        y = contour.center[1] + contour.b * scale * np.sign(sn) * np.abs(sn) ** (1 / contour.n)
        if contours:
            ax.plot(x, y, color=OBSTACLE_COLOR, lw=0.6, ls="--", label="attackers' obstacle contour" if k == 0 else None)


def _draw_plan(ax, result: SimulationResult):
    """The gathering formation the defenders chose and the herding route planned for the
    net's centre."""
    plan = _gathering_arc(result)
    if plan is not None:
        arc, slots = plan
        ax.plot(arc[:, 0], arc[:, 1], color=PLAN_COLOR, lw=1.0, ls="--", label="gathering formation")
        ax.plot(slots[:, 0], slots[:, 1], "D", color=PLAN_COLOR, ms=4, mfc="white", mew=1.0, label="gathering slots")
    route = _polyline(result.summary.get("herding_route") or {}, "path")
    if len(route) > 1:
        ax.plot(route[:, 0], route[:, 1], color=ROUTE_COLOR, lw=1.4, ls=(0, (6, 3)), label="herding route (net's centre)")


# --- the snapshot panels (paths.png) and the overview (overview.png) ----------------------

def _step_at(result: SimulationResult, t: float) -> int:
    """The recorded step nearest time t."""
    return int(np.clip(np.searchsorted(result.time, t), 0, len(result.time) - 1))


def snapshot_moments(result: SimulationResult) -> list[tuple[str, int]]:
    """The moments paths.png shows, as (name, recorded step), in time order: the defenders
    gathered (or halfway through gathering if they never did), halfway from there to the
    net closed, halfway through herding, and the end. A phase the run never reached has no
    panel."""
    times, phase = result.summary["phase_times"], result.phase
    last = len(result.time) - 1
    moments = []

    def middle(code: int) -> int | None:
        steps = np.flatnonzero(phase == code)
        return int(steps[len(steps) // 2]) if len(steps) else None

    gathering = _step_at(result, times["gathered"]) if times.get("gathered") is not None else middle(1)
    closing = middle(2)
    if times.get("gathered") is not None and times.get("net_closed") is not None:
        closing = _step_at(result, (times["gathered"] + times["net_closed"]) / 2)  # the phase goes on once closed
    for name, step in (("gathering", gathering), ("net closing", closing), ("herding", middle(3))):
        if step is not None and step < last:
            moments.append((name, step))
    return moments + [("end", last)]


def _tail_start(result: SimulationResult, k: int, tail: float) -> int:
    return int(np.searchsorted(result.time, result.time[k] - tail))


def _panel_frame(result: SimulationResult, scenario: _core.Scenario, name: str, k: int, tail: float,
                 aspect: float = 1.0, margin: float = 0.12):
    """Limits round what happens at step k: every agent and its tail, the gathering
    formation while gathering, S at the end of a herded run; at least a few safety
    distances across, with width / height = aspect."""
    first = _tail_start(result, k, tail)
    points = [result.attacker_positions[first:k + 1].reshape(-1, 2), result.defender_positions[first:k + 1].reshape(-1, 2)]
    if name == "gathering":
        plan = _gathering_arc(result)
        if plan is not None:
            points.append(plan[0])
    if name == "end" and result.summary["outcome"] == "herded":  # S is where it ended (each team's, with teams)
        used = {team["safe_area"] for team in result.summary.get("teams") or [] if team.get("dissolved") is None}
        for k, s in enumerate(_safe_areas(scenario)):
            if k in used or (not used and k == 0):
                points.append(np.asarray(s.center) + s.radius * np.array([[-1, -1], [1, 1]]))
    points = np.concatenate(points)
    lo, hi = points.min(axis=0), points.max(axis=0)
    center, size = (lo + hi) / 2, (hi - lo) * (1 + 2 * margin)
    smallest = 8 * scenario.params.attackers.defender.potential.R_hat  # never zoomed in on a speck
    size = np.maximum(size, smallest)
    size = np.maximum(size, [size[1] * aspect, size[0] / aspect])  # the panel's shape
    return (center[0] - size[0] / 2, center[0] + size[0] / 2), (center[1] - size[1] / 2, center[1] + size[1] / 2)


def _fading(ax, tracks: np.ndarray, color: str, lw: float):
    """Each agent's tail (T, N, 2) as a line fading out toward its oldest point."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_rgba

    if len(tracks) < 2:
        return None
    # At most 80 pieces a tail (overlapping ends would add their alphas up), butt-ended.
    keep = np.unique(np.linspace(0, len(tracks) - 1, min(len(tracks), 81)).astype(int))
    tracks = tracks[keep]
    segments = np.stack([tracks[:-1], tracks[1:]], axis=2)  # (T - 1, N, 2 points, 2)
    age = np.linspace(0.0, 1.0, len(tracks) - 1) ** 1.5 * 0.85 + 0.03
    rgba = np.tile(to_rgba(color), (len(age), 1))
    rgba[:, 3] = age
    lines = LineCollection(segments.transpose(1, 0, 2, 3).reshape(-1, 2, 2), colors=np.tile(rgba, (tracks.shape[1], 1)),
                           linewidths=lw, capstyle="butt", zorder=3)
    ax.add_collection(lines)
    return lines


def _draw_instant(ax, result: SimulationResult, k: int, tail: float, arrows: bool = True) -> None:
    """The agents at step k (markers, their fading tails, short velocity arrows) and the
    strings that exist then."""
    first = _tail_start(result, k, tail)
    ra, rd = result.attacker_positions, result.defender_positions
    _fading(ax, ra[first:k + 1], ATTACKER_COLOR, 1.3)
    _fading(ax, rd[first:k + 1], DEFENDER_COLOR, 1.3)
    for seg, team in _net_segments(result, k, teams=True):
        ax.plot(seg[:, 0], seg[:, 1], color=team_color(team), lw=2.0, solid_capstyle="round", zorder=4)
    if arrows:  # where each agent goes in the next 5 s at its present velocity
        for pos, vel, color in ((ra[k], result.attacker_velocities[k], ATTACKER_COLOR),
                                (rd[k], result.defender_velocities[k], DEFENDER_COLOR)):
            ax.quiver(pos[:, 0], pos[:, 1], 5 * vel[:, 0], 5 * vel[:, 1], color=color, angles="xy", scale_units="xy",
                      scale=1, width=0.006, headwidth=3.5, headlength=4, zorder=5)
    ax.plot(ra[k, :, 0], ra[k, :, 1], "o", color=ATTACKER_COLOR, mec="white", mew=0.6, ms=6, zorder=6)
    ax.plot(rd[k, :, 0], rd[k, :, 1], "s", color=DEFENDER_COLOR, mec="white", mew=0.6, ms=6.5, zorder=6)


def _paths_legend(fig, result: SimulationResult, tail: float, ncol: int):
    """One compact legend for every panel, under them."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    teams = sorted({int(t) for t in np.unique(result.team) if t >= 1}) if len(result.team) else []
    nets = {"strings (the net)": Line2D([], [], color=STRING_COLOR, lw=2.0)} if not teams else {
        "strings, a colour a team": tuple(Line2D([], [], color=team_color(t), lw=2.0) for t in teams[:4])}
    entries = {
        "attackers": Line2D([], [], marker="o", color=ATTACKER_COLOR, mec="white", ms=7, lw=1.3),
        "defenders": Line2D([], [], marker="s", color=DEFENDER_COLOR, mec="white", ms=7, lw=1.3),
        **nets,
        "herding route": Line2D([], [], color=ROUTE_COLOR, lw=1.4, ls=(0, (6, 3))),
        "gathering formation": Line2D([], [], color=PLAN_COLOR, lw=1.0, ls="--", marker="D", mfc="white", ms=4),
        "protected area P": Patch(fc=P_COLOR, ec=P_COLOR, alpha=0.45, hatch="///"),
        ("safe areas" if result.summary.get("teams") else "safe area S"): Patch(fc=S_COLOR, ec=S_COLOR, alpha=0.25),
        "obstacle": Patch(color=OBSTACLE_COLOR),
    }
    from matplotlib.legend_handler import HandlerTuple

    note = f"tails: the last {tail:g} s, fading with age; arrows: 5 s at the present velocity"
    legend = fig.legend(entries.values(), entries.keys(), loc="outside lower center", ncol=ncol, fontsize=9,
                        frameon=False, title=note, title_fontsize=8.5, handler_map={tuple: HandlerTuple(ndivide=None)})
    return legend


def plot_paths(result: SimulationResult, scenario: _core.Scenario, path: str | Path | None = None,
               dpi: float = 150, tail: float = 40.0):
    """The paper's herding figure, one moment per panel (``snapshot_moments``: gathering,
    net closing, herding, end), each framed on the agents then, with the net as it is at
    that instant, every agent's last `tail` seconds and its velocity. Returns the Figure;
    writes it to `path` (png, pdf or svg) if given."""
    _recorded(result, "plot_paths")
    plt = _pyplot()
    moments = snapshot_moments(result)
    columns = 2 if len(moments) > 1 else 1
    rows = -(-len(moments) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 4.6 * rows + 0.9), dpi=dpi, layout="constrained",
                             squeeze=False)
    for n, (ax, (name, k)) in enumerate(zip(axes.flat, moments)):
        frame = _panel_frame(result, scenario, name, k, tail)
        _draw_world(ax, scenario, frame, hint=False, contours=False)
        route = _polyline(result.summary.get("herding_route") or {}, "path")
        if len(route) > 1 and name in ("net closing", "herding", "end"):
            ax.plot(route[:, 0], route[:, 1], color=ROUTE_COLOR, lw=1.4, ls=(0, (6, 3)), zorder=2)
        if name == "gathering":
            plan = _gathering_arc(result)
            if plan is not None:
                ax.plot(plan[0][:, 0], plan[0][:, 1], color=PLAN_COLOR, lw=1.0, ls="--", zorder=2)
                ax.plot(plan[1][:, 0], plan[1][:, 1], "D", color=PLAN_COLOR, ms=4, mfc="white", zorder=2)
        _draw_instant(ax, result, k, tail)
        _frame_axes(ax, frame)
        ax.grid(alpha=0.25)
        outcome = f": {result.summary['outcome']}" if name == "end" else ""
        ax.set_title(f"({'abcd'[n]}) {name}{outcome}, t = {result.time[k]:.0f} s", fontsize=10.5, loc="left")
        ax.tick_params(labelsize=8)
    for ax in axes.flat[len(moments):]:
        ax.set_visible(False)
    _paths_legend(fig, result, tail, ncol=4)
    return _write(fig, path, dpi)


def _direction_arrows(ax, track: np.ndarray, color: str, count: int = 4) -> None:
    """Arrowheads along a track (T, 2) at `count` points evenly spaced by length, pointing the
    way it was flown."""
    step = np.linalg.norm(np.diff(track, axis=0), axis=1)
    length = np.concatenate([[0.0], np.cumsum(step)])
    if len(track) < 3 or length[-1] <= 0:
        return
    for s in length[-1] * (np.arange(count) + 0.5) / count:
        k = int(np.clip(np.searchsorted(length, s), 1, len(track) - 1))
        ax.annotate("", xy=track[k], xytext=track[k - 1],
                    arrowprops=dict(arrowstyle="-|>,head_length=0.5,head_width=0.25", color=color, lw=0, shrinkA=0,
                                    shrinkB=0), zorder=4)


def plot_overview(result: SimulationResult, scenario: _core.Scenario, path: str | Path | None = None,
                  dpi: float = 150, tail: float = 40.0):
    """The whole run in one frame: obstacles, P, S, every track with arrows the way it was
    flown, the plan (the attackers' expected path, the defenders' routes, the gathering
    formation, the herding route), the net at the end, and the frame of each panel of
    paths.png, lettered. Returns the Figure; writes it to `path` if given."""
    _recorded(result, "plot_overview")
    from matplotlib.patches import Rectangle

    plt = _pyplot()
    fig, ax = plt.subplots(dpi=dpi, layout="constrained")
    frame = _action_frame(result, scenario)
    _draw_world(ax, scenario, frame)
    ra, rd = result.attacker_positions, result.defender_positions
    for i in range(ra.shape[1]):
        ax.plot(ra[:, i, 0], ra[:, i, 1], color=ATTACKER_COLOR, lw=0.9, label="attacker tracks" if i == 0 else None)
        _direction_arrows(ax, ra[:, i], ATTACKER_COLOR)
    for j in range(rd.shape[1]):
        ax.plot(rd[:, j, 0], rd[:, j, 1], color=DEFENDER_COLOR, lw=0.9, label="defender tracks" if j == 0 else None)
        _direction_arrows(ax, rd[:, j], DEFENDER_COLOR)
    expected = _polyline(result.summary, "expected_path")
    if len(expected):
        ax.plot(expected[:, 0], expected[:, 1], color=EXPECTED_COLOR, lw=0.8, ls="-.", label="attackers' expected path")
    for n, route in enumerate(result.summary.get("defender_routes") or []):
        route = np.asarray(route, dtype=float).reshape(-1, 2)
        if len(route) > 1:
            ax.plot(route[:, 0], route[:, 1], color=PLAN_COLOR, lw=0.9, ls=":",
                    label="defenders' planned routes" if n == 0 else None)
    _draw_plan(ax, result)
    last = len(result.time) - 1
    for n, (seg, team) in enumerate(_net_segments(result, last, teams=True)):
        ax.plot(seg[:, 0], seg[:, 1], color=team_color(team), lw=1.6, zorder=4,
                label="the net at the end" if n == 0 else None)
    for side, marker, color, r in (("attackers", "o", ATTACKER_COLOR, ra), ("defenders", "s", DEFENDER_COLOR, rd)):
        ax.plot(r[0, :, 0], r[0, :, 1], marker, color=color, mfc="white", ms=5, zorder=5, label=f"{side}' start")
        ax.plot(r[-1, :, 0], r[-1, :, 1], marker, color=color, mec="white", mew=0.5, ms=5, zorder=5)
    for n, (name, k) in enumerate(snapshot_moments(result)):
        (x0, x1), (y0, y1) = _panel_frame(result, scenario, name, k, tail)
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="0.2", lw=0.7, ls="-", zorder=6,
                               label="paths.png's panels" if n == 0 else None))
        ax.text(x0, y1, f" ({'abcd'[n]}) {result.time[k]:.0f} s", fontsize=7.5, ha="left", va="bottom", color="0.1",
                zorder=7, bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.8))
    handles, labels = ax.get_legend_handles_labels()
    entries = dict(zip(labels, handles))
    _frame_axes(ax, frame)
    ax.grid(alpha=0.3)
    ax.set_title(f"Overview: {result.summary['outcome']} at t = {result.summary['t_final']:.1f} s")
    columns = 3
    _legend_below(ax, entries, columns)
    fig.set_size_inches(*_figure_size(frame, 7.0, -(-len(entries) // columns)))
    return _write(fig, path, dpi)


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


def _span(result: SimulationResult, name: str) -> tuple[float, float] | None:
    """The first and last recorded time of a phase, None if it never ran."""
    steps = np.flatnonzero(result.phase == PHASE_NAMES.index(name))
    return (float(result.time[steps[0]]), float(result.time[steps[-1]])) if len(steps) else None


def plot_metrics(result: SimulationResult, scenario: _core.Scenario, path: str | Path | None = None, dpi: float = 150):
    """Control norms and the six critical ratios over time, with the phases shaded. The
    inputs panel draws the bounds u_ma and u_md and the shares of them the defence plans
    with: `strategy.path_input` u_md while the defenders fly their planned routes to the
    slots, `herding.route_input` u_md^h while the net follows its herding route (the
    plateaus). The drops during gathering are not noise: each is a defender reaching the
    end of its route (its slot), or its route re-planned when the slot moved; the figure
    says so. The ratios panel draws the line at 1 (a collision). The legends sit beside
    the axes. Returns the Figure; writes it to `path` if given."""
    _recorded(result, "plot_metrics")
    from matplotlib.patches import Patch

    plt = _pyplot()
    fig, (ax_u, ax_r) = plt.subplots(2, 1, figsize=(10, 6.8), dpi=dpi, sharex=True, layout="constrained")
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
    # The plans' shares of the bounds, over the phases that fly them.
    path_input = scenario.strategy.path_input
    gathering = _span(result, "gathering")
    planned = scenario.strategy.gathering_route == _core.GatheringRoute.planned
    if gathering and planned:
        ax_u.hlines(path_input * u_md, *gathering, color=DEFENDER_COLOR, ls=(0, (1, 1.5)), lw=1.6,
                    label=f"{path_input:g} $u_{{md}}$, routes to the slots\n(strategy.path_input)")
    herding = _span(result, "herding")
    route = result.summary.get("herding_route") or {}
    u_md_h = (result.summary.get("derived") or {}).get("u_md_h")
    if herding and route.get("found") and u_md_h:
        share = scenario.params.herding.route_input
        ax_u.hlines(share * u_md_h, *herding, color=ROUTE_COLOR, ls=(0, (1, 1.5)), lw=1.6,
                    label=f"{share:g} $u_{{md}}^h$, the herding route\n(herding.route_input)")
    top = max(u_ma, u_md, float(np.nanmax(ua)) if ua.size else 0.0, float(np.nanmax(ud)) if ud.size else 0.0)
    ax_u.set_ylim(0, 1.12 * top)  # the bounds' lines clear of the frame
    if gathering and planned:
        ax_u.text(gathering[0] + 0.01 * (t[-1] - t[0]), 1.1 * top, "drops: a defender at its slot, or its route re-planned",
                  fontsize=7.5, va="top", ha="left", color="0.25")
    ax_u.set_ylabel(r"control norm [m/s$^2$]")
    inputs = ax_u.legend(**beside)
    if shaded:
        ax_u.add_artist(inputs)
        ax_u.legend([Patch(color=PHASE_COLORS[name], alpha=0.6) for name in shaded], shaded, title="phase",
                    loc="lower left", bbox_to_anchor=(1.01, 0.0), borderaxespad=0.0, fontsize=9, title_fontsize=9)
    ax_u.set_title("Inputs", loc="left")
    for k, name in enumerate(RATIO_NAMES):
        ratio = result.ratios[:, k]
        if ratio.size and np.all(ratio == 0):
            # A line along the axis would be hidden: draw it bold, and say so.
            ax_r.plot(t, ratio, lw=2.2, ls=(0, (1, 1.5)), color=RATIO_STYLES[name][0], zorder=3,
                      label=f"{RATIO_LABELS[name]} {ZERO_THROUGHOUT}")
        else:
            color, style = RATIO_STYLES[name]
            ax_r.plot(t, ratio, lw=1.1, color=color, ls=style, label=RATIO_LABELS[name])
    ax_r.axhline(1.0, color="k", lw=1.0, ls="--", label="collision (1)")
    top = max(1.1, float(np.nanmax(result.ratios)) * 1.05 if result.ratios.size else 1.1)
    ax_r.set_ylim(-0.03 * top, top)  # room below 0 so a zero line shows
    ax_r.set_ylabel("critical ratio [-]")
    ax_r.set_xlabel("time [s]")
    ax_r.set_title("Critical ratios: each safety distance over the distance it guards (1 is a collision)", loc="left")
    ax_r.legend(**beside)
    for ax in (ax_u, ax_r):
        ax.grid(alpha=0.3)
    return _write(fig, path, dpi)


def mp4_available() -> bool:
    """Whether matplotlib finds ffmpeg, which an MP4 needs (a GIF never does)."""
    from matplotlib import animation

    return animation.writers.is_available("ffmpeg")


def _check_movie(path: Path) -> None:
    """An animation is a .gif, or an .mp4 where ffmpeg is found."""
    suffix = path.suffix.lower()
    if suffix == ".mp4" and not mp4_available():
        raise RuntimeError(f"{path}: an MP4 needs ffmpeg, which matplotlib does not find; write a .gif")
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{path}: the animation is written as .gif or .mp4, not {suffix or 'no suffix'}")


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    """A centred moving average of each column over `window` rows, the ends held."""
    if window <= 1 or len(values) < 2:
        return values
    pad = np.pad(values, ((window // 2, window - 1 - window // 2), (0, 0)), mode="edge")
    kernel = np.ones(window) / window
    return np.column_stack([np.convolve(pad[:, c], kernel, mode="valid") for c in range(values.shape[1])])


def _running_max(values: np.ndarray, window: int) -> np.ndarray:
    pad = np.pad(values, ((window, window), (0, 0)), mode="edge")
    return np.stack([pad[k:k + 2 * window + 1].max(axis=0) for k in range(len(values))])


def camera_views(result: SimulationResult, scenario: _core.Scenario, steps: np.ndarray, trail: float, aspect: float,
                 window: int = 15, margin: float = 0.15) -> np.ndarray:
    """The animation's view at each frame, (frames, 4) as x0, x1, y0, y1: the agents and
    their trails then, with `margin` each way, at least a few safety distances across, of
    width / height `aspect`; moved and zoomed smoothly (a view is never smaller than what
    it must hold over `window` frames either side)."""
    smallest = 8 * scenario.params.attackers.defender.potential.R_hat
    window = min(window, len(steps) // 10)  # a short animation is not smoothed
    centers, widths, boxes = [], [], []
    for k in steps:
        first = _tail_start(result, int(k), trail)
        pts = np.concatenate([result.attacker_positions[first:k + 1].reshape(-1, 2),
                              result.defender_positions[first:k + 1].reshape(-1, 2)])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        size = np.maximum((hi - lo) * (1 + 2 * margin), smallest)
        centers.append((lo + hi) / 2)
        widths.append([max(size[0], size[1] * aspect)])  # the height follows from the aspect
        boxes.append(np.concatenate([lo, hi]))
    centers = _smooth(np.array(centers), window)
    widths = _smooth(_running_max(np.array(widths), window), window)[:, 0]
    # Whatever the smoothing did, each view holds its agents, with half the margin.
    boxes = np.array(boxes)
    reach_x = np.maximum(centers[:, 0] - boxes[:, 0], boxes[:, 2] - centers[:, 0])
    reach_y = np.maximum(centers[:, 1] - boxes[:, 1], boxes[:, 3] - centers[:, 1])
    widths = np.maximum(widths, 2 * (1 + margin) * np.maximum(reach_x, reach_y * aspect))
    half = np.column_stack([widths, widths / aspect]) / 2
    return np.column_stack([centers[:, 0] - half[:, 0], centers[:, 0] + half[:, 0],
                            centers[:, 1] - half[:, 1], centers[:, 1] + half[:, 1]])


class RunAnimation:
    """A run frame by frame, the camera on the action: it follows the agents and zooms with
    the phases (``camera_views``), P, S, obstacles and the plan drawn under them, each agent
    with the last `trail` seconds of its track, the strings, the time and phase in the title
    and the outcome on the last frame; an inset shows the whole field and where the view is.
    `width` pixels wide (at least 1,280 by default, 16:9). `draw(n)` shows frame n;
    `save(path)` writes a .gif (Pillow, always available) or an .mp4 (ffmpeg); `figure` is
    the matplotlib Figure."""

    def __init__(self, result: SimulationResult, scenario: _core.Scenario, frames: int = 150, trail: float = 30.0,
                 hold: int = 15, width: int = 1280):
        _recorded(result, "RunAnimation")
        from matplotlib.patches import Rectangle

        plt = _pyplot()
        self.result = result
        count = min(frames, len(result.time))
        steps = np.linspace(0, len(result.time) - 1, count).astype(int)
        # The last frame held `hold` frames longer, so the outcome can be read.
        self.steps = np.concatenate([steps, np.full(hold if count else 0, len(result.time) - 1, dtype=int)])
        self.trail = trail
        dpi = 100
        self.figure = fig = plt.figure(figsize=(width / dpi, width * 9 / 16 / dpi), dpi=dpi)
        ax = fig.add_axes((0.06, 0.08, 0.66, 0.84))  # fixed: a frame then draws no layout
        whole = _action_frame(result, scenario)
        _draw_world(ax, scenario, whole, hint=False, contours=False)
        _draw_plan(ax, result)
        box = ax.get_position()
        aspect = (box.width * fig.get_figwidth()) / (box.height * fig.get_figheight())
        self.views = camera_views(result, scenario, self.steps, trail, aspect)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.3)
        na, nd = result.attacker_positions.shape[1], result.defender_positions.shape[1]
        self._trails_a = [ax.plot([], [], color=ATTACKER_COLOR, lw=1.4, alpha=0.6)[0] for _ in range(na)]
        self._trails_d = [ax.plot([], [], color=DEFENDER_COLOR, lw=1.4, alpha=0.6)[0] for _ in range(nd)]
        self._nets = [ax.plot([], [], color=STRING_COLOR, lw=2.0, label="strings (the net)" if e == 0 else None)[0]
                      for e in range(nd)]
        self._attackers, = ax.plot([], [], "o", color=ATTACKER_COLOR, mec="white", mew=0.6, ms=7, label="attackers",
                                   zorder=5)
        self._defenders, = ax.plot([], [], "s", color=DEFENDER_COLOR, mec="white", mew=0.6, ms=7.5, label="defenders",
                                   zorder=5)
        self._title = ax.set_title(self.title(len(result.time) - 1), loc="left", fontsize=13)
        handles, labels = ax.get_legend_handles_labels()
        entries = dict(zip(labels, handles))
        if na and nd:
            entries[f"last {self.trail:g} s of track"] = (self._trails_a[0], self._trails_d[0])
        from matplotlib.legend_handler import HandlerTuple

        self._legend = fig.legend(entries.values(), entries.keys(), loc="upper left", bbox_to_anchor=(0.74, 0.92),
                                  fontsize=10, frameon=False, handler_map={tuple: HandlerTuple(ndivide=None)})
        # The whole field, and the view's place in it.
        inset = fig.add_axes((0.755, 0.08, 0.23, 0.36))
        _draw_world(inset, scenario, whole, hint=False, contours=False)
        every = max(1, len(result.time) // 400)  # a thumbnail: 400 points a track
        for side, color in ((result.attacker_positions, ATTACKER_COLOR), (result.defender_positions, DEFENDER_COLOR)):
            for i in range(side.shape[1]):
                inset.plot(side[::every, i, 0], side[::every, i, 1], color=color, lw=0.5, alpha=0.5)
        _frame_axes(inset, whole)
        inset.set_xlabel("")
        inset.set_ylabel("")
        inset.tick_params(labelsize=7)
        inset.set_title("the whole field", fontsize=9)
        # The view's box is the figure's, in the inset's coordinates: it stays when the
        # inset is shown as a still image.
        self._view = fig.add_artist(Rectangle((0, 0), 1, 1, fill=False, ec="k", lw=1.2, zorder=6,
                                              transform=inset.transData, clip_on=True, clip_box=inset.bbox))
        self.axes, self._inset = ax, inset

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
        first = _tail_start(r, k, self.trail)
        for i, line in enumerate(self._trails_a):
            line.set_data(ra[first:k + 1, i, 0], ra[first:k + 1, i, 1])
        for j, line in enumerate(self._trails_d):
            line.set_data(rd[first:k + 1, j, 0], rd[first:k + 1, j, 1])
        self._attackers.set_data(ra[k, :, 0], ra[k, :, 1])
        self._defenders.set_data(rd[k, :, 0], rd[k, :, 1])
        for j, line in enumerate(self._nets):  # defender j's string, in its team's colour
            if r.links[k, j] >= 0:
                seg = rd[k, [j, int(r.links[k, j])]]
                line.set_data(seg[:, 0], seg[:, 1])
                line.set_color(team_color(int(r.team[k, j])))
            else:
                line.set_data([], [])
        x0, x1, y0, y1 = self.views[n]
        self.axes.set_xlim(x0, x1)
        self.axes.set_ylim(y0, y1)
        self._view.set_bounds(x0, y0, x1 - x0, y1 - y0)
        self._title.set_text(self.title(k))
        return [*self._trails_a, *self._trails_d, *self._nets, self._attackers, self._defenders, self._title, self._view]

    def frames(self):
        """Each frame as an (H, W, 3) uint8 array. What never moves (the legend, the inset)
        is rendered once and restored under every frame, which then draws only the main
        axes and the view's box."""
        fig, canvas, moving = self.figure, self.figure.canvas, [self.axes, self._view]
        for artist in moving:
            artist.set_visible(False)
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        for artist in moving:
            artist.set_visible(True)
        renderer = canvas.get_renderer()
        for n in range(len(self)):
            self.draw(n)
            canvas.restore_region(background)
            for artist in moving:
                artist.draw(renderer)
            yield np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def save(self, path: str | Path, fps: int = 15) -> Path:
        """Write every frame, by the suffix: .gif (Pillow) or .mp4 (ffmpeg, H.264)."""
        path = Path(path)
        _check_movie(path)
        if path.suffix.lower() == ".gif":
            from PIL import Image

            # A fast palette per frame (the figure has few colours); a GIF's delay is in ms.
            images = [Image.fromarray(f).quantize(colors=128, method=Image.Quantize.FASTOCTREE) for f in self.frames()]
            images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
            return path
        import subprocess

        import matplotlib

        width, height = self.figure.canvas.get_width_height()
        command = [matplotlib.rcParams["animation.ffmpeg_path"], "-y", "-loglevel", "error", "-f", "rawvideo",
                   "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", str(fps), "-i", "-", "-c:v", "libx264",
                   "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", str(path)]
        with subprocess.Popen(command, stdin=subprocess.PIPE) as proc:
            for frame in self.frames():
                proc.stdin.write(frame.tobytes())
            proc.stdin.close()
            if proc.wait() != 0:
                raise RuntimeError(f"{path}: ffmpeg failed (exit status {proc.returncode})")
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

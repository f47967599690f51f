"""Figures of a run: the paper's "herding paths" and "inputs and critical distances"."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _core
from .sim import PHASE_NAMES, RATIO_NAMES, SimulationResult

__all__ = ["plot_paths", "plot_metrics", "animate", "net_snapshots"]

RATIO_LABELS = {"dd": r"$\Delta_d^d$", "ad": r"$\Delta_a^d$", "aa": r"$\Delta_a^a$", "ao": r"$\Delta_a^o$", "do": r"$\Delta_d^o$", "as": r"$\Delta_a^s$"}
PHASE_COLORS = {"gathering": "#fff3cd", "formation": "#d1ecf1", "herding": "#d4edda"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # headless
    import matplotlib.pyplot as plt

    return plt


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


def _draw_world(ax, scenario: _core.Scenario):
    from matplotlib.patches import Circle, Rectangle

    p, s = scenario.protected_area, scenario.safe_area
    ax.add_patch(Circle(p.center, p.radius, color="#d9534f", alpha=0.35, label="protected area P"))
    ax.add_patch(Circle(s.center, s.radius, color="#5cb85c", alpha=0.25, label="safe area S"))
    derived = _core.derive(scenario)
    ax.add_patch(Circle(p.center, scenario.sensing_radius, fill=False, ls=":", color="#d9534f", lw=0.8, label="sensing zone"))
    for k, rect in enumerate(scenario.obstacles):
        corner = np.asarray(rect.center) - [rect.width / 2, rect.height / 2]
        ax.add_patch(Rectangle(corner, rect.width, rect.height, color="0.35", label="obstacle" if k == 0 else None))
        contour = _core.Superellipse.around(rect, scenario.params.attackers.obstacle.clearance)
        t = np.linspace(0, 2 * np.pi, 400)
        scale = (1 + contour.level) ** (1 / (2 * contour.n))
        c, sn = np.cos(t), np.sin(t)
        x = contour.center[0] + contour.a * scale * np.sign(c) * np.abs(c) ** (1 / contour.n)
        y = contour.center[1] + contour.b * scale * np.sign(sn) * np.abs(sn) ** (1 / contour.n)
        ax.plot(x, y, color="0.35", lw=0.6, ls="--")
    return derived


def _draw_plan(ax, result: SimulationResult):
    """The gathering formation the defenders chose (its semicircle and slots, the paper's
    theta_df^{g*} + pi k / (N_d - 1)) and the herding route planned for the net's centre."""
    summary = result.summary
    derived = summary.get("derived") or {}
    n_d = len(summary.get("roles") or [])
    if summary.get("phase_times", {}).get("detected") is not None and n_d >= 2 and "rho_df_s" in derived:
        center = np.asarray(summary["gathering_center"])
        theta_g = summary["path_heading"] - np.pi / 2
        arc = theta_g + np.linspace(0.0, np.pi, 60)
        ax.plot(center[0] + derived["rho_df_s"] * np.cos(arc), center[1] + derived["rho_df_s"] * np.sin(arc),
                color="#7a4fa0", lw=0.9, ls="--", label="gathering formation")
        slots = theta_g + np.pi * np.arange(n_d) / (n_d - 1)
        ax.plot(center[0] + derived["rho_df_s"] * np.cos(slots), center[1] + derived["rho_df_s"] * np.sin(slots),
                "D", color="#7a4fa0", ms=3, mfc="none")
    route = np.asarray((summary.get("herding_route") or {}).get("path") or np.empty((0, 2)))
    if len(route) > 1:
        ax.plot(route[:, 0], route[:, 1], color="#e08a00", lw=1.1, ls="--", label="herding route (net's centre)")


def plot_paths(result: SimulationResult, scenario: _core.Scenario, path: str | Path) -> None:
    """Obstacles, P, S, every trajectory, the plan (expected path, the defenders' routes,
    the gathering formation, the herding route) and the net at a few instants."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 8), dpi=120)
    _draw_world(ax, scenario)
    ra, rd = result.attacker_positions, result.defender_positions
    for i in range(ra.shape[1]):
        ax.plot(ra[:, i, 0], ra[:, i, 1], color="#c9302c", lw=0.9, label="attackers" if i == 0 else None)
        ax.plot(*ra[0, i], "o", color="#c9302c", ms=3)
    for j in range(rd.shape[1]):
        ax.plot(rd[:, j, 0], rd[:, j, 1], color="#286090", lw=0.9, label="defenders" if j == 0 else None)
        ax.plot(*rd[0, j], "s", color="#286090", ms=3)
    expected = np.asarray(result.summary.get("expected_path") or np.empty((0, 2)))
    if len(expected):
        ax.plot(expected[:, 0], expected[:, 1], color="0.5", lw=0.8, ls="-.", label="expected path")
    for n, route in enumerate(result.summary.get("defender_routes") or []):
        route = np.asarray(route)
        if len(route) > 1:
            ax.plot(route[:, 0], route[:, 1], color="#286090", lw=0.8, ls=":", alpha=0.8,
                    label="planned routes to the slots" if n == 0 else None)
    _draw_plan(ax, result)
    for n, k in enumerate(net_snapshots(result)):
        for seg in _net_segments(result, k):
            ax.plot(seg[:, 0], seg[:, 1], color="#f0ad4e", lw=1.6, label="StringNet" if n == 0 and seg is not None else None)
        ax.plot(rd[k, :, 0], rd[k, :, 1], "s", color="#286090", ms=4)
        ax.plot(ra[k, :, 0], ra[k, :, 1], "o", color="#c9302c", ms=3)
        ax.annotate(f"t = {result.time[k]:.0f} s", rd[k].mean(axis=0), fontsize=7, color="0.2")
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(unique.values(), unique.keys(), loc="best", fontsize=7)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Herding paths: {result.summary['outcome']} at t = {result.summary['t_final']:.1f} s")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _shade_phases(ax, result: SimulationResult):
    t, phase = result.time, result.phase
    start = 0
    for k in range(1, len(t) + 1):
        if k == len(t) or phase[k] != phase[start]:
            name = PHASE_NAMES[phase[start]]
            if name in PHASE_COLORS:
                ax.axvspan(t[start], t[k - 1], color=PHASE_COLORS[name], alpha=0.6, lw=0)
            start = k


def plot_metrics(result: SimulationResult, scenario: _core.Scenario, path: str | Path) -> None:
    """Control norms and the five critical ratios over time, with the line at 1."""
    plt = _pyplot()
    fig, (ax_u, ax_r) = plt.subplots(2, 1, figsize=(8, 6.5), dpi=120, sharex=True)
    t = result.time
    for ax in (ax_u, ax_r):
        _shade_phases(ax, result)
    ua, ud = result.attacker_control_norms, result.defender_control_norms
    for i in range(ua.shape[1]):
        ax_u.plot(t, ua[:, i], color="#c9302c", lw=0.7, alpha=0.8, label=r"$\|u_{a}\|$" if i == 0 else None)
    for j in range(ud.shape[1]):
        ax_u.plot(t, ud[:, j], color="#286090", lw=0.7, alpha=0.8, label=r"$\|u_{d}\|$" if j == 0 else None)
    ax_u.axhline(scenario.params.attackers.max_accel, color="#c9302c", ls="--", lw=0.8, label=r"$u_{ma}$")
    ax_u.axhline(scenario.params.defenders.max_accel, color="#286090", ls="--", lw=0.8, label=r"$u_{md}$")
    ax_u.set_ylabel(r"control norm [m/s$^2$]")
    ax_u.legend(fontsize=7, ncol=4, loc="upper right")
    ax_u.set_title("Inputs and critical distances")
    for k, name in enumerate(RATIO_NAMES):
        ax_r.plot(t, result.ratios[:, k], lw=0.9, label=RATIO_LABELS[name])
    ax_r.axhline(1.0, color="k", lw=1.0, ls="--", label="collision (1)")
    ax_r.set_ylim(0, max(1.1, float(np.nanmax(result.ratios[:, :])) * 1.05 if result.ratios.size else 1.1))
    ax_r.set_ylabel("critical ratio")
    ax_r.set_xlabel("time [s]")
    ax_r.legend(fontsize=7, ncol=6, loc="upper left")
    for ax in (ax_u, ax_r):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def animate(result: SimulationResult, scenario: _core.Scenario, path: str | Path, frames: int = 150, fps: int = 15) -> Path:
    """A headless GIF of the run (Pillow writer); returns the written path."""
    plt = _pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    fig, ax = plt.subplots(figsize=(6, 6), dpi=90)
    _draw_world(ax, scenario)
    ra, rd = result.attacker_positions, result.defender_positions
    every = np.linspace(0, len(result.time) - 1, min(frames, len(result.time))).astype(int)
    allpts = np.concatenate([ra.reshape(-1, 2), rd.reshape(-1, 2)])
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    pad = 0.05 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    att, = ax.plot([], [], "o", color="#c9302c", ms=3)
    dfn, = ax.plot([], [], "s", color="#286090", ms=4)
    nd = rd.shape[1]
    nets = [ax.plot([], [], color="#f0ad4e", lw=1.5)[0] for _ in range(nd)]
    title = ax.set_title("")

    def draw(n):
        k = every[n]
        att.set_data(ra[k, :, 0], ra[k, :, 1])
        dfn.set_data(rd[k, :, 0], rd[k, :, 1])
        roles = result.summary["roles"]
        for e, line in enumerate(nets):
            if result.strings[k, e]:
                seg = rd[k, [roles[e], roles[(e + 1) % nd]]]
                line.set_data(seg[:, 0], seg[:, 1])
            else:
                line.set_data([], [])
        title.set_text(f"t = {result.time[k]:.0f} s, {PHASE_NAMES[result.phase[k]]}")
        return [att, dfn, *nets, title]

    anim = FuncAnimation(fig, draw, frames=len(every), blit=False)
    path = Path(path)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path

"""The run figures as a reader sees them: what paths.png, metrics.png and the animation
frame, label and say, asserted on the returned Figures rather than on the files."""


from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402

import stringnet as sn  # noqa: E402
from stringnet import plot  # noqa: E402


@pytest.fixture(scope="module")
def paper():
    scenario = sn.load_scenario(sn.bundled_scenario())
    return scenario, sn.simulate(scenario)


def _drawn(draw, scenario, result):
    """A figure drawn (its layout final), closed after the tests that use it."""
    fig = draw(result, scenario)
    fig.canvas.draw()
    yield fig
    plt.close(fig)


@pytest.fixture(scope="module")
def paper_paths(paper):
    yield from _drawn(plot.plot_paths, *paper)


@pytest.fixture(scope="module")
def paper_overview(paper):
    yield from _drawn(plot.plot_overview, *paper)


@pytest.fixture(scope="module", params=["paper", "clutter"])
def paths(request, paper):
    """(scenario, result, paths figure) for the paper scenario and the cluttered one."""
    if request.param == "paper":
        scenario, result = paper
        fig = request.getfixturevalue("paper_paths")
        yield scenario, result, fig
        return
    scenario = sn.load_scenario(sn.bundled_scenario("clutter"))
    result = sn.simulate(scenario)
    for fig in _drawn(plot.plot_paths, scenario, result):
        yield scenario, result, fig


def _legends(fig) -> list[Legend]:
    return [child for ax in fig.axes for child in ax.get_children() if isinstance(child, Legend)]


def _legend_labels(fig) -> list[str]:
    return [text.get_text() for legend in _legends(fig) for text in legend.get_texts()]


def _track_points(result):
    return np.concatenate([result.attacker_positions.reshape(-1, 2), result.defender_positions.reshape(-1, 2)])


def _string_lines(ax):
    """The strings a panel draws: its black lines of two points."""
    return [np.column_stack(line.get_data()) for line in ax.get_lines()
            if line.get_color() == plot.STRING_COLOR and len(line.get_xdata()) == 2]


def test_the_paths_panels_are_the_paper_moments_in_order(paths):
    scenario, result, fig = paths
    moments = plot.snapshot_moments(result)
    assert [name for name, _ in moments] == ["gathering", "net closing", "herding", "end"]
    steps = [k for _, k in moments]
    assert steps == sorted(steps) and steps[-1] == len(result.time) - 1
    t = result.summary["phase_times"]
    assert result.time[steps[0]] == pytest.approx(t["gathered"], abs=0.02)
    assert result.time[steps[1]] == pytest.approx((t["gathered"] + t["net_closed"]) / 2, abs=0.02)
    assert t["net_closed"] < result.time[steps[2]] < t["herded"]
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert len(panels) == 4
    for n, (ax, (name, k)) in enumerate(zip(panels, moments)):
        assert ax.get_title(loc="left").startswith(f"({'abcd'[n]}) {name}")
        assert f"t = {result.time[k]:.0f} s" in ax.get_title(loc="left")
        assert ax.get_aspect() == 1.0


def test_each_panel_draws_the_net_of_its_instant_and_is_framed_on_it(paths):
    """The net at that instant, every string legible: the agents inside the frame, and the
    net at least a fifth of the panel across (the whole-run frame made it a speck)."""
    scenario, result, fig = paths
    panels = [ax for ax in fig.axes if ax.get_visible()]
    for ax, (name, k) in zip(panels, plot.snapshot_moments(result)):
        drawn = _string_lines(ax)
        expected = plot._net_segments(result, k)
        assert len(drawn) == len(expected) == int(result.strings[k].sum()), name
        for seg in expected:
            assert any(np.allclose(seg, line) for line in drawn), name
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        agents = np.concatenate([result.attacker_positions[k], result.defender_positions[k]])
        assert ((agents[:, 0] > x0) & (agents[:, 0] < x1) & (agents[:, 1] > y0) & (agents[:, 1] < y1)).all(), name
        net = result.defender_positions[k]
        assert (net.max(axis=0) - net.min(axis=0)).max() >= 0.2 * max(x1 - x0, y1 - y0), name
    strings = [int(result.strings[k].sum()) for _, k in plot.snapshot_moments(result)]
    nd = result.strings.shape[1]
    assert strings[0] < nd and strings[1] < nd and strings[2] == strings[3] == nd  # open, closing, closed


def test_the_paths_legend_is_one_compact_legend_under_the_panels(paper_paths):
    legends = paper_paths.legends
    assert len(legends) == 1 and not _legends(paper_paths)  # the figure's, none on the panels
    labels = [text.get_text() for text in legends[0].get_texts()]
    assert len(labels) <= 10
    for entry in ("attackers", "defenders", "strings (the net)", "herding route", "protected area P", "safe area S"):
        assert entry in labels
    panels = [ax for ax in paper_paths.axes if ax.get_visible()]
    assert legends[0].get_window_extent().y1 <= min(ax.get_window_extent().y0 for ax in panels)


def test_the_palette_keeps_each_kind_apart_in_colour_and_in_grey():
    """Attackers, defenders, strings, the herding route, P and S: different colours, and
    different enough in lightness to part them in greyscale too (or, where the lightness
    is near, drawn as different shapes: the agents' circles and squares)."""
    from matplotlib.colors import to_rgb

    kinds = {"attackers": plot.ATTACKER_COLOR, "defenders": plot.DEFENDER_COLOR, "strings": plot.STRING_COLOR,
             "route": plot.ROUTE_COLOR, "P": plot.P_COLOR, "S": plot.S_COLOR}
    assert len(set(kinds.values())) == len(kinds)
    grey = {k: float(np.dot(to_rgb(c), [0.299, 0.587, 0.114])) for k, c in kinds.items()}
    assert abs(grey["strings"] - min(v for k, v in grey.items() if k != "strings")) > 0.2  # black strings stand out
    assert abs(grey["P"] - grey["S"]) > 0.1


@pytest.mark.parametrize("suffix, magic", [("png", b"\x89PNG"), ("pdf", b"%PDF"), ("svg", b"<?xml")])
def test_figures_are_written_as_png_pdf_or_svg(paper, tmp_path, suffix, magic):
    scenario, result = paper
    for draw in (plot.plot_paths, plot.plot_overview, plot.plot_metrics):
        path = tmp_path / f"{draw.__name__}.{suffix}"
        draw(result, scenario, path, dpi=80)
        assert path.read_bytes()[:len(magic)] == magic, path


def test_a_png_is_written_at_the_dpi_asked(paper, tmp_path):
    import matplotlib.image

    scenario, result = paper
    sizes = {}
    for dpi in (60, 120):
        plot.plot_metrics(result, scenario, tmp_path / f"m{dpi}.png", dpi=dpi)
        sizes[dpi] = matplotlib.image.imread(tmp_path / f"m{dpi}.png").shape[1]
    assert sizes[120] == pytest.approx(2 * sizes[60], rel=0.05)


def test_a_figure_with_another_suffix_is_refused(paper, tmp_path):
    scenario, result = paper
    with pytest.raises(ValueError, match="png, pdf, svg"):
        plot.plot_metrics(result, scenario, tmp_path / "metrics.jpg")
    assert not list(tmp_path.iterdir())


def test_the_overview_frames_the_action_not_the_sensing_circle(paper, paper_overview):
    scenario, result = paper
    ax = paper_overview.axes[0]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    points = _track_points(result)
    assert (points[:, 0] >= x0).all() and (points[:, 0] <= x1).all()
    assert (points[:, 1] >= y0).all() and (points[:, 1] <= y1).all()
    discs = [scenario.protected_area, scenario.safe_area]
    for disc in discs:  # wholly inside
        (cx, cy), r = disc.center, disc.radius
        assert x0 <= cx - r and cx + r <= x1 and y0 <= cy - r and cy + r <= y1
    edges = np.concatenate([points] + [np.asarray(d.center) + d.radius * np.array([[-1, -1], [1, 1]]) for d in discs])
    lo, hi = edges.min(axis=0), edges.max(axis=0)
    # Within a quarter of the action's larger side beyond it on every side.
    slack = 0.25 * (hi - lo).max()
    assert lo[0] - x0 <= slack and x1 - hi[0] <= slack and lo[1] - y0 <= slack and y1 - hi[1] <= slack
    # The sensing circle is only hinted at: the frame does not hold it.
    (x, y), reach = scenario.protected_area.center, scenario.sensing_radius
    assert not (x0 <= x - reach and x + reach <= x1 and y0 <= y - reach and y + reach <= y1)
    assert ax.get_aspect() == 1.0  # metres are metres both ways


def test_the_overview_marks_where_each_panel_is_and_which_way_the_tracks_go(paper, paper_overview):
    from matplotlib.patches import Rectangle as Box

    scenario, result = paper
    ax = paper_overview.axes[0]
    moments = plot.snapshot_moments(result)
    boxes = [p for p in ax.patches if isinstance(p, Box) and not p.get_fill()]
    assert len(boxes) == len(moments)
    for n, (box, (name, k)) in enumerate(zip(boxes, moments)):
        (x0, x1), (y0, y1) = plot._panel_frame(result, scenario, name, k, 40.0)
        assert (box.get_x(), box.get_y()) == pytest.approx((x0, y0))
        assert any(text.get_text().strip() == f"({'abcd'[n]}) {result.time[k]:.0f} s" for text in ax.texts)
    arrows = [text for text in ax.texts if getattr(text, "arrow_patch", None) is not None and not text.get_text()]
    assert len(arrows) >= 4 * (result.attacker_positions.shape[1] + result.defender_positions.shape[1])
    for entry in ("attacker tracks", "defender tracks", "herding route (net's centre)", "gathering formation",
                  "defenders' planned routes", "attackers' expected path", "the net at the end", "paths.png's panels"):
        assert entry in _legend_labels(paper_overview), entry


def test_a_sensing_circle_wholly_outside_the_frame_gets_an_arrow_toward_it(paper):
    _, result = paper
    scenario = sn.load_scenario(sn.bundled_scenario())  # a copy to change: the result is drawn, not rerun
    scenario.sensing_radius = 5000.0
    fig = plot.plot_overview(result, scenario)
    ax = fig.axes[0]
    (hint,) = [text for text in ax.texts if text.get_text().startswith("sensing zone edge")]
    assert "5000 m from P" in hint.get_text()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    tip, tail = np.asarray(hint.xy), np.asarray(hint.get_position())
    assert x0 < tip[0] < x1 and y0 < tip[1] < y1
    center = np.asarray(scenario.protected_area.center)
    assert np.linalg.norm(tip - center) > np.linalg.norm(tail - center)  # it points away from P, outward
    plt.close(fig)


@pytest.fixture(scope="module")
def metrics(paper):
    scenario, result = paper
    fig = plot.plot_metrics(result, scenario)
    fig.canvas.draw()
    yield fig
    plt.close(fig)


def test_the_metrics_legends_name_the_phases_and_sit_beside_the_axes(paper, metrics):
    scenario, result = paper
    labels = _legend_labels(metrics)
    for phase in ("gathering", "formation", "herding"):
        assert phase in labels
    assert any("u_{md}" in label for label in labels) and "collision (1)" in labels
    for ax in metrics.axes:
        legends = [child for child in ax.get_children() if isinstance(child, Legend)]
        assert legends
        for legend in legends:
            assert legend.get_window_extent().x0 >= ax.get_window_extent().x1  # beside the data, not on it
            assert min(text.get_fontsize() for text in legend.get_texts()) >= 9


def test_the_metrics_draw_the_plans_shares_and_title_the_ratios_as_ratios(paper, metrics):
    scenario, result = paper
    ax_u, ax_r = metrics.axes[:2]
    u_md, share = scenario.params.defenders.max_accel, scenario.strategy.path_input
    (planned,) = [c for c in ax_u.collections if "strategy.path_input" in c.get_label()]
    (segment,) = planned.get_segments()
    gathering = np.flatnonzero(result.phase == 1)
    assert segment[:, 1] == pytest.approx([share * u_md] * 2)
    assert segment[:, 0] == pytest.approx([result.time[gathering[0]], result.time[gathering[-1]]])
    # The defenders fly at that share while they follow their routes: the plateau is it.
    at_share = np.isclose(result.defender_control_norms[gathering], share * u_md, rtol=0.02)
    assert at_share.mean() > 0.5
    assert any("herding.route_input" in c.get_label() for c in ax_u.collections)
    assert any(text.get_text().startswith("drops:") for text in ax_u.texts)  # the gathering's drops explained
    assert "ratio" in ax_r.get_title(loc="left").lower() and "distance" not in ax_u.get_title(loc="left")


def test_a_ratio_that_stays_zero_says_so(paper, metrics):
    scenario, result = paper
    zero = [name for k, name in enumerate(sn.RATIO_NAMES) if np.all(result.ratios[:, k] == 0)]
    assert zero == ["do"]  # the defenders never come near an obstacle in the paper scenario
    labels = _legend_labels(metrics)
    for name in sn.RATIO_NAMES:
        said = f"{plot.RATIO_LABELS[name]} {plot.ZERO_THROUGHOUT}" in labels
        assert said == (name in zero), name
    ax_r = metrics.axes[1]
    assert ax_r.get_ylim()[0] < 0  # a line at 0 clears the axis' spine
    (line,) = [line for line in ax_r.get_lines() if plot.ZERO_THROUGHOUT in line.get_label()]
    assert line.get_linewidth() >= 2


def test_figures_are_returned_and_written_only_when_asked(paper, tmp_path):
    scenario, result = paper
    open_before = plt.get_fignums()
    fig = plot.plot_metrics(result, scenario)
    assert isinstance(fig, Figure) and fig.number in plt.get_fignums() and not list(tmp_path.iterdir())
    plt.close(fig)
    fig = plot.plot_metrics(result, scenario, tmp_path / "metrics.png")
    assert (tmp_path / "metrics.png").exists()
    assert plt.get_fignums() == open_before and fig.axes  # written, released, still there to adjust


@pytest.fixture
def movie(paper):
    scenario, result = paper
    movie = plot.RunAnimation(result, scenario, frames=4, hold=2)
    yield movie
    movie.close()


def test_the_animation_follows_the_action_and_ends_with_the_outcome(paper, paper_overview, movie, tmp_path):
    scenario, result = paper
    ax = movie.axes
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    labels = [text.get_text() for legend in movie.figure.legends for text in legend.get_texts()]
    for entry in ("attackers", "defenders", "strings (the net)", "safe area S", "last 30 s of track"):
        assert entry in labels
    whole = np.ptp(paper_overview.axes[0].get_xlim())
    for n in range(len(movie)):
        movie.draw(n)
        k = movie.steps[n]
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        agents = np.concatenate([result.attacker_positions[k], result.defender_positions[k]])
        assert ((agents[:, 0] > x0) & (agents[:, 0] < x1) & (agents[:, 1] > y0) & (agents[:, 1] < y1)).all(), n
    # Zoomed in on the net once it herds: a fraction of the whole field across.
    herding = [n for n in range(len(movie)) if result.phase[movie.steps[n]] == 3]
    assert herding and max(np.ptp(movie.views[n, :2]) for n in herding) < 0.5 * whole
    # A trail is the last 30 s of the agent's track.
    movie.draw(2)
    k = movie.steps[2]
    trail = np.column_stack(movie._trails_d[0].get_data())
    first = int(np.searchsorted(result.time, result.time[k] - 30.0))
    np.testing.assert_array_equal(trail, result.defender_positions[first:k + 1, 0])
    assert ax.get_title(loc="left") == f"t = {result.time[k]:.0f} s, {sn.PHASE_NAMES[result.phase[k]]}"
    path = movie.save(tmp_path / "animation.gif")
    from PIL import Image

    with Image.open(path) as gif:
        assert gif.size[0] >= 1280 and gif.n_frames == len(set(movie.steps))  # a held frame is one, shown longer
    s = result.summary
    assert ax.get_title(loc="left") == f"{s['outcome']} at t = {s['t_final']:.1f} s" and s["outcome"] == "herded"


def test_the_camera_moves_smoothly(paper):
    """No jump cuts: between frames the view's centre moves and its width changes by a
    small part of the width."""
    scenario, result = paper
    steps = np.linspace(0, len(result.time) - 1, 150).astype(int)
    views = plot.camera_views(result, scenario, steps, 30.0, 16 / 9)
    width = views[:, 1] - views[:, 0]
    centre = np.column_stack([views[:, :2].mean(axis=1), views[:, 2:].mean(axis=1)])
    assert np.all(np.abs(np.diff(width)) <= 0.1 * width[1:])
    assert np.all(np.linalg.norm(np.diff(centre, axis=0), axis=1) <= 0.15 * width[1:])
    assert (views[:, 3] - views[:, 2]) == pytest.approx(width / (16 / 9))


@pytest.mark.skipif(not plot.mp4_available(), reason="no ffmpeg here: the GIF is the animation")
def test_an_mp4_is_written_where_ffmpeg_is(movie, tmp_path):
    path = movie.save(tmp_path / "animation.mp4")
    assert path.read_bytes()[4:8] == b"ftyp"  # an MP4 container


def test_the_animation_format_follows_the_suffix(movie, tmp_path, monkeypatch):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        movie.save(tmp_path / "animation.avi")
    monkeypatch.setattr(plot, "mp4_available", lambda: False)
    with pytest.raises(RuntimeError, match="ffmpeg"):
        movie.save(tmp_path / "animation.mp4")
    assert not list(tmp_path.iterdir())


def test_animate_leaves_no_figure_open(paper, tmp_path):
    scenario, result = paper
    open_before = plt.get_fignums()
    assert plot.animate(result, scenario, tmp_path / "a.gif", frames=3) == tmp_path / "a.gif"
    assert plt.get_fignums() == open_before


def test_run_writes_an_mp4_beside_the_gif_where_ffmpeg_is(tmp_path, monkeypatch, capsys):
    from stringnet.cli import main

    saved = []

    def save(self, path, fps=15):  # the frames are the other tests' business
        saved.append(path.name)
        path.write_bytes(b"")
        return path

    monkeypatch.setattr(plot.RunAnimation, "save", save)
    monkeypatch.setattr(plot, "mp4_available", lambda: True)
    open_before = plt.get_fignums()
    assert main(["run", "--out", str(tmp_path), "--animate"]) == 0
    # Each written beside its name and renamed to it (whole or not at all).
    assert [Path(name).suffix for name in saved] == [".gif", ".mp4"]
    assert (tmp_path / "animation.gif").exists() and (tmp_path / "animation.mp4").exists()
    assert "paths.png, overview.png, metrics.png, animation.gif, animation.mp4" in capsys.readouterr().out
    assert plt.get_fignums() == open_before


def test_the_end_of_a_run_that_did_not_herd_is_framed_on_where_it_ended():
    """S frames the end only of a herded run: an escape is shown where it happened."""
    from scenario_helpers import modified

    scenario = modified(lambda d: (d.update(strings={"model": "sensed"}),
                                   d["attackers"].update(string={"potential": {"mu": 0.05}})))
    result = sn.simulate(scenario)
    assert result.summary["outcome"] == "escaped"
    fig = plot.plot_paths(result, scenario)
    end = [ax for ax in fig.axes if ax.get_visible()][-1]
    assert end.get_title(loc="left").startswith(f"({'abcd'[len(plot.snapshot_moments(result)) - 1]}) end: escaped")
    (x0, x1), (y0, y1) = end.get_xlim(), end.get_ylim()
    (sx, sy) = scenario.safe_area.center
    assert not (x0 < sx < x1 and y0 < sy < y1)
    agents = np.concatenate([result.attacker_positions[-1], result.defender_positions[-1]])
    assert (np.ptp(agents, axis=0).max()) >= 0.2 * max(x1 - x0, y1 - y0)
    plt.close(fig)

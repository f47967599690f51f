"""The run figures as a reader sees them: what paths.png, metrics.png and the animation
frame, label and say, asserted on the returned Figures rather than on the files."""

import itertools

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


@pytest.fixture(scope="module")
def paper_paths(paper):
    scenario, result = paper
    fig = plot.plot_paths(result, scenario)
    fig.canvas.draw()
    yield fig
    plt.close(fig)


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
    fig = plot.plot_paths(result, scenario)
    fig.canvas.draw()
    yield scenario, result, fig
    plt.close(fig)


def _legends(fig) -> list[Legend]:
    return [child for ax in fig.axes for child in ax.get_children() if isinstance(child, Legend)]


def _legend_labels(fig) -> list[str]:
    return [text.get_text() for legend in _legends(fig) for text in legend.get_texts()]


def _track_points(result):
    return np.concatenate([result.attacker_positions.reshape(-1, 2), result.defender_positions.reshape(-1, 2)])


def _time_labels(ax):
    return [text for text in ax.texts if text.get_text().startswith("t = ")]


def test_the_paths_figure_frames_the_action_not_the_sensing_circle(paths):
    scenario, result, fig = paths
    ax = fig.axes[0]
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


def test_a_sensing_circle_wholly_outside_the_frame_gets_an_arrow_toward_it(paper):
    _, result = paper
    scenario = sn.load_scenario(sn.bundled_scenario())  # a copy to change: the result is drawn, not rerun
    scenario.sensing_radius = 5000.0
    fig = plot.plot_paths(result, scenario)
    ax = fig.axes[0]
    (hint,) = [text for text in ax.texts if text.get_text().startswith("sensing zone edge")]
    assert "5000 m from P" in hint.get_text()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    tip, tail = np.asarray(hint.xy), np.asarray(hint.get_position())
    assert x0 < tip[0] < x1 and y0 < tip[1] < y1
    center = np.asarray(scenario.protected_area.center)
    assert np.linalg.norm(tip - center) > np.linalg.norm(tail - center)  # it points away from P, outward
    plt.close(fig)


def test_the_paths_legend_names_the_strings_the_markers_and_the_plan(paper_paths):
    labels = _legend_labels(paper_paths)
    for entry in ("strings (the net at the labelled times)", "attackers' start", "attackers' end", "defenders' start",
                  "defenders' end", "defenders, attackers at a labelled time", "attacker tracks", "defender tracks",
                  "protected area P", "safe area S", "sensing zone (1300 m round P)", "obstacle",
                  "gathering formation", "gathering slots", "herding route (net's centre)", "expected path"):
        assert entry in labels, entry
    assert len(labels) == len(set(labels))
    ax = paper_paths.axes[0]
    (legend,) = _legends(paper_paths)
    assert legend.get_window_extent().y1 < ax.get_window_extent().y0  # below the axes, off the tracks


def test_time_labels_overlap_neither_each_other_nor_the_tracks(paths):
    scenario, result, fig = paths
    ax = fig.axes[0]
    labels = _time_labels(ax)
    snapshots = plot.net_snapshots(result)
    assert [text.get_text() for text in labels][:1] and len(labels) == len(snapshots)
    assert labels[-1].get_text() == f"t = {result.time[-1]:.0f} s, {result.summary['outcome']}"
    boxes = [text.get_window_extent() for text in labels]
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b), (a, b)
    frame = ax.get_window_extent()
    tracks = ax.transData.transform(_track_points(result))
    for text, box in zip(labels, boxes):
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
        inside = ((tracks[:, 0] >= box.x0) & (tracks[:, 0] <= box.x1)
                  & (tracks[:, 1] >= box.y0) & (tracks[:, 1] <= box.y1))
        assert not inside.any(), f"{text.get_text()!r} sits on {inside.sum()} track points"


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


def test_the_animation_is_framed_labelled_and_ends_with_the_outcome(paper, paper_paths, movie, tmp_path):
    scenario, result = paper
    ax = movie.figure.axes[0]
    assert (ax.get_xlim(), ax.get_ylim()) == (paper_paths.axes[0].get_xlim(), paper_paths.axes[0].get_ylim())
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    labels = _legend_labels(movie.figure)
    for entry in ("attackers", "defenders", "strings", "safe area S", "last 30 s of track"):
        assert entry in labels
    # A trail is the last 30 s of the agent's track.
    movie.draw(2)
    k = movie.steps[2]
    trail = np.column_stack(movie._trails_d[0].get_data())
    first = int(np.searchsorted(result.time, result.time[k] - 30.0))
    np.testing.assert_array_equal(trail, result.defender_positions[first:k + 1, 0])
    assert ax.get_title() == f"t = {result.time[k]:.0f} s, {sn.PHASE_NAMES[result.phase[k]]}"
    path = movie.save(tmp_path / "animation.gif")
    assert path.stat().st_size > 0
    s = result.summary
    assert ax.get_title() == f"{s['outcome']} at t = {s['t_final']:.1f} s" == "herded at t = 600.4 s"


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
    assert saved == ["animation.gif", "animation.mp4"]
    assert "paths.png, metrics.png, animation.gif, animation.mp4" in capsys.readouterr().out
    assert plt.get_fignums() == open_before

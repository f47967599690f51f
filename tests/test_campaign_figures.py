"""The campaign figures, checked on the data behind them: pooled heatmap counts, stacked
outcome bars, integer count axes."""

import numpy as np
import pytest

from stringnet.campaign import load_campaign
from stringnet.campaign.figures import (OUTCOME_COLOURS, herding_times_figure, outcomes_figure, pooled_rates,
                                        success_rate_figure)
from stringnet.campaign.journal import OUTCOMES
from stringnet.campaign.report import wilson_interval

CAMPAIGN = """
[campaign]
name = "figures"
base = "cdc2019"
runs_per_cell = 4
master_seed = 3

[grid]
{grid}
"""


def campaign(tmp_path, grid):
    path = tmp_path / "figures.toml"
    path.write_text(CAMPAIGN.format(grid=grid))
    return load_campaign(path)


def cell(values, outcomes):
    counts = {o: outcomes.count(o) for o in OUTCOMES}
    judged = len(outcomes) - counts["error"]
    lo, hi = wilson_interval(counts["herded"], judged)
    return {**values, "runs": len(outcomes), "judged": judged, "herded": counts["herded"], "errors": counts["error"],
            "outcomes": counts, "success_rate": counts["herded"] / judged if judged else None,
            "wilson_low": lo, "wilson_high": hi}


@pytest.fixture
def three_keys(tmp_path):
    c = campaign(tmp_path, 'n_defenders = [3, 5]\nspeed_ratio = [0.8, 1.5]\nnoise = [0.0, 4.0]')
    outcomes = {(3, 0.8): ["herded", "breached"], (3, 1.5): ["herded", "herded"], (5, 0.8): ["escaped", "error"],
                (5, 1.5): ["herded", "timeout"]}
    cells = [cell(v, outcomes[(v["n_defenders"], v["speed_ratio"])] + (["herded"] if v["noise"] else ["collision"]))
             for v in c.cells]
    return c, cells


def test_a_heatmap_pools_the_other_keys(three_keys):
    c, cells = three_keys
    xs, ys, herded, judged = pooled_rates(cells, "n_defenders", "speed_ratio")
    assert (xs, ys) == ([3, 5], [0.8, 1.5])
    # (3, 0.8): herded+breached twice, plus collision (noise 0) and herded (noise 4): 3 of 6
    assert herded.tolist() == [[3, 1], [5, 3]] and judged.tolist() == [[6, 4], [6, 6]]


def test_the_success_rate_figure_has_a_heatmap_per_pair_annotated_herded_over_judged(three_keys):
    c, cells = three_keys
    fig = success_rate_figure(c, cells)
    maps = [ax for ax in fig.axes if ax.images]
    assert len(maps) == 3  # three keys, three pairs
    first = maps[0]
    assert (first.get_xlabel(), first.get_ylabel()) == ("n_defenders", "speed_ratio")
    np.testing.assert_allclose(first.images[0].get_array().filled(np.nan), [[3 / 6, 1 / 4], [5 / 6, 3 / 6]])
    assert sorted(t.get_text() for t in first.texts) == sorted(["3/6", "1/4", "5/6", "3/6"])
    assert [t.get_text() for t in first.get_xticklabels()] == ["3", "5"]
    assert first.get_title() == "pooled over noise"


def test_one_grid_key_gives_bars_with_categorical_ticks(tmp_path):
    c = campaign(tmp_path, "n_defenders = [2, 3, 4]")
    cells = [cell({"n_defenders": 2}, ["escaped"] * 4), cell({"n_defenders": 3}, ["herded"] * 3 + ["error"]),
             cell({"n_defenders": 4}, ["error"] * 4)]
    fig = success_rate_figure(c, cells)
    (ax,) = fig.axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["2", "3", "4"]  # no tick at 2.5
    assert [round(p.get_height(), 6) for p in ax.patches] == [0.0, 1.0, 0.0]
    assert [t.get_text() for t in ax.texts] == ["0/4", "3/3", "no judged run"]


def test_the_outcome_bars_stack_every_cells_counts(three_keys):
    c, cells = three_keys
    fig = outcomes_figure(c, cells)
    ax = fig.axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == list(OUTCOMES)
    heights = {}
    for container, outcome in zip(ax.containers, OUTCOMES):
        assert all(np.allclose(p.get_facecolor()[:3], _rgb(OUTCOME_COLOURS[outcome])) for p in container)
        heights[outcome] = [p.get_height() for p in container]
    for k, cl in enumerate(cells):
        assert [heights[o][k] for o in OUTCOMES] == [cl["outcomes"][o] for o in OUTCOMES]
    assert all(float(t).is_integer() for t in ax.get_yticks())


def _rgb(hex_colour):
    return tuple(int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5))


def test_herding_times_count_in_whole_runs(tmp_path):
    c = campaign(tmp_path, "n_defenders = [3]")
    table = [{"outcome": "herded", "herding_time": t} for t in (300.0, 310.0, 420.0)] + \
            [{"outcome": "breached", "herding_time": None}]
    fig = herding_times_figure(c, table)
    ax = fig.axes[0]
    assert sum(p.get_height() for p in ax.patches) == 3
    fig.canvas.draw()
    assert all(float(t).is_integer() for t in ax.get_yticks())
    assert ax.get_title() == "figures: 3 herded runs"

"""The Python API checks what it is given at its boundary (issue 22, finding 15): an edited
Scenario is refused as its file would be, with the ParameterError naming the field and the
rule; the geometry helpers refuse NaN and say when a goal cannot be reached; the figures
say that they need a recorded run."""

import math

import numpy as np
import pytest

import stringnet as sn


@pytest.fixture
def scenario():
    return sn.load_scenario(sn.bundled_scenario("cdc2019"))


@pytest.mark.parametrize("value, rule", [
    (math.nan, "attackers.positions[0][0] = nan: must be a finite number"),
    # (1e300 gave an error about a rectangle the user never set, and derive rho_ac = inf)
    (1e300, "attackers.positions[0][0] = 1e+300: must be within +- the world's extent (10000000)"),
])
@pytest.mark.parametrize("call", ["derive", "broken_assumptions", "simulate", "Simulator"])
def test_an_edited_scenario_is_checked_as_a_file_would_be(scenario, value, rule, call):
    derived = sn.derive(scenario)
    positions = np.array(scenario.attacker_positions)
    positions[0, 0] = value
    scenario.attacker_positions = positions
    run = {"derive": lambda: sn.derive(scenario), "broken_assumptions": lambda: sn.broken_assumptions(scenario, derived),
           "simulate": lambda: sn.simulate(scenario, record=False), "Simulator": lambda: sn.Simulator(scenario)}[call]
    with pytest.raises(sn.ParameterError) as exc:
        run()
    assert str(exc.value) == rule


def walls(goal, gap=None):
    """Four walls 2 m thick round `goal`, their inner faces 5 m from it; with `gap`, the west
    wall has an opening that wide in its middle."""
    x, y = goal
    out = [sn.Rectangle(center=[x, y + 6], width=14, height=2), sn.Rectangle(center=[x, y - 6], width=14, height=2),
           sn.Rectangle(center=[x + 6, y], width=2, height=14)]
    if gap is None:
        return out + [sn.Rectangle(center=[x - 6, y], width=2, height=14)]
    piece = (14 - gap) / 2
    return out + [sn.Rectangle(center=[x - 6, y + (gap + piece) / 2], width=2, height=piece),
                  sn.Rectangle(center=[x - 6, y - (gap + piece) / 2], width=2, height=piece)]


def test_shortest_path_says_when_the_goal_cannot_be_reached():
    # It returned the straight segment, through the walls.
    with pytest.raises(ValueError, match=r"^shortest_path: the goal cannot be reached from the start: the obstacles, "
                                         r"grown by margin, close it in$"):
        sn.shortest_path([-20.0, 0.0], [0.0, 0.0], walls([0.0, 0.0]), 0.0)
    # A 2 m gap lets it through with a margin under 1 m; a margin over 1 m closes it.
    path = sn.shortest_path([-20.0, 0.0], [0.0, 0.0], walls([0.0, 0.0], gap=2.0), 0.5)
    assert path[0].tolist() == [-20.0, 0.0] and path[-1].tolist() == [0.0, 0.0] and len(path) == 2
    with pytest.raises(ValueError, match="cannot be reached"):
        sn.shortest_path([-20.0, 0.0], [0.0, 0.0], walls([0.0, 0.0], gap=2.0), 1.5)


@pytest.mark.parametrize("args, name", [
    (([math.nan, 0.0], [10.0, 0.0], [], 0.0), "start[0]"),
    (([0.0, 0.0], [10.0, math.inf], [], 0.0), "goal[1]"),
    (([0.0, 0.0], [10.0, 0.0], [], math.inf), "margin"),
])
def test_shortest_path_refuses_what_is_not_finite(args, name):
    with pytest.raises(sn.ParameterError, match=rf"^{re_escape(name)} = (nan|inf): must be a finite number$"):
        sn.shortest_path(*args)


def re_escape(text):
    import re

    return re.escape(text)


@pytest.mark.parametrize("k, name", [(0, "attacker_start"), (1, "attacker_end"), (2, "end0_start"), (3, "end0_end"),
                                     (4, "end1_start"), (5, "end1_end")])
def test_crosses_string_refuses_nan(k, name):
    points = [[0.0, -1.0], [0.0, 1.0], [-1.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [1.0, 0.0]]
    assert sn.crosses_string(*points)
    points[k] = [points[k][0], math.nan]
    with pytest.raises(sn.ParameterError, match=rf"^{name}\[1\] = nan: must be a finite number$"):
        sn.crosses_string(*points)


@pytest.mark.parametrize("draw", ["plot_paths", "plot_metrics", "RunAnimation"])
def test_a_figure_of_an_unrecorded_run_says_it_needs_a_recorded_one(scenario, draw):
    import stringnet.plot as plot

    result = sn.simulate(scenario, record=False)
    with pytest.raises(ValueError, match=rf"^{draw}: the result has no recorded steps; run it with "
                                         r"simulate\(scenario, record=True\)$"):
        getattr(plot, draw)(result, scenario)

"""The recording stays within simulation.record_budget: halving its stride as often as
it takes (decimate), or refusing before the run (refuse)."""

import numpy as np
import pytest

import stringnet as sn
from scenario_helpers import modified


def simulate(budget, overflow="decimate", every=1, duration=30.0):
    def shorten(d):
        d["simulation"].update(duration=duration, record_budget=budget, record_every=every, record_overflow=overflow)
    return sn.simulate(modified(shorten))


@pytest.fixture(scope="module")
def full():
    return simulate(512.0)


def test_a_recording_within_its_budget_keeps_every_step(full):
    assert full.summary["recording"] == {"every": 1, "steps": 3001, "decimations": 0}
    assert len(full.time) == 3001 and not any(w.startswith("recording:") for w in full.summary["warnings"])


@pytest.mark.parametrize("every", [1, 3])
def test_a_decimated_recording_is_the_full_one_subsampled_and_fits_the_budget(full, every):
    budget = 0.05  # MiB: about a hundred steps of the paper scenario
    small = simulate(budget, every=every)
    kept = small.summary["recording"]
    assert kept["decimations"] >= 1 and kept["every"] == every * 2 ** kept["decimations"]
    assert sum(a.nbytes for a in small.arrays().values()) <= budget * 2**20
    # More than half the budget is used: it halves only when full.
    assert sum(a.nbytes for a in small.arrays().values()) > budget * 2**20 / 2
    stride = kept["every"]
    for name, values in small.arrays().items():
        np.testing.assert_array_equal(values[:-1], full.arrays()[name][:-1:stride][: len(values) - 1], err_msg=name)
        np.testing.assert_array_equal(values[-1], full.arrays()[name][-1], err_msg=name)  # the last step, always
    assert kept["steps"] == len(small.time)
    assert any(f"one step in {stride}" in w and "simulation.record_budget = 0.05 MiB" in w
               for w in small.summary["warnings"])


def test_a_recording_over_budget_is_refused_before_the_run_when_asked():
    with pytest.raises(ValueError, match=r"^simulation\.record_budget = 1 MiB: the recording of 3001 steps needs 2 MiB "
                                         r"\(record_overflow = refuse"):
        simulate(1.0, overflow="refuse", duration=30.0)
    # Unrecorded runs have nothing to refuse.
    assert sn.simulate(modified(lambda d: d["simulation"].update(duration=1.0, record_budget=1e-6,
                                                                  record_overflow="refuse")), record=False)


def test_a_budget_that_cannot_hold_the_first_and_last_steps_is_refused():
    with pytest.raises(ValueError, match=r"^simulation\.record_budget = 1 MiB: cannot hold the first and last steps"):
        simulate(1e-4)


@pytest.mark.parametrize("value, message", [
    (0.0, r"simulation\.record_budget = 0: must be positive"),
    (float("nan"), r"simulation\.record_budget: must be finite, got nan"),
    (2.0**41, r"simulation\.record_budget = .*: must be at most 2\^40 MiB"),
])
def test_a_bad_budget_names_the_key(value, message):
    with pytest.raises(ValueError, match=message):
        modified(lambda d: d["simulation"].update(record_budget=value))


def test_record_overflow_names_its_choices():
    with pytest.raises(ValueError, match=r"simulation\.record_overflow.*decimate.*refuse"):
        modified(lambda d: d["simulation"].update(record_overflow="stream"))


def test_record_overflow_is_set_from_python_too():
    s = modified(lambda d: d["simulation"].update(duration=30.0, record_budget=1.0))
    assert s.simulation.record_overflow == sn.RecordOverflow.decimate
    s.simulation.record_overflow = sn.RecordOverflow.refuse
    with pytest.raises(ValueError, match=r"record_overflow = refuse"):
        sn.simulate(s)


def test_stringnet_run_names_the_file_of_a_recording_it_refuses(tmp_path, capsys):
    # The message named the key but no file (issue 22, finding 16).
    from stringnet.cli import main

    text = sn.bundled_scenario().read_text()
    assert "[simulation]\n" in text
    path = tmp_path / "refuse.toml"
    path.write_text(text.replace("[simulation]\n", '[simulation]\nrecord_overflow = "refuse"\nrecord_budget = 1\n'))
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"stringnet run: {path}: simulation.record_budget = 1 MiB: the recording of ")
    assert err.count("\n") == 1

"""The journal cannot lie: every line is checked against its run and the campaign's
fingerprint; damaged or foreign lines are set aside to quarantine.jsonl and redone."""

import csv
import json

import pytest

from stringnet.campaign import load_campaign, read_journal, run_campaign
from stringnet.campaign.journal import OUTCOME_COLUMNS, record_problem

CAMPAIGN = """
[campaign]
name = "journalled"
base = "cdc2019"
runs_per_cell = 2
master_seed = {seed}

[overrides]
"simulation.duration" = 1.0

[perturb]
acom_radius = 50.0

[grid]
n_defenders = [3, 5]
"""


def campaign_file(tmp_path, seed=11, name="journalled.toml"):
    path = tmp_path / name
    path.write_text(CAMPAIGN.format(seed=seed))
    return path


def table(out):
    with (out / "results.csv").open() as f:
        return [{k: v for k, v in r.items() if k != "wall_seconds"} for r in csv.DictReader(f)]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished four-run campaign: its file, its output and the journal's lines."""
    tmp = tmp_path_factory.mktemp("journal")
    path = campaign_file(tmp)
    out = tmp / "clean"
    run_campaign(load_campaign(path), out, workers=1, progress=False)
    return path, out, (out / "journal.jsonl").read_bytes().splitlines(keepends=True)


def resume_with(tmp_path, finished, journal: bytes, capsys):
    """Copy the finished campaign's output with this journal, resume it, return what it said."""
    import shutil

    path, out, _ = finished
    damaged = tmp_path / "damaged"
    shutil.copytree(out, damaged)
    (damaged / "journal.jsonl").write_bytes(journal)
    res = run_campaign(load_campaign(path), damaged, workers=1, progress=False)
    return damaged, res, capsys.readouterr().err.splitlines()


def quarantined(out):
    return [json.loads(line) for line in (out / "quarantine.jsonl").read_text().splitlines()]


def test_a_clean_resume_reruns_nothing_and_quarantines_nothing(tmp_path, finished, capsys):
    _, _, lines = finished
    damaged, res, err = resume_with(tmp_path, finished, b"".join(lines), capsys)
    assert res["ran"] == 0 and err == [] and not (damaged / "quarantine.jsonl").exists()
    assert all(json.loads(line)["campaign"] == load_campaign(finished[0]).fingerprint for line in lines)


@pytest.mark.parametrize("bad, reason", [
    (b'{"run_id": "c000-r001", "outcome": "herd', "not JSON"),                 # garbled, then a newline
    (b"\xff\xfe\x00garbage", "not UTF-8"),
    (b"\x00" * 40, "not JSON (NUL bytes)"),
    (b"42", "not a run record (a JSON int)"),
    (b'{"foo": 1}', "no campaign fingerprint"),
])
def test_a_damaged_line_is_set_aside_and_its_run_redone(tmp_path, finished, capsys, bad, reason):
    _, out, lines = finished
    # The damaged line takes the place of run 2's record, in the middle of the journal.
    journal = b"".join(lines[:2]) + bad + b"\n" + b"".join(lines[3:])
    damaged, res, err = resume_with(tmp_path, finished, journal, capsys)
    assert res["ran"] == 1
    assert table(damaged) == table(out)
    (entry,) = quarantined(damaged)
    assert (entry["line"], entry["reason"]) == (3, reason)
    assert entry["text"] == bad.decode("utf-8", errors="backslashreplace")
    assert err == [f"{damaged / 'journal.jsonl'}: line 3 set aside to quarantine.jsonl ({reason}); its run will be redone"]
    # The journal now holds only good lines: the next resume is clean.
    run_campaign(load_campaign(finished[0]), damaged, workers=1, progress=False)
    assert capsys.readouterr().err == "" and len(quarantined(damaged)) == 1


def test_two_torn_lines_and_a_torn_tail_are_all_set_aside(tmp_path, finished, capsys):
    _, out, lines = finished
    journal = lines[0] + lines[1][:30] + b"\n" + lines[2][:-20] + b"\n" + lines[3][:17]  # the last unterminated
    damaged, res, err = resume_with(tmp_path, finished, journal, capsys)
    assert res["ran"] == 3 and table(damaged) == table(out)
    assert [(q["line"], q["reason"]) for q in quarantined(damaged)] == [
        (2, "not JSON"), (3, "not JSON"), (4, "an unfinished last line (an interrupted write)")]
    assert len(err) == 3


def run_record(lines, k):
    return json.loads(lines[k])


@pytest.mark.parametrize("edit, reason", [
    (lambda r: {"run_id": r["run_id"]}, "no campaign fingerprint"),
    (lambda r: {**r, "campaign": "0" * 64}, "written by another campaign (its fingerprint differs)"),
    (lambda r: {**r, "run_id": "c099-r000"}, "run_id 'c099-r000' is not one of this campaign's runs"),
    (lambda r: {**r, "seed": r["seed"] + 1}, "c000-r001: seed = {seed1}, this campaign's run has {seed}"),
    (lambda r: {**r, "n_defenders": 4}, "c000-r001: n_defenders = 4, this campaign's run has 3"),
    (lambda r: {**r, "cell": True}, "c000-r001: cell = True, this campaign's run has 0"),
    (lambda r: {k: v for k, v in r.items() if k != "steps"}, "c000-r001: no steps"),
    (lambda r: {**r, "outcome": "won"}, "c000-r001: outcome 'won' is not one of herded, contained, collision, "
                                         "escaped, breached, timeout, error"),
    (lambda r: {**r, "t_final": "soon"}, "c000-r001: t_final must be a finite number or null, got 'soon'"),
    (lambda r: {**r, "max_dd": float("nan")}, "c000-r001: max_dd must be a finite number or null, got nan"),
    # An infinity passed the type checks, then broke the report: the campaign could never resume.
    (lambda r: {**r, "max_dd": float("inf")}, "c000-r001: max_dd must be a finite number or null, got inf"),
    (lambda r: {**r, "steps": -3}, "c000-r001: steps must be a count or null, got -3"),
    (lambda r: {**r, "steps": 2 ** 64}, "c000-r001: steps must be a count or null, got 18446744073709551616"),
    # Ids of other JSON types: a list or a dict raised TypeError (unhashable) and broke the resume.
    (lambda r: {**r, "run_id": ["c000-r001"]}, "run_id ['c000-r001'] is not one of this campaign's runs"),
    (lambda r: {**r, "run_id": {"c000-r001": 1}}, "run_id {{'c000-r001': 1}} is not one of this campaign's runs"),
    (lambda r: {**r, "run_id": 1}, "run_id 1 is not one of this campaign's runs"),
    (lambda r: {**r, "seed": float(r["seed"])}, "c000-r001: seed = {seedf}, this campaign's run has {seed}"),
    (lambda r: {**r, "n_defenders": [3]}, "c000-r001: n_defenders = [3], this campaign's run has 3"),
    (lambda r: {**r, "error": "boom"}, "c000-r001: an error record needs its error, and only an error record has one"),
    (lambda r: {**r, "outcome": "error"}, "c000-r001: an error record needs its error, and only an error record has one"),
    (lambda r: {**r, "t_final": None}, "c000-r001: a judged run needs t_final and steps"),
    (lambda r: {**r, "steps": None}, "c000-r001: a judged run needs t_final and steps"),
])
def test_a_record_that_is_not_its_runs_is_named(finished, edit, reason):
    path, _, lines = finished
    campaign = load_campaign(path)
    row = run_record(lines, 1)
    assert record_problem(row, campaign.fingerprint, campaign.expected()) is None
    assert set(OUTCOME_COLUMNS) <= set(row)
    want = reason.format(seed=row["seed"], seed1=row["seed"] + 1, seedf=float(row["seed"]))
    assert record_problem(edit(row), campaign.fingerprint, campaign.expected()) == want


def test_an_error_record_needs_no_time_or_steps(finished):
    """A run that failed to build has neither: its record stands as it is."""
    path, _, lines = finished
    campaign = load_campaign(path)
    row = {**run_record(lines, 1), "outcome": "error", "error": "ScenarioError: boom", "t_final": None, "steps": None}
    assert record_problem(row, campaign.fingerprint, campaign.expected()) is None


def test_blank_lines_are_skipped_not_the_end(tmp_path, finished, capsys):
    _, out, lines = finished
    journal = lines[0] + b"\n  \n" + b"".join(lines[1:])
    damaged, res, err = resume_with(tmp_path, finished, journal, capsys)
    assert res["ran"] == 0 and err == [] and table(damaged) == table(out)
    assert not (damaged / "quarantine.jsonl").exists()


def test_a_second_record_of_a_run_is_set_aside(tmp_path, finished, capsys):
    _, out, lines = finished
    damaged, res, err = resume_with(tmp_path, finished, b"".join(lines) + lines[0], capsys)
    assert res["ran"] == 0 and table(damaged) == table(out)
    assert [q["reason"] for q in quarantined(damaged)] == ["a second record of run c000-r000"]


def test_a_foreign_campaigns_lines_never_count(tmp_path, finished, capsys):
    """Another seed's records under this campaign's record (campaign.json copied in): the
    fingerprints differ, so every line is set aside and every run redone; the table is
    this campaign's alone."""
    _, out, lines = finished
    other = campaign_file(tmp_path, seed=12, name="other.toml")
    foreign = tmp_path / "foreign"
    run_campaign(load_campaign(other), foreign, workers=1, progress=False)
    damaged, res, err = resume_with(tmp_path, finished, (foreign / "journal.jsonl").read_bytes(), capsys)
    assert res["ran"] == 4 and table(damaged) == table(out)
    assert {q["reason"] for q in quarantined(damaged)} == {"written by another campaign (its fingerprint differs)"}
    assert read_journal(load_campaign(other), damaged) == {}


def sweep(path, out, timeout=60):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "stringnet", "sweep", str(path), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
def test_a_journal_that_is_no_regular_file_is_refused_naming_it(tmp_path, finished, kind):
    # A FIFO hung the resume for ever, /dev/zero read until MemoryError (at 3.7 GB).
    import os
    import shutil

    path, out, _ = finished
    odd = tmp_path / "odd"
    shutil.copytree(out, odd)
    journal = odd / "journal.jsonl"
    journal.unlink()
    {"fifo": lambda: os.mkfifo(journal), "device": lambda: journal.symlink_to("/dev/zero"),
     "directory": journal.mkdir}[kind]()
    res = sweep(path, odd)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr == (f"stringnet sweep: {journal}: not a regular file (a journal is one); move it away to "
                          "resume\n")


def test_a_line_nested_too_deeply_or_too_long_is_set_aside(tmp_path, finished, capsys):
    from stringnet.campaign.journal import MAX_LINE

    _, out, lines = finished
    deep = b"[" * 30_000 + b"]" * 30_000  # (200,000 of them raised RecursionError through the resume)
    long = b'{"run_id": "' + b"x" * (MAX_LINE + 10) + b'"}'
    journal = lines[0] + deep + b"\n" + lines[1] + long + b"\n" + b"".join(lines[2:])
    damaged, res, err = resume_with(tmp_path, finished, journal, capsys)
    assert res["ran"] == 0 and table(damaged) == table(out)  # neither was a record of a run
    entries = quarantined(damaged)
    assert [(q["line"], q["reason"]) for q in entries] == [(2, "not JSON (nested too deeply)"),
                                                           (4, f"longer than {MAX_LINE} bytes")]
    assert len(entries[1]["text"]) == MAX_LINE  # what is kept of it


def test_the_quarantine_says_which_runs_it_redoes(tmp_path, finished, capsys):
    """Only a run left without a valid record is redone: a second record of a run that has
    one is not (the notes said 'its run will be redone' of both)."""
    _, out, lines = finished
    wrong_seed = json.dumps({**run_record(lines, 1), "seed": 1}).encode() + b"\n"
    journal = lines[0] + wrong_seed + b"".join(lines[2:]) + lines[0]
    damaged, res, err = resume_with(tmp_path, finished, journal, capsys)
    assert res["ran"] == 1 and table(damaged) == table(out)
    j = damaged / "journal.jsonl"
    seed = run_record(lines, 1)["seed"]
    assert err == [f"{j}: line 2 set aside to quarantine.jsonl (c000-r001: seed = 1, this campaign's run has "
                   f"{seed}); run c000-r001 will be redone",
                   f"{j}: line 5 set aside to quarantine.jsonl (a second record of run c000-r000); run c000-r000 "
                   "keeps its valid record"]


def test_the_same_campaign_by_another_spelling_of_its_path_resumes(tmp_path, finished):
    path, out, _ = finished
    resumed = tmp_path / "resumed"
    import shutil

    shutil.copytree(out, resumed)
    spelled = path.parent / ".." / path.parent.name / f"./{path.name}"  # the same file
    assert spelled.resolve() == path.resolve() and str(spelled) != str(path)
    res = sweep(spelled, resumed)
    assert res.returncode == 0, res.stderr
    assert "nothing to run: every run is in the journal" in res.stdout and res.stderr == ""


def test_a_second_sweep_into_a_directory_in_use_is_refused(tmp_path, finished):
    # Two at once ran every run twice, and the quarantine of one then set aside the other's lines.
    from stringnet.campaign import claim_output
    from stringnet.campaign.execute import release_output

    path, out, _ = finished
    busy = tmp_path / "busy"
    claim_output(load_campaign(path), busy)  # this process holds it, as a running sweep would
    try:
        res = sweep(path, busy)
        assert res.returncode == 2 and res.stdout == ""
        assert res.stderr == (f"stringnet sweep: --out {busy}: another sweep is writing into it; wait for it to end, "
                              "or use another --out\n")
    finally:
        release_output(busy)
    assert sweep(path, busy).returncode == 0  # free again


def test_values_are_the_same_only_with_their_json_types_all_the_way_down():
    from stringnet.campaign.journal import _same

    assert _same([1, [2.0]], [1, [2.0]]) and _same({"a": [1]}, {"a": [1]})
    assert not _same([1, 2], [1]) and not _same([1], [1, 2]) and not _same([1, 2], [1, 3])
    assert not _same({"a": 1}, {"a": 1, "b": 2}) and not _same({"a": 1}, {"b": 1}) and not _same({"a": 1}, {"a": 2})
    assert not _same(1, 1.0) and not _same(True, 1) and not _same([1], (1,))


def test_a_long_value_in_a_reason_is_cut_short(finished):
    path, _, lines = finished
    campaign = load_campaign(path)
    row = {**run_record(lines, 1), "run_id": "r" * 200}
    assert record_problem(row, campaign.fingerprint, campaign.expected()) == \
        f"run_id {repr('r' * 200)[:60]}... (202 characters) is not one of this campaign's runs"
    row = {**run_record(lines, 1), "run_id": "r" * 78}  # 80 characters with its quotes: shown whole
    assert record_problem(row, campaign.fingerprint, campaign.expected()) == \
        f"run_id {'r' * 78!r} is not one of this campaign's runs"
    largest = {**run_record(lines, 1), "steps": 2 ** 63 - 1}
    assert record_problem(largest, campaign.fingerprint, campaign.expected()) is None


def test_lines_up_to_max_line_are_read_whole_and_the_one_after_a_long_line_still_counts(tmp_path, finished, capsys):
    from stringnet.campaign.journal import MAX_LINE

    _, out, lines = finished
    exact = b"x" * MAX_LINE  # read whole: not JSON
    long = b"y" * (3 * MAX_LINE + 7)  # read in pieces, the rest of it skipped
    journal = lines[0] + exact + b"\n" + long + b"\n" + b"".join(lines[1:])
    damaged, res, err = resume_with(tmp_path, finished, journal, capsys)
    assert res["ran"] == 0 and table(damaged) == table(out)
    entries = quarantined(damaged)
    assert [(q["line"], q["reason"]) for q in entries] == [(2, "not JSON"), (3, f"longer than {MAX_LINE} bytes")]
    assert entries[0]["text"] == "x" * MAX_LINE and entries[1]["text"] == "y" * MAX_LINE
    import datetime

    assert datetime.datetime.fromisoformat(entries[0]["set_aside"]).tzinfo is not None


def test_a_line_of_this_campaign_naming_no_run_of_it_redoes_nothing_by_name(tmp_path, finished, capsys):
    _, out, lines = finished
    stray = json.dumps({**run_record(lines, 1), "run_id": "c099-r000"}).encode() + b"\n"
    damaged, res, err = resume_with(tmp_path, finished, b"".join(lines) + stray, capsys)
    assert res["ran"] == 0 and err == [f"{damaged / 'journal.jsonl'}: line 5 set aside to quarantine.jsonl (run_id "
                                       "'c099-r000' is not one of this campaign's runs); its run will be redone"]

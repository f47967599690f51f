"""A campaign's journal: one JSON line per finished run, appended and fsynced as it ends.

Each line carries the campaign's fingerprint (its spec, runs per cell, master seed and the
package version) and is checked against the run it claims to be before it counts: the
run id must be one of the campaign's, its seed, cell and grid values those of that run,
its outcome columns present with the right types. A line that fails (not UTF-8, not JSON,
not a run record, another campaign's, a second record of a run, an unfinished last line
left by a kill) is set aside: appended to ``quarantine.jsonl`` beside the journal with
its line number and the reason, removed from the journal, and its run redone.
"""

from __future__ import annotations

import datetime
import json
import math
import os
from pathlib import Path
from typing import Iterable

OUTCOMES = ("herded", "contained", "collision", "escaped", "breached", "timeout", "error")
# Outcome columns and the types a record may hold in each (None: not reached / not run).
TEXT_COLUMNS = ("outcome", "reason", "error")
INT_COLUMNS = ("contacts", "steps")
NUMBER_COLUMNS = ("t_detected", "t_gathered", "t_net_closed", "t_herded", "t_final", "herding_time", "max_dd",
                  "max_ad", "max_aa", "max_ao", "max_do", "max_as", "tracking_formation", "tracking_herding",
                  "wall_seconds")
OUTCOME_COLUMNS = ["outcome", "reason", "t_detected", "t_gathered", "t_net_closed", "t_herded", "t_final",
                   "herding_time", "max_dd", "max_ad", "max_aa", "max_ao", "max_do", "max_as", "tracking_formation",
                   "tracking_herding", "contacts", "steps", "error", "wall_seconds"]
QUARANTINE = "quarantine.jsonl"


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def record_problem(row, fingerprint: str, expected: dict[str, dict]) -> str | None:
    """Why a decoded line is not a record of one of this campaign's runs (None: it is)."""
    if not isinstance(row, dict):
        return f"not a run record (a JSON {type(row).__name__})"
    if row.get("campaign") != fingerprint:
        return "written by another campaign (its fingerprint differs)" if "campaign" in row else "no campaign fingerprint"
    run_id = row.get("run_id")
    if run_id not in expected:
        return f"run_id {run_id!r} is not one of this campaign's runs"
    for key, want in expected[run_id].items():
        if key not in row or row[key] != want or isinstance(row[key], bool) != isinstance(want, bool):
            return f"{run_id}: {key} = {row.get(key)!r}, this campaign's run has {want!r}"
    missing = [k for k in OUTCOME_COLUMNS if k not in row]
    if missing:
        return f"{run_id}: no {', '.join(missing)}"
    if row["outcome"] not in OUTCOMES:
        return f"{run_id}: outcome {row['outcome']!r} is not one of {', '.join(OUTCOMES)}"
    for k in TEXT_COLUMNS:
        if row[k] is not None and not isinstance(row[k], str):
            return f"{run_id}: {k} must be text or null, got {row[k]!r}"
    for k in INT_COLUMNS:
        if row[k] is not None and not (isinstance(row[k], int) and not isinstance(row[k], bool) and row[k] >= 0):
            return f"{run_id}: {k} must be a count or null, got {row[k]!r}"
    for k in NUMBER_COLUMNS:
        if row[k] is not None and not (_is_number(row[k]) and not math.isnan(row[k])):
            return f"{run_id}: {k} must be a number or null, got {row[k]!r}"
    if (row["outcome"] == "error") != isinstance(row["error"], str):
        return f"{run_id}: an error record needs its error, and only an error record has one"
    if row["outcome"] != "error" and (row["t_final"] is None or row["steps"] is None):
        return f"{run_id}: a judged run needs t_final and steps"
    return None


def _scan(path: Path, fingerprint: str, expected: dict[str, dict]):
    """(good lines by run id, [(line number, reason, raw bytes)]) of the journal at path."""
    good: dict[str, tuple[bytes, dict]] = {}
    bad: list[tuple[int, str, bytes]] = []
    if not path.exists():
        return good, bad
    data = path.read_bytes()
    lines = data.split(b"\n")
    unfinished = lines.pop()  # b"" when the file ends in a newline
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        reason = None
        try:
            row = json.loads(line.decode("utf-8"))
        except UnicodeDecodeError:
            reason = "not UTF-8"
        except ValueError:
            reason = "not JSON" if b"\x00" not in line else "not JSON (NUL bytes)"
        if reason is None:
            reason = record_problem(row, fingerprint, expected)
        if reason is None and row["run_id"] in good:
            reason = f"a second record of run {row['run_id']}"
        if reason is None:
            good[row["run_id"]] = (line, row)
        else:
            bad.append((n, reason, line))
    if unfinished:
        bad.append((len(lines) + 1, "an unfinished last line (an interrupted write)", unfinished))
    return good, bad


def read_rows(path: Path, fingerprint: str, expected: dict[str, dict]) -> dict[str, dict]:
    """The journal's valid records by run id, reading only (damaged lines are skipped)."""
    return {run_id: row for run_id, (_, row) in _scan(path, fingerprint, expected)[0].items()}


def read_journal(campaign, out: Path) -> dict[str, dict]:
    """A Campaign's finished runs in the journal in `out` (damaged or foreign lines skipped)."""
    return read_rows(out / "journal.jsonl", campaign.fingerprint, campaign.expected())


def set_aside(path: Path, fingerprint: str, expected: dict[str, dict]) -> tuple[dict[str, dict], list[str]]:
    """Move every damaged or foreign line of the journal to quarantine.jsonl (first there,
    fsynced, then the journal replaced), and return the valid records and one note per
    line set aside."""
    good, bad = _scan(path, fingerprint, expected)
    if not bad:
        return {run_id: row for run_id, (_, row) in good.items()}, []
    quarantine = path.with_name(QUARANTINE)
    now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    with quarantine.open("ab") as f:
        for n, reason, raw in bad:
            entry = {"journal": path.name, "line": n, "reason": reason, "set_aside": now,
                     "text": raw.decode("utf-8", errors="backslashreplace")}
            f.write(json.dumps(entry, sort_keys=True).encode() + b"\n")
        f.flush()
        os.fsync(f.fileno())
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("wb") as f:
        f.write(b"".join(line + b"\n" for line, _ in good.values()))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    notes = [f"{path}: line {n} set aside to {quarantine.name} ({reason}); its run will be redone"
             for n, reason, _ in bad]
    return {run_id: row for run_id, (_, row) in good.items()}, notes


class JournalWriter:
    """Appends records stamped with the campaign's fingerprint, one fsynced write per batch."""

    def __init__(self, path: Path, fingerprint: str):
        self.fingerprint = fingerprint
        self.file = path.open("ab")

    def append(self, rows: Iterable[dict]) -> None:
        self.file.write(b"".join(json.dumps({**r, "campaign": self.fingerprint}, sort_keys=True).encode() + b"\n"
                                 for r in rows))
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self) -> None:
        self.file.close()

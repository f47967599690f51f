"""A campaign's report, from its journal: results.csv, cells.csv, summary.json and the
figures; the success rate with its Wilson interval over the judged runs."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .. import _core
from .figures import plot_campaign
from .journal import OUTCOME_COLUMNS, OUTCOMES, read_journal
from .spec import Campaign, build_scenario

RESULT_COLUMNS = ["run_id", "seed", "cell"]


# Five lines of closed form, checked against hand values in the tests: not worth scipy
# (binomtest) or statsmodels (proportion_confint), tens of MB each, as dependencies.
def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval for a binomial proportion (95 % by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    center = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At 0 or n successes one end is exactly 0 or 1; the formula leaves rounding dust there.
    lo = 0.0 if successes == 0 else max(0.0, center - half)
    hi = 1.0 if successes == n else min(1.0, center + half)
    return (lo, hi)


def result_table(campaign: Campaign, rows: dict[str, dict]) -> list[dict]:
    return [rows[r["run_id"]] for r in campaign.runs() if r["run_id"] in rows]


def cell_summaries(campaign: Campaign, table: list[dict]) -> list[dict]:
    by_cell: dict[int, list[dict]] = {}
    for row in table:
        by_cell.setdefault(row["cell"], []).append(row)
    out = []
    for c, values in enumerate(campaign.cells):
        rows = by_cell.get(c, [])
        n = len(rows)
        # A run that failed to build or raised says nothing of the defence: the rate is
        # over the judged runs only, the errors are counted apart.
        errors = sum(r["outcome"] == "error" for r in rows)
        judged = n - errors
        herded = sum(r["outcome"] == "herded" for r in rows)
        lo, hi = wilson_interval(herded, judged)
        # Held: herded, or contained where S cannot hold the net (every attacker in S, the
        # net closed round them): the defence's goal met either way.
        held = herded + sum(r["outcome"] == "contained" for r in rows)
        held_lo, held_hi = wilson_interval(held, judged)
        times = sorted(r["herding_time"] for r in rows if r["outcome"] == "herded" and r["herding_time"] is not None)
        derived = _core.derive(build_scenario(campaign.spec(), values, seed=None))
        out.append({
            "cell": c, **values, "runs": n, "judged": judged, "errors": errors, "herded": herded,
            "success_rate": herded / judged if judged else None,
            "wilson_low": lo, "wilson_high": hi,
            "held": held, "held_rate": held / judged if judged else None, "held_low": held_lo, "held_high": held_hi,
            "outcomes": {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES},
            "herding_time_median": float(np.median(times)) if times else None,
            "herding_time_p90": float(np.percentile(times, 90)) if times else None,
            "n_d_min": derived.n_d_min,
        })
    return out


def _write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else repr(row[k]) if isinstance(row.get(k), float) else row[k])
                        for k in columns})


def write_results(campaign: Campaign, out: Path) -> dict:
    rows = read_journal(campaign, out)
    table = result_table(campaign, rows)
    columns = RESULT_COLUMNS + list(campaign.grid) + OUTCOME_COLUMNS
    _write_csv(out / "results.csv", table, columns)
    cells = cell_summaries(campaign, table)
    flat_cells = [{**{k: v for k, v in c.items() if k != "outcomes"}, **{f"n_{o}": c["outcomes"][o] for o in OUTCOMES}}
                  for c in cells]
    cell_columns = ["cell", *campaign.grid, "runs", "judged", "errors", "herded", "success_rate", "wilson_low", "wilson_high",
                    "held", "held_rate", "held_low", "held_high", *[f"n_{o}" for o in OUTCOMES], "herding_time_median", "herding_time_p90", "n_d_min"]
    _write_csv(out / "cells.csv", flat_cells, cell_columns)
    (out / "summary.json").write_text(json.dumps({"campaign": campaign.name, "runs": len(table),
                                                  "expected_runs": len(campaign.cells) * campaign.runs_per_cell,
                                                  "cells": cells}, indent=2) + "\n")
    figures = plot_campaign(campaign, table, cells, out)
    return {"results": out / "results.csv", "cells": out / "cells.csv", "summary": out / "summary.json",
            "figures": figures, "table": table, "cell_summaries": cells}

"""The figures of the docs, drawn from a run of the paper scenario as `stringnet run` draws
them (stringnet.plot):

    python docs/figures.py            docs/_generated/images/: paths, overview, metrics (the
                                      docs build runs this)
    python docs/figures.py --readme   also docs/images/paths.png, the README's picture

The README's picture is the one figure kept in git (a page must show it without a build).
Its PNG text holds the run it shows (``stringnet-run``: the outcome and the phase times),
and tests/test_docs.py compares that with what the code gives today: after a change to the
core, `--readme` draws it again.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import stringnet as sn
from stringnet import plot

DOCS = Path(__file__).resolve().parent
GENERATED = DOCS / "_generated" / "images"
README_PICTURE = DOCS / "images" / "paths.png"


def shown(summary: dict) -> str:
    """What a picture says of its run: the outcome, its time and the phase times."""
    return json.dumps({"outcome": summary["outcome"], "t_final": summary["t_final"],
                       "phase_times": summary["phase_times"]}, sort_keys=True)


def draw(readme: bool = False, scenario_name: str = "cdc2019") -> list[Path]:
    scenario = sn.load_scenario(sn.bundled_scenario(scenario_name))
    result = sn.simulate(scenario)
    GENERATED.mkdir(parents=True, exist_ok=True)
    written = []
    for name, figure in (("paths", plot.plot_paths), ("overview", plot.plot_overview), ("metrics", plot.plot_metrics)):
        written.append(GENERATED / f"{name}.png")
        figure(result, scenario, written[-1], dpi=110)
    if readme:
        fig = plot.plot_paths(result, scenario)
        fig.savefig(README_PICTURE, dpi=80, bbox_inches="tight", metadata={"stringnet-run": shown(result.summary)})
        written.append(README_PICTURE)
    return written


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--readme", action="store_true", help="also draw the README's picture, docs/images/paths.png")
    for path in draw(parser.parse_args().readme):
        print(f"wrote {path}")

"""How big a job may be before the command line refuses to start it.

A run's work is its agents times its steps (the core does about 1e6 to 3e6 agent-steps a
second on one core); a campaign's is the sum over its runs. Past a soft limit the job is
refused before anything runs, naming the sizes and the keys that make them, unless
``--force`` (``force=True``) is given; past the hard limit on runs nothing starts, since
the plan of runs, the journal and the tables are held in memory.
"""

from __future__ import annotations

import math

SPEED = 2e6                # agent-steps per second and core, for the estimates in messages
RUN_WORK = 2e9             # agent-steps of one run: some 10 to 30 minutes
CAMPAIGN_WORK = 1e11       # agent-steps of a campaign: hours on a few cores
CAMPAIGN_CELLS = 10_000    # each cell's scenario is built and checked before any run (~0.5 ms each)
CAMPAIGN_RUNS = 100_000
CAMPAIGN_RUNS_HARD = 1_000_000

# The most agents a campaign's grid may ask for (the swarm lattice and the defenders' ring
# are built for every cell before any run).
AGENT_COUNTS = {"n_attackers": 100_000, "n_defenders": 1_000}

FORCE = "--force starts it anyway"


class SizeError(ValueError):
    """A job past a documented size limit."""


def _minutes(work: float) -> str:
    return f"some {work / SPEED / 60:.3g} minutes at {SPEED:.0e} agent-steps/s"


def run_steps(duration: float, dt: float) -> int:
    return math.ceil(duration / dt - 1e-9)


def run_work(scenario) -> float:
    """Agent-steps of one run of a core Scenario."""
    agents = len(scenario.attacker_positions) + len(scenario.defender_positions)
    return float(agents) * run_steps(scenario.simulation.duration, scenario.simulation.dt)


def check_run(scenario, source: str, force: bool = False) -> None:
    """SizeError unless the run is within RUN_WORK (or forced)."""
    work = run_work(scenario)
    if work > RUN_WORK and not force:
        steps = run_steps(scenario.simulation.duration, scenario.simulation.dt)
        agents = len(scenario.attacker_positions) + len(scenario.defender_positions)
        raise SizeError(f"{source}: simulation.duration / simulation.dt = {steps} steps x {agents} agents = "
                        f"{work:.3g} agent-steps, past the limit of {RUN_WORK:.3g} ({_minutes(work)}; {FORCE})")


def check_campaign_counts(source: str, cells: int, runs_per_cell: int, force: bool = False) -> None:
    """SizeError for a grid or a run count past the limits, before any cell is built."""
    runs = cells * runs_per_cell
    if runs > CAMPAIGN_RUNS_HARD:
        raise SizeError(f"{source}: grid cells x campaign.runs_per_cell = {cells} x {runs_per_cell} = {runs} runs, "
                        f"past the hard limit of {CAMPAIGN_RUNS_HARD} (split the campaign)")
    if cells > CAMPAIGN_CELLS and not force:
        raise SizeError(f"{source}: grid: {cells} cells, past the limit of {CAMPAIGN_CELLS} ({FORCE})")
    if runs > CAMPAIGN_RUNS and not force:
        raise SizeError(f"{source}: grid cells x campaign.runs_per_cell = {cells} x {runs_per_cell} = {runs} runs, "
                        f"past the limit of {CAMPAIGN_RUNS} ({FORCE})")


def check_campaign_work(source: str, work: float, largest_run: float, force: bool = False) -> None:
    """SizeError for a campaign whose runs add up past CAMPAIGN_WORK, or one run past RUN_WORK."""
    if force:
        return
    if largest_run > RUN_WORK:
        raise SizeError(f"{source}: a run of {largest_run:.3g} agent-steps (agents x duration / dt) is past the "
                        f"limit of {RUN_WORK:.3g} per run ({_minutes(largest_run)}; {FORCE})")
    if work > CAMPAIGN_WORK:
        raise SizeError(f"{source}: the runs add up to {work:.3g} agent-steps, past the limit of "
                        f"{CAMPAIGN_WORK:.3g} ({_minutes(work)} on one core; {FORCE})")

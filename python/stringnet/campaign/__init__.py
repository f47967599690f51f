"""Campaigns: seeded Monte Carlo sweeps over a scenario.

A campaign file (TOML)::

    [campaign]
    name = "frontier"
    base = "cdc2019"          # a bundled scenario, or a path relative to this file
    runs_per_cell = 12
    master_seed = 2019

    [overrides]               # dotted scenario keys applied to the base (optional)
    "strategy.tracking_bound" = 15.0

    [perturb]                 # seeded per run; every key optional, all off by default
    acom_radius = 200.0       # the attackers' center of mass moves uniformly in this disc [m]
    heading_deg = 30.0        # their velocities turn uniformly within +-heading_deg
    speed = [4.0, 6.0]        # their initial speed, uniform in [lo, hi] [m/s]
    rotate = true             # the swarm turns about its center by a uniform angle
    swarm_scale = [0.8, 1.2]  # its spread about the center scales uniformly in [lo, hi]
    defender_jitter = 10.0    # each defender start moves uniformly in this disc [m]
    obstacle_jitter = 10.0    # each obstacle moves uniformly in this disc [m]

    [grid]                    # the cartesian product of these lists; each list non-empty
    n_defenders = [2, 3, 4, 5]   # defenders on a ring around the base defenders' center
    speed_ratio = [0.8, 1.5]     # defenders' max_accel over the attackers'
    n_attackers = [4, 8]         # attackers on a hexagonal lattice at the flock's spacing
    noise = [0.0, 5.0]           # sensing.position_noise [m]
    "formation.c0" = [0.8, 0.9]  # or any dotted scenario key

A ``[field]`` table (the keys of ``stringnet.fields``) draws each run's whole world,
obstacles, swarm, defenders and S, from the run's seed instead; the base then gives the
parameters only, and ``[perturb]`` must be absent.

Every run has a stable id (``c<cell>-r<rep>``) and a seed derived from the master seed
and that id; the perturbations and the sensing noise draw from it. Unknown keys, empty
lists, negative counts and values the scenario rejects are errors before any run.

Execution appends each finished run to ``journal.jsonl`` in the output directory as
it completes; the same command resumes an interrupted campaign and runs only what the
journal lacks (``stringnet.campaign.journal`` says which lines count). The result table and the
per-cell summary are built from the journal.
"""

from .execute import claim_output, connect_dask, execute_runs, local_workers, run_campaign
from .journal import read_journal
from .report import cell_summaries, result_table, wilson_interval, write_results
from .spec import Campaign, CampaignError, build_scenario, bundled_campaign, load_campaign, run_seed, scenario_data

__all__ = ["CampaignError", "Campaign", "load_campaign", "run_campaign", "wilson_interval", "bundled_campaign",
           "local_workers", "claim_output", "build_scenario", "execute_runs", "read_journal", "cell_summaries",
           "result_table", "write_results", "run_seed", "connect_dask", "scenario_data"]

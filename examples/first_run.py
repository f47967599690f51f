"""A first simulation from Python: load a scenario, look at the plan, run it, inspect the
arrays, and draw the figures.

    python examples/first_run.py [SCENARIO] [OUT]

SCENARIO defaults to examples/minimal.toml, OUT (where the figures go) to first-run/.
"""

import sys
from pathlib import Path

import numpy as np

import stringnet as sn
from stringnet.plot import plot_metrics, plot_paths

here = Path(__file__).parent
scenario_path = Path(sys.argv[1]) if len(sys.argv) > 1 else here / "minimal.toml"
out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("first-run")

scenario = sn.load_scenario(scenario_path)  # ValueError naming the file and key if it is wrong
plan = sn.derive(scenario)                  # what the defence derives: the net's radius, N_d^min, ...
print(f"{scenario_path.name}: {len(scenario.attacker_positions)} attackers, {len(scenario.defender_positions)} "
      f"defenders; net radius rho_sn = {plan.rho_sn:.1f} m, N_d^min = {plan.n_d_min}")

result = sn.simulate(scenario)              # the closed loop runs in C++
summary = result.summary
print(f"outcome: {summary['outcome']} at t = {summary['t_final']:.1f} s ({summary['reason']})")
for phase, t in summary["phase_times"].items():
    print(f"  {phase:10s} {'-' if t is None else f'{t:7.1f} s'}")

# The arrays: one row per recorded step.
herding = result.phase == sn.PHASE_NAMES.index("herding")
speeds = np.linalg.norm(result.attacker_velocities, axis=2)           # (T, N_a)
spread = np.linalg.norm(result.attacker_positions - result.acom[:, None, :], axis=2).max(axis=1)
print(f"{len(result.time)} steps recorded; herding for {herding.sum() * scenario.simulation.dt:.1f} s")
print(f"attackers' top speed {speeds.max():.2f} m/s; swarm radius while herded at most {spread[herding].max():.1f} m")
worst = dict(zip(sn.RATIO_NAMES, result.ratios.max(axis=0)))
print("largest critical ratios (1 is a collision): " + ", ".join(f"{k} {v:.2f}" for k, v in worst.items()))

out.mkdir(parents=True, exist_ok=True)
plot_paths(result, scenario, out / "paths.png")
plot_metrics(result, scenario, out / "metrics.png")
result.save_npz(out / "trajectory.npz")
print(f"wrote paths.png, metrics.png and trajectory.npz to {out}")

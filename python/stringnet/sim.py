"""Running a scenario: ``simulate(scenario)`` returns NumPy arrays and a summary."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core

__all__ = ["SimulationResult", "simulate", "saturation_notes", "RATIO_NAMES", "PHASE_NAMES"]

RATIO_NAMES = ("dd", "ad", "aa", "ao", "do", "as")
PHASE_NAMES = ("idle", "gathering", "formation", "herding")

# The phases whose proofs assume unsaturated defender inputs: Theorem 1 (gathering's
# finite-time tracker, the formation's linear tracker) and Theorem 2 (herding, which
# tracks the formation with Theorem 1's argument).
UNSATURATED_PROOFS = {"gathering": "Theorem 1", "formation": "Theorem 1", "herding": "Theorem 2"}


def saturation_notes(summary: dict, limit: float = 0.5) -> list[str]:
    """One sentence per phase whose proof assumes unsaturated inputs and in which some
    defender's input was at u_md on more than `limit` of the phase's steps."""
    notes = []
    for phase, theorem in UNSATURATED_PROOFS.items():
        entry = summary["saturation"][phase]
        fractions = entry["defenders"]
        if not entry["steps"] or not fractions or max(fractions) <= limit:
            continue
        worst = max(range(len(fractions)), key=fractions.__getitem__)
        notes.append(f"{phase}: defender {worst}'s input was at u_md on {100 * fractions[worst]:.0f} % of the "
                     f"phase's {entry['steps']} steps ({theorem} assumes unsaturated inputs)")
    return notes


@dataclass
class SimulationResult:
    """A run's arrays (one row per recorded step) and its summary.

    ``ratios[:, k]`` are the critical ratios Delta of the Simulations section in the
    order of ``RATIO_NAMES`` (the paper's five, then ``as``: the attackers' string
    potential's R_hat over the distance to the nearest string); ``strings[:, k]`` says whether the string joining roles
    k and k + 1 (mod N_d) of the one net exists, ``summary["roles"][k]`` being the defender that plays
    role D_{k+1}; ``links[t, j]`` is the defender that defender j's string reaches (-1: none), every
    net's, and ``team[t, j]`` the team defender j is in (0 while the one net runs, -1 none;
    ``summary["teams"]`` describes each). ``phase[t]`` is the defenders' phase code, an index into
    ``PHASE_NAMES``: 0 idle (attackers not yet sensed), 1 gathering, 2 formation (the net
    closing), 3 herding. Controls at a step are those applied over the step that ended
    there. ``stringnet.RATIO_NAMES`` and ``stringnet.PHASE_NAMES`` are exported.
    """

    time: np.ndarray
    attacker_positions: np.ndarray
    attacker_velocities: np.ndarray
    attacker_controls: np.ndarray
    defender_positions: np.ndarray
    defender_velocities: np.ndarray
    defender_controls: np.ndarray
    acom: np.ndarray
    virtual_agent: np.ndarray
    ratios: np.ndarray
    phase: np.ndarray
    strings: np.ndarray
    links: np.ndarray
    team: np.ndarray
    summary: dict = field(default_factory=dict)

    ARRAYS = ("time", "attacker_positions", "attacker_velocities", "attacker_controls", "defender_positions",
              "defender_velocities", "defender_controls", "acom", "virtual_agent", "ratios", "phase", "strings",
              "links", "team")

    @property
    def attacker_control_norms(self) -> np.ndarray:
        return np.linalg.norm(self.attacker_controls, axis=2)

    @property
    def defender_control_norms(self) -> np.ndarray:
        return np.linalg.norm(self.defender_controls, axis=2)

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in self.ARRAYS}

    def save_npz(self, path: str | Path) -> None:
        np.savez_compressed(path, **self.arrays(), roles=np.asarray(self.summary["roles"], dtype=np.int64))


def simulate(scenario: _core.Scenario, record: bool = True) -> SimulationResult:
    """Run the closed loop in the C++ core (the GIL is released meanwhile)."""
    derived = _core.derive(scenario)
    warnings = list(_core.broken_assumptions(scenario, derived))
    summary, arrays = _core.run(scenario, record)
    kept = summary["recording"]
    if kept["decimations"]:
        warnings.append(f"recording: kept one step in {kept['every']} ({kept['steps']} steps), record_every doubled "
                        f"{kept['decimations']} times to stay within simulation.record_budget = "
                        f"{scenario.simulation.record_budget:g} MiB")
    summary["warnings"] = warnings
    summary["given_up"] = list(_core.given_up(scenario, derived))
    summary["derived"] = derived.as_dict()
    if arrays is None:
        arrays = {name: np.empty(0) for name in SimulationResult.ARRAYS}
    return SimulationResult(**arrays, summary=summary)

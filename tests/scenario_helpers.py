"""Scenario dicts for tests: the bundled paper scenario with modifications."""

import copy
import tomllib

import numpy as np

import stringnet as sn


def paper_dict() -> dict:
    return tomllib.loads(sn.bundled_scenario("cdc2019").read_text())


def modified(mod=None, source="test.toml"):
    data = copy.deepcopy(paper_dict())
    if mod:
        mod(data)
    return sn.scenario_from_dict(data, source)


def polygon_angles(theta_g, n):
    """The StringNet places' angles with the default split (both ends): the paper's
    theta_df^{g*} + pi (2 k + 1) / N_d turned by the offset nearest -pi / 2 that puts a
    string's middle on the heading theta_df^{g*} + pi / 2."""
    offset = np.pi / 2 - 2 * np.pi * (n // 2) / n
    return theta_g + offset + np.pi * (2 * np.arange(n) + 1) / n


def net_facing_up(sim, center, radius):
    """Defenders at rest on a ring in role order, turned so that the string joining roles 0
    and 1 is horizontal above the centre; returns that string's height above the centre."""
    n = len(sim.roles)
    angles = np.pi / 2 - np.pi / n + 2 * np.pi * np.arange(n) / n
    r = np.empty((n, 2))
    r[sim.roles] = np.asarray(center) + radius * np.column_stack([np.cos(angles), np.sin(angles)])
    sim.set_defenders(r, np.zeros_like(r))
    return radius * np.cos(np.pi / n)

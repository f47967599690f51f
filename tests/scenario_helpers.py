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

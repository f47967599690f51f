"""Scenario dicts for tests: the bundled paper scenario with modifications."""

import copy
import tomllib

import stringnet as sn


def paper_dict() -> dict:
    return tomllib.loads(sn.bundled_scenario("cdc2019").read_text())


def modified(mod=None, source="test.toml"):
    data = copy.deepcopy(paper_dict())
    if mod:
        mod(data)
    return sn.scenario_from_dict(data, source)

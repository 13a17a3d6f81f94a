"""The package's shape: its public spellings."""

import importlib

import quadarc


def test_the_built_in_scenarios_answer_to_both_names():
    # quadarc.scenarios (README, users' code) is the module quadarc.catalog, as an attribute and
    # as an importable name.
    assert quadarc.scenarios is quadarc.catalog
    assert importlib.import_module("quadarc.scenarios") is quadarc.catalog
    from quadarc.scenarios import get, paper_experiment

    assert get is quadarc.catalog.get and paper_experiment is quadarc.catalog.paper_experiment

"""Fixtures of the output tests: the shared reproduction run and its summary.json."""

from __future__ import annotations

import json

import pytest


@pytest.fixture(scope="session")
def run(reproduce_run):
    """The session's ``regensus reproduce`` run (tests/conftest.py), checked to have succeeded."""
    assert reproduce_run.code == 0, reproduce_run.stderr
    return reproduce_run


@pytest.fixture(scope="session")
def summary(run):
    """The run's summary.json, parsed."""
    return json.loads((run.out / "summary.json").read_text(encoding="utf-8"))

"""Shared fixtures."""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass
from pathlib import Path

import pytest


@dataclass(frozen=True)
class ReproduceRun:
    out: Path
    code: int
    stdout: str
    stderr: str


@pytest.fixture(scope="session")
def reproduce_run(tmp_path_factory) -> ReproduceRun:
    """One small ``regensus reproduce`` run (2 realizations), shared by every test that reads it."""
    from regensus.cli import main

    out = tmp_path_factory.mktemp("reproduce") / "results"
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["reproduce", "--out", str(out), "--realizations", "2", "--seed", "1", "--quiet"])
    return ReproduceRun(out, code, stdout.getvalue(), stderr.getvalue())


@pytest.fixture(scope="session")
def models():
    """The paper's models with the paper's parameters, by name (frozen, so safely shared)."""
    from regensus.model.assembly import MODEL_NAMES, build_model

    return {name: build_model(name) for name in MODEL_NAMES}

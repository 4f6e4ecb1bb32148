"""Defaults named in option help come from the code that owns them, not a second copy."""

from __future__ import annotations

import dataclasses
import json

from cli_helpers import run
from regensus.studies.sine import PAPER_SPEEDS_M_PER_S
from regensus.studies.specs import RoadSpec


def _help(capsys, command):
    code, out, err = run(capsys, command, "--help")
    assert code == 0, err
    return " ".join(out.split())  # click wraps lines; compare the words


def test_band_help_names_road_spec_defaults(capsys):
    defaults = {f.name: f.default for f in dataclasses.fields(RoadSpec)}
    for command in ("road", "cycle"):
        text = _help(capsys, command)
        assert f"Lower band edge [cycle/m] (default {defaults['n_min_cycles_per_m']:g})." in text
        assert f"Upper band edge [cycle/m] (default {defaults['n_max_cycles_per_m']:g})." in text
        assert "(default 0.011)" in text and "(default 2.83)" in text  # ISO 8608's band


def test_sine_speeds_default_is_the_papers(capsys):
    text = _help(capsys, "sine")
    assert "[default: 1,5,10,15,20,25,30]" in text
    assert ",".join(f"{v:g}" for v in PAPER_SPEEDS_M_PER_S) == "1,5,10,15,20,25,30"


def test_sine_without_speeds_runs_the_papers(capsys):
    code, out, err = run(capsys, "sine", "--model", "quarter", "--method", "frequency", "--json")
    assert code == 0, err
    assert json.loads(out)["speeds_m_per_s"] == list(PAPER_SPEEDS_M_PER_S)

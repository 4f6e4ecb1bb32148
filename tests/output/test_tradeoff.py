"""``regensus figure tradeoff``: harvested power against comfort and road holding, its CSV's
numbers against the figures of merit computed alone, and the figure registry by name."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from regensus.cli import main
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.model.assembly import build_model
from regensus.output.files import read_csv
from regensus.solvers.merit import FLAT_NAMES, expected_merit

from cli_helpers import PNG_MAGIC


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """One ``figure 9 tradeoff energy_flow --out`` run: its directory and stdout."""
    out = tmp_path_factory.mktemp("tradeoff")
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
        code = main(["figure", "9", "tradeoff", "energy_flow", "--out", str(out)])
    assert code == 0
    return out, stdout.getvalue()


def _rows(out):
    columns = read_csv(out / "tradeoff.csv")
    return [dict(zip(columns, values)) for values in zip(*columns.values())], list(columns)


def test_the_figure_is_made(made):
    out, stdout = made
    assert (out / "tradeoff.png").read_bytes()[:8] == PNG_MAGIC
    assert (out / "tradeoff.svg").read_text().lstrip().startswith("<?xml")
    assert "tradeoff: " in stdout and "Fig. 9: " in stdout and "energy_flow: " in stdout
    assert (out / "energy_flow.png").read_bytes()[:8] == PNG_MAGIC
    rows, names = _rows(out)
    assert names == ["model", "road_class", "speed_m_per_s", *FLAT_NAMES]
    assert len(rows) == 3 * 5 * 36
    assert sorted({float(r["speed_m_per_s"]) for r in rows}) == list(np.arange(5.0, 41.0))
    assert {r["road_class"] for r in rows} == set("ABCDE")


@pytest.mark.parametrize("model, letter, speed", [("quarter", "A", 5.0), ("half", "D", 27.0),
                                                  ("full", "E", 40.0)])
def test_csv_numbers_are_the_expected_merit(made, model, letter, speed):
    """A row equals expected_merit computed alone on that class's spectrum (not scaled)."""
    rows, _ = _rows(made[0])
    row = next(r for r in rows if (r["model"], r["road_class"], float(r["speed_m_per_s"]))
               == (model, letter, speed))
    alone = expected_merit(build_model(model), RoadSpectrum.from_class(letter), speed).flat()
    for key in FLAT_NAMES:
        if alone[key] is None:  # pitch of the quarter model, roll of the half
            assert row[key] == ""
        else:
            assert float(row[key]) == pytest.approx(alone[key], rel=1e-9, abs=1e-300), key


def test_power_grows_four_times_per_class(made):
    """One class rougher is 4 x Gd(n0): every mean power x 4, every RMS x 2, at each speed."""
    rows, _ = _rows(made[0])
    table = {(r["model"], r["road_class"], float(r["speed_m_per_s"])): r for r in rows}
    for model in ("quarter", "half", "full"):
        for speed in (5.0, 20.0, 40.0):
            for low, high in zip("ABCD", "BCDE"):
                a, b = table[(model, low, speed)], table[(model, high, speed)]
                assert float(b["harvested_power_w"]) == pytest.approx(
                    4 * float(a["harvested_power_w"]), rel=1e-12)
                assert float(b["weighted_acceleration_rms_m_per_s2"]) == pytest.approx(
                    2 * float(a["weighted_acceleration_rms_m_per_s2"]), rel=1e-12)


def test_rerun_finds_the_figure_of_the_file(made, capsys):
    """A run of several figures, one of them by name, reruns the one of the file."""
    out, _ = made
    assert main(["rerun", str(out / "fig09.csv")]) == 0
    assert capsys.readouterr().out.startswith("same numbers: ")

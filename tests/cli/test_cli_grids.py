"""``regensus freq`` on grids too coarse for the curve, and ``regensus calibrate`` over a range.

The main peak printed must be the model's whatever the grid, the grid's inability to draw
the curve is said on stderr with the grid that would, and the calibration lists every
solution and names a parameter that cannot move the peak.
"""

from __future__ import annotations

import json

import pytest

from cli_helpers import run, run_json
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.solvers.frequency import frequency_grid, power_transmissibility


@pytest.fixture(scope="module")
def default_peaks():
    return {name: power_transmissibility(build_model(name), frequency_grid(0, 25, 25001)).main_peak
            for name in ("quarter", "full")}


@pytest.mark.parametrize("grid", [("--fmax", "1e12", "--points", "11"),
                                  ("--fmin", "8", "--fmax", "9", "--points", "3"),
                                  ("--points", "2"), ("--fmax", "1e6", "--points", "4")])
@pytest.mark.parametrize("model", ["quarter", "full"])
def test_freq_main_peak_whatever_the_grid(capsys, default_peaks, grid, model):
    code, out, err = run(capsys, "freq", "--model", model, *grid, "--json")
    assert code == 0, err
    peaks = json.loads(out)["peaks"]
    assert peaks[0]["frequency_hz"] == pytest.approx(default_peaks[model].frequency_hz, abs=1e-4)
    assert peaks[0]["total_w_per_m2"] == pytest.approx(default_peaks[model].total_w_per_m2, rel=1e-7)


def test_freq_warns_when_the_grid_cannot_draw_the_curve(capsys):
    code, out, err = run(capsys, "freq", "--model", "quarter", "--points", "5")
    assert code == 0
    assert out.startswith("quarter  wheel Q excited; peaks (highest first): 8.600 Hz")
    (line,) = err.splitlines()
    assert line.startswith("regensus: warning: quarter model (--fmin/--fmax/--points): a frequency spacing "
                           "of 6.25 Hz cannot represent the resonance at 1.328 Hz")
    needed = int(line.split("i.e. ")[1].split(" points")[0])
    code, out, err = run(capsys, "freq", "--model", "quarter", "--points", needed)
    assert code == 0 and err == ""


def test_freq_warns_once_for_all_models_and_asks_for_a_narrower_range(capsys):
    code, out, err = run(capsys, "freq", "--model", "all", "--fmax", "1e12", "--points", "11")
    assert code == 0
    (line,) = err.splitlines()
    assert line.startswith("regensus: warning: quarter, half, full models")
    assert "narrow it to at most" in line


def test_freq_default_grid_says_nothing(capsys):
    data = run_json(capsys, "freq", "--model", "all")  # run_json checks stderr is empty
    assert data["full"]["peaks"][0]["frequency_hz"] == pytest.approx(8.606, abs=1e-3)
    assert data["warnings"] == []
    code, out, err = run(capsys, "freq", "--model", "all")
    assert code == 0 and err == ""


def test_freq_json_carries_the_warning_in_the_object(capsys):
    data = run_json(capsys, "freq", "--model", "quarter", "--points", "101")
    (text,) = data["warnings"]
    assert text.startswith("quarter model (--fmin/--fmax/--points): a frequency spacing of 0.25 Hz")


def test_calibrate_the_issue_case(capsys):
    data = run_json(capsys, "calibrate", "--target-peak-hz", "9.5", "--parameter",
                    "vehicle.tyre_stiffness_n_per_m")
    assert 160000 < data["value"] < 170000
    assert data["solutions"] == [data["value"]]
    assert data["achieved_peak_hz"] == pytest.approx(9.5, abs=1e-3)
    assert all(abs(j["above_hz"] - j["below_hz"]) > 0.2 for j in data["peak_jumps"])
    # Recompute independently.
    params = ParameterSet().updated({"vehicle": {"tyre_stiffness_n_per_m": data["value"]}})
    peak = power_transmissibility(build_model("quarter", params), frequency_grid(0, 25, 25001)).main_peak
    assert peak.frequency_hz == pytest.approx(9.5, abs=1e-3)


def test_calibrate_lists_the_other_solutions(capsys):
    code, out, err = run(capsys, "calibrate", "--target-peak-hz", "8.5", "--parameter",
                         "vehicle.body_mass_kg")
    assert code == 0, err
    assert "the nearest of 2 solutions to the initial value, the others: " in out


def test_calibrate_a_parameter_that_does_not_move_the_peak(capsys):
    code, out, err = run(capsys, "calibrate", "--target-peak-hz", "8.6", "--parameter",
                         "vehicle.wheelbase_m")
    assert code != 0 and out == ""
    (line,) = err.splitlines()
    assert line.startswith("regensus: error: parameter = 'vehicle.wheelbase_m': must be a "
                           "parameter that moves the peak; it does not move the quarter model's main peak")

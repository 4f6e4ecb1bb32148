"""Finite results, or the command fails: no NaN, infinity or negative power, variance or
RMS is ever printed or written; the refusal is one line naming the value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cli_helpers import run
from regensus.errors import InputError
from regensus.output.files import check_result, is_non_negative_quantity, write_csv, write_json


@pytest.mark.parametrize("name,expected", [
    ("total_power_w", True), ("per_rsa_power_w", True), ("ci_low_w", True),
    ("total_w_per_m2", True), ("stroke_variance_m2", True), ("stroke_rms_m", True),
    ("frequency_hz", False), ("stroke_m", False), ("energy_relative_imbalance", False),
    ("seed", False), ("speed_m_per_s", False), ("quadratic_forms", False),
    ("power_std_w", True), ("terms", False),
])
def test_which_names_are_non_negative_quantities(name, expected):
    assert is_non_negative_quantity(name) is expected


def test_a_finite_result_passes_unchanged():
    data = {"model": "quarter", "peaks": [{"frequency_hz": 8.6, "total_w_per_m2": 4e4}],
            "stroke_m": -0.01, "rows": np.array([1.0, 2.0]), "seed": -1, "ok": True}
    check_result(data)


@pytest.mark.parametrize("data,where,value", [
    ({"quarter": {"total_power_w": [1.0, math.nan]}}, r"result\.quarter\.total_power_w\[1\]", "nan"),
    ({"rows": np.array([[1.0, 2.0], [np.inf, 3.0]])}, r"result\.rows\[1\]\[0\]", "inf"),
    ({"stroke_m": -math.inf}, r"result\.stroke_m", "-inf"),
    ({"response": np.array([1.0 + 1j, complex(math.nan, 0)])}, r"result\.response\[1\]", r"\(?nan"),
])
def test_a_non_finite_number_is_refused_naming_it(data, where, value):
    with pytest.raises(InputError, match=rf"^{where} = {value}.*: must be a finite number \("):
        check_result(data)


def test_a_negative_power_is_refused_but_a_negative_stroke_is_not():
    with pytest.raises(InputError, match=r"^result\.road\.ci_low_w = -14\.9: must be >= 0 \(a power"):
        check_result({"road": {"ci_low_w": -14.9, "ci_high_w": 15.3}})
    with pytest.raises(InputError, match=r"^result\.per_rsa_power_w\[0\] = -1e-09: must be >= 0"):
        check_result({"per_rsa_power_w": [-1e-9, 2.0]})
    check_result({"stroke_m": [-0.02, 0.02], "speed_m_per_s": 0.0})


def test_writers_refuse_a_bad_result_and_write_nothing(tmp_path):
    with pytest.raises(InputError, match=r"^CSV bad\.csv, column total_power_w\[1\] = nan: "):
        write_csv(tmp_path / "bad.csv", {"speed_m_per_s": [1.0, 2.0],
                                         "total_power_w": [1.0, math.nan]})
    with pytest.raises(InputError, match=r"^CSV neg\.csv, column power_w\[0\] = -2\.0: must be >= 0"):
        write_csv(tmp_path / "neg.csv", {"power_w": np.array([-2.0])})
    with pytest.raises(InputError, match=r"^JSON bad\.json\.x_w = inf: must be a finite number"):
        write_json(tmp_path / "bad.json", {"x_w": math.inf})
    assert list(tmp_path.iterdir()) == []
    write_csv(tmp_path / "good.csv", {"name": ["a", "b"], "stroke_m": [-1.0, 1.0], "n": [1, 2]})
    assert (tmp_path / "good.csv").exists()


def _one_line_error(capsys, *args):
    code, out, err = run(capsys, *args)
    assert code != 0
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("regensus: error: "), err
    assert "Traceback" not in err and "Warning" not in err
    return err


@pytest.mark.parametrize("args,fragment", [
    (("freq", "--model", "quarter", "--set", "vehicle.suspension_stiffness_n_per_m=1e300"),
     "vehicle.suspension_stiffness_n_per_m = 1e+300: must lie in [10, 1e+08] N/m"),
    (("params", "--set", "harvester.gear_ratio=1e200"), "harvester.gear_ratio = 1e+200: must lie in"),
    (("road", "--set", "harvester.gear_ratio=1e200"), "harvester.gear_ratio = 1e+200"),
    (("sine", "--set", "harvester.gear_ratio=1e200"), "harvester.gear_ratio = 1e+200"),
    (("cycle", "--set", "harvester.gear_ratio=1e200"), "harvester.gear_ratio = 1e+200"),
    (("calibrate", "--target-peak-hz", "8", "--set", "harvester.gear_ratio=1e200"),
     "harvester.gear_ratio = 1e+200"),
    (("params", "--set", "vehicle.wheel_mass_kg=1e305"), "vehicle.wheel_mass_kg = 1e+305"),
    (("freq", "--model", "quarter", "--set", "vehicle.body_mass_kg=1e308"),
     "vehicle.body_mass_kg = 1e+308: must lie in [0.1, 1e+06] kg"),
    (("params", "--set", "harvester.equivalent_radius_m=3e-4", "--set",
      "harvester.flywheel_inertia_kg_m2=100"), "derived.equivalent_mass_kg = "),
])
def test_the_issue_examples_end_in_one_line(capsys, args, fragment):
    assert fragment in _one_line_error(capsys, *args)


@pytest.mark.parametrize("extra", [(), ("--json",)])
def test_an_overflowing_result_is_refused_not_printed(capsys, extra):
    # An amplitude of 1e300 m overflows the power (~A^2): nothing printed but the refusal.
    err = _one_line_error(capsys, "sine", "--model", "quarter", "--speeds", "10",
                          "--method", "frequency", "--amplitude", "1e300", *extra)
    # Either the amplitude's own bound or the finite-result guard; never a printed nan.
    assert "amplitude" in err or err.startswith("regensus: error: result.quarter.")


def test_a_text_result_printing_nan_is_refused(capsys):
    from regensus.cli.common import Context

    context = Context(None, None, (), False, None)
    with pytest.raises(InputError, match=r"^result = 'quarter nan W': must print only finite numbers"):
        context.emit({"model": "quarter"}, "speeds\nquarter   nan W")
    with pytest.raises(InputError, match=r"^result = '-inf': must print only finite"):
        context.emit({}, "-inf")
    context.emit({"note": "information"}, "infinitely informative, 1e+300 W")  # words pass
    assert capsys.readouterr().out == "infinitely informative, 1e+300 W\n"

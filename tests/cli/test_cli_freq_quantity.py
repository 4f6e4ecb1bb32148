"""``regensus freq --quantity``: the JSON, text, CSV and PNG of every quantity, power unchanged."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from regensus.model.assembly import build_model
from regensus.solvers.frequency import frequency_grid, power_transmissibility
from regensus.studies.frequency import output_transmissibility

from cli_helpers import PNG_MAGIC, run, run_json


def _columns(path):
    with open(path, newline="") as handle:
        rows = [r for r in csv.reader(handle) if r and not r[0].startswith("#")]
    return {name: [float(r[k]) for r in rows[1:]] for k, name in enumerate(rows[0])}


def test_power_is_todays_output(capsys):
    """The default is power, with today's keys and numbers (and its quantity and unit)."""
    default = run_json(capsys, "freq", "--model", "half", "--points", "201")
    power = run_json(capsys, "freq", "--model", "half", "--points", "201", "--quantity", "power")
    assert default == power
    assert set(power) == {"model", "excited_wheel", "quantity", "unit", "frequency_hz",
                          "per_rsa_w_per_m2", "total_w_per_m2", "peaks", "warnings"}
    assert (power["quantity"], power["unit"]) == ("power", "W/m^2")
    expected = power_transmissibility(build_model("half"), frequency_grid(0, 25, 201))
    np.testing.assert_allclose(power["total_w_per_m2"], expected.total_w_per_m2, rtol=1e-12)
    assert [p["frequency_hz"] for p in power["peaks"]] == [p.frequency_hz for p in expected.peaks]


@pytest.mark.parametrize("quantity, unit, keys", [
    ("body_acceleration", "(m/s^2)/m", {"body"}),
    ("weighted_body_acceleration", "(m/s^2)/m", {"body"}),
    ("tyre_force", "N/m", {"FL", "FR", "RL", "RR"}),
    ("stroke", "m/m", {"FL", "FR", "RL", "RR"}),
])
def test_quantity_json(capsys, quantity, unit, keys):
    data = run_json(capsys, "freq", "--model", "full", "--points", "101", "--quantity", quantity)
    assert set(data) == {"model", "excited_wheel", "quantity", "unit", "frequency_hz",
                         "transmissibility", "peaks", "warnings"}
    assert (data["quantity"], data["unit"], data["excited_wheel"]) == (quantity, unit, "FR")
    assert set(data["transmissibility"]) == set(data["peaks"]) == keys
    expected = output_transmissibility(build_model("full"), quantity, frequency_grid(0, 25, 101))
    for key in keys:
        np.testing.assert_allclose(data["transmissibility"][key], expected.curves[key], rtol=1e-12)
        assert [p["transmissibility"] for p in data["peaks"][key]] == pytest.approx(
            [p.transmissibility for p in expected.peaks[key]], rel=1e-12)
    # 101 points over 25 Hz cannot draw the heave resonance: the same warning as for power.
    assert any("cannot represent the resonance" in w for w in data["warnings"])


def test_wheel_and_all_models(capsys):
    data = run_json(capsys, "freq", "--model", "half", "--wheel", "r", "--points", "51",
                    "--quantity", "stroke")
    assert data["excited_wheel"] == "R"
    rear, front = np.array(data["transmissibility"]["R"]), np.array(data["transmissibility"]["F"])
    assert rear.max() > 10 * front.max()  # the excited corner strokes most
    both = run_json(capsys, "freq", "--model", "all", "--points", "51", "--quantity", "tyre_force")
    assert (both["quantity"], both["unit"]) == ("tyre_force", "N/m")
    assert {both[m]["excited_wheel"] for m in ("quarter", "half", "full")} == {"Q", "F", "FR"}


def test_quantity_files(capsys, tmp_path):
    code, out, err = run(capsys, "freq", "--model", "all", "--points", "61", "--quantity",
                         "weighted_body_acceleration", "--out", tmp_path)
    assert code == 0, err
    assert "weighted_body_acceleration [(m/s^2)/m] peaks (highest first): body " in out
    columns = _columns(tmp_path / "freq_full_weighted_body_acceleration.csv")
    assert list(columns) == ["frequency_hz", "body_weighted_m_per_s2_per_m"]
    for name in ("quarter", "half", "full", "models"):
        assert (tmp_path / f"freq_{name}_weighted_body_acceleration.png").read_bytes()[:8] == PNG_MAGIC
    assert not (tmp_path / "freq_full.csv").exists()
    code, _, err = run(capsys, "freq", "--model", "full", "--points", "61", "--quantity",
                       "tyre_force", "--cog", "b", "--out", tmp_path)
    assert code == 0, err
    columns = _columns(tmp_path / "freq_full_cog_b_tyre_force.csv")
    assert list(columns) == ["frequency_hz", "FL_n_per_m", "FR_n_per_m", "RL_n_per_m", "RR_n_per_m"]


def test_unknown_quantity_lists_the_valid_ones(capsys):
    code, out, err = run(capsys, "freq", "--quantity", "comfort")
    assert code == 2 and out == ""
    assert err.splitlines() == ["regensus: error: --quantity = 'comfort': must be one of power, "
                                "body_acceleration, weighted_body_acceleration, tyre_force, stroke "
                                "(see 'regensus freq --help')"]

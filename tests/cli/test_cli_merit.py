"""Figures of merit in ``road``, ``cycle`` and ``sine`` output (issue 10): JSON groups, text,
CSV columns, ``--seat`` and ``vehicle.max_stroke_m``."""

from __future__ import annotations

import json
import math

import pytest

from cli_helpers import run, run_json
from regensus.excitation.sine_road import SineRoad
from regensus.model.assembly import build_model
from regensus.output.files import read_csv
from regensus.parameters import ParameterSet
from regensus.solvers.merit import FLAT_NAMES, expected_merit, sine_road_merit
from regensus.studies.merits import merit_groups
from regensus.studies.specs import RoadSpec

GROUPS = ("comfort", "road_holding", "working_space", "energy_flow_w")
PARAMS = ParameterSet().updated({"vehicle": {"max_stroke_m": 0.02}})


def _one_error_line(capsys, *args, contains=()):
    code, out, err = run(capsys, *args)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("regensus: error: "), err
    assert "Traceback" not in err + out
    for text in contains:
        assert text in lines[0], (text, lines[0])
    return lines[0]


def _no_nulls(value):
    if isinstance(value, dict):
        return all(_no_nulls(v) for v in value.values())
    if isinstance(value, list):
        return all(_no_nulls(v) for v in value)
    return value is not None


@pytest.fixture(scope="module")
def road_json():
    from regensus.cli import main
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["road", "--tracks", "2", "--speed", "17", "--seat", "0.5,0.3", "--set",
                     "vehicle.max_stroke_m=0.02", "--json"]) == 0
    return json.loads(buffer.getvalue())


def test_road_json_groups_are_expected_merit(road_json):
    spectrum = RoadSpec("C", tracks=2).spectrum()
    assert road_json["seat_m"] == [0.5, 0.3] and road_json["max_stroke_m"] == 0.02
    for name in ("quarter", "half", "full"):
        exact = merit_groups(expected_merit(build_model(name, PARAMS), spectrum, 17.0, 2,
                                            seat_m=(0.5, 0.3), max_stroke_m=0.02))
        assert {g: road_json[name][g] for g in GROUPS} == exact
        assert not any(f"{g}_simulated" in road_json[name] for g in GROUPS)
    # A figure a model lacks is left out, never null.
    assert "pitch_acceleration_rms_rad_per_s2" not in road_json["quarter"]["comfort"]
    assert "roll_acceleration_rms_rad_per_s2" not in road_json["half"]["comfort"]
    assert road_json["full"]["comfort"]["roll_acceleration_rms_rad_per_s2"] > 0  # two tracks
    assert _no_nulls(road_json)


def test_road_json_energy_flow_adds_up_and_harvested_is_the_expected_power(road_json):
    for name in ("quarter", "half", "full"):
        flow = road_json[name]["energy_flow_w"]
        losses = (flow["tyre_damping"] + flow["shock_damping"] + flow["loss_damping"]
                  + flow["coil"] + flow["harvested"])
        assert math.isclose(flow["road_input"], losses, rel_tol=1e-9)
        assert math.isclose(flow["dissipated"], losses, rel_tol=1e-12)
        assert math.isclose(flow["efficiency"], flow["harvested"] / flow["dissipated"], rel_tol=1e-12)
        assert math.isclose(flow["harvested"], road_json[name]["expected_total_power_w"],
                            rel_tol=1e-9)
        # The harvester takes a small share of what the suspension dissipates (issue 10).
        assert 0 < flow["efficiency"] < 0.02


def test_a_seat_at_the_cog_feels_the_cog(capsys):
    data = run_json(capsys, "road", "--seat", "0,0", "--road-class", "B")
    for name in ("quarter", "half", "full"):
        comfort = data[name]["comfort"]
        assert math.isclose(comfort["seat_weighted_acceleration_rms_m_per_s2"],
                            comfort["weighted_acceleration_rms_m_per_s2"], rel_tol=1e-12)
        assert comfort["seat_comfort_band"] == comfort["comfort_band"]
    # Forward of the COG the pitch adds: the seat over the front axle feels more.
    front = run_json(capsys, "road", "--model", "half", "--seat", "1.6,0", "--road-class", "B")
    assert (front["half"]["comfort"]["seat_weighted_acceleration_rms_m_per_s2"]
            > data["half"]["comfort"]["weighted_acceleration_rms_m_per_s2"])


@pytest.mark.parametrize("command", [("road",), ("sine", "--speeds", "5"),
                                     ("cycle", "--realizations", "2")])
def test_bad_seat_is_one_line(capsys, command):
    _one_error_line(capsys, *command, "--seat", "5,0.3",
                    contains=("--seat = (5.0, 0.3): must lie on the body", "x in [-1.6, 1.6] m",
                              "y in [-0.7, 0.7] m"))
    _one_error_line(capsys, *command, "--seat", "0.5",
                    contains=("--seat = '0.5': must be two numbers X,Y",))
    _one_error_line(capsys, *command, "--seat", "a,b",
                    contains=("--seat = 'a,b': must be two numbers X,Y",))


@pytest.mark.parametrize("value", ["0", "-0.1", "2", "nan"])
def test_bad_max_stroke_is_one_line(capsys, value):
    _one_error_line(capsys, "road", "--set", f"vehicle.max_stroke_m={value}",
                    contains=("vehicle.max_stroke_m = ", ": must lie in (0, 1] m"))


def test_road_text_and_csv_carry_the_flat_figures(capsys, tmp_path):
    code, out, _ = run(capsys, "road", "--out", tmp_path, "--set", "vehicle.max_stroke_m=0.02")
    assert code == 0
    assert out.count("expected: a_w ") == 3 and "worst tyre load ratio" in out
    data = run_json(capsys, "road", "--set", "vehicle.max_stroke_m=0.02")
    table = read_csv(tmp_path / "road.csv")
    assert table["model"] == ["quarter", "half", "full"]
    for k, name in enumerate(table["model"]):
        flat = expected_merit(build_model(name, PARAMS), RoadSpec("C").spectrum(), 20.0,
                              max_stroke_m=0.02).flat()
        for column in FLAT_NAMES:
            cell = table[column][k]
            if flat[column] is None:
                assert cell == ""
            else:
                assert float(cell) == flat[column], column
        assert float(table["harvested_power_w"][k]) == data[name]["energy_flow_w"]["harvested"]


def test_road_realizations_give_simulated_groups_with_intervals(capsys, tmp_path):
    data = run_json(capsys, "road", "--model", "quarter", "--realizations", "3", "--duration",
                    "10", "--seed", "4", "--out", tmp_path)
    entry = data["quarter"]
    for group in GROUPS:
        simulated = entry[f"{group}_simulated"]
        assert set(simulated) >= set(entry[group]) - {"comfort_band"}
    ci = entry["energy_flow_w_simulated"]["harvested"]
    assert ci["ci_low"] <= ci["mean"] <= ci["ci_high"]
    assert math.isclose(ci["mean"], entry["mean_total_power_w"], rel_tol=1e-9)
    force = entry["road_holding_simulated"]["tyre_force_rms_n"]["Q"]
    assert 0 < force["ci_low"] <= force["mean"] <= force["ci_high"]
    assert entry["comfort_simulated"]["vibration_dose_value_m_per_s1_75"]["mean"] > 0
    table = read_csv(tmp_path / "road.csv")
    assert float(table["mean_harvested_power_w"][0]) == ci["mean"]
    assert float(table["ci_low_stroke_rms_max_m"][0]) == \
        entry["working_space_simulated"]["stroke_rms_m"]["Q"]["ci_low"]
    # A step too coarse for the Wk filter: power only, and a warning says so.
    coarse = run_json(capsys, "road", "--model", "quarter", "--realizations", "2", "--duration",
                      "5", "--step", "2e-3")
    assert "comfort_simulated" not in coarse["quarter"] and "comfort" in coarse["quarter"]
    assert any("simulated figures of merit left out" in w for w in coarse["warnings"])


def test_sine_json_groups_and_csv(capsys, tmp_path):
    data = run_json(capsys, "sine", "--model", "all", "--speeds", "0,5,12", "--method",
                    "frequency", "--seat", "0.3,0.2", "--out", tmp_path)
    road = SineRoad(0.03, 1.0)
    for name in ("quarter", "half", "full"):
        model = build_model(name, ParameterSet())
        comfort = data[name]["comfort"]
        assert comfort["weighted_acceleration_rms_m_per_s2"][0] == 0.0  # standing still
        for k, v in ((1, 5.0), (2, 12.0)):
            exact = merit_groups(sine_road_merit(model, road, v, (0.3, 0.2)))
            assert comfort["weighted_acceleration_rms_m_per_s2"][k] == \
                exact["comfort"]["weighted_acceleration_rms_m_per_s2"]
            assert data[name]["energy_flow_w"]["harvested"][k] == pytest.approx(
                data[name]["total_power_w"][k], rel=1e-12)
            for corner, values in data[name]["road_holding"]["tyre_load_ratio"].items():
                assert values[k] == exact["road_holding"]["tyre_load_ratio"][corner]
    assert _no_nulls(data)
    table = read_csv(tmp_path / "sine_speed.csv")
    assert [float(x) for x in table["quarter_stroke_rms_max_m"]] == \
        data["quarter"]["working_space"]["stroke_rms_m"]["Q"]
    assert "quarter_pitch_acceleration_rms_rad_per_s2" not in table
    assert "full_roll_acceleration_rms_rad_per_s2" in table


def test_cycle_json_groups_and_csv(capsys, tmp_path):
    cycle = tmp_path / "c.csv"
    cycle.write_text("time_s,speed_m_per_s\n0,0\n3,10\n20,10\n24,0\n", encoding="utf-8")
    out = tmp_path / "o"
    data = run_json(capsys, "cycle", "--model", "quarter", "--cycle", cycle, "--realizations",
                    "2", "--out", out)
    entry = data["quarter"]
    assert set(GROUPS) | {f"{g}_simulated" for g in GROUPS} <= set(entry)
    assert math.isclose(entry["energy_flow_w"]["harvested"], entry["expected_total_power_w"],
                        rel_tol=1e-9)
    assert math.isclose(entry["energy_flow_w_simulated"]["harvested"]["mean"],
                        entry["mean_total_power_w"], rel_tol=1e-9)
    table = read_csv(out / "cycle_merit.csv")
    assert float(table["harvested_power_w"][0]) == entry["energy_flow_w"]["harvested"]
    assert float(table["mean_weighted_acceleration_rms_m_per_s2"][0]) == \
        entry["comfort_simulated"]["weighted_acceleration_rms_m_per_s2"]["mean"]

"""Tests of the core CLI commands (params, freq, calibrate) and of its error handling."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from regensus.cli import main
from regensus.errors import OutputError, ParameterError, RegensusError
from regensus.parameters import ParameterSet
from regensus.solvers.frequency import frequency_grid, power_transmissibility
from regensus.model.assembly import build_model

from cli_helpers import PNG_MAGIC, run, run_json

SCRIPT = Path(sys.executable).parent / "regensus"


def read_csv_columns(path: Path) -> dict[str, list[float]]:
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(line for line in handle if not line.startswith("#")))
    header, body = rows[0], rows[1:]
    return {name: [float(row[i]) for row in body] for i, name in enumerate(header)}


# --------------------------------------------------------------------------------------
# params
# --------------------------------------------------------------------------------------

def test_params_json(capsys):
    data = run_json(capsys, "params")
    assert {"vehicle", "harvester", "derived"} <= set(data)
    derived = data["derived"]
    assert derived["equivalent_mass_kg"] == pytest.approx(13.145, abs=5e-4)
    assert derived["kappa_v_s_per_m"] == pytest.approx(0.018 * 22.6 / 3.268e-2, rel=1e-12)
    assert derived["eq3_loss_damping_n_s_per_m"] == pytest.approx(16.19, abs=5e-3)
    assert data["vehicle"]["body_mass_kg"] == 1200.0
    assert data["vehicle"]["cog_to_front_axle_m"] == 1.6
    assert data["harvester"]["flywheel_inertia_kg_m2"] == 6.8e-3
    quarter = data["modes"]["quarter"]
    assert quarter["natural_frequency_hz"] == pytest.approx([1.333, 8.607], abs=2e-3)
    assert quarter["real_poles_1_per_s"] == pytest.approx([-20.0 / 9.4e-5], rel=1e-6)
    assert len(data["modes"]["full"]["natural_frequency_hz"]) == 7


def test_params_shows_the_valid_range_the_parameters_are_checked_against(capsys):
    """Every parameter's range is shown (JSON valid_ranges, and in the text), and it is the
    range the checks apply: its ends accepted (unless open), just beyond them refused."""
    data = run_json(capsys, "params", "--set", "vehicle.wheelbase_m=2.5")
    ranges = data["valid_ranges"]
    keys = {f"{s}.{k}" for s in ("vehicle", "harvester") for k in data[s]}
    keys -= {"harvester.transmission"}  # a word, not a number: its valid words are in its error
    assert keys <= set(ranges)
    assert ranges["vehicle.body_mass_kg"] == {"min": 0.1, "max": 1e6, "min_open": False,
                                              "max_open": False, "unit": "kg",
                                              "why": "a bench rig to a 1000 t load"}
    assert "unit" not in ranges["harvester.gear_ratio"]  # a ratio has none
    assert (ranges["vehicle.cog_to_front_axle_m"]["max"],
            ranges["vehicle.cog_to_front_axle_m"]["max_open"]) == (2.5, True)  # the wheelbase
    base = ParameterSet().with_assignments(["vehicle.wheelbase_m=2.5"])
    for dotted in sorted(keys):
        r = ranges[dotted]
        for end, is_open, outward in ((r["min"], r["min_open"], -1), (r["max"], r["max_open"], 1)):
            beyond = end * (1 + outward * 1e-9) if end else outward * 1e-9
            with pytest.raises(ParameterError):
                base.with_assignments([f"{dotted}={beyond!r}"])
            if not is_open:
                assert base.with_assignments([f"{dotted}={end!r}"]).get(dotted) == end
    code, out, err = run(capsys, "params")
    line = next(ln for ln in out.splitlines() if ln.split()[:1] == ["gear_ratio"])
    assert line.split()[1:3] == ["22.6", "[0.1,"] and "(real gear trains, with margin)" in line


def test_params_set_and_text(capsys, tmp_path):
    data = run_json(capsys, "params", "--set", "harvester.load_resistance_ohm=30",
                    "--set", "harvester.loss_damping_n_s_per_m=eq3")
    assert data["harvester"]["load_resistance_ohm"] == 30.0
    assert data["derived"]["total_resistance_ohm"] == 40.0
    assert data["derived"]["loss_damping_n_s_per_m"] == pytest.approx(16.1948 / 2, abs=1e-3)
    code, out, err = run(capsys, "params", "--out", str(tmp_path / "p"))
    assert code == 0
    assert "[derived]" in out and "equivalent_mass_kg" in out
    written = json.loads((tmp_path / "p" / "params.json").read_text())
    assert written["derived"]["equivalent_mass_kg"] == pytest.approx(13.145, abs=5e-4)


def test_params_from_toml_files(capsys, tmp_path):
    vehicle = tmp_path / "v.toml"
    vehicle.write_text("[vehicle]\nwheel_mass_kg = 45.0\n")
    harvester = tmp_path / "h.toml"
    harvester.write_text("[harvester]\ngear_ratio = 20.0\n")
    data = run_json(capsys, "params", "--vehicle", str(vehicle), "--harvester", str(harvester),
                    "--set", "vehicle.wheel_mass_kg=46")
    assert data["vehicle"]["wheel_mass_kg"] == 46.0
    assert data["harvester"]["gear_ratio"] == 20.0


# --------------------------------------------------------------------------------------
# freq
# --------------------------------------------------------------------------------------

def test_freq_full_json(capsys):
    data = run_json(capsys, "freq", "--model", "full", "--points", "501")
    assert data["model"] == "full" and data["excited_wheel"] == "FR"
    f = np.array(data["frequency_hz"])
    assert f.size == 501 and f[0] == 0.0 and f[-1] == 25.0
    assert set(data["per_rsa_w_per_m2"]) == {"FL", "FR", "RL", "RR"}
    total = np.array(data["total_w_per_m2"])
    np.testing.assert_allclose(sum(np.array(v) for v in data["per_rsa_w_per_m2"].values()), total,
                               rtol=1e-12)
    peaks = data["peaks"]
    assert len(peaks) >= 2
    assert all(set(p) == {"frequency_hz", "total_w_per_m2"} for p in peaks)
    heights = [p["total_w_per_m2"] for p in peaks]
    assert heights == sorted(heights, reverse=True)
    assert peaks[0]["frequency_hz"] == pytest.approx(8.6, abs=0.05)
    # Same numbers as the library.
    expected = power_transmissibility(build_model("full"), frequency_grid(0, 25, 501))
    np.testing.assert_allclose(total, expected.total_w_per_m2, rtol=1e-12)


@pytest.mark.parametrize("model,names,wheel", [("quarter", {"Q"}, "Q"), ("half", {"F", "R"}, "F")])
def test_freq_rsa_names(capsys, model, names, wheel):
    data = run_json(capsys, "freq", "--model", model, "--points", "101")
    assert set(data["per_rsa_w_per_m2"]) == names
    assert data["excited_wheel"] == wheel


def test_freq_wheel_option(capsys):
    data = run_json(capsys, "freq", "--model", "half", "--wheel", "r", "--points", "101")
    assert data["excited_wheel"] == "R"


def test_freq_cog_changes_result(capsys):
    centre = run_json(capsys, "freq", "--model", "full", "--points", "201")
    shifted = run_json(capsys, "freq", "--model", "full", "--points", "201", "--cog", "a")
    assert shifted["cog"] == "a"
    a, b = np.array(centre["total_w_per_m2"]), np.array(shifted["total_w_per_m2"])
    assert np.abs(a - b).max() > 1e-3 * a.max()
    # The same as setting the distances explicitly.
    explicit = run_json(capsys, "freq", "--model", "full", "--points", "201",
                        "--set", "vehicle.cog_to_left_track_m=1.05")
    np.testing.assert_allclose(explicit["total_w_per_m2"], b, rtol=1e-12)


def test_freq_all_models(capsys):
    data = run_json(capsys, "freq", "--model", "all", "--points", "101")
    assert {"frequency_hz", "quarter", "half", "full"} <= set(data)
    assert data["half"]["excited_wheel"] == "F"


def test_freq_out_writes_csv_and_png(capsys, tmp_path):
    out = tmp_path / "results" / "deep"
    code, stdout, err = run(capsys, "freq", "--model", "quarter", "--points", "101", "--out", str(out))
    assert code == 0, err
    assert "wrote CSV and PNG files" in stdout
    columns = read_csv_columns(out / "freq_quarter.csv")
    assert list(columns) == ["frequency_hz", "Q_w_per_m2", "total_w_per_m2"]
    assert len(columns["frequency_hz"]) == 101
    expected = power_transmissibility(build_model("quarter"), frequency_grid(0, 25, 101))
    np.testing.assert_allclose(columns["total_w_per_m2"], expected.total_w_per_m2, rtol=1e-15)
    assert (out / "freq_quarter.png").read_bytes()[:8] == PNG_MAGIC
    # With a COG position the file names say so.
    code, _, err = run(capsys, "freq", "--model", "full", "--points", "51", "--cog", "c", "--out", str(out))
    assert code == 0, err
    assert (out / "freq_full_cog_c.png").read_bytes()[:8] == PNG_MAGIC
    assert set(read_csv_columns(out / "freq_full_cog_c.csv")) == {
        "frequency_hz", "FL_w_per_m2", "FR_w_per_m2", "RL_w_per_m2",
        "RR_w_per_m2", "total_w_per_m2"}
    # No temporary files left behind.
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


# --------------------------------------------------------------------------------------
# calibrate
# --------------------------------------------------------------------------------------

def test_calibrate_json(capsys):
    data = run_json(capsys, "calibrate", "--target-peak-hz", "8.6")
    assert data["parameter"] == "harvester.flywheel_inertia_kg_m2"
    assert data["value"] == pytest.approx(6.8e-3, rel=5e-3)
    assert data["initial_value"] == 6.8e-3
    assert data["achieved_peak_hz"] == pytest.approx(8.6, abs=1e-4)
    assert data["target_peak_hz"] == 8.6
    assert data["model"] == "quarter"


def test_calibrate_text(capsys):
    code, out, err = run(capsys, "calibrate", "--target-peak-hz", "9", "--parameter",
                         "vehicle.wheel_mass_kg")
    assert code == 0, err
    assert out.startswith("vehicle.wheel_mass_kg = ")
    assert "9 Hz" in out


def test_calibrate_derived_values_belong_to_the_solved_parameters(capsys):
    data = run_json(capsys, "calibrate", "--target-peak-hz", "8.0", "--parameter", "harvester.gear_ratio")
    ratio = data["value"]
    assert ratio != pytest.approx(22.6, rel=0.05)
    derived = data["derived"]
    assert derived["equivalent_mass_kg"] > 13.2  # solved gear ratio (this part is right)
    assert derived["kappa_v_s_per_m"] == pytest.approx(0.018 * ratio / 3.268e-2, rel=1e-9)


# --------------------------------------------------------------------------------------
# help and errors
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("args", [["--help"], ["-h"], ["params", "--help"], ["freq", "--help"],
                                  ["calibrate", "--help"], []])
def test_help_exits_zero(capsys, args):
    code, out, err = run(capsys, *args)
    assert code == 0
    assert "Usage" in out
    assert "Traceback" not in out + err


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0
    assert "regensus" in out and "0.1.0" in out


@pytest.fixture
def bad_files(tmp_path):
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("[vehicle\nbody_mass_kg = 1\n")
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("not a directory\n")
    wrong = tmp_path / "wrong_section.toml"
    wrong.write_text("[harvester]\ngear_ratio = 20.0\n")
    return {"BAD_TOML": str(bad_toml), "A_FILE": str(a_file), "WRONG": str(wrong),
            "MISSING": str(tmp_path / "missing.toml")}


BAD_INPUTS = [
    (["freq", "--fmin", "5", "--fmax", "1"], "fmax = 1.0: must be > fmin = 5 Hz"),
    (["freq", "--fmin", "2", "--fmax", "2"], "fmax = 2.0: must be > fmin = 2 Hz"),
    (["freq", "--fmin", "-1"], "[0, 1e+12] Hz"),
    (["freq", "--points", "0"], "points"),
    (["freq", "--points", "-5"], "points"),
    (["freq", "--fmax", "abc"], "--fmax"),
    (["freq", "--model", "bogus"], "--model"),
    (["calibrate", "--target-peak-hz", "8.6", "--model", "all"], "--model"),
    (["freq", "--model", "half", "--wheel", "FR"], "wheel = 'FR': must be one of F, R"),
    (["freq", "--model", "full", "--wheel", "Q"], "wheel = 'Q': must be one of FL, FR, RL, RR"),
    (["freq", "--model", "all", "--wheel", "FR"], "--wheel"),
    (["freq", "--cog", "z"], "--cog"),
    (["freq", "--set", "harvester.flywheel=1"], "did you mean 'harvester.flywheel_inertia_kg_m2'"),
    (["params", "--set", "vehicel.body_mass_kg=1"], "section"),
    (["params", "--set", "vehicle.body_mass_kg"], "section.key=value"),
    (["freq", "--set", "vehicle.body_mass_kg=0"], "vehicle.body_mass_kg"),
    (["params", "--set", "vehicle.wheel_mass_kg=-40"], "vehicle.wheel_mass_kg"),
    (["calibrate", "--target-peak-hz", "8.6", "--set", "harvester.gear_ratio=0"], "harvester.gear_ratio"),
    (["params", "--set", "harvester.efficiency_generator=1.5"], "[0.01, 1]"),
    (["freq", "--set", "vehicle.cog_to_front_axle_m=5"], "strictly between"),
    (["freq", "--vehicle", "BAD_TOML"], "must be valid TOML"),
    (["params", "--harvester", "BAD_TOML"], "must be valid TOML"),
    (["params", "--vehicle", "WRONG"], "must hold a [vehicle] section"),
    (["params", "--vehicle", "MISSING"], "must exist"),
    (["freq", "--out", "A_FILE"], "must be a directory (it is a file)"),
    (["params", "--out", "A_FILE"], "must be a directory (it is a file)"),
    (["calibrate", "--target-peak-hz", "30"], "(0, 25)"),
    (["calibrate", "--target-peak-hz", "20"], "main peak only between"),
    (["calibrate", "--target-peak-hz", "8.6", "--parameter", "vehicle.nothing"], "vehicle.nothing"),
    (["calibrate"], "--target-peak-hz"),
    (["bogus"], "bogus"),
    (["freq", "--no-such-option"], "--no-such-option"),
]


@pytest.mark.parametrize("args,fragment", BAD_INPUTS, ids=[" ".join(a) for a, _ in BAD_INPUTS])
def test_bad_input_one_error_line(capsys, bad_files, args, fragment):
    args = [bad_files.get(a, a) for a in args]
    code, out, err = run(capsys, *args)
    assert code != 0
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("regensus: error:")
    assert fragment in lines[0]
    assert "Traceback" not in err


def test_out_file_untouched(capsys, bad_files):
    before = Path(bad_files["A_FILE"]).read_text()
    code, _, _ = run(capsys, "freq", "--out", bad_files["A_FILE"])
    assert code != 0
    assert Path(bad_files["A_FILE"]).read_text() == before


# --------------------------------------------------------------------------------------
# The installed console script
# --------------------------------------------------------------------------------------

needs_script = pytest.mark.skipif(not SCRIPT.exists(), reason="console script not installed")


@needs_script
def test_script_params_json():
    proc = subprocess.run([str(SCRIPT), "params", "--json"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["derived"]["kappa_v_s_per_m"] == pytest.approx(12.448, abs=1e-3)


@needs_script
@pytest.mark.parametrize("args", [["freq", "--fmin", "5", "--fmax", "1"], ["freq", "--model", "bogus"],
                                  ["params", "--set", "vehicle.body_mass_kg=-1"]])
def test_script_errors(args):
    proc = subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, timeout=60)
    assert proc.returncode != 0
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("regensus: error:")
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("args", [("params",), ("freq", "--points", "101"),
                                  ("freq", "--model", "all", "--points", "101"),
                                  ("sine", "--speeds", "5", "--method", "frequency")])
def test_every_json_object_has_its_warnings_list_and_text_runs_print_them_alike(capsys, args):
    """One warning style: ``regensus: warning: ...`` on stderr without --json, and the same
    lines (or an empty list) under ``warnings`` with it."""
    data = run_json(capsys, *args)
    assert isinstance(data["warnings"], list)
    code, _, err = run(capsys, *args)
    assert code == 0
    assert err.splitlines() == [f"regensus: warning: {w}" for w in data["warnings"]]


def test_set_is_applied_as_a_whole_whatever_the_order(capsys):
    """The COG inside the wheelbase is judged on the final wheelbase, in either order."""
    first = run_json(capsys, "params", "--set", "vehicle.wheelbase_m=5",
                     "--set", "vehicle.cog_to_front_axle_m=4")
    second = run_json(capsys, "params", "--set", "vehicle.cog_to_front_axle_m=4",
                      "--set", "vehicle.wheelbase_m=5")
    assert first == second
    assert (first["vehicle"]["wheelbase_m"], first["vehicle"]["cog_to_front_axle_m"]) == (5.0, 4.0)
    code, out, err = run(capsys, "params", "--set", "vehicle.wheelbase_m=5",
                         "--set", "vehicle.wheelbase_m=6")
    assert code == 2 and out == ""
    assert err.startswith("regensus: error: --set = 'vehicle.wheelbase_m': must set a "
                          "parameter once (given '5', then '6'")


@pytest.mark.parametrize("args,echoed", [
    (("freq", "--model", "quarter", "--fmin", "-0.0", "--fmax", "0.3", "--points", "4"),
     {"frequency_hz": [0.0, 0.1, 0.2, 0.3]}),
    (("freq", "--model", "quarter", "--fmin", "0.1", "--fmax", "0.7", "--points", "7"),
     {"frequency_hz": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]}),
    (("sine", "--model", "quarter", "--speeds", "0.1,0.2,0.3", "--amplitude", "0.03",
      "--wavelength", "0.7", "--method", "frequency"),
     {"speeds_m_per_s": [0.1, 0.2, 0.3], "amplitude_m": 0.03, "wavelength_m": 0.7}),
    (("road", "--model", "quarter", "--speed", "0.1"), {"speed_m_per_s": 0.1}),
    (("road", "--model", "quarter", "--speed", "-0.0"), {"speed_m_per_s": 0.0}),
    # the averaging time is a whole number of steps: 5100 x 1 ms, not 5.1000000000000005 s
    (("road", "--model", "quarter", "--realizations", "2", "--duration", "5.1", "--quiet"),
     {"duration_s": 5.1}),
])
def test_json_echoes_inputs_as_given(capsys, args, echoed):
    """Inputs come back as typed (the shortest decimal that round-trips), never with float
    noise (0.30000000000000004 from a linspace) or a negative zero."""
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    data = json.loads(out)
    for key, want in echoed.items():
        assert data[key] == want
        assert json.dumps(data[key]) == json.dumps(want)  # -0.0 would print as -0.0
    assert "-0.0" not in out


def test_freq_default_grid_is_in_hundredths_and_params_read_minus_zero_as_zero(capsys):
    f = run_json(capsys, "freq", "--model", "quarter")["frequency_hz"]
    assert [repr(x) for x in f] == [repr(k / 100) for k in range(2501)]
    data = run_json(capsys, "params", "--set", "vehicle.tyre_damping_n_s_per_m=-0.0",
                    "--set", "vehicle.wheelbase_m=0.3")
    assert json.dumps(data["vehicle"]["tyre_damping_n_s_per_m"]) == "0.0"
    assert (data["vehicle"]["wheelbase_m"], data["vehicle"]["cog_to_front_axle_m"]) == (0.3, 0.15)


@pytest.mark.parametrize("failure,code", [
    (type("WriteFailed", (RegensusError, OSError), {})("out/params.csv = 'x': must be written "
                                                       "(No space left on device)"), 1),
    (OutputError("out/params.json = 'x': must be written (No space left on device)"), 1),
    (MemoryError(), 1),
    (ParameterError("vehicle.body_mass_kg = 0.0: must lie in [0.1, 1e+06] kg"), 2),
])
def test_exit_status_tells_a_refusal_from_a_failed_run(capsys, monkeypatch, tmp_path, failure, code):
    """2 for a refused request; 1 for a run that failed once under way (a write failure, an
    OSError-based RegensusError such as OutputError; out of memory)."""
    import regensus.cli.frequency

    def fail(*args, **kwargs):
        raise failure

    monkeypatch.setattr(regensus.cli.frequency, "_write_params", fail)
    got, out, err = run(capsys, "params", "--out", tmp_path / "out")
    assert got == code
    assert out == "" and len(err.splitlines()) == 1 and err.startswith("regensus: error: ")

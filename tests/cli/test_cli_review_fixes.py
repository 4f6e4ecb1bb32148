"""Defects a review found in the CLI: calibrate's files all-or-nothing, road's grid options
named as typed, an unset COG distance said in words, numbers in parameter files, --resume
without realizations refused."""

from __future__ import annotations

import os

import pytest

import regensus.atomic
from cli_helpers import DiskFullAt as _DiskFullAt, run, run_json


@pytest.mark.parametrize("command", [
    ("calibrate", "--target-peak-hz", "9"),
    ("params",),
    ("freq", "--model", "quarter", "--points", "501"),
])
def test_a_full_disk_leaves_no_file_of_the_frequency_commands(tmp_path, monkeypatch, capsys,
                                                              command):
    """calibrate wrote calibration.json straight into --out: a full disk at the next file
    ended in a traceback with calibration.json left behind."""
    out = tmp_path / "out"
    out.mkdir()
    disk = _DiskFullAt(2)
    monkeypatch.setattr(regensus.atomic, "atomic_write_bytes", disk)
    code, stdout, err = run(capsys, *command, "--out", out)
    assert disk.count == 2
    assert (code, stdout) == (1, "")
    assert err == (f"regensus: error: --out = {str(out)!r}: must be writable (No space left on "
                   f"device writing {disk.names[1]}); nothing was written\n")
    assert os.listdir(out) == []


def test_calibrate_writes_its_files_and_says_so(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = run(capsys, "calibrate", "--target-peak-hz", "9", "--out", out)
    assert (code, err) == (0, "")
    assert stdout.splitlines()[-1] == (f"wrote calibration.json, calibration.csv and "
                                       f"calibration.png to {out}")
    assert {"calibration.json", "calibration.csv", "calibration.png"} <= set(os.listdir(out))


@pytest.mark.parametrize("args, n_min", [(("--n-max", "1e6"), 0.011),
                                         (("--n-min", "0.5", "--n-max", "10.5"), 0.5)])
def test_a_band_beyond_the_road_grid_names_n_max(capsys, args, n_min):
    """--n-max 1e6 named spacing_m, which no option sets: the band's top is what to change."""
    code, stdout, err = run(capsys, "road", "--model", "quarter", *args)
    n_max = float(args[-1])
    assert (code, stdout) == (2, "")
    assert err == (f"regensus: error: n_max_cycles_per_m = {n_max!r}: must be > "
                   f"n_min_cycles_per_m = {n_min:g} and <= 10 cycle/m (the road is generated on "
                   f"a grid of spacing_m = 0.05 m, which resolves wavelengths down to "
                   f"2 x 0.05 m = 0.1 m)\n")


def test_the_top_of_the_band_the_grid_resolves_is_accepted(capsys):
    assert run(capsys, "road", "--model", "quarter", "--n-max", "10")[0] == 0


@pytest.mark.parametrize("key, said", [
    ("cog_to_front_axle_m", "the COG distance defaults to half the wheelbase, 1.6 m"),
    ("cog_to_left_track_m", "the COG distance defaults to half the track, 0.7 m"),
])
def test_an_unset_cog_distance_is_said_in_words(capsys, key, said):
    """It said "(it is None; ...)", a Python word in a user's message."""
    code, stdout, err = run(capsys, "calibrate", "--parameter", f"vehicle.{key}",
                            "--target-peak-hz", "9")
    assert (code, stdout) == (2, "")
    assert err == (f"regensus: error: parameter = 'vehicle.{key}': must have a number > 0 as "
                   f"its value, the start of the log-scale search (it is not set: {said}; give "
                   f"one with --set vehicle.{key}=VALUE)\n")
    assert "None" not in err


@pytest.mark.parametrize("line, message", [
    ('body_mass_kg = "1200"', "vehicle.body_mass_kg = '1200': must be a number (a TOML "
                              "number, without quotes)"),
    ('body_mass_kg = "heavy"', "vehicle.body_mass_kg = 'heavy': must be a number (a TOML "
                               "number, without quotes)"),
])
def test_a_quoted_number_in_a_vehicle_file_is_refused(tmp_path, capsys, line, message):
    """body_mass_kg = "1200" (a TOML string) was read as 1200."""
    path = tmp_path / "v.toml"
    path.write_text(f"[vehicle]\n{line}\n")
    code, stdout, err = run(capsys, "params", "--vehicle", path)
    assert (code, stdout) == (2, "")
    assert err == f"regensus: error: vehicle file {path}, {message}\n"


def test_only_the_keyword_is_text_in_a_harvester_file(tmp_path, capsys):
    quoted, keyword = tmp_path / "h.toml", tmp_path / "eq3.toml"
    quoted.write_text('[harvester]\nloss_damping_n_s_per_m = "5"\n')
    keyword.write_text('[harvester]\nloss_damping_n_s_per_m = "eq3"\n')
    code, _, err = run(capsys, "params", "--harvester", quoted)
    assert (code, err) == (2, f"regensus: error: harvester file {quoted}, "
                              f"harvester.loss_damping_n_s_per_m = '5': must be a number (a "
                              f"TOML number, without quotes) or 'eq3'\n")
    data = run_json(capsys, "params", "--harvester", keyword)
    assert data["harvester"]["loss_damping_n_s_per_m"] == "eq3"


def test_a_set_value_is_text_read_as_a_number(capsys):
    data = run_json(capsys, "params", "--set", "vehicle.body_mass_kg=1300")
    assert data["vehicle"]["body_mass_kg"] == 1300.0


def test_resume_without_realizations_is_refused(tmp_path, monkeypatch, capsys):
    """road --resume DIR (realizations 0) ran the expected value and ignored DIR."""
    monkeypatch.chdir(tmp_path)
    code, stdout, err = run(capsys, "road", "--model", "quarter", "--resume", "pieces")
    assert (code, stdout) == (2, "")
    assert err == ("regensus: error: --resume = 'pieces': must be given with "
                   "--realizations >= 2 (nothing is simulated without)\n")
    assert os.listdir(tmp_path) == []

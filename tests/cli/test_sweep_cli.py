"""``regensus sweep``: one design is the single-run command value for value; the files
agree with each other and with the JSON; a failed write or an interruption costs nothing;
bad input is one line."""

from __future__ import annotations

import json
import os

import numpy as np
import pandas as pd
import pytest

import regensus.atomic
import regensus.studies.pieces as pieces_module
from cli_helpers import DiskFullAt, run, run_json
from regensus.solvers.merit import FLAT_NAMES

R = "harvester.load_resistance_ohm"
C = "vehicle.shock_damping_n_s_per_m"
ROAD = ("--road-class", "C", "--speed", "20")
GRID = ("sweep", "--model", "quarter", "--vary", f"{R}=2:50:4:log", "--vary", f"{C}=300:900:3",
        *ROAD, "--workers", "1")
# A third key of one value: the same designs, only the Pareto scatter to draw (fast).
GRID3 = (*GRID, "--vary", "vehicle.wheel_mass_kg=40")


def flat_from_groups(entry: dict) -> dict:
    """The 13 flat figures of a model's entry in ``road``/``sine`` JSON (worst corner of the
    per-corner ones), a list's first item for ``sine``'s one speed."""
    def one(value):
        return value[0] if isinstance(value, list) else value

    def worst(group: dict) -> float:
        return max(one(v) for v in group.values())

    comfort, holding, space, energy = (entry[g] for g in ("comfort", "road_holding",
                                                          "working_space", "energy_flow_w"))
    flat = {"harvested_power_w": one(energy["harvested"]),
            "road_input_power_w": one(energy["road_input"]),
            "dissipated_power_w": one(energy["dissipated"]),
            "harvest_efficiency": one(energy["efficiency"]),
            "tyre_force_rms_max_n": worst(holding["tyre_force_rms_n"]),
            "tyre_load_ratio_max": worst(holding["tyre_load_ratio"]),
            "lift_off_probability_max": worst(holding["lift_off_probability"]),
            "stroke_rms_max_m": worst(space["stroke_rms_m"]),
            "stroke_exceedance_max": worst(space["stroke_exceedance"])}
    for name in ("body_acceleration_rms_m_per_s2", "weighted_acceleration_rms_m_per_s2",
                 "pitch_acceleration_rms_rad_per_s2", "roll_acceleration_rms_rad_per_s2"):
        if name in comfort:
            flat[name] = one(comfort[name])
    return flat


@pytest.mark.parametrize("scenario, single", [
    (ROAD, ("road", *ROAD)),
    (("--sine", "--speed", "10"), ("sine", "--speeds", "10", "--method", "frequency")),
])
def test_a_sweep_of_one_design_is_the_single_run_command(capsys, scenario, single):
    # the baseline's own value: the design is the unmodified parameters
    data = run_json(capsys, "sweep", "--model", "all", "--vary", f"{R}=10", *scenario)
    reference = run_json(capsys, *single, "--model", "all")
    assert data["designs"] == data["evaluated"] == 1 and data["skipped"] == []
    # one design is each model's whole front
    fronts = {p["model"]: p for p in data["pareto"]}
    for model in ("quarter", "half", "full"):
        expected = flat_from_groups(reference[model])
        assert fronts[model]["parameters"] == {R: 10.0}
        assert fronts[model]["figures"] == expected  # value for value, lacking ones left out
        assert data["baseline"]["figures"][model] == expected


def test_files_agree_with_each_other_and_the_json(capsys, tmp_path):
    data = run_json(capsys, *GRID3, "--out", tmp_path)
    csv = pd.read_csv(tmp_path / "sweep.csv", comment="#")
    parquet = pd.read_parquet(tmp_path / "sweep.parquet")
    keys = [R, C, "vehicle.wheel_mass_kg"]
    assert list(csv.columns) == ["model", *keys, *FLAT_NAMES]
    pd.testing.assert_frame_equal(csv, parquet, check_exact=True)
    assert len(csv) == data["designs"] == 12
    # three varied keys: the table and the Pareto scatter, no line or heat map
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "sweep.csv", "sweep.json", "sweep.parquet", "sweep_pareto.png"]
    saved = json.loads((tmp_path / "sweep.json").read_text())
    assert saved.pop("provenance")["command"] == "sweep"
    assert saved == data
    # The Pareto set is exactly the table's non-dominated rows (more power, less a_w),
    # found here by brute force.
    power, accel = csv["harvested_power_w"].to_numpy(), csv[
        "weighted_acceleration_rms_m_per_s2"].to_numpy()
    dominated = [any(power[j] >= power[i] and accel[j] <= accel[i]
                     and (power[j] > power[i] or accel[j] < accel[i]) for j in range(len(csv)))
                 for i in range(len(csv))]
    front = {(csv[R][i], csv[C][i]) for i in range(len(csv)) if not dominated[i]}
    assert {(p["parameters"][R], p["parameters"][C]) for p in data["pareto"]} == front
    for point in data["pareto"]:
        (row,) = csv[(csv[R] == point["parameters"][R]) & (csv[C] == point["parameters"][C])
                     ].to_dict("records")
        assert point["figures"] == {n: row[n] for n in FLAT_NAMES if not np.isnan(row[n])}
    best = data["best"]["harvested_power_w"]
    assert list(best) == ["quarter"] and best["quarter"]["value"] == power.max()
    assert data["best"]["weighted_acceleration_rms_m_per_s2"]["quarter"]["value"] == accel.min()


def test_the_best_design_is_per_model(capsys):
    # A quarter model's power is one corner's and a full model's four: each model's best
    # is its own, never one model's rows ranked against another's.
    data = run_json(capsys, "sweep", "--model", "all", "--vary", f"{R}=2:50:4:log", *ROAD)
    for name in ("harvested_power_w", "tyre_load_ratio_max"):
        assert list(data["best"][name]) == ["quarter", "half", "full"]
        for model, best in data["best"][name].items():
            code, out, err = run(capsys, "sweep", "--model", model, "--vary",
                                 f"{R}=2:50:4:log", *ROAD, "--json")
            assert code == 0 and json.loads(out)["best"][name] == {model: best}


def test_a_skipped_design_is_listed_not_dropped(capsys):
    code, out, err = run(capsys, "sweep", "--model", "quarter", "--vary", f"{R}=0,5,1e9", *ROAD)
    assert (code, err) == (0, "")
    assert "skipped 2 design(s):" in out
    assert f"{R} = 0.0: must lie in [0.001, 1e+06] ohm" in out
    data = run_json(capsys, "sweep", "--model", "quarter", "--vary", f"{R}=0,5,1e9", *ROAD)
    assert (data["designs"], data["evaluated"]) == (3, 1)
    assert [s["parameters"] for s in data["skipped"]] == [{R: 0.0}, {R: 1e9}]
    assert all(s["reason"].startswith(f"{R} = ") for s in data["skipped"])


class DiskFullInOut(DiskFullAt):
    """A full disk at the `at`-th file of the command's output (the pieces saved on the
    way are written as usual)."""

    def __call__(self, path, data):
        if ".regensus-staging-" not in str(path):
            return self.real(path, data)
        return super().__call__(path, data)


@pytest.mark.parametrize("grid, at", [(GRID3, 1), (GRID3, 3), (GRID, 4)])
def test_a_failed_write_leaves_nothing(tmp_path, monkeypatch, capsys, grid, at):
    """sweep.json, sweep.csv, sweep.parquet, (sweep_heatmap.png,) sweep_pareto.png: a
    failure at the first, the Parquet file or the heat map leaves none of them."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("the user's")
    disk = DiskFullInOut(at)
    monkeypatch.setattr(regensus.atomic, "atomic_write_bytes", disk)
    code, stdout, err = run(capsys, *grid, "--out", out)
    assert (code, stdout) == (1, "")
    assert err.startswith(f"regensus: error: --out = {str(out)!r}: must be writable (No space "
                          f"left on device writing {disk.names[at - 1]}); nothing was written")
    assert len(err.splitlines()) == 1
    assert disk.names == ["sweep.json", "sweep.csv", "sweep.parquet", "sweep_heatmap.png"][:at]
    left = sorted(os.listdir(out))
    pieces = [n for n in left if n.startswith(".regensus-pieces-")]  # kept for the next run
    assert [n for n in left if n not in pieces] == ["keep.txt"]  # no file, no staging


def test_resume_after_an_interruption_gives_the_same_table(tmp_path, monkeypatch, capsys):
    assert run(capsys, *GRID3, "--quiet", "--out", tmp_path / "whole")[0] == 0
    real, calls = pieces_module.RunPieces.save, []

    def interrupted(self, r, value):  # Ctrl-C as the fifth design comes in
        calls.append(r)
        if len(calls) == 5:
            raise KeyboardInterrupt
        return real(self, r, value)

    monkeypatch.setattr(pieces_module.RunPieces, "save", interrupted)
    out, where = tmp_path / "o", tmp_path / "p"
    code, stdout, err = run(capsys, *GRID3, "--quiet", "--out", out, "--resume", where)
    assert (code, stdout) == (130, "")
    # The pieces are designs (the baseline is the last), not road realizations.
    assert err.startswith("regensus: interrupted: 4 of 13 designs saved in ") and f"--resume {where}" in err
    assert not out.exists()
    monkeypatch.setattr(pieces_module.RunPieces, "save", real)
    assert run(capsys, *GRID3, "--quiet", "--out", out, "--resume", where)[0] == 0
    assert len(calls) == 5  # the four saved designs were not evaluated again
    whole = (tmp_path / "whole" / "sweep.csv").read_text().splitlines()
    again = (out / "sweep.csv").read_text().splitlines()
    assert [x for x in again if not x.startswith("#")] == [x for x in whole if not x.startswith("#")]
    assert not where.exists()


def test_rerun_of_the_table(capsys, tmp_path):
    assert run(capsys, *GRID3, "--quiet", "--out", tmp_path)[0] == 0
    code, out, err = run(capsys, "rerun", tmp_path / "sweep.csv")
    assert (code, err) == (0, "")
    assert out.startswith("same numbers: ") and "in sweep.csv match" in out


@pytest.mark.parametrize("args, message", [
    (("--vary", f"{R}=1:100:5", "--sine", *ROAD), "scenario = random and sine: must be exactly one of"),
    (("--vary", f"{R}=1:100:5"), "scenario = (none): must be exactly one of"),
    (("--vary", f"{R}=1:2:3", "--sine", "--cycle", "NEDC", "--speed", "3"), "scenario = sine and cycle"),
    (("--vary", "harvester.load_resistnce_ohm=1:100:5", *ROAD), "did you mean 'harvester.load_resistance_ohm'?"),
    (("--vary", f"{R}=1:100:0", *ROAD), "must have N >= 1 points (N = 0 gives none)"),
    (("--vary", f"{R}=nan,1", *ROAD), "must hold finite numbers ('nan' is not)"),
    (("--vary", f"{R}=1:100:1000000000", *ROAD), "must have at most 100000 points"),
    (("--vary", f"{R}=1,2,3,4", "--vary", f"{C}=1:1000:20000", "--vary", f"vehicle.body_mass_kg=1e3:2e3:20000", *ROAD),
     "designs = 1600000000: must be at most "),
    (("--vary", f"{R}=1:1e300:3", "--vary", f"{R}=1,2", *ROAD), "must vary a parameter once"),
    (("--vary", f"{R}=1:2:3", "--road-class", "C", "--speed", "1e300"), "speed_m_per_s = 1e+300: must lie in [0, 150] m/s"),
    (("--vary", f"{R}=1:2:3", *ROAD, "--realizations", "4"), "--realizations = 4: must be given only with --cycle"),
    (("--vary", f"{R}=1:2:3", "--road-class", "C"), "--speed = (not given): must be given"),
    (("--vary", f"{R}=1:2:3", "--cycle", "NEDC"), "--road-class = (not given): must be given with --cycle"),
    (("--vary", f"{R}=0,1e-300", *ROAD), "must leave at least one valid design"),
    (("--vary", f"{R}=1:2:3", "--set", f"{R}=3", *ROAD), "must vary a parameter not also given to --set"),
    ((*ROAD,), "--vary = (not given): must be given at least once"),
    (("--vary", "harvester.transmission=1:2:3", *ROAD),
     "--vary = 'harvester.transmission': must name a numeric parameter (harvester.transmission "
     "is a word: give it with --set harvester.transmission=... and vary numbers only)"),
    (("--vary", f"{R}=1:100:log", *ROAD), "must give the number of points N before :log"),
    (("--vary", f"{R}=1:2:1e12", *ROAD), "must have at most 100000 points (N = 1000000000000)"),
    (("--cycle", "NEDC", "--road-class", "C", "--realizations", "1000000000", "--vary",
      f"{R}=5:20:3"), "realizations = 1000000000: must be at most "),
])
def test_bad_input_is_one_line_before_any_work(capsys, tmp_path, args, message):
    out = tmp_path / "out"
    code, stdout, err = run(capsys, "sweep", "--model", "quarter", *args, "--out", out)
    assert (code, stdout) == (2, "")
    assert err.startswith("regensus: error: ") and message in err, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()  # refused before anything was made

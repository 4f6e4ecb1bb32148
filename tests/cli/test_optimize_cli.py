"""``regensus optimize``: the optimum keeps its constraints and is no worse than the best
point of a sweep over the same ranges; its baseline is the single-run command's; the front
of two objectives is non-dominated and its files agree; bad input is one line."""

from __future__ import annotations

import json
import os

import pandas as pd
import pytest

import regensus.atomic
from cli_helpers import DiskFullAt, run, run_json
from regensus.solvers.merit import FLAT_NAMES

R = "harvester.load_resistance_ohm"
C = "vehicle.shock_damping_n_s_per_m"
ROAD = ("--road-class", "C", "--speed", "20")
VARY = ("--vary", f"{R}=1:100:log", "--vary", f"{C}=200:900")  # bounds
A_W = "weighted_acceleration_rms_m_per_s2"
P = "harvested_power_w"
OPT = ("optimize", "--model", "quarter", *VARY, *ROAD, "--workers", "1", "--quiet")


def test_constrained_optimum_beats_the_sweep_and_keeps_its_constraints(capsys, tmp_path):
    # More power at a bounded a_w and tyre load ratio: the constraints bind (less damping
    # harvests more but shakes the body and the tyre; bounded by the baseline's own tyre
    # load ratio, the optimum is the baseline itself, so a number a little above it).
    limit, ratio = 0.9, 0.25
    constraints = ("--constraint", f"tyre_load_ratio_max<={ratio}", "--constraint",
                   f"{A_W}<={limit}")
    data = run_json(capsys, *OPT, "--objective", f"max:{P}", *constraints,
                    "--max-evaluations", "150")
    best, base = data["best"]["figures"], data["baseline"]["figures"]
    assert data["constraints_met"] is True and data["evaluations"] <= 150
    assert best["tyre_load_ratio_max"] <= ratio and best[A_W] <= limit
    assert set(data["best"]["parameters"]) == {R, C}
    assert 1 <= data["best"]["parameters"][R] <= 100 and 200 <= data["best"]["parameters"][C] <= 900
    # The same ranges swept on a grid: the optimum is no worse than its best feasible point.
    # (A third key of one value: the same designs, only the scatter plot to draw.)
    assert run(capsys, "sweep", "--model", "quarter", "--vary", f"{R}=1:100:9:log", "--vary",
               f"{C}=200:900:8", "--vary", "vehicle.wheel_mass_kg=40", *ROAD, "--workers", "1",
               "--out", tmp_path)[0] == 0
    table = pd.read_csv(tmp_path / "sweep.csv", comment="#")
    feasible = table[(table[A_W] <= limit) & (table["tyre_load_ratio_max"] <= ratio)][P]
    assert len(feasible) > 1 and best[P] >= feasible.max()
    assert best[P] > base[P]  # and it found something better than the paper's RSA


def test_baseline_is_the_single_run_and_the_run_is_reproducible(capsys, tmp_path):
    args = (*OPT, "--objective", f"min:{A_W}", "--max-evaluations", "30", "--seed", "7")
    code, out, err = run(capsys, *args, "--out", tmp_path)
    # 30 evaluations stop the search before it settles: that warning, and no other line.
    assert code == 0 and [_budget(line) for line in err.splitlines()] == [True]
    assert out.splitlines()[-1] == f"wrote optimize.json to {tmp_path}"
    data = json.loads((tmp_path / "optimize.json").read_text())
    assert data.pop("provenance")["command"] == "optimize"
    road = run_json(capsys, "road", "--model", "quarter", *ROAD)
    assert data["baseline"]["figures"][P] == road["quarter"]["energy_flow_w"]["harvested"]
    assert data["baseline"]["figures"][A_W] == road["quarter"]["comfort"][A_W]
    assert set(data["best"]["figures"]) == set(FLAT_NAMES) - {
        "pitch_acceleration_rms_rad_per_s2", "roll_acceleration_rms_rad_per_s2"}
    assert data["best"]["figures"][A_W] <= data["baseline"]["figures"][A_W]
    assert (data["seed"], data["objectives"], data["constraints"]) == (7, [f"min:{A_W}"], [])
    # the same command (seeded) repeats every number: rerun checks them all
    code, out, err = run(capsys, "rerun", tmp_path / "optimize.json")
    assert (code, err) == (0, "") and "in optimize.json match" in out


def test_two_objectives_give_a_non_dominated_front_in_its_files(capsys, tmp_path):
    data = run_json(capsys, "optimize", "--model", "quarter", "--vary", f"{C}=100:1000:3",
                    *ROAD, "--workers", "1", "--objective", f"max:{P}", "--objective",
                    f"min:{A_W}", "--max-evaluations", "81", "--out", tmp_path)
    front = data["front"]
    assert len(front) >= 3
    points = [(p["figures"][P], p["figures"][A_W]) for p in front]
    for i, (p, a) in enumerate(points):  # nothing on the front dominates another
        assert not any(q >= p and b <= a and (q > p or b < a)
                       for j, (q, b) in enumerate(points) if j != i)
    assert data["best"]["figures"][P] == max(p for p, _ in points)
    table = pd.read_csv(tmp_path / "optimize_front.csv", comment="#")
    assert list(table.columns) == ["model", C, *FLAT_NAMES]
    assert sorted(zip(table[P], table[A_W])) == sorted(points)
    assert sorted(table[C]) == sorted(p["parameters"][C] for p in front)
    assert sorted(os.listdir(tmp_path)) == ["optimize.json", "optimize_front.csv",
                                            "optimize_front.png"]


def test_a_failed_write_leaves_nothing(capsys, tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()

    class InOut(DiskFullAt):
        def __call__(self, path, data):
            if ".regensus-staging-" not in str(path):
                return self.real(path, data)  # the pieces saved on the way
            return super().__call__(path, data)

    monkeypatch.setattr(regensus.atomic, "atomic_write_bytes", InOut(2))
    code, stdout, err = run(capsys, "optimize", "--model", "quarter", "--vary", f"{C}=100:1000:3",
                            *ROAD, "--workers", "1", "--objective", f"max:{P}", "--objective",
                            f"min:{A_W}", "--max-evaluations", "41", "--out", out)
    assert (code, stdout) == (1, "")
    assert "No space left on device writing optimize_front.csv); nothing was written" in err
    assert [n for n in os.listdir(out) if not n.startswith(".regensus-pieces-")] == []


@pytest.mark.parametrize("args, message", [
    (("--model", "all", *VARY, "--objective", f"max:{P}", *ROAD),
     "--model = 'all': must be one model (quarter, half or full)"),
    (("--model", "quarter", *VARY, "--objective", "max:harvested_pwr", *ROAD),
     "harvested_power_w, road_input_power_w,"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--constraint",
      "tyre_load<=baseline", *ROAD), "stroke_exceedance_max"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--constraint",
      f"{A_W}<=nan", *ROAD), "--constraint"),
    (("--model", "quarter", "--vary", "harvester.gear_ration=1:30:3", "--objective", f"max:{P}",
      *ROAD), "did you mean 'harvester.gear_ratio'?"),
    (("--model", "quarter", *VARY, *ROAD), "--objective = []: must be given once"),
    (("--model", "quarter", *VARY, *ROAD, *(["--objective", f"max:{P}"] * 3)),
     "must be given once (one optimum) or twice"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--sine", *ROAD),
     "scenario = random and sine"),
    (("--model", "quarter", *VARY, "--objective", "max:pitch_acceleration_rms_rad_per_s2", *ROAD),
     "must name a figure the quarter model has"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--max-evaluations", "0", *ROAD),
     "max_evaluations = 0"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--max-evaluations", "1000000000000",
      *ROAD), "max_evaluations = 1000000000000: must be at most"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--constraint",
      "pitch_acceleration_rms_rad_per_s2<=baseline", *ROAD),
     "--constraint = 'pitch_acceleration_rms_rad_per_s2<=baseline': must name a figure the "
     "quarter model has"),
    (("--model", "quarter", "--vary", f"{R}=1,2,5", "--objective", f"max:{P}", *ROAD),
     f"--vary = '{R}=1,2,5': must be a range LOW:HIGH[:log] for the optimizer (its bounds; "
     "a list of values is for regensus sweep)"),
    (("--model", "quarter", "--vary", "harvester.transmission=1:2", "--objective", f"max:{P}",
      *ROAD), "--vary = 'harvester.transmission': must name a numeric parameter"),
    (("--model", "quarter", "--vary", f"{R}=1e-300:1e300:log", "--objective", f"max:{P}",
      *ROAD), "must have bounds inside the valid range [0.001, 1e+06] ohm"),
    (("--model", "quarter", "--vary", f"{R}=1:20", "--set", f"{R}=5", "--objective", f"max:{P}",
      *ROAD), "must vary a parameter not also given to --set"),
    (("--model", "quarter", *VARY, "--objective", f"max:{P}", "--objective", f"min:{P}", *ROAD),
     "must name two different figures"),
    (("--model", "quarter", "--cycle", "NEDC", "--road-class", "C", "--realizations",
      "1000000000", "--vary", f"{R}=5:20", "--objective", f"max:{P}"),
     "realizations = 1000000000: must be at most "),
])
def test_bad_input_is_one_line(capsys, tmp_path, args, message):
    code, stdout, err = run(capsys, "optimize", *args, "--out", tmp_path / "out")
    assert (code, stdout) == (2, "")
    assert err.startswith("regensus: error: ") and message in err, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    # Refused before any work: nothing written, not even the --out directory (a figure the
    # model lacks was once found at the baseline, after its piece was saved in --out).
    assert not (tmp_path / "out").exists()


def test_a_sweeps_n_is_accepted_with_a_warning_and_changes_nothing(capsys):
    base = ("optimize", "--model", "quarter", *ROAD, "--workers", "1", "--objective",
            f"max:{P}", "--max-evaluations", "25", "--json")
    plain = run_json(capsys, *base, "--vary", f"{R}=1:100:log")
    code, stdout, err = run(capsys, *base[:-1], "--vary", f"{R}=1:100:7:log")
    assert code == 0
    lines = [line for line in err.splitlines() if not _budget(line)]
    assert lines == [f"regensus: warning: --vary {R}=1:100:7:log: N = 7 is not used "
                     f"by the optimizer (it searches between 1.0 and 100.0 at "
                     f"points of its own)"]
    gridded = run_json(capsys, *base, "--vary", f"{R}=1:100:7:log")
    assert ([w for w in gridded["warnings"] if not _budget(w)]
            == [lines[0].removeprefix("regensus: warning: ")])
    assert [w for w in plain["warnings"] if not _budget(w)] == []
    assert gridded["best"] == plain["best"] and gridded["varied"] == plain["varied"]


def test_help_says_what_the_seed_seeds_and_what_resume_saves(capsys):
    text = {c: " ".join(run(capsys, c, "--help")[1].split()) for c in ("sweep", "optimize", "cycle")}
    assert "--vary SECTION.KEY=LOW:HIGH[:log]" in text["optimize"]
    assert "--seed INTEGER Seed of the optimizer, on every scenario, and for --cycle of the roads" in text["optimize"]
    assert "--seed INTEGER Cycle: seed of the roads" in text["sweep"]
    assert "Save each finished design in DIR" in text["sweep"]
    assert "Save each finished evaluation" in text["optimize"]
    assert "road realizations" not in text["optimize"].split("--resume")[1]
    assert "Save finished road realizations in DIR" in text["cycle"]  # unchanged there


def _budget(line: str) -> bool:
    """Whether a warning line is the one of a budget that ran out (25 or 30 evaluations
    stop these searches early, which they say)."""
    return "ran out before the search settled" in line

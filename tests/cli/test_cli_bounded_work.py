"""Every command sizes its work first: a request beyond the work limits is one error line,
exit code 2, nothing printed on stdout and nothing written into --out, before any road is
generated, any wheel input sampled, any model simulated or any figure made (those are made to
fail here, so a refusal that came late would show as another error)."""

from __future__ import annotations

import re

import pytest

import regensus
import regensus.output.figures
import regensus.output.reproduce
from cli_helpers import run
from regensus.errors import InputError
from regensus.excitation import profiles
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.studies import drive as drive_module


class _WorkStarted(Exception):
    pass


@pytest.fixture
def no_work(monkeypatch):
    def forbidden(*args, **kwargs):
        raise _WorkStarted("the work started before the refusal")

    monkeypatch.setattr(TimeDomainSimulator, "__init__", forbidden)
    monkeypatch.setattr(TimeDomainSimulator, "run", forbidden)
    monkeypatch.setattr(profiles, "generate_road", forbidden)
    monkeypatch.setattr(drive_module, "generate_road", forbidden)
    monkeypatch.setattr(drive_module, "DriveSampler", forbidden)
    monkeypatch.setattr(regensus.output.figures, "make_figure", forbidden)
    monkeypatch.setattr(regensus.output.reproduce, "make_figure", forbidden)


def files_under(path):
    return sorted(p for p in path.rglob("*") if p.is_file()) if path.exists() else []


BILLION = "1000000000"
MANY_SPEEDS = ",".join(f"{v:.2f}" for v in [1.0 + 0.01 * k for k in range(2900)])


@pytest.mark.parametrize("args,rule", [
    (["road", "--realizations", BILLION],
     r"realizations = 1000000000: must be at most \d+ for this request \(1e9 realizations of 3 "
     r"runs, .* samples, about .* years on \d workers?, .*; the limits are 2e10 samples, .*\)"),
    (["cycle", "--realizations", BILLION],
     r"realizations = 1000000000: must be at most \d+ for this request \(.*\)"),
    (["figure", "7", "17", "--realizations", BILLION],
     r"realizations = 1000000000: must be at most \d+ for this request \(1e9 realizations of 9 "
     r"runs, 9,165,609 time samples .*\)"),
    (["reproduce", "--realizations", BILLION],
     r"realizations = 1000000000: must be at most \d+ for this request \(.*\)"),
    (["road", "--realizations", "2", "--duration", "1e12"],
     r"duration_s = 1e\+12 at step_s = 0.001, samples = \d+: must be at most 3e\+07 .*"),
    (["road", "--realizations", "2", "--step", "1e-9"],
     r"duration_s = 60 at step_s = 1e-09, samples = \d+: must be at most 3e\+07 .*"),
    (["road", "--realizations", "2", "--duration", "25000"],
     r"duration_s = 25000.0: must be shorter for this request \(2 realizations of .* time "
     r"samples need about .* GiB of memory .*\): duration_s <= \d+ would fit"),
    (["road", "--realizations", "2", "--n-min", "1e-6"],
     r"n_min_cycles_per_m = 1e-06: must be >= [\d.e-]+ for this request \(the road's FFT grid "
     r"of 1,000,000,000 points is too large: .*\)"),
    (["cycle", "--realizations", "2", "--step", "1e-5"],
     r"cycle 'NEDC' at step_s = 1e-05, samples = \d+: must be at most 3e\+07 .*"),
    (["sine", "--speeds", "1,150", "--wavelength", "0.01"],
     r"--speeds = 150.0: must be <= [\d.]+ m/s at --wavelength 0.01 for the time method "
     r"\(its run would be [\d,]+ time samples, at most 30,000,000 fit; --wavelength >= [\d.]+ "
     r"fits at 150 m/s\), or --method frequency \(exact, simulates nothing\)"),
    (["sine", "--speeds", MANY_SPEEDS, "--wavelength", "0.01"],
     r"--speeds = \[1.0, 1.01, 1.02, ..., 29.99\] \(2900 speeds\): must need at most 2e10 "
     r"simulated samples and 4 GiB of memory for the time method \(these 8700 model-speed "
     r"cases are .*\): the first \d+ speeds \[1.0, 1.01, 1.02, ..., [\d.]+\] \(\d+ speeds\) "
     r"fit; or --method frequency \(exact, simulates nothing\)"),
    (["sine", "--speeds", "1e-300"],
     r"--speeds = 1e-300: must be >= [\d.]+ m/s at --wavelength 1 for the time method \(its "
     r"run would be 2e\+304 time samples, at most 30,000,000 fit\), or --method frequency "
     r"\(exact, simulates nothing\)"),
    (["sine", "--speeds", "60,60.5", "--wavelength", "0.01"],
     r"--speeds = \[60.0, 60.5\]: must need .* not even the first speed fits: --speeds <= "
     r"[\d.]+ m/s fit at --wavelength 0.01, or --wavelength >= [\d.]+ fits at 60 m/s; or "
     r"--method frequency \(exact, simulates nothing\)"),
], ids=["road-realizations", "cycle-realizations", "figure-17", "reproduce", "road-duration",
        "road-step", "road-memory", "road-band", "cycle-step", "sine-case", "sine-speeds", "sine-crawl",
        "sine-memory"])
def test_a_request_beyond_the_limits_is_one_line_before_any_work(tmp_path, capsys, no_work,
                                                                 args, rule):
    out = tmp_path / "out"
    code, stdout, err = run(capsys, *args, "--out", str(out))
    assert code == 2, err
    assert stdout == ""
    assert len(err.splitlines()) == 1, err
    assert re.fullmatch(f"regensus: error: {rule}\n", err), err
    assert files_under(tmp_path) == []
    assert not out.exists()  # not even an empty --out directory


def test_realizations_beyond_the_limits_do_not_stop_figures_that_use_none(tmp_path, capsys):
    # Only Fig. 17 simulates road realizations: Fig. 9 is made whatever --realizations says.
    code, _, err = run(capsys, "figure", "9", "--realizations", BILLION, "--out", str(tmp_path))
    assert code == 0, err
    assert (tmp_path / "fig09.csv").is_file()


def test_python_reproduce_refuses_before_making_its_directory(tmp_path, no_work):
    out = tmp_path / "results"
    with pytest.raises(InputError, match=r"^realizations = 5000: must be at most \d+ for this "):
        regensus.reproduce(out, realizations=5000)
    assert not out.exists()


def test_the_largest_realizations_named_are_accepted(capsys, monkeypatch):
    """The count a refusal names passes the same command's check; one more does not."""
    _, _, err = run(capsys, "cycle", "--realizations", BILLION, "--quiet")
    largest = int(re.search(r"must be at most (\d+)", err).group(1))
    checked = []

    def stop(self, monte_carlo):
        checked.append(original(self, monte_carlo).realizations)
        raise _WorkStarted

    original = drive_module.DriveSetup.check_work
    monkeypatch.setattr(drive_module.DriveSetup, "check_work", stop)
    with pytest.raises(_WorkStarted):
        run(capsys, "cycle", "--realizations", str(largest), "--quiet")
    assert checked == [largest]
    monkeypatch.setattr(drive_module.DriveSetup, "check_work", original)
    code, _, err = run(capsys, "cycle", "--realizations", str(largest + 1), "--quiet")
    assert code == 2 and f"realizations = {largest + 1}: must be at most {largest} " in err

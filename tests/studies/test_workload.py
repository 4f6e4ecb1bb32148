"""Tests of regensus.studies.workload: the work estimate of a request and its refusal.

The estimate counts what a run really simulates (compared with the samples the simulator is
given and the FFT sizes the road generator uses); its memory bounds the peak tracemalloc
measures; and every refusal names a smaller request that passes the check, where a slightly
larger one does not. Limits are lowered (monkeypatched) where a real-size case would be slow.
"""

from __future__ import annotations

import re
import tracemalloc

import numpy as np
import pytest
import scipy.fft

from regensus import limits
from regensus.errors import InputError
from regensus.excitation.cycles import DrivingCycle
from regensus.excitation.sine_road import SineRoad
from regensus.parameters import ParameterSet
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.studies import drive as drive_module
from regensus.studies import workload
from regensus.studies.cycle import PAPER_DRIVES, PAPER_ROADS, cycle_study
from regensus.studies.drive import DriveSetup, build_models
from regensus.studies.run_length import transient_time_s
from regensus.studies.road import road_study
from regensus.studies.sine import sine_speed_study, sine_time_work
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

PARAMS = ParameterSet()
STOP_GO = DrivingCycle("stop-go", [5.0, 8.0, 12.0, 20.0, 24.0, 30.0, 33.0, 40.0],
                       [0.0, 0.0, 8.0, 12.0, 0.0, 0.0, 6.0, 0.0])
MIB = 2**20


def setup(names=("quarter",), road=RoadSpec(), drives=(DriveSpec(speed_m_per_s=20.0),)):
    return DriveSetup(road, list(drives), build_models(names, PARAMS), PARAMS)


def refusal(call) -> str:
    with pytest.raises(InputError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    return message


def number_after(pattern: str, message: str) -> float:
    match = re.search(pattern, message)
    assert match, message
    return float(match.group(1))


@pytest.fixture
def simulated(monkeypatch):
    """Time samples of every simulator run and FFT size of every generated road."""
    seen = {"samples": [], "fft": []}
    run, irfft = TimeDomainSimulator.run, scipy.fft.irfft

    def counting_run(self, inputs, *args, **kwargs):
        seen["samples"].append(int(np.shape(inputs.time_s)[0]))
        return run(self, inputs, *args, **kwargs)

    def counting_irfft(x, n=None, axis=-1, **kwargs):
        seen["fft"].append((n, x.shape[0]))
        return irfft(x, n=n, axis=axis, **kwargs)

    monkeypatch.setattr(TimeDomainSimulator, "run", counting_run)
    monkeypatch.setattr(scipy.fft, "irfft", counting_irfft)
    return seen


# --- the estimate is what runs ---------------------------------------------------------------

@pytest.mark.parametrize("tracks", [1, 2])
def test_road_estimate_counts_the_samples_and_road_points_simulated(simulated, tracks):
    road, drive = RoadSpec(tracks=tracks), DriveSpec(speed_m_per_s=15.0, duration_s=5.0)
    runs = MonteCarloSpec(3, workers=1)
    road_study(road, drive, runs, models=("quarter", "half"))
    work = setup(("quarter", "half"), road, [drive]).work(3, 1)
    assert work.runs == len(simulated["samples"]) == 6
    assert sum(work.run_samples) * work.realizations == sum(simulated["samples"])
    # One FFT per realization, of elevation and slope of each track.
    assert simulated["fft"] == [(work.road_points // tracks, 2 * tracks)] * 3
    assert work.total_samples == sum(simulated["samples"]) + 3 * work.road_points


def test_cycle_estimate_counts_every_cycle_and_model(simulated):
    drives = [DriveSpec(cycle=STOP_GO), DriveSpec(cycle="HWFET")]
    study = cycle_study(RoadSpec(), [DriveSpec(cycle=STOP_GO)], MonteCarloSpec(2, workers=1),
                        models=("quarter", "half"))
    assert study.realizations == 2
    work = setup(("quarter", "half"), drives=[DriveSpec(cycle=STOP_GO)]).work(2, 1)
    assert sum(work.run_samples) * 2 == sum(simulated["samples"])
    # Two cycles: each cycle's grid for each model, the road sized by the longer.
    both = setup(("quarter", "half"), drives=drives)
    work = both.work(5, 1)
    assert work.run_samples == tuple(d.time_s.size for d in both.drives for _ in range(2))
    assert work.runs == 20


def test_sine_estimate_counts_the_samples_simulated(simulated):
    speeds, names = [3.0, 17.0], ("quarter", "half")
    calls = []
    sine_speed_study(names, speeds, wavelength_m=2.0, progress=lambda d, t: calls.append(d))
    # The progress counts the samples simulated, case by case.
    assert np.diff(calls).tolist() == simulated["samples"]
    models = build_models(names, PARAMS)
    work = sine_time_work(models, SineRoad(0.03, 2.0), speeds,
                          [transient_time_s(m, 1e-6) for m in models])
    assert list(work.run_samples) == simulated["samples"]


# --- memory ----------------------------------------------------------------------------------

@pytest.mark.parametrize("names,road,drive", [
    (("quarter",), RoadSpec(), DriveSpec(speed_m_per_s=20.0, duration_s=400.0)),
    (("quarter", "half"), RoadSpec(tracks=2), DriveSpec(speed_m_per_s=20.0, duration_s=150.0)),
    (("half",), RoadSpec(n_min_cycles_per_m=5e-4), DriveSpec(speed_m_per_s=20.0, duration_s=5.0)),
], ids=["long-drive", "two-models-two-tracks", "large-road-fft"])
def test_memory_estimate_bounds_the_measured_peak(names, road, drive):
    """The estimate is above tracemalloc's peak of a run in one process; without the fixed
    allowance per process, its large arrays are within 0.9 to 1.7 times that peak."""
    tracemalloc.start()
    try:
        drive_setup = setup(names, road, [drive])
        drive_setup.monte_carlo(lambda run: (run.mean_total_power_w,), MonteCarloSpec(2, workers=1))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    estimate = drive_setup.work(2, 1).peak_memory_bytes
    assert estimate > peak
    arrays = estimate - 2 * workload.BYTES_PER_PROCESS
    assert 0.9 * peak < arrays < 1.7 * peak


def test_memory_grows_with_workers_and_realizations():
    one = setup().work(10, 1)
    assert setup().work(10, 4).peak_memory_bytes > 3 * one.peak_memory_bytes / 2
    more = setup().work(10_000, 1).peak_memory_bytes - one.peak_memory_bytes
    assert more == 9990 * (workload.BYTES_PER_REALIZATION + 16 * 2)
    # No more workers than realizations.
    assert setup().work(2, 8).workers == 2


# --- refusals and what fits ------------------------------------------------------------------

def test_too_many_realizations_names_the_largest_that_fits():
    paper = DriveSetup(PAPER_ROADS[0], PAPER_DRIVES, build_models(("quarter", "half", "full"),
                                                                 PARAMS), PARAMS)
    message = refusal(lambda: paper.check_work(MonteCarloSpec(10**9)))
    assert re.fullmatch(r"realizations = 1000000000: must be at most \d+ for this request "
                        r"\(1e9 realizations of 9 runs, 9,165,609 time samples and [\d,]+ road "
                        r"points each, are 9.5e15 samples, about .*; the limits are 2e10 "
                        r"samples, about .* and 4 GiB of memory\)", message), message
    largest = int(number_after(r"at most (\d+)", message))
    assert paper.check_work(MonteCarloSpec(largest)).total_samples <= limits.MAX_TOTAL_SAMPLES
    refusal(lambda: paper.check_work(MonteCarloSpec(largest + 1)))
    # The paper's own run, 100 realizations, is far inside.
    assert paper.check_work(MonteCarloSpec(100)).fits


def test_realizations_bound_by_memory(monkeypatch):
    """A short drive, many realizations: what they keep sets the bound."""
    monkeypatch.setattr(workload, "MAX_MEMORY_BYTES", 400 * MIB)
    short = setup(drives=[DriveSpec(speed_m_per_s=20.0, duration_s=5.0)])
    message = refusal(lambda: short.check_work(MonteCarloSpec(10**7, workers=1)))
    largest = int(number_after(r"^realizations = 10000000: must be at most (\d+)", message))
    short.check_work(MonteCarloSpec(largest, workers=1))
    refusal(lambda: short.check_work(MonteCarloSpec(largest + 1, workers=1)))


def test_too_many_workers_names_the_most_that_fit(monkeypatch):
    monkeypatch.setattr(workload, "MAX_MEMORY_BYTES", 700 * MIB)
    long = setup(drives=[DriveSpec(speed_m_per_s=20.0, duration_s=600.0)])
    message = refusal(lambda: long.check_work(MonteCarloSpec(20, workers=8)))
    most = int(number_after(r"^workers = 8: must be at most (\d) for this request", message))
    assert 1 <= most < 8
    assert long.check_work(MonteCarloSpec(20, workers=most)).workers == most
    refusal(lambda: long.check_work(MonteCarloSpec(20, workers=most + 1)))


def test_default_workers_are_cut_to_those_that_fit(monkeypatch):
    monkeypatch.setattr(workload, "MAX_MEMORY_BYTES", 700 * MIB)
    monkeypatch.setattr(drive_module, "default_workers", lambda: 8)
    long = setup(drives=[DriveSpec(speed_m_per_s=20.0, duration_s=600.0)])
    work = long.check_work(MonteCarloSpec(20))
    assert 1 <= work.workers < 8
    assert not long.work(20, work.workers + 1).fits


def test_a_drive_too_long_for_two_realizations_names_a_duration_that_fits(monkeypatch):
    monkeypatch.setattr(workload, "MAX_MEMORY_BYTES", 300 * MIB)
    drive = DriveSpec(speed_m_per_s=20.0, duration_s=3000.0)
    message = refusal(lambda: setup(drives=[drive]).check_work(MonteCarloSpec(2)))
    assert message.startswith("duration_s = 3000.0: must be shorter for this request (2 "
                              "realizations of ")
    longest = number_after(r"duration_s <= ([\d.e+-]+)", message)
    setup(drives=[DriveSpec(speed_m_per_s=20.0, duration_s=longest)]).check_work(
        MonteCarloSpec(2))
    refusal(lambda: setup(drives=[DriveSpec(speed_m_per_s=20.0, duration_s=1.02 * longest)])
            .check_work(MonteCarloSpec(2)))


def test_cycles_too_long_for_two_realizations_name_a_step_that_fits(monkeypatch):
    monkeypatch.setattr(workload, "MAX_MEMORY_BYTES", 300 * MIB)
    names = ("quarter", "full")
    message = refusal(lambda: setup(names, drives=[DriveSpec(cycle="HWFET")]).check_work(
        MonteCarloSpec(2)))
    assert message.startswith("step_s = 0.00125: must be coarser for this request")
    step = number_after(r"step_s >= ([\d.e+-]+)", message)
    setup(names, drives=[DriveSpec(cycle="HWFET", step_s=step)]).check_work(MonteCarloSpec(2))
    refusal(lambda: setup(names, drives=[DriveSpec(cycle="HWFET", step_s=0.98 * step)])
            .check_work(MonteCarloSpec(2)))


def test_a_road_grid_too_large_names_the_band_edge_that_fits(monkeypatch):
    monkeypatch.setattr(workload, "MAX_MEMORY_BYTES", 300 * MIB)
    drive = DriveSpec(speed_m_per_s=20.0, duration_s=5.0)
    message = refusal(lambda: setup(road=RoadSpec(n_min_cycles_per_m=1e-5), drives=[drive])
                      .check_work(MonteCarloSpec(2)))
    least = number_after(r"^n_min_cycles_per_m = 1e-05: must be >= ([\d.e+-]+) for this "
                         r"request \(the road's FFT grid of 100,000,000 points", message)
    setup(road=RoadSpec(n_min_cycles_per_m=least), drives=[drive]).check_work(MonteCarloSpec(2))
    refusal(lambda: setup(road=RoadSpec(n_min_cycles_per_m=0.98 * least), drives=[drive])
            .check_work(MonteCarloSpec(2)))


def test_the_refusal_comes_before_any_road_or_simulation(monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("work started")

    monkeypatch.setattr(TimeDomainSimulator, "__init__", forbidden)
    monkeypatch.setattr(drive_module, "generate_road", forbidden)
    monkeypatch.setattr(drive_module, "DriveSampler", forbidden)
    message = refusal(lambda: road_study(monte_carlo=MonteCarloSpec(10**9)))
    assert message.startswith("realizations = 1000000000: must be at most ")
    message = refusal(lambda: cycle_study(monte_carlo=MonteCarloSpec(10**9)))
    assert message.startswith("realizations = 1000000000: must be at most ")


# --- the sine study --------------------------------------------------------------------------

def test_sine_names_the_first_speeds_that_fit(monkeypatch):
    monkeypatch.setattr(workload, "MAX_TOTAL_SAMPLES", 500_000)
    speeds = [1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
    models = build_models(("quarter", "full"), PARAMS)
    road, settle = SineRoad(0.03, 1.0), [transient_time_s(m, 1e-6) for m in models]
    message = refusal(lambda: sine_speed_study(("quarter", "full"), speeds))
    assert message.startswith("speeds_m_per_s = [1.0, 5.0, 10.0, ..., 30.0] (7 speeds): must "
                              "need at most 500,000 simulated samples")
    first = int(number_after(r"the first (\d+) speed", message))
    # The speeds that fit are named as well as counted.
    assert f"{first} speeds {speeds[:first]} fit" in message or first == 1
    assert sine_time_work(models, road, speeds[:first], settle).fits
    refusal(lambda: sine_time_work(models, road, speeds[:first + 1], settle))
    # The frequency method simulates nothing: the same speeds run.
    assert sine_speed_study(("quarter", "full"), speeds, method="frequency").method == "frequency"


def test_sine_refuses_a_case_too_long_before_simulating_any(monkeypatch):
    monkeypatch.setattr(TimeDomainSimulator, "run", lambda *a, **k: pytest.fail("simulated"))
    message = refusal(lambda: sine_speed_study("quarter", [1.0, 150.0], wavelength_m=0.01))
    assert message.startswith("speeds_m_per_s[1] = 150.0: must be <= ")


@pytest.mark.parametrize("speed,wavelength", [(1e-5, 1.0), (150.0, 0.01), (3e-5, 0.5)],
                         ids=["too-slow", "too-fast", "too-slow-short-road"])
def test_sine_case_too_long_names_a_speed_and_a_wavelength_that_fit(speed, wavelength):
    """The bounds a refusal names run (a count of 300 digits: tests/cli)."""
    models = build_models(("full",), PARAMS)
    settle = [transient_time_s(m, 1e-6) for m in models]
    message = refusal(lambda: sine_time_work(models, SineRoad(0.03, wavelength), [speed],
                                             settle))
    slow = speed < 1.0
    match = re.fullmatch(
        rf"speeds_m_per_s\[0\] = {speed!r}: must be {'>=' if slow else '<='} (\S+) m/s at "
        rf"wavelength_m = {wavelength:g} for the time method \(its run would be (\S+) time "
        rf"samples, at most 30,000,000 fit; wavelength_m {'<=' if slow else '>='} (\S+) fits "
        rf"at {speed:g} m/s\), or method = 'frequency' \(exact, simulates nothing\)", message)
    assert match, message
    bound, longest = float(match.group(1)), float(match.group(3))
    sine_time_work(models, SineRoad(0.03, wavelength), [bound], settle)
    sine_time_work(models, SineRoad(0.03, longest), [speed], settle)


def test_sine_study_where_no_speed_fits_names_what_would():
    # At 60 m/s on a 1 cm road a full-model run needs more memory than the limit.
    models = build_models(("quarter", "full"), PARAMS)
    settle = [transient_time_s(m, 1e-6) for m in models]
    speeds = [60.0, 60.5]
    message = refusal(lambda: sine_time_work(models, SineRoad(0.03, 0.01), speeds, settle))
    match = re.fullmatch(
        r"speeds_m_per_s = \[60.0, 60.5\]: must need at most 2e10 simulated samples and 4 GiB "
        r"of memory for the time method \(these 4 model-speed cases .*\): not even the first "
        r"speed fits: speeds_m_per_s <= (\S+) m/s fit at wavelength_m = 0.01, or wavelength_m "
        r">= (\S+) fits at 60 m/s; or method = 'frequency' \(exact, simulates nothing\)",
        message)
    assert match, message
    fastest, shortest = float(match.group(1)), float(match.group(2))
    assert sine_time_work(models, SineRoad(0.03, 0.01), [fastest], settle).fits
    assert sine_time_work(models, SineRoad(0.03, shortest), [60.0], settle).fits
    refusal(lambda: sine_time_work(models, SineRoad(0.03, 0.01), [fastest * 1.05], settle))


def test_speeds_text_shows_a_long_list_by_its_ends_and_count():
    assert workload.speeds_text([60.0, 60.5]) == "[60.0, 60.5]"
    many = [1.0 + 0.01 * k for k in range(2900)]
    assert workload.speeds_text(np.round(many, 2)) == "[1.0, 1.01, 1.02, ..., 29.99] (2900 speeds)"


def test_sine_speeds_are_bounded():
    speeds = np.full(limits.MAX_SPEEDS + 1, 10.0)
    message = refusal(lambda: sine_speed_study("quarter", speeds, method="frequency"))
    assert message == ("speeds_m_per_s = <ndarray of shape (100001,)>: must hold at most "
                       "100,000 speeds (it holds 100,001)")


# --- wording ---------------------------------------------------------------------------------

@pytest.mark.parametrize("seconds,text", [(40.0, "40 s"), (130.0, "2.2 min"), (5000.0, "83 min"),
                                          (6000.0, "1.7 h"), (9 * 86400.0, "9 days"),
                                          (3e9, "95 years")])
def test_durations_read_in_their_unit(seconds, text):
    assert workload.format_duration(seconds) == text


def test_the_fft_size_is_the_road_generators():
    # At least the road, at least 50 lines per n_min of band, then a fast size.
    assert workload.road_fft_points(100, 0.05, 0.011) == scipy.fft.next_fast_len(90910, real=True)
    assert workload.road_fft_points(10**6, 0.05, 0.011) == scipy.fft.next_fast_len(10**6 - 1,
                                                                                  real=True)

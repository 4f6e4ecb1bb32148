"""Peaks and grid resolution whatever the frequency grid (regensus.solvers.resonance).

A user's grid may step over every resonance (0 to 1e12 Hz in 11 points) or hold three
points around one: the peaks reported must still be the model's, found around the damped
natural frequencies of its modes, and the grid's inability to draw the curve is said.
"""

from __future__ import annotations

import numpy as np
import pytest

from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.modal import modal_analysis
from regensus.solvers.frequency import (frequency_grid, harmonic_response, main_power_peak,
                                        power_transmissibility)
from regensus.solvers.resonance import grid_resolution, resonance_samples, resonances

FINE = frequency_grid(0.0, 25.0, 25001)  # 1 mHz
ABSURD = [(0.0, 1e12, 11), (8.0, 9.0, 3), (0.0, 25.0, 2), (0.0, 25.0, 5), (0.0, 1e6, 2),
          (5.0, 1e4, 7), (0.5, 12.0, 4)]


@pytest.fixture(scope="module", params=MODEL_NAMES)
def model(request):
    return build_model(request.param)


@pytest.fixture(scope="module")
def fine(model):
    return power_transmissibility(model, FINE)


def total_at(model, f_hz):
    result = power_transmissibility(model, np.atleast_1d(f_hz), refine_peaks=False)
    return result.total_w_per_m2


@pytest.mark.parametrize("fmin,fmax,points", ABSURD)
def test_peaks_on_absurd_grids_are_those_of_the_fine_grid(model, fine, fmin, fmax, points):
    result = power_transmissibility(model, frequency_grid(fmin, fmax, points))
    expected = [p for p in fine.peaks if fmin <= p.frequency_hz <= min(fmax, 25.0)]
    assert len(result.peaks) == len(expected)
    for got, want in zip(result.peaks, expected):
        assert got.frequency_hz == pytest.approx(want.frequency_hz, abs=1e-4)
        assert got.total_w_per_m2 == pytest.approx(want.total_w_per_m2, rel=1e-7)
    if fmin <= fine.main_peak.frequency_hz <= fmax:
        assert result.main_peak.frequency_hz == pytest.approx(fine.main_peak.frequency_hz, abs=1e-4)


@pytest.mark.parametrize("fmin,fmax,points", ABSURD + [(0.0, 25.0, 2501)])
def test_every_reported_peak_is_a_local_maximum_of_the_response(model, fmin, fmax, points):
    result = power_transmissibility(model, frequency_grid(fmin, fmax, points))
    for peak in result.peaks:
        around = total_at(model, [peak.frequency_hz * (1 - 1e-4), peak.frequency_hz * (1 + 1e-4)])
        assert np.all(around < peak.total_w_per_m2)


def test_main_power_peak_is_the_main_peak(model, fine):
    peak = main_power_peak(model)
    assert peak.frequency_hz == pytest.approx(fine.main_peak.frequency_hz, abs=1e-4)
    assert peak.total_w_per_m2 == pytest.approx(fine.main_peak.total_w_per_m2, rel=1e-7)


def test_main_peak_lies_at_a_damped_natural_frequency(model, fine):
    # The power peaks come from the modes: each lies within a half-power width of one.
    for peak in fine.peaks:
        assert any(abs(peak.frequency_hz - r.damped_frequency_hz) < r.half_power_width_hz
                   for r in resonances(model))


def test_resonance_samples_resolve_each_mode(model):
    samples = resonance_samples(model, 0.0, 25.0)
    assert np.all(np.diff(samples) > 0) and samples[0] >= 0.0 and samples[-1] <= 25.0
    for r in resonances(model):
        if r.damped_frequency_hz < 25.0:
            near = samples[np.abs(samples - r.damped_frequency_hz) < r.half_power_width_hz / 2]
            assert near.size >= 4


def test_resonances_are_the_oscillatory_modes(model):
    modes = modal_analysis(model).oscillatory_modes
    assert [r.damped_frequency_hz for r in resonances(model)] == [m.damped_frequency_hz for m in modes]


def interpolation_error(model, fmin, fmax, points):
    """Largest error of the curve drawn through the grid, relative to the peak height."""
    grid = frequency_grid(fmin, fmax, points)
    fine_f = np.linspace(fmin, fmax, 20001)
    fine_total = total_at(model, fine_f)
    drawn = np.interp(fine_f, grid, total_at(model, grid))
    return float(np.max(np.abs(drawn - fine_total)) / np.max(fine_total))


def test_default_grid_resolves_the_curve(model):
    assert grid_resolution(model, frequency_grid()) is None
    assert interpolation_error(model, 0.0, 25.0, 2501) < 1e-2


@pytest.mark.parametrize("points", [2, 5, 40])
def test_a_coarse_grid_is_named_and_the_advised_one_draws_the_curve(model, points):
    coarse = grid_resolution(model, frequency_grid(0.0, 25.0, points))
    assert coarse is not None
    assert coarse.spacing_hz == pytest.approx(25.0 / (points - 1))
    assert interpolation_error(model, 0.0, 25.0, points) > 0.05  # the warning is deserved
    advised = frequency_grid(0.0, 25.0, coarse.needed_points)
    assert grid_resolution(model, advised) is None
    assert interpolation_error(model, 0.0, 25.0, coarse.needed_points) < 0.05
    assert f"{coarse.needed_points} points or more" in coarse.message(10_000_000)


def test_a_grid_too_wide_for_any_allowed_size_asks_for_a_narrower_range(model):
    coarse = grid_resolution(model, frequency_grid(0.0, 1e12, 11))
    text = coarse.message(10_000_000)
    assert "narrow it to at most" in text
    widest = float(text.split("narrow it to at most ")[1].split(" Hz")[0])
    assert grid_resolution(model, np.linspace(0.0, widest * 0.999, 10_000_000 // 20)) is not None
    assert coarse.needed_spacing_hz * (10_000_000 - 1) == pytest.approx(widest, rel=1e-3)


def test_peaks_need_no_grid_point_near_them(model, fine):
    # Two points that straddle the main resonance far away: the peak between them is found.
    result = power_transmissibility(model, [0.0, 1e3])
    assert result.main_peak.frequency_hz == pytest.approx(fine.main_peak.frequency_hz, abs=1e-4)
    # harmonic_response itself is untouched: only the two frequencies asked for.
    assert harmonic_response(model, [0.0, 1e3], model.corner_names[0]).frequency_hz.size == 2

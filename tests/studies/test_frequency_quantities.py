"""Transmissibility of body acceleration, tyre force and stroke (regensus freq --quantity):
the physics of each curve at its ends and under more damping, and peaks whatever the grid."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from regensus.errors import InputError
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.solvers.weighting import weighting
from regensus.studies import frequency as study
from regensus.studies.frequency import output_transmissibility


def _model(name: str, **vehicle):
    params = ParameterSet()
    return build_model(name, ParameterSet(dataclasses.replace(params.vehicle, **vehicle),
                                          params.harvester))


@pytest.mark.parametrize("name", ["quarter", "half", "full"])
@pytest.mark.parametrize("c_t", [264.7, 2000.0])
def test_tyre_force_tends_to_the_tyre_impedance(name, c_t):
    """High above wheel hop the wheel stands still: F / Y -> |k_t + i 2 pi f c_t| under the
    excited wheel, and the other corners see a small fraction of it."""
    model = _model(name, tyre_damping_n_s_per_m=c_t)
    f = np.array([1e4, 1e5])
    r = output_transmissibility(model, "tyre_force", f)
    k_t = ParameterSet().vehicle.tyre_stiffness_n_per_m
    impedance = np.abs(k_t + 2j * np.pi * f * c_t)
    np.testing.assert_allclose(r.curves[r.excitation], impedance, rtol=1e-3)
    assert abs(r.curves[r.excitation][1] / impedance[1] - 1) < 1e-5  # closer, higher up
    for corner, values in r.curves.items():
        if corner != r.excitation:
            assert np.all(values < 1e-4 * impedance)


@pytest.mark.parametrize("name, heave", [("quarter", 1.0), ("half", 0.5), ("full", 0.25)])
def test_the_car_follows_the_road_slowly(name, heave):
    """Far below the body resonance the body moves with the road: its acceleration per metre
    is (2 pi f)^2 times the share of the COG's heave (1 quarter, 1/2 half, 1/4 full, COG at
    the centre), so it tends to 0 as f^2; the stroke of quarter and half tends to 0 too.
    A body on four corners has three freedoms: one wheel of the full model raised by 1 m
    keeps a static warp, a quarter of the input at every corner, shared by the tyre and the
    spring in series, so each stroke is 1/4 k_t / (k_s + k_t)."""
    model = build_model(name)
    f = np.array([1e-3, 1e-2])
    body = output_transmissibility(model, "body_acceleration", f).curves["body"]
    np.testing.assert_allclose(body / (2 * np.pi * f) ** 2, heave, rtol=2e-3)
    stroke = output_transmissibility(model, "stroke", f).curves
    if name != "full":
        for values in stroke.values():
            assert values[0] < 1e-5 and values[0] < 0.02 * values[1]  # ~ f^2
    else:
        v = ParameterSet().vehicle
        warp = 0.25 * v.tyre_stiffness_n_per_m / (v.tyre_stiffness_n_per_m
                                                  + v.suspension_stiffness_n_per_m)
        zero = output_transmissibility(model, "stroke", [0.0]).curves
        assert all(values[0] == pytest.approx(warp, rel=1e-12) for values in zero.values())


def test_more_shock_damping_lowers_the_body_resonance_and_raises_above_wheel_hop():
    f = np.linspace(0.2, 25.0, 500)
    soft = output_transmissibility(_model("quarter"), "body_acceleration", f)
    hard = output_transmissibility(_model("quarter", shock_damping_n_s_per_m=2000.0),
                                   "body_acceleration", f)
    body_peak = lambda r: max(p.transmissibility for p in r.peaks["body"] if p.frequency_hz < 3)
    assert body_peak(hard) < 0.7 * body_peak(soft)
    high = f > 15.0
    assert np.all(hard.curves["body"][high] > 1.2 * soft.curves["body"][high])


def test_weighted_is_wk_times_unweighted():
    f = np.linspace(0.0, 80.0, 321)
    model = build_model("full")
    plain = output_transmissibility(model, "body_acceleration", f)
    weighted = output_transmissibility(model, "weighted_body_acceleration", f)
    np.testing.assert_allclose(weighted.curves["body"],
                               weighting("Wk").magnitude(f) * plain.curves["body"], rtol=1e-13)
    assert weighted.unit == plain.unit == "(m/s^2)/m"


@pytest.mark.parametrize("quantity", ["body_acceleration", "tyre_force", "stroke"])
def test_peaks_whatever_the_grid(quantity):
    """Peaks are located on the grid and around every resonance, so 11 points over 0 to 25 Hz
    find the main peaks of 2501."""
    model = build_model("half")
    fine = output_transmissibility(model, quantity, np.linspace(0, 25, 2501))
    coarse = output_transmissibility(model, quantity, np.linspace(0, 25, 11))
    for key in fine.curves:
        top_fine, top_coarse = fine.peaks[key][0], coarse.peaks[key][0]
        assert top_coarse.frequency_hz == pytest.approx(top_fine.frequency_hz, abs=1e-3)
        assert top_coarse.transmissibility == pytest.approx(top_fine.transmissibility, rel=1e-6)
        heights = [p.transmissibility for p in fine.peaks[key]]
        assert heights == sorted(heights, reverse=True)


def test_chunks_join_exactly(monkeypatch):
    model = build_model("full")
    f = np.linspace(0, 25, 101)
    whole = output_transmissibility(model, "stroke", f).curves
    monkeypatch.setattr(study, "_CHUNK", 7)
    pieces = output_transmissibility(model, "stroke", f).curves
    for key in whole:
        np.testing.assert_array_equal(whole[key], pieces[key])


def test_bad_quantity_and_wheel_are_one_line():
    with pytest.raises(InputError, match=r"^quantity = 'power': must be one of body_acceleration"):
        output_transmissibility(build_model("quarter"), "power")
    with pytest.raises(InputError):
        output_transmissibility(build_model("half"), "stroke", wheel="FL")


def test_the_cli_choices_are_the_studys():
    from regensus.cli.frequency import QUANTITY_CHOICES

    assert QUANTITY_CHOICES == study.QUANTITIES
    assert set(study.QUANTITY_UNITS) == set(study.QUANTITY_COLUMN_UNITS) == set(study.QUANTITIES)

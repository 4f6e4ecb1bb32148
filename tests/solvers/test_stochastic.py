"""Tests of regensus.solvers.stochastic: expected harvested power on an ISO 8608 road at constant speed.

The reference values are computed here by independent code: adaptive quadrature over the
*temporal* frequency f [Hz] (the module integrates over the spatial frequency n with
Simpson's rule on a log grid), with the PSD, the wheel delays and the left-right coherency
written out from their definitions (ISO 8608; Dodds and Robson 1973 for the coherency):

    E[P_i] = R_e int sum_jl H_ij(f) C_jl(n) conj(H_il(f)) e^{-i 2 pi f (d_j - d_l) / v} Gd(n) / v df,

with n = f / v, Gd(n) = Gd(n0) (n / n0)^(-w), C_jl = 1 on the same track and rho(n) =
x K1(x), x = 2 pi n B, across tracks.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.special
from scipy.integrate import quad_vec

from regensus.errors import InputError
from regensus.solvers.frequency import current_transfer
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.excitation.iso8608 import ROAD_CLASSES, RoadSpectrum
from regensus.solvers.stochastic import expected_power, expected_total_power_vs_speed

MODELS = ("quarter", "half", "full")
CLASS_C = RoadSpectrum.from_class("C")
# Where the integrands have their peaks (body modes near 1.3 Hz, wheel hop near 8.6 Hz):
# breakpoints for the adaptive quadrature.
PEAKS_HZ = (0.8, 1.1, 1.3, 1.5, 2.0, 7.0, 8.6, 10.0)


def with_rear_delay(half, delay_m: float):
    """The half model with only its rear wheel's road delay changed (dynamics untouched)."""
    front, rear = half.corners
    return dataclasses.replace(half, corners=(front, dataclasses.replace(rear, behind_front_axle_m=delay_m)))


def gd(spectrum: RoadSpectrum, n):
    return spectrum.gd_n0_m3 * (np.asarray(n) / spectrum.n0_cycles_per_m) ** (-spectrum.waviness)


def reference_power(model, spectrum: RoadSpectrum, v: float, coupling=None, delays=None,
                    epsrel: float = 1e-11) -> np.ndarray:
    """Mean power of each RSA [W] by adaptive quadrature over temporal frequency.

    coupling(n) -> (nc, nc) real matrix of input cross-spectra over Gd (default all ones:
    every wheel on the same track); delays default to the model's distances behind the
    front axle.
    """
    re = model.harvester.load_resistance_ohm
    d = (np.array([c.behind_front_axle_m for c in model.corners]) if delays is None
         else np.asarray(delays, dtype=float))
    nc = model.n_corners

    def integrand(f):
        h = current_transfer(model, [f])[0]  # (rsa, wheel) [A/m]
        n = f / v
        a = h * np.exp(-2j * np.pi * f * d / v)[None, :]
        c = np.ones((nc, nc)) if coupling is None else coupling(n)
        quadratic = np.real(np.einsum("ij,jl,il->i", a, c, np.conj(a)))
        return re * quadratic * gd(spectrum, n) / v

    f_lo, f_hi = v * spectrum.n_min_cycles_per_m, v * spectrum.n_max_cycles_per_m
    breaks = [p for p in PEAKS_HZ if f_lo < p < f_hi]
    value, _ = quad_vec(integrand, f_lo, f_hi, epsrel=epsrel, epsabs=0.0, points=breaks or None,
                        limit=20000)
    return value


def per_rsa(result) -> np.ndarray:
    return np.array(list(result.per_rsa_power_w.values()))


# --------------------------------------------------------------------------------------------
# Numerics of the integral
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", MODELS)
def test_converges_with_points(models, name):
    model = models[name]
    fine = expected_power(model, CLASS_C, 20.0, points=32001).total_power_w
    errors = [abs(expected_power(model, CLASS_C, 20.0, points=p).total_power_w - fine) / fine
              for p in (201, 501, 1001, 2001)]
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[0] < 1e-4
    default = expected_power(model, CLASS_C, 20.0)  # points=4001
    assert default.total_power_w == pytest.approx(fine, rel=1e-10)
    assert default.total_power_w == pytest.approx(sum(default.per_rsa_power_w.values()), rel=1e-14)
    assert default.model_name == name and default.speed_m_per_s == 20.0


@pytest.mark.parametrize("v", [3.0, 20.0, 35.0])
def test_quarter_matches_quadrature_over_temporal_frequency(models, v):
    q = models["quarter"]
    reference = reference_power(q, CLASS_C, v)
    assert expected_power(q, CLASS_C, v).total_power_w == pytest.approx(reference[0], rel=1e-8)


def test_other_waviness_and_band_match_quadrature(models):
    spectrum = RoadSpectrum(3e-5, waviness=2.5, n_min_cycles_per_m=0.05, n_max_cycles_per_m=5.0)
    for name in MODELS:
        model = models[name]
        got = per_rsa(expected_power(model, spectrum, 15.0, points=8001))
        np.testing.assert_allclose(got, reference_power(model, spectrum, 15.0), rtol=1e-7)


# --------------------------------------------------------------------------------------------
# Exact structure: class scaling, full = 2 x half, v = 0
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", MODELS)
def test_exactly_proportional_to_gd_n0(models, name):
    model = models[name]
    a = expected_power(model, RoadSpectrum.from_class("A"), 17.0)
    for letter, value in ROAD_CLASSES.items():
        other = expected_power(model, RoadSpectrum.from_class(letter), 17.0)
        np.testing.assert_allclose(per_rsa(other), per_rsa(a) * value / ROAD_CLASSES["A"], rtol=1e-12)
    c = expected_power(model, RoadSpectrum.from_class("C"), 17.0).total_power_w
    e = expected_power(model, RoadSpectrum.from_class("E"), 17.0).total_power_w
    assert c == pytest.approx(16.0 * a.total_power_w, rel=1e-12)
    assert e == pytest.approx(256.0 * a.total_power_w, rel=1e-12)


@pytest.mark.parametrize("v", [1.0, 8.0, 20.0, 33.0])
def test_full_is_exactly_two_halves_on_one_track(models, v):
    half = expected_power(models["half"], CLASS_C, v)
    full = expected_power(models["full"], CLASS_C, v)
    assert full.total_power_w == pytest.approx(2.0 * half.total_power_w, rel=1e-12)
    for side in ("L", "R"):
        assert full.per_rsa_power_w[f"F{side}"] == pytest.approx(half.per_rsa_power_w["F"], rel=1e-12)
        assert full.per_rsa_power_w[f"R{side}"] == pytest.approx(half.per_rsa_power_w["R"], rel=1e-12)


def test_half_without_delay_is_exactly_two_quarters(models):
    # a = b and equal corners: with both wheels on the same road at the same time the body
    # only heaves, and each corner is the quarter model.
    half0 = with_rear_delay(models["half"], 0.0)
    for v in (5.0, 20.0):
        q = expected_power(models["quarter"], CLASS_C, v).total_power_w
        h = expected_power(half0, CLASS_C, v)
        assert h.per_rsa_power_w["F"] == pytest.approx(q, rel=1e-10)
        assert h.per_rsa_power_w["R"] == pytest.approx(q, rel=1e-10)


def test_zero_speed_gives_zero_and_bad_arguments_raise(models):
    for model in models.values():
        e = expected_power(model, CLASS_C, 0.0)
        assert e.total_power_w == 0.0
        assert set(e.per_rsa_power_w) == set(model.corner_names)
        assert all(p == 0.0 for p in e.per_rsa_power_w.values())
        assert expected_power(model, CLASS_C, 0.0, n_tracks=2).total_power_w == 0.0
    q = models["quarter"]
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(InputError, match=r"^speed_m_per_s = .*: must be a finite number >= 0 m/s$"):
            expected_power(q, CLASS_C, bad)
    for bad in (0, 3):
        with pytest.raises(InputError, match=f"^n_tracks = {bad}: must be 1 or 2$"):
            expected_power(q, CLASS_C, 10.0, n_tracks=bad)
    with pytest.raises(InputError, match=r"^speed_m_per_s = 1e\+300: must keep the expected power .* finite"):
        expected_power(q, CLASS_C, 1e300)
    # Power is positive and tends to zero with the speed.
    assert 0 < expected_power(q, CLASS_C, 1e-3).total_power_w < 1e-6 * expected_power(q, CLASS_C, 20.0).total_power_w


def test_vs_speed_agrees_with_expected_power(models):
    speeds = np.array([0.0, 4.0, 12.5, 30.0])
    for name in MODELS:
        got = expected_total_power_vs_speed(models[name], CLASS_C, speeds)
        want = [expected_power(models[name], CLASS_C, v).total_power_w for v in speeds]
        np.testing.assert_allclose(got, want, rtol=1e-8)
        assert got[0] == 0.0


# --------------------------------------------------------------------------------------------
# Speed: white-velocity road (w = 2)
# --------------------------------------------------------------------------------------------


def test_white_velocity_road_is_linear_in_speed(models):
    """For w = 2 the road's velocity PSD is white: G_ydot(f) = (2 pi n0)^2 Gd(n0) v, so on an
    unbounded band P(v) = v R_e (2 pi n0)^2 Gd(n0) int_0^inf |H(f) / (2 pi f)|^2 df exactly.
    A band of 1e-4 to 1e3 cycle/m leaves out a negligible part of that integral."""
    q = models["quarter"]
    re = q.harvester.load_resistance_ohm
    wide = RoadSpectrum(CLASS_C.gd_n0_m3, n_min_cycles_per_m=1e-4, n_max_cycles_per_m=1e3)

    def velocity_gain(f):
        return float(np.abs(current_transfer(q, [f])[0, 0, 0]) ** 2 / (2 * np.pi * f) ** 2)

    integral, _ = quad_vec(velocity_gain, 1e-6, 1e4, points=PEAKS_HZ, epsrel=1e-10, epsabs=0.0,
                           limit=20000)
    slope = re * (2 * np.pi * wide.n0_cycles_per_m) ** 2 * wide.gd_n0_m3 * integral
    for v in (1.0, 5.0, 20.0, 40.0):
        assert expected_power(q, wide, v, points=20001).total_power_w / v == pytest.approx(slope, rel=1e-4)


def test_default_band_is_roughly_linear_in_speed(models):
    """The check used: P(v) / v within 1 % of P(20) / 20 for v in 10..40 m/s. Below that the
    band's top (v x 2.83 cycle/m) falls under the wheel hop (8.6 Hz) and P / v drops: at
    1 m/s the band ends at 2.83 Hz and P / v is less than half its 20 m/s value."""
    for name in MODELS:
        model = models[name]
        ref = expected_power(model, CLASS_C, 20.0).total_power_w / 20.0
        for v in (10.0, 15.0, 25.0, 30.0, 40.0):
            assert expected_power(model, CLASS_C, v).total_power_w / v == pytest.approx(ref, rel=0.01)
        assert expected_power(model, CLASS_C, 1.0).total_power_w < 0.5 * ref


# --------------------------------------------------------------------------------------------
# Front-rear delay
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("delay_m", [0.0, 0.5, 3.2, 10.0])
def test_rear_delay_matches_prediction(models, delay_m):
    """Rear RSA: |H_RF + H_RR e^{-i w d / v}|^2; front RSA: |H_FF + H_FR e^{-i w d / v}|^2."""
    model = with_rear_delay(models["half"], delay_m)
    got = per_rsa(expected_power(model, CLASS_C, 20.0, points=16001))
    np.testing.assert_allclose(got, reference_power(model, CLASS_C, 20.0), rtol=1e-8)


def test_delay_changes_the_rear_power(models):
    half = models["half"]
    rear = {d: expected_power(with_rear_delay(half, d), CLASS_C, 20.0).per_rsa_power_w["R"]
            for d in (0.0, 3.2, 10.0)}
    # The effect is a few per cent, far above the integration error (< 1e-9).
    assert rear[3.2] / rear[0.0] - 1 > 0.01
    assert rear[10.0] / rear[0.0] - 1 < -0.01


@pytest.mark.parametrize("wheelbase_m", [0.2, 20.0])
def test_wheelbase_delay_matches_prediction(wheelbase_m):
    base = ParameterSet()
    params = ParameterSet(base.vehicle.with_values(wheelbase_m=wheelbase_m), base.harvester)
    half = build_model("half", params)
    assert [c.behind_front_axle_m for c in half.corners] == [0.0, wheelbase_m]
    got = expected_power(half, CLASS_C, 20.0, points=16001)
    np.testing.assert_allclose(per_rsa(got), reference_power(half, CLASS_C, 20.0), rtol=1e-8)
    # The delay matters: the same model without the delay gives a different rear power.
    no_delay = expected_power(with_rear_delay(half, 0.0), CLASS_C, 20.0).per_rsa_power_w["R"]
    assert abs(got.per_rsa_power_w["R"] / no_delay - 1) > 0.01


# --------------------------------------------------------------------------------------------
# Two tracks
# --------------------------------------------------------------------------------------------


def track_coupling(model, rho):
    tracks = np.array([c.track for c in model.corners])
    same = tracks[:, None] == tracks[None, :]
    return lambda n: np.where(same, 1.0, rho(n))


def test_two_tracks_lie_between_correlated_and_uncorrelated(models):
    full = models["full"]
    width = full.vehicle.track_width_m
    assert width == pytest.approx(1.4)

    def isotropic(n):
        x = 2 * np.pi * n * width
        return x * scipy.special.k1(x)

    correlated = reference_power(full, CLASS_C, 20.0, track_coupling(full, lambda n: 1.0))
    uncorrelated = reference_power(full, CLASS_C, 20.0, track_coupling(full, lambda n: 0.0))
    coherent = reference_power(full, CLASS_C, 20.0, track_coupling(full, isotropic))

    one = expected_power(full, CLASS_C, 20.0, n_tracks=1)
    two = expected_power(full, CLASS_C, 20.0, n_tracks=2)
    np.testing.assert_allclose(per_rsa(one), correlated, rtol=1e-8)
    np.testing.assert_allclose(per_rsa(two), coherent, rtol=1e-8)
    low, high = sorted((correlated.sum(), uncorrelated.sum()))
    assert low < two.total_power_w < high
    assert abs(two.total_power_w / one.total_power_w - 1) > 0.005
    # The limits of the coherency: zero width is one track, a huge width no coherence.
    zero = expected_power(full, CLASS_C, 20.0, n_tracks=2, track_width_m=0.0)
    np.testing.assert_allclose(per_rsa(zero), per_rsa(one), rtol=1e-12)
    huge = expected_power(full, CLASS_C, 20.0, n_tracks=2, track_width_m=1e4)
    np.testing.assert_allclose(per_rsa(huge), uncorrelated, rtol=1e-6)


def test_two_tracks_do_not_change_single_track_models(models):
    # Every wheel of the quarter and half models runs on the same track.
    for name in ("quarter", "half"):
        one = expected_power(models[name], CLASS_C, 20.0, n_tracks=1)
        two = expected_power(models[name], CLASS_C, 20.0, n_tracks=2)
        np.testing.assert_allclose(per_rsa(two), per_rsa(one), rtol=1e-14)

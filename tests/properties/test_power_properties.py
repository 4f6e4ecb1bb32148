"""Frequency-domain and expected-power properties over the parameter space (issue 9, item 3).

* Passivity: at every frequency, for every combination of wheel inputs, the mean harvested
  power is at most the mean power the road puts in. Checked as a matrix inequality: the
  Hermitian forms of road input and harvested power in the wheel amplitudes differ by a
  positive semi-definite matrix, so the inequality holds for any cross spectrum of the
  wheel inputs, hence for expected values on any random road too.
* Expected power on an ISO 8608 road equals the integral of the harmonic power over the
  road's spectrum, and is at most the expected road input power.
* A full model whose left and right wheels see the same road is two half models.
* Scaling the road by a scales every power by a^2.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, strategies as st
from scipy.integrate import simpson

from parameter_space import examples, parameter_sets
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.energy import harvested_power_terms, road_power_term
from regensus.solvers.frequency import harmonic_response
from regensus.solvers.stochastic import expected_power

FREQUENCIES_HZ = np.geomspace(0.05, 200.0, 120)
INTEGRATION_POINTS = 801
models_names = st.sampled_from(MODEL_NAMES)
# Road amplitudes [m]: from 1 um (not subnormal: relative checks need full precision) to 1 m.
amplitudes_m = st.complex_numbers(min_magnitude=1e-6, max_magnitude=1.0, allow_nan=False,
                                  allow_infinity=False)
speeds = st.floats(2.0, 40.0)
road_classes = st.sampled_from("ABCDE")


def hermitian_form(term, phi: np.ndarray) -> np.ndarray:
    """F with mean power 1/2 sum c Re((a.W) conj(b.W)) = Y^H F Y for W = phi Y.

    `phi` is (nf, size, n_wheels): the extended amplitudes per unit input at each wheel.
    Returns (nf, n_wheels, n_wheels), Hermitian.
    """
    a = np.einsum("ks,fsj->fkj", term.left, phi)
    b = np.einsum("ks,fsj->fkj", term.right, phi)
    cross = np.einsum("k,fki,fkj->fij", term.coefficients, np.conj(b), a)
    return 0.25 * (cross + np.conj(np.swapaxes(cross, 1, 2)))


def unit_responses(model, f: np.ndarray) -> np.ndarray:
    """Extended amplitudes per unit road displacement under each wheel, (nf, size, n_wheels)."""
    return np.stack([harmonic_response(model, f, wheel).extended_amplitudes()
                     for wheel in model.corner_names], axis=-1)


@examples(2.5)
@given(parameter_sets(), models_names)
def test_harvested_never_exceeds_road_input_for_any_wheel_inputs(params, name):
    model = build_model(name, params)
    phi = unit_responses(model, FREQUENCIES_HZ)
    road = hermitian_form(road_power_term(model), phi)
    harvested = sum(hermitian_form(term, phi) for term in harvested_power_terms(model).values())
    scale = np.abs(road).max(axis=(1, 2))
    assert np.all(scale > 0)
    for label, matrix in (("harvested", harvested), ("road input - harvested", road - harvested)):
        lowest = np.linalg.eigvalsh(matrix).min(axis=1)
        # Rounding of forms whose entries reach `scale`: 1e-9 of it is far above it.
        assert np.all(lowest >= -1e-9 * scale), (label, FREQUENCIES_HZ[np.argmin(lowest / scale)])


@examples(2.5)
@given(parameter_sets(), models_names,
       st.lists(amplitudes_m,
                min_size=4, max_size=4))
def test_power_balance_closes_and_harvest_is_at_most_the_input(params, name, amplitudes):
    model = build_model(name, params)
    Y = np.array(amplitudes[:model.n_corners])
    balance = harmonic_response(model, FREQUENCIES_HZ, Y).power_balance()
    input_w, harvested_w = balance.road_input_w, balance.harvested_w
    scale = max(float(np.max(np.abs(input_w))), np.finfo(float).tiny)
    assert np.all(harvested_w >= 0)
    assert np.all(balance.dissipated_w >= -1e-12 * scale)
    assert np.all(harvested_w <= input_w + 1e-9 * scale)
    closure = input_w - balance.dissipated_w - harvested_w
    assert np.all(np.abs(closure) <= 1e-9 * scale)


def _expected_from_harmonics(model, spectrum: RoadSpectrum, speed: float) -> tuple[float, float]:
    """E[harvested], E[road input] [W] on a one-track road, from harmonic responses.

    A wheel d behind the front axle sees the road delayed by d / v: unit amplitude with
    phase exp(-i 2 pi n d). Mean power per unit mean square of the input is twice the
    harmonic mean (a unit sine has mean square 1/2); the temporal PSD is Gd(n) / v per Hz
    and df = v dn, so E[P] = integral Gd(n) 2 P_mean(n) dn.
    """
    n = np.geomspace(spectrum.n_min_cycles_per_m, spectrum.n_max_cycles_per_m, INTEGRATION_POINTS)
    delays = np.array([c.behind_front_axle_m for c in model.corners])
    Y = np.exp(-2j * np.pi * n[:, None] * delays[None, :])
    balance = harmonic_response(model, speed * n, Y).power_balance()
    weight = 2.0 * spectrum.psd(n)
    return (float(simpson(weight * balance.harvested_w, x=n)),
            float(simpson(weight * balance.road_input_w, x=n)))


@examples(0.5)
@given(parameter_sets(), models_names, speeds, road_classes)
def test_expected_power_is_the_spectrum_weighted_harmonic_power_and_at_most_the_input(
        params, name, speed, letter):
    model = build_model(name, params)
    spectrum = RoadSpectrum.from_class(letter)
    expected = expected_power(model, spectrum, speed, points=INTEGRATION_POINTS)
    harvested, road_input = _expected_from_harmonics(model, spectrum, speed)
    # The same grid and rule, computed along another path (transfer functions vs the
    # extended amplitudes of the energy forms): equal to rounding.
    assert abs(expected.total_power_w / harvested - 1) < 1e-9
    assert abs(sum(expected.per_rsa_power_w.values()) / expected.total_power_w - 1) < 1e-12
    assert 0 < expected.total_power_w <= road_input * (1 + 1e-9)


@examples(2.5)
@given(parameter_sets(centred=True),
       amplitudes_m,
       amplitudes_m)
def test_full_model_with_equal_tracks_is_two_half_models(params, front, rear):
    half = harmonic_response(build_model("half", params), FREQUENCIES_HZ, {"F": front, "R": rear})
    full = harmonic_response(build_model("full", params), FREQUENCIES_HZ,
                             {"FL": front, "FR": front, "RL": rear, "RR": rear})
    p_half, p_full = half.mean_harvested_power_w, full.mean_harvested_power_w
    scale = max(float(p_half.max()), np.finfo(float).tiny)
    # Columns: half F, R; full FL, FR, RL, RR.
    for full_column, half_column in ((0, 0), (1, 0), (2, 1), (3, 1)):
        assert np.allclose(p_full[:, full_column], p_half[:, half_column], rtol=1e-9,
                           atol=1e-12 * scale)
    stroke_scale = np.abs(half.stroke_m).max()
    assert np.allclose(full.stroke_m[:, [0, 1, 2, 3]], half.stroke_m[:, [0, 0, 1, 1]],
                       rtol=1e-9, atol=1e-12 * stroke_scale)


@examples(0.5)
@given(parameter_sets(centred=True), speeds, road_classes)
def test_expected_power_of_a_full_model_on_one_track_is_two_half_models(params, speed, letter):
    spectrum = RoadSpectrum.from_class(letter)
    half = expected_power(build_model("half", params), spectrum, speed, points=INTEGRATION_POINTS)
    full = expected_power(build_model("full", params), spectrum, speed, points=INTEGRATION_POINTS)
    assert abs(full.total_power_w / (2 * half.total_power_w) - 1) < 1e-9
    for side in ("L", "R"):
        assert abs(full.per_rsa_power_w["F" + side] / half.per_rsa_power_w["F"] - 1) < 1e-9
        assert abs(full.per_rsa_power_w["R" + side] / half.per_rsa_power_w["R"] - 1) < 1e-9


@examples(2.5)
@given(parameter_sets(), models_names, st.floats(1e-3, 1e3))
def test_scaling_the_road_by_a_scales_every_harmonic_power_by_a_squared(params, name, a):
    model = build_model(name, params)
    Y = np.linspace(1.0, 0.5, model.n_corners) * np.exp(1j * np.arange(model.n_corners))
    one = harmonic_response(model, FREQUENCIES_HZ, Y).power_balance()
    scaled = harmonic_response(model, FREQUENCIES_HZ, a * Y).power_balance()
    for field in ("road_input_w", "tyre_damping_w", "shock_damping_w", "loss_damping_w",
                  "coil_resistance_w", "harvested_w"):
        reference = getattr(one, field)
        assert np.allclose(getattr(scaled, field), a ** 2 * reference, rtol=1e-9,
                           atol=1e-12 * a ** 2 * np.abs(one.road_input_w).max()), field


@examples(0.5)
@given(parameter_sets(), models_names, speeds, road_classes, st.floats(1e-2, 1e2))
def test_scaling_the_road_spectrum_by_a_squared_scales_expected_power_by_a_squared(
        params, name, speed, letter, a):
    model = build_model(name, params)
    spectrum = RoadSpectrum.from_class(letter)
    scaled = RoadSpectrum(spectrum.gd_n0_m3 * a ** 2, spectrum.n0_cycles_per_m, spectrum.waviness,
                          spectrum.n_min_cycles_per_m, spectrum.n_max_cycles_per_m)
    one = expected_power(model, spectrum, speed, points=INTEGRATION_POINTS)
    other = expected_power(model, scaled, speed, points=INTEGRATION_POINTS)
    assert abs(other.total_power_w / (a ** 2 * one.total_power_w) - 1) < 1e-9
    for corner, value in one.per_rsa_power_w.items():
        assert abs(other.per_rsa_power_w[corner] / (a ** 2 * value) - 1) < 1e-9

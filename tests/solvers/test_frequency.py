"""Tests of regensus.solvers.frequency and regensus.studies.calibration.

Checks that would catch a wrong model, not only a crashing one: the full model with equal
left and right inputs is exactly two half models; per-frequency energy balance; an
independent state-space solution of the steady state; closed-form limits (0 Hz, the
high-frequency plateau, kappa -> 0, the characteristic polynomial); the calibration of the
missing flywheel inertia J_FW.
"""

from __future__ import annotations

import numpy as np
import pytest

from regensus.studies.calibration import calibrate_peak, main_peak_hz
from regensus.errors import InputError, ParameterError
from regensus.solvers.frequency import (
    current_transfer,
    default_excited_wheel,
    frequency_grid,
    harmonic_response,
    locate_peaks,
    power_transmissibility,
)
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.parameters import ParameterSet

BASE = ParameterSet()
COG_B = ParameterSet(BASE.vehicle.with_cog("b"), BASE.harvester)
COG_C = ParameterSet(BASE.vehicle.with_cog("c"), BASE.harvester)
F_WIDE = np.geomspace(0.1, 50.0, 400)


def random_inputs(rng, nf, nc):
    return rng.normal(size=(nf, nc)) + 1j * rng.normal(size=(nf, nc))


def with_values(params: ParameterSet, vehicle=None, harvester=None) -> ParameterSet:
    return ParameterSet(params.vehicle.with_values(**(vehicle or {})),
                        params.harvester.with_values(**(harvester or {})))


# --------------------------------------------------------------------------------------
# Full model with equal left/right inputs = two half models
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("params", [BASE, COG_B], ids=["centre", "cog_b"])
def test_full_with_equal_tracks_is_two_half_models(params):
    rng = np.random.default_rng(7)
    f = F_WIDE
    front, rear = random_inputs(rng, f.size, 1)[:, 0], random_inputs(rng, f.size, 1)[:, 0]
    half = harmonic_response(build_model("half", params), f, np.stack([front, rear], axis=1))
    full = harmonic_response(build_model("full", params), f,
                             np.stack([front, front, rear, rear], axis=1))
    ph = half.mean_harvested_power_w
    pf = full.mean_harvested_power_w
    # Per RSA: FL = FR = F, RL = RR = R; totals: full = 2 x half.
    np.testing.assert_allclose(pf[:, 0] + pf[:, 1], 2 * ph[:, 0], rtol=1e-10)
    np.testing.assert_allclose(pf[:, 2] + pf[:, 3], 2 * ph[:, 1], rtol=1e-10)
    np.testing.assert_allclose(pf[:, 0], pf[:, 1], rtol=1e-10)
    np.testing.assert_allclose(pf[:, 1], ph[:, 0], rtol=1e-10)
    np.testing.assert_allclose(pf[:, 3], ph[:, 1], rtol=1e-10)
    np.testing.assert_allclose(pf.sum(axis=1), 2 * ph.sum(axis=1), rtol=1e-10)
    # The motions agree too: heave and pitch equal, no roll, wheels pairwise equal.
    np.testing.assert_allclose(full.displacement[:, :2], half.displacement[:, :2], rtol=1e-10)
    assert np.abs(full.displacement[:, 2]).max() < 1e-12 * np.abs(full.displacement[:, 0]).max()


def test_full_vs_half_with_delayed_rear_input():
    """The paper's sine road: the rear wheels see the front input wheelbase / speed later."""
    f = frequency_grid(0.0, 25.0, 501)
    delay = np.exp(-1j * 2 * np.pi * f * 3.2 / 10.0)  # 10 m/s
    one = np.ones_like(delay)
    h = harmonic_response(build_model("half"), f, np.stack([one, delay], axis=1))
    fu = harmonic_response(build_model("full"), f, np.stack([one, one, delay, delay], axis=1))
    np.testing.assert_allclose(fu.mean_harvested_power_w.sum(axis=1),
                               2 * h.mean_harvested_power_w.sum(axis=1), rtol=1e-10, atol=0)
    # All wheels in phase, through power_transmissibility.
    half = power_transmissibility(build_model("half"), f, wheel_amplitudes_m=[1.0, 1.0])
    full = power_transmissibility(build_model("full"), f,
                                  wheel_amplitudes_m={"FL": 1, "FR": 1, "RL": 1, "RR": 1})
    assert half.excitation == full.excitation == "custom"
    np.testing.assert_allclose(full.total_w_per_m2, 2 * half.total_w_per_m2, rtol=1e-10)


def test_full_front_pair_vs_half_front_wheel():
    f = frequency_grid(0.0, 25.0, 501)
    half = power_transmissibility(build_model("half"), f, wheel="F")
    full = power_transmissibility(build_model("full"), f, wheel_amplitudes_m={"FL": 1.0, "FR": 1.0})
    np.testing.assert_allclose(full.total_w_per_m2, 2 * half.total_w_per_m2, rtol=1e-10, atol=0)
    np.testing.assert_allclose(full.per_rsa_w_per_m2["FL"] + full.per_rsa_w_per_m2["FR"],
                               2 * half.per_rsa_w_per_m2["F"], rtol=1e-10, atol=0)
    assert full.peaks[0].frequency_hz == pytest.approx(half.peaks[0].frequency_hz, rel=1e-6)


def test_identity_is_sensitive_to_a_lateral_cog_shift():
    """Sanity: with the COG off the centre line the identity must fail (the test above is
    not vacuous)."""
    params = ParameterSet(BASE.vehicle.with_cog("a"), BASE.harvester)
    f = frequency_grid(0.5, 25.0, 200)
    half = power_transmissibility(build_model("half", params), f, wheel="F")
    full = power_transmissibility(build_model("full", params), f, wheel_amplitudes_m={"FL": 1, "FR": 1})
    ratio = full.total_w_per_m2 / (2 * half.total_w_per_m2)
    assert np.abs(ratio - 1).max() > 1e-3


# --------------------------------------------------------------------------------------
# Energy balance and an independent state-space solution
# --------------------------------------------------------------------------------------

CASES = [(m, p) for m in MODEL_NAMES for p in ("base", "cog_c")]


def _params(tag):
    return {"base": BASE, "cog_c": COG_C}[tag]


def _reactive_scale(model, response):
    """0.5 sum |F_tyre| |i w Y|: the size of the products whose real part is the road input.

    At low frequency the road input is the small real part of a mostly reactive product
    (the body follows the road almost rigidly), so rounding limits how well it can close:
    about eps * |Y| / |Y - w| * scale."""
    jw = 1j * response.omega[:, None]
    deflection = response.road_m - response.displacement @ model.wheel_matrix.T
    force = model.tyre_stiffness * deflection + model.tyre_damping * jw * deflection
    return 0.5 * (np.abs(force) * np.abs(jw * response.road_m)).sum(axis=1)


@pytest.mark.parametrize("model_name,tag", CASES)
def test_power_balance_closes(model_name, tag):
    model = build_model(model_name, _params(tag))
    rng = np.random.default_rng(11)
    Y = random_inputs(rng, F_WIDE.size, model.n_corners)
    response = harmonic_response(model, F_WIDE, Y)
    balance = response.power_balance()
    assert np.all(balance.road_input_w > 0)
    for term in (balance.tyre_damping_w, balance.shock_damping_w, balance.loss_damping_w,
                 balance.coil_resistance_w, balance.harvested_w):
        assert np.all(term >= 0)
    imbalance = balance.relative_imbalance
    # 1e-10 relative from 0.3 Hz up (achieved: below 1e-11) ...
    assert imbalance[F_WIDE >= 0.3].max() < 1e-10
    # ... and to rounding level everywhere: at 0.1 Hz the road input is ~1e-4 of the
    # reactive product, so the relative imbalance there is ~1e-9 (not a model error).
    absolute = imbalance * balance.road_input_w
    assert np.all(absolute <= 1e-12 * _reactive_scale(model, response))
    assert imbalance.max() < 1e-8
    # R = R_e: the coil dissipates exactly what the load harvests.
    np.testing.assert_allclose(balance.coil_resistance_w, balance.harvested_w, rtol=1e-13)


def state_space_steady_state(model, f, Y):
    """(i w I - A)^{-1} B u with u = [Y, i w Y], straight from the state space."""
    ss = model.state_space
    X = np.empty((f.size, model.n_states), dtype=complex)
    for k, fk in enumerate(f):
        jw = 2j * np.pi * fk
        u = np.concatenate([Y[k], jw * Y[k]])
        X[k] = np.linalg.solve(jw * np.eye(model.n_states) - ss.A, ss.B @ u)
    return X


@pytest.mark.parametrize("model_name,tag", CASES)
def test_state_space_steady_state_agrees(model_name, tag):
    model = build_model(model_name, _params(tag))
    rng = np.random.default_rng(5)
    f = F_WIDE[::4]
    Y = random_inputs(rng, f.size, model.n_corners)
    X = state_space_steady_state(model, f, Y)
    ss = model.state_space
    n, nc = model.n_dofs, model.n_corners
    jw = 2j * np.pi * f[:, None]
    current = X[:, model.current_slice]
    response = harmonic_response(model, f, Y)

    def close(a, b, rtol=1e-9):
        scale = np.abs(b).max(axis=-1, keepdims=True)
        assert np.all(np.abs(a - b) <= rtol * scale)

    close(response.current_a, current)
    close(response.displacement, X[:, :n])
    close(X[:, n:2 * n], jw * X[:, :n])  # the velocity states are i w times displacements
    H = current_transfer(model, f)
    assert H.shape == (f.size, nc, nc)
    close(np.einsum("fij,fj->fi", H, Y), current)

    # Powers from the state-space outputs, compared with PowerBalance.
    u = np.concatenate([Y, jw * Y], axis=1)
    out = X @ ss.C.T + u @ ss.D.T
    tyre_force = out[:, [ss.output_index(f"tyre_force_{c}_n") for c in model.corner_names]]
    stroke_rate = out[:, [ss.output_index(f"stroke_rate_{c}_m_per_s") for c in model.corner_names]]
    voltage = out[:, [ss.output_index(f"voltage_{c}_v") for c in model.corner_names]]
    v, h = model.vehicle, model.harvester
    road_in = 0.5 * np.real(tyre_force * np.conj(jw * Y)).sum(axis=1)
    wheel_rate = X[:, n:2 * n] @ model.wheel_matrix.T
    tyre = 0.5 * v.tyre_damping_n_s_per_m * (np.abs(jw * Y - wheel_rate) ** 2).sum(axis=1)
    shock = 0.5 * v.shock_damping_n_s_per_m * (np.abs(stroke_rate) ** 2).sum(axis=1)
    loss = 0.5 * model.loss_damping_n_s_per_m * (np.abs(stroke_rate) ** 2).sum(axis=1)
    coil = 0.5 * h.coil_resistance_ohm * (np.abs(current) ** 2).sum(axis=1)
    harvested = 0.5 * (np.abs(voltage) ** 2).sum(axis=1) / h.load_resistance_ohm
    # Road input to rounding of a mostly reactive product (see _reactive_scale).
    scale = _reactive_scale(model, response)
    assert np.all(np.abs(road_in - (tyre + shock + loss + coil + harvested)) <= 1e-12 * scale)
    balance = response.power_balance()
    assert np.all(np.abs(road_in - balance.road_input_w) <= 1e-12 * scale)
    for mine, theirs in ((tyre, balance.tyre_damping_w),
                         (shock, balance.shock_damping_w), (loss, balance.loss_damping_w),
                         (coil, balance.coil_resistance_w), (harvested, balance.harvested_w)):
        np.testing.assert_allclose(theirs, mine, rtol=1e-9)
    np.testing.assert_allclose(response.mean_harvested_power_w,
                               0.5 * np.abs(voltage) ** 2 / h.load_resistance_ohm, rtol=1e-9)


def test_input_forms_agree():
    model = build_model("full")
    f = np.array([1.0, 8.6])
    by_name = harmonic_response(model, f, "FR").current_a
    by_dict = harmonic_response(model, f, {"fr": 1.0}).current_a
    by_vector = harmonic_response(model, f, [0, 1, 0, 0]).current_a
    by_matrix = harmonic_response(model, f, np.array([[0, 1, 0, 0]] * 2)).current_a
    for other in (by_dict, by_vector, by_matrix):
        np.testing.assert_array_equal(other, by_name)
    np.testing.assert_allclose(current_transfer(model, f)[:, :, 1], by_name, rtol=1e-12)
    # Linear in the amplitude: power scales with |Y|^2.
    scaled = harmonic_response(model, f, {"FR": 0.03j})
    np.testing.assert_allclose(scaled.mean_harvested_power_w,
                               0.03 ** 2 * harmonic_response(model, f, "FR").mean_harvested_power_w,
                               rtol=1e-12)


def test_input_validation():
    model = build_model("half")
    with pytest.raises(InputError, match=r"^wheel = 'FR': must be one of "):
        harmonic_response(model, [1.0], "FR")
    with pytest.raises(InputError, match=r"^wheel_amplitudes_m = <ndarray of shape \(3, 2\)>: "
                                         r"must have shape \(2,\) or \(2, 2\) for the half model"):
        harmonic_response(model, [1.0, 2.0], np.ones((3, 2)))
    with pytest.raises(InputError, match=r"^amplitude of wheel F = \(nan\+0j\): must be a finite"):
        harmonic_response(model, [1.0], [np.nan, 0])
    with pytest.raises(InputError, match=r"^frequency_hz = \[-1.0\]: must be a non-empty 1-D array"):
        harmonic_response(model, [-1.0], "F")
    with pytest.raises(InputError, match=r"^frequency_hz = \[\]: must be"):
        harmonic_response(model, [], "F")
    with pytest.raises(InputError, match="^wheel = 'F': must be None when wheel_amplitudes_m is given"):
        power_transmissibility(model, [1.0, 2.0], wheel="F", wheel_amplitudes_m={"F": 1})
    with pytest.raises(InputError, match=r"^wheel_amplitudes_m = \[0, 0\]: must not all be zero"):
        power_transmissibility(model, [1.0, 2.0], wheel_amplitudes_m=[0, 0])


@pytest.mark.parametrize("args,match", [
    ((5.0, 1.0, 10), r"^fmax = 1.0: must be > fmin = 5 Hz"),
    ((1.0, 1.0, 10), r"^fmax = 1.0: must be > fmin = 1 Hz"),
    ((-1.0, 1.0, 10), r"^fmin = -1.0: must lie in \[0, 1e\+12\] Hz"),
    ((0.0, np.inf, 10), r"^fmax = inf: must lie in \[0, 1e\+12\] Hz"),
    ((0.0, 1e200, 10), r"^fmax = 1e\+200: must lie in \[0, 1e\+12\] Hz \(far above the coil"),
    ((0.0, 1.0, 1), r"^points = 1: must be an integer from 2 to 1000000"),
    ((0.0, 1.0, 0), r"^points = 0: must be an integer"),
    ((0.0, 1.0, 2.5), r"^points = 2.5: must be an integer"),
    ((0.0, 1.0, 10**8), r"^points = 100000000: must be an integer from 2 to 1000000"),
])
def test_frequency_grid_validation(args, match):
    with pytest.raises(InputError, match=match):
        frequency_grid(*args)


def test_frequency_grid_default():
    f = frequency_grid()
    assert f[0] == 0.0 and f[-1] == 25.0 and f.size == 2501


# --------------------------------------------------------------------------------------
# Closed-form limits
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("model_name", MODEL_NAMES)
def test_no_power_at_zero_frequency(model_name):
    model = build_model(model_name)
    rng = np.random.default_rng(3)
    Y = random_inputs(rng, 1, model.n_corners)
    response = harmonic_response(model, [0.0], Y)
    assert np.all(response.current_a == 0)
    assert np.all(response.mean_harvested_power_w == 0)
    # Static deflection: the body follows a uniform road lift rigidly.
    lift = harmonic_response(model, [0.0], np.full(model.n_corners, 0.01))
    np.testing.assert_allclose(lift.stroke_m, 0, atol=1e-15)
    np.testing.assert_allclose(lift.displacement[0, 0], 0.01, rtol=1e-12)
    transmissibility = power_transmissibility(model, frequency_grid(0, 1, 11))
    assert transmissibility.total_w_per_m2[0] == 0.0


def test_quarter_high_frequency_plateau():
    """For w >> the mechanical frequencies the tyre damper drives the wheel at a constant
    velocity c_t Y M^-1 e_w; the stroke rate tends to c_t Y m_b / (m_b m_w + m_s (m_b + m_w)),
    and the harvested power to R_e kappa^2 |s'|^2 / (2 |R + R_e + i w L|^2): a plateau that
    the coil inductance rolls off only near (R + R_e) / L."""
    model = build_model("quarter")
    mb, mw, ct = 300.0, 40.0, 264.7
    ms = model.equivalent_mass_kg
    kappa, L, Rt, Re = model.kappa_v_s_per_m, 9.4e-5, 20.0, 10.0
    stroke_rate = ct * mb / (mb * mw + ms * (mb + mw))
    f = np.array([300.0, 1e3, 3e3, 1e4, 1e5])
    w = 2 * np.pi * f
    limit = 0.5 * Re * kappa ** 2 * stroke_rate ** 2 / np.abs(Rt + 1j * w * L) ** 2
    power = harmonic_response(model, f, "Q").mean_harvested_power_w[:, 0]
    error = np.abs(power / limit - 1)
    assert np.all(np.diff(error) < 0)          # converges monotonically
    assert error[1] < 1e-2 and error[3] < 1e-4 and error[4] < 1e-5
    # The plateau (before the inductive roll-off) is about 45 W/m^2.
    assert limit[1] == pytest.approx(45.0, rel=0.01)


def test_quarter_peak_near_wheel_hop_estimate():
    model = build_model("quarter")
    ms = model.equivalent_mass_kg
    estimate = np.sqrt((130000.0 + 26000.0) / (40.0 + ms)) / (2 * np.pi)
    result = power_transmissibility(model)
    assert result.peaks[0].frequency_hz == pytest.approx(estimate, rel=0.03)
    assert result.peaks[0].frequency_hz == pytest.approx(8.6, abs=0.01)
    assert result.excitation == "Q"
    assert len(result.peaks) == 2


def _quarter_char_poly(mb, mw, ms, kt, ct, ks, c):
    """det(K + lam C + lam^2 M) of the quarter model, by hand: with a = k_s + c lam + m_s lam^2
    (the suspension), b = m_b lam^2 (body), d = k_t + c_t lam + m_w lam^2 (wheel on the
    tyre), the determinant of [[a + b, -a], [-a, a + d]] is a (b + d) + b d."""
    P = np.polynomial.Polynomial
    a, b, d = P([ks, c, ms]), P([0, 0, mb]), P([kt, ct, mw])
    return a * (b + d) + b * d


def test_quarter_kappa_to_zero_lightly_damped_peaks_at_undamped_frequencies():
    params = with_values(BASE, vehicle=dict(tyre_damping_n_s_per_m=0.0, shock_damping_n_s_per_m=20.0),
                         harvester=dict(loss_damping_n_s_per_m=0.0, load_resistance_ohm=1e6))
    model = build_model("quarter", params)
    ms = model.equivalent_mass_kg
    poly = _quarter_char_poly(300.0, 40.0, ms, 130000.0, 0.0, 26000.0, 0.0)
    # Undamped: only even powers; roots in lam^2 = -w^2.
    lam2 = np.roots([poly.coef[4], poly.coef[2], poly.coef[0]])
    expected = np.sort(np.sqrt(-lam2.real)) / (2 * np.pi)
    result = power_transmissibility(model, frequency_grid(0.0, 25.0, 25001))
    found = sorted(p.frequency_hz for p in result.peaks)
    assert len(found) == 2
    np.testing.assert_allclose(found, expected, rtol=1e-3)


def test_quarter_kappa_to_zero_damped_peaks_and_mechanical_limit():
    """Large load resistance: kappa^2/(R+R_e) -> 0; the power R_e |I|^2 / 2 tends to
    R_e kappa^2 |s'|^2 / (2 (R + R_e)^2) with s' the stroke rate of the purely mechanical
    2-DOF system, and its peaks lie near the damped frequencies of the characteristic
    polynomial."""
    Re = 1e6
    params = with_values(BASE, harvester=dict(load_resistance_ohm=Re))
    model = build_model("quarter", params)
    mb, mw, ms = 300.0, 40.0, model.equivalent_mass_kg
    kt, ct, ks, c = 130000.0, 264.7, 26000.0, 620.0
    f = frequency_grid(0.0, 25.0, 251)
    w = 2 * np.pi * f
    # Mechanical 2x2 solve by hand (q = [z, w], no circuit).
    Mm = np.array([[mb + ms, -ms], [-ms, mw + ms]])
    Cm = np.array([[c, -c], [-c, c + ct]])
    Km = np.array([[ks, -ks], [-ks, ks + kt]])
    s_rate = np.array([1j * wk * np.array([-1, 1]) @ np.linalg.solve(
        Km - wk ** 2 * Mm + 1j * wk * Cm, np.array([0, kt + 1j * wk * ct])) for wk in w])
    kappa, Rt = model.kappa_v_s_per_m, 10.0 + Re
    mechanical = 0.5 * Re * kappa ** 2 * np.abs(s_rate) ** 2 / Rt ** 2
    power = harmonic_response(model, f, "Q").mean_harvested_power_w[:, 0]
    np.testing.assert_allclose(power[1:], mechanical[1:], rtol=1e-3)
    roots = _quarter_char_poly(mb, mw, ms, kt, ct, ks, c).roots()
    damped = np.sort(np.abs(roots[roots.imag > 0].imag)) / (2 * np.pi)
    peaks = sorted(p.frequency_hz for p in power_transmissibility(model).peaks)
    np.testing.assert_allclose(peaks, damped, rtol=0.03)


def test_kappa_enters_as_generator_constant_times_ratio_over_radius():
    """Doubling k_e quadruples the low-frequency power (P ~ kappa^2 at fixed motion) up to
    the extra electrical damping; with a large resistance that damping is negligible."""
    f = np.array([2.0, 8.6, 20.0])
    base = with_values(BASE, harvester=dict(load_resistance_ohm=1e5))
    double = with_values(BASE, harvester=dict(load_resistance_ohm=1e5, generator_constant_v_s_per_rad=0.036))
    p1 = harmonic_response(build_model("quarter", base), f, "Q").mean_harvested_power_w
    p2 = harmonic_response(build_model("quarter", double), f, "Q").mean_harvested_power_w
    np.testing.assert_allclose(p2 / p1, 4.0, rtol=2e-3)


# --------------------------------------------------------------------------------------
# Peaks
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("model_name", MODEL_NAMES)
def test_peaks_are_refined_local_maxima_highest_first(model_name):
    model = build_model(model_name)
    result = power_transmissibility(model, frequency_grid(0, 25, 251))
    assert result.excitation == default_excited_wheel(model) == {"quarter": "Q", "half": "F", "full": "FR"}[model_name]
    heights = [p.total_w_per_m2 for p in result.peaks]
    assert heights == sorted(heights, reverse=True)
    for p in result.peaks:
        around = harmonic_response(model, [p.frequency_hz - 1e-3, p.frequency_hz, p.frequency_hz + 1e-3],
                                   result.excitation).mean_harvested_power_w.sum(axis=1)
        assert around[1] >= around[0] and around[1] >= around[2]
        assert around[1] == pytest.approx(p.total_w_per_m2, rel=1e-12)
    assert set(result.per_rsa_w_per_m2) == set(model.corner_names)
    np.testing.assert_allclose(sum(result.per_rsa_w_per_m2.values()), result.total_w_per_m2, rtol=1e-14)


def test_locate_peaks_parabola():
    f = np.linspace(0, 10, 101)
    v = -(f - 3.33) ** 2 + 5
    (peak,) = locate_peaks(f, v)
    assert peak.frequency_hz == pytest.approx(3.33, abs=1e-9)
    assert peak.total_w_per_m2 == pytest.approx(5.0, abs=1e-9)


def test_main_peak_needs_a_peak():
    result = power_transmissibility(build_model("quarter"), frequency_grid(0, 0.5, 11))
    assert result.peaks == ()
    with pytest.raises(InputError, match=r"^frequency grid = '0 to 0.5 Hz': must contain a power peak"):
        result.main_peak


# --------------------------------------------------------------------------------------
# Calibration
# --------------------------------------------------------------------------------------

def test_calibrate_flywheel_inertia_round_trip():
    result = calibrate_peak(8.6)
    assert result.parameter == "harvester.flywheel_inertia_kg_m2"
    assert result.value == pytest.approx(6.8e-3, rel=5e-3)
    assert result.initial_value == 6.8e-3
    assert abs(result.achieved_peak_hz - 8.6) < 1e-4
    assert result.parameters.harvester.flywheel_inertia_kg_m2 == result.value
    # Independently: rebuild and locate the peak on a different grid.
    model = build_model("quarter", result.parameters)
    peak = power_transmissibility(model, frequency_grid(0, 20, 2001)).main_peak.frequency_hz
    assert abs(peak - 8.6) < 1e-4
    # The default J_FW really is the 8.6 Hz one (within the 0.5 % the notes imply).
    assert main_peak_hz("quarter", BASE) == pytest.approx(8.6, abs=2e-3)


def test_calibrate_other_parameter_then_rebuild():
    result = calibrate_peak(9.2, parameter="vehicle.wheel_mass_kg")
    assert result.value < 40.0  # a lighter wheel raises the wheel-hop frequency
    rebuilt = ParameterSet().with_assignments([f"vehicle.wheel_mass_kg={result.value!r}"])
    peak = power_transmissibility(build_model("quarter", rebuilt), frequency_grid(0, 25, 1001)).main_peak
    assert abs(peak.frequency_hz - 9.2) < 1e-4


def test_calibrate_half_model():
    result = calibrate_peak(8.4, model_name="half")
    assert result.value > 6.8e-3
    peak = power_transmissibility(build_model("half", result.parameters)).main_peak
    assert abs(peak.frequency_hz - 8.4) < 1e-4


@pytest.mark.parametrize("kwargs,error,match", [
    (dict(target_peak_hz=0.0), InputError, r"\(0, 25\)"),
    (dict(target_peak_hz=30.0), InputError, r"\(0, 25\)"),
    (dict(target_peak_hz=float("nan")), InputError, r"\(0, 25\)"),
    (dict(target_peak_hz=20.0), InputError, "moves the quarter model's main peak only between"),
    (dict(target_peak_hz=8.6, parameter="harvester.flywheel"), ParameterError, "flywheel_inertia_kg_m2"),
    (dict(target_peak_hz=8.6, parameter="vehicle.cog_to_front_axle_m"), InputError, "must have a number > 0"),
])
def test_calibrate_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        calibrate_peak(**kwargs)


def test_studies_check_their_frequencies_like_the_solver():
    from regensus.solvers.frequency import frequency_axis
    from regensus.studies.frequency import compare_cog_positions, compare_models

    assert np.array_equal(frequency_axis(), frequency_grid())
    assert np.array_equal(frequency_axis([1.0, 2.5]), [1.0, 2.5])
    for study in (compare_models, compare_cog_positions):
        with pytest.raises(InputError, match=r"^frequency_hz = \[-1.0\]: must be a non-empty 1-D array"):
            study(frequency_hz=[-1.0])

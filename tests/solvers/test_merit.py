"""Tests of regensus.solvers.merit: the figures of merit, exactly from the PSD and from the
harmonic response.

References are independent of the module's modal route where it matters: the closed form
of Zuo and Zhang (J. Vib. Acoust. 2013) for the total power a quarter car without tyre
damping dissipates on an n^-2 road, adaptive quadrature over temporal frequency of
``|H|^2 G`` with H from the direct harmonic solve, ISO 2631-1's weighted RMS from a PSD,
time samples of a sine for the exact fractions, and scipy's normal distribution.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad_vec, simpson
from scipy.stats import norm

from regensus.errors import InputError
from regensus.excitation.iso8608 import ROAD_CLASSES, RoadSpectrum
from regensus.excitation.sine_road import SineRoad
from regensus.model.assembly import build_model
from regensus.model.outputs import GRAVITY_M_PER_S2, static_corner_loads_n
from regensus.parameters import ParameterSet
from regensus.solvers import spectral_moments
from regensus.solvers.frequency import harmonic_response
from regensus.solvers.merit import (FLAT_NAMES, expected_merit, expected_merit_grid, harmonic_merit,
                                    output_amplitudes, sine_road_merit)
from regensus.solvers.spectral_moments import simpson_weights
from regensus.solvers.stochastic import expected_power
from regensus.solvers.weighting import weighted_rms_from_psd

MODELS = ("quarter", "half", "full")
CLASS_C = RoadSpectrum.from_class("C")
#: Body modes near 1.3 Hz, wheel hop near 8.6 Hz: breakpoints for adaptive quadrature.
PEAKS_HZ = (0.8, 1.1, 1.3, 1.5, 2.0, 7.0, 8.6, 10.0)


def with_vehicle(**values) -> ParameterSet:
    return ParameterSet().updated({"vehicle": values})


def mean_squares(fm) -> dict:
    """Every variance-like figure (RMS squared, powers) under one flat name."""
    out = {"body": fm.comfort.body_acceleration_rms_m_per_s2 ** 2,
           "weighted": fm.comfort.weighted_acceleration_rms_m_per_s2 ** 2}
    for attribute in ("pitch", "roll"):
        value = getattr(fm.comfort, f"{attribute}_acceleration_rms_rad_per_s2")
        if value is not None:
            out[attribute] = value ** 2
    for c, value in fm.road_holding.tyre_force_rms_n.items():
        out[f"force_{c}"] = value ** 2
    for c, value in fm.working_space.stroke_rms_m.items():
        out[f"stroke_{c}"] = value ** 2
    flow = fm.energy_flow
    for name in ("road_input_w", "tyre_damping_w", "shock_damping_w", "loss_damping_w", "coil_w",
                 "harvested_w"):
        out[name] = getattr(flow, name)
    return out


def assert_same(a: dict, b: dict, rtol: float, atol: float = 0.0):
    assert a.keys() == b.keys()
    for key in a:
        assert a[key] == pytest.approx(b[key], rel=rtol, abs=atol), key


# --------------------------------------------------------------------------------------------
# Closed form and the energy account
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("values", [
    {},
    {"body_mass_kg": 600.0, "wheel_mass_kg": 25.0},
    {"suspension_stiffness_n_per_m": 60_000.0, "shock_damping_n_s_per_m": 1500.0,
     "tyre_stiffness_n_per_m": 250_000.0},
    {"shock_damping_n_s_per_m": 100.0, "wheel_mass_kg": 80.0},
])
def test_zuo_zhang_total_dissipation_on_an_n2_road(values):
    """c_t = 0 on Gd(n) = Gd(n0) (n0 / n)^2: the road velocity is white, and the quarter
    car dissipates pi^2 k_t Gd(n0) n0^2 v whatever its masses, springs and dampers. On the
    band 1e-4 to 1e3 cycle/m with 8001 points the integral is within 2e-10 of it (measured);
    1e-8 is asserted."""
    params = with_vehicle(tyre_damping_n_s_per_m=0.0, **values)
    model = build_model("quarter", params)
    road = RoadSpectrum(2.56e-4, waviness=2.0, n_min_cycles_per_m=1e-4, n_max_cycles_per_m=1e3)
    for v in (10.0, 30.0):
        fm = expected_merit(model, road, v, points=8001)
        exact = math.pi ** 2 * params.vehicle.tyre_stiffness_n_per_m * 2.56e-4 * 0.1 ** 2 * v
        assert fm.energy_flow.dissipated_w == pytest.approx(exact, rel=1e-8)
        assert fm.energy_flow.road_input_w == pytest.approx(exact, rel=1e-8)
        assert fm.energy_flow.tyre_damping_w == 0.0


@pytest.mark.parametrize("load_ohm", [3.0, 10.0, 40.0])
def test_harvested_share_of_the_coil_power(load_ohm):
    """The coil converts kappa s' I; R_e / (R + R_e) of it reaches the load. The converted
    power is computed here from the direct harmonic solve (stroke rate and current)."""
    params = ParameterSet().updated({"harvester": {"load_resistance_ohm": load_ohm}})
    model = build_model("half", params)
    share = load_ohm / (model.harvester.coil_resistance_ohm + load_ohm)
    kappa = model.kappa_v_s_per_m
    for f in (1.2, 8.0, 30.0):
        response = harmonic_response(model, [f], {"F": 0.01, "R": 0.004j})
        converted = 0.5 * kappa * np.real(response.stroke_rate_m_per_s * np.conj(response.current_a))[0]
        fm = harmonic_merit(model, f, {"F": 0.01, "R": 0.004j})
        flow = fm.energy_flow
        for i, c in enumerate(model.corner_names):
            assert flow.harvested_per_rsa_w[c] == pytest.approx(share * converted[i], rel=1e-10)
        assert flow.harvested_w / (flow.harvested_w + flow.coil_w) == pytest.approx(share, rel=1e-12)
    flow = expected_merit(model, CLASS_C, 20.0).energy_flow
    assert flow.harvested_w / (flow.harvested_w + flow.coil_w) == pytest.approx(share, rel=1e-12)


@pytest.mark.parametrize("cog", ["centre", "c"])
def test_energy_flow_adds_up(cog):
    params = ParameterSet(ParameterSet().vehicle.with_cog(cog), ParameterSet().harvester)
    for name in MODELS:
        model = build_model(name, params)
        cases = [expected_merit(model, CLASS_C, v, n_tracks=k) for v in (3.0, 25.0) for k in (1, 2)]
        cases += [harmonic_merit(model, f, model.corner_names[-1]) for f in (1.1, 9.0, 60.0)]
        for fm in cases:
            flow = fm.energy_flow
            assert flow.road_input_w == pytest.approx(flow.dissipated_w, rel=1e-9)
            assert flow.dissipated_w > flow.shock_damping_w > flow.harvested_w > 0
            assert flow.efficiency == pytest.approx(flow.harvested_w / flow.dissipated_w)
            assert flow.harvested_w == pytest.approx(sum(flow.harvested_per_rsa_w.values()), rel=1e-14)


@pytest.mark.parametrize("name", MODELS)
def test_harvested_power_is_expected_power(models, name):
    for v in (2.0, 20.0, 40.0):
        for k in (1, 2):
            fm = expected_merit(models[name], CLASS_C, v, n_tracks=k)
            ep = expected_power(models[name], CLASS_C, v, n_tracks=k)
            assert fm.energy_flow.harvested_w == pytest.approx(ep.total_power_w, rel=1e-10)
            for c, p in ep.per_rsa_power_w.items():
                assert fm.energy_flow.harvested_per_rsa_w[c] == pytest.approx(p, rel=1e-10)


# --------------------------------------------------------------------------------------------
# Transmissibilities
# --------------------------------------------------------------------------------------------


def test_more_shock_damping_lowers_the_body_peak_and_raises_it_above_wheel_hop():
    f = np.linspace(0.3, 30.0, 3000)
    gains = {}
    for c_s in (300.0, 520.0, 1500.0):
        model = build_model("quarter", with_vehicle(shock_damping_n_s_per_m=c_s))
        gains[c_s] = np.abs(output_amplitudes(model, f, "Q")["body_acceleration_m_per_s2"])
    body, high = f < 3.0, f > 15.0
    peaks = [gains[c][body].max() for c in (300.0, 520.0, 1500.0)]
    assert peaks[0] > peaks[1] > peaks[2]
    for lower, higher in ((300.0, 520.0), (520.0, 1500.0)):
        assert np.all(gains[higher][high] > gains[lower][high])


@pytest.mark.parametrize("tyre_damping", [0.0, 264.7])
def test_tyre_force_tends_to_the_tyre_impedance_at_high_frequency(tyre_damping):
    """Far above wheel hop the wheel stands still: F / Y -> k_t + i w c_t. The wheel moves by
    about |k_t + i w c_t| / (w^2 m) of the road, so the relative gap shrinks like that."""
    params = with_vehicle(tyre_damping_n_s_per_m=tyre_damping)
    for name in MODELS:
        model = build_model(name, params)
        wheel = model.corner_names[0]
        kt = model.vehicle.tyre_stiffness_n_per_m
        gaps = []
        for f in (300.0, 3000.0, 30000.0):
            w = 2 * np.pi * f
            impedance = abs(kt + 1j * w * tyre_damping)
            force = output_amplitudes(model, [f], wheel)[f"tyre_force_{wheel}_n"][0]
            gap = abs(abs(force) / impedance - 1)
            assert gap < 2 * impedance / (w ** 2 * model.vehicle.wheel_mass_kg)
            gaps.append(gap)
        assert gaps[0] > gaps[1] > gaps[2]


def test_output_rows_are_the_motion_they_name(models):
    """Each output against the displacements of the direct solve, and the signs: at 4 Hz
    (above the body modes, below wheel hop) the wheel follows the road and the body hardly
    moves, so a rising road compresses the stroke; at 40 Hz the wheel stands still and a
    rising road compresses the tyre."""
    x, y = 0.9, -0.4
    for name in MODELS:
        model = models[name]
        wheel = model.corner_names[0]
        f = np.array([0.01, 1.3, 4.0, 9.0, 40.0])
        w = 2 * np.pi * f
        response = harmonic_response(model, f, wheel)
        out = output_amplitudes(model, f, wheel, seat_m=(x, y))
        Q = dict(zip(model.body_dofs, response.displacement.T))
        arms = {"heave": 1.0, "pitch": x, "roll": y}
        seat = sum(arms[d] * Q[d] for d in model.body_dofs)
        np.testing.assert_allclose(out["seat_acceleration_m_per_s2"], -w ** 2 * seat, rtol=1e-9)
        np.testing.assert_allclose(out["body_acceleration_m_per_s2"], -w ** 2 * Q["heave"], rtol=1e-9)
        for d in model.body_dofs[1:]:
            np.testing.assert_allclose(out[f"{d}_acceleration_rad_per_s2"], -w ** 2 * Q[d], rtol=1e-9)
        kt, ct = model.vehicle.tyre_stiffness_n_per_m, model.vehicle.tyre_damping_n_s_per_m
        for i, c in enumerate(model.corner_names):
            wheel_motion = response.displacement[:, len(model.body_dofs) + i]
            road = response.road_m[:, i]
            np.testing.assert_allclose(out[f"tyre_force_{c}_n"], (kt + 1j * w * ct) * (road - wheel_motion),
                                       rtol=1e-9, atol=1e-12 * kt)
            np.testing.assert_allclose(out[f"stroke_{c}_m"], response.stroke_m[:, i], rtol=1e-9, atol=1e-15)
        assert out[f"stroke_{wheel}_m"][2].real > 0.5
        assert out[f"tyre_force_{wheel}_n"][4].real > 0.9 * kt


# --------------------------------------------------------------------------------------------
# Scaling, cross-checks, identities
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", MODELS)
def test_one_class_rougher_multiplies_every_variance_by_four(models, name):
    model = models[name]
    speeds = [4.0, 17.0, 33.0]
    grid = expected_merit_grid(model, CLASS_C, speeds, ("A", "B", "C", "D"), n_tracks=2,
                               seat_m=(0.4, 0.2))
    for k, v in enumerate(speeds):
        for lower, upper in (("A", "B"), ("B", "C"), ("C", "D")):
            a, b = mean_squares(grid[lower][k]), mean_squares(grid[upper][k])
            assert_same({key: 4 * value for key, value in a.items()}, b, rtol=1e-12)
            assert (grid[upper][k].flat()["body_acceleration_rms_m_per_s2"]
                    == pytest.approx(2 * grid[lower][k].flat()["body_acceleration_rms_m_per_s2"],
                                     rel=1e-12))
        # Scaled from C equals integrated on that class's own spectrum.
        direct = expected_merit(model, RoadSpectrum.from_class("A"), v, n_tracks=2, seat_m=(0.4, 0.2))
        assert_same(mean_squares(grid["A"][k]), mean_squares(direct), rtol=1e-12)
        assert grid["A"][k].road_holding.lift_off_probability == direct.road_holding.lift_off_probability


def test_psd_route_agrees_with_quadrature_of_the_direct_response(models):
    """The tyre force and Wk-weighted body acceleration of the half model: adaptive quadrature
    over temporal frequency of |H|^2 G with H from the direct solve (no eigenvectors)."""
    model, v = models["half"], 20.0
    delays = np.array([c.behind_front_axle_m for c in model.corners])

    def integrand(f):
        n = f / v
        amplitudes = np.exp(-2j * np.pi * n * delays)  # one track: both wheels, delayed
        out = output_amplitudes(model, [f], amplitudes)
        g = CLASS_C.gd_n0_m3 * (n / CLASS_C.n0_cycles_per_m) ** -2 / v
        return np.array([abs(out["tyre_force_R_n"][0]) ** 2, abs(out["stroke_F_m"][0]) ** 2]) * g

    lo, hi = v * CLASS_C.n_min_cycles_per_m, v * CLASS_C.n_max_cycles_per_m
    want, _ = quad_vec(integrand, lo, hi, epsrel=1e-11, epsabs=0.0, points=PEAKS_HZ, limit=20000)
    fm = expected_merit(model, CLASS_C, v)
    assert fm.road_holding.tyre_force_rms_n["R"] ** 2 == pytest.approx(want[0], rel=1e-8)
    assert fm.working_space.stroke_rms_m["F"] ** 2 == pytest.approx(want[1], rel=1e-8)
    # Wk: ISO 2631-1's weighted RMS of the acceleration PSD on a fine grid (trapezoid).
    f = np.geomspace(lo, hi, 40_001)
    accel = output_amplitudes(model, f, np.exp(-2j * np.pi * (f / v)[:, None] * delays))
    psd = np.abs(accel["body_acceleration_m_per_s2"]) ** 2 * CLASS_C.psd(f / v) / v
    want_wk = weighted_rms_from_psd(f, psd, "Wk")
    assert fm.comfort.weighted_acceleration_rms_m_per_s2 == pytest.approx(want_wk, rel=1e-6)


@pytest.mark.parametrize("name", ["quarter", "full"])
def test_narrow_band_road_is_a_sine_of_the_same_variance(models, name):
    """A road of one wavenumber n_c and variance sigma^2 is, for second moments, a sine of
    amplitude sqrt(2) sigma with the wheels' delays as phases. Over a band n_c (1 +- eps) the
    response and the delayed phases change, so the two differ at second order in eps: 1.3e-8
    relative was measured for eps = 1e-5 where heave and pitch nearly cancel."""
    model, v, nc = models[name], 15.0, 0.45
    band = RoadSpectrum(1e-4, n_min_cycles_per_m=nc * (1 - 1e-5), n_max_cycles_per_m=nc * (1 + 1e-5))
    amplitude = math.sqrt(2 * band.variance_m2())
    delays = np.array([c.behind_front_axle_m for c in model.corners])
    sine = harmonic_merit(model, v * nc, amplitude * np.exp(-2j * np.pi * nc * delays))
    random = expected_merit(model, band, v, points=201)
    assert_same(mean_squares(random), mean_squares(sine), rtol=1e-7, atol=1e-20)


def test_modal_route_equals_the_direct_solve(models, monkeypatch):
    cases = [(name, k) for name in MODELS for k in (1, 2)]
    modal = {case: expected_merit(models[case[0]], CLASS_C, 12.0, n_tracks=case[1], seat_m=(1.0, -0.5))
             for case in cases}
    harmonic = {name: harmonic_merit(models[name], 7.3, models[name].corner_names[0]) for name in MODELS}
    monkeypatch.setattr(spectral_moments, "MODAL_CONDITION_LIMIT", 0.0)
    for name, k in cases:
        direct = expected_merit(models[name], CLASS_C, 12.0, n_tracks=k, seat_m=(1.0, -0.5))
        assert_same(mean_squares(modal[name, k]), mean_squares(direct), rtol=1e-9, atol=1e-30)
    for name in MODELS:
        direct = harmonic_merit(models[name], 7.3, models[name].corner_names[0])
        assert_same(mean_squares(harmonic[name]), mean_squares(direct), rtol=1e-9, atol=1e-30)


def test_full_with_equal_sides_is_the_half_model(models):
    half, full = models["half"], models["full"]
    for fh, ff in [(expected_merit(half, CLASS_C, v), expected_merit(full, CLASS_C, v))
                   for v in (5.0, 25.0)] + \
                  [(harmonic_merit(half, f, {"F": 0.02, "R": -0.01j}),
                    harmonic_merit(full, f, {"FL": 0.02, "FR": 0.02, "RL": -0.01j, "RR": -0.01j}))
                   for f in (1.3, 11.0)]:
        a, b = fh.flat(), ff.flat()
        for key in ("body_acceleration_rms_m_per_s2", "weighted_acceleration_rms_m_per_s2",
                    "pitch_acceleration_rms_rad_per_s2", "tyre_force_rms_max_n", "tyre_load_ratio_max",
                    "lift_off_probability_max", "stroke_rms_max_m", "stroke_exceedance_max",
                    "harvest_efficiency"):
            assert b[key] == pytest.approx(a[key], rel=1e-9, abs=1e-300), key
        for key in ("harvested_power_w", "road_input_power_w", "dissipated_power_w"):
            assert b[key] == pytest.approx(2 * a[key], rel=1e-9), key
        # Zero but for rounding, which the square root of a mean square lifts to ~1e-8.
        assert b["roll_acceleration_rms_rad_per_s2"] < 1e-6 * b["pitch_acceleration_rms_rad_per_s2"]
        for side in ("L", "R"):
            for axle in ("F", "R"):
                assert ff.road_holding.tyre_force_rms_n[axle + side] == pytest.approx(
                    fh.road_holding.tyre_force_rms_n[axle], rel=1e-9)
                assert ff.working_space.stroke_rms_m[axle + side] == pytest.approx(
                    fh.working_space.stroke_rms_m[axle], rel=1e-9)


@pytest.mark.parametrize("n_tracks", [1, 2])
def test_symmetric_vehicle_has_equal_left_and_right(models, n_tracks):
    fm = expected_merit(models["full"], CLASS_C, 20.0, n_tracks=n_tracks)
    for axle in ("F", "R"):
        for group in (fm.road_holding.tyre_force_rms_n, fm.road_holding.lift_off_probability,
                      fm.working_space.stroke_rms_m, fm.working_space.stroke_exceedance,
                      fm.energy_flow.harvested_per_rsa_w):
            assert group[axle + "L"] == pytest.approx(group[axle + "R"], rel=1e-9)
    # One track: both sides move together, so the body does not roll.
    roll = fm.comfort.roll_acceleration_rms_rad_per_s2
    pitch = fm.comfort.pitch_acceleration_rms_rad_per_s2
    assert (roll < 1e-6 * pitch) if n_tracks == 1 else (roll > 0.5 * pitch)


def test_sine_road_phases_select_heave_or_pitch(models):
    """Half model, COG centred: a sine as long as the wheelbase puts both wheels in phase (the
    body only heaves); twice as long puts them in antiphase (it only pitches)."""
    half = models["half"]
    base = half.vehicle.wheelbase_m
    heave = sine_road_merit(half, SineRoad(0.01, base), 10.0)
    pitch = sine_road_merit(half, SineRoad(0.01, 2 * base), 10.0)
    assert heave.frequency_hz == pytest.approx(10.0 / base) and heave.speed_m_per_s == 10.0
    assert heave.comfort.pitch_acceleration_rms_rad_per_s2 < 1e-9 * heave.comfort.body_acceleration_rms_m_per_s2
    assert pitch.comfort.body_acceleration_rms_m_per_s2 < 1e-9 * pitch.comfort.pitch_acceleration_rms_rad_per_s2
    # The seat at the front axle feels the pitch: l_f theta''.
    front = sine_road_merit(half, SineRoad(0.01, 2 * base), 10.0, seat_m=(half.vehicle.front_distance_m, 0))
    assert front.comfort.seat_weighted_acceleration_rms_m_per_s2 > 0.1


# --------------------------------------------------------------------------------------------
# Probabilities, static load, comfort band, stillness
# --------------------------------------------------------------------------------------------


def test_harmonic_fractions_are_exact():
    """Lift-off and exceedance against a sampled period of the force and the stroke."""
    model = build_model("quarter")
    static = static_corner_loads_n(model)["Q"]
    for f, y in ((8.6, 0.01), (8.6, 0.03), (2.0, 0.05), (1.0, 1e-4)):
        fm = harmonic_merit(model, f, {"Q": y}, max_stroke_m=0.05)
        out = output_amplitudes(model, [f], {"Q": y})
        phase = np.linspace(0, 2 * np.pi, 2_000_000, endpoint=False)
        force = np.real(out["tyre_force_Q_n"][0] * np.exp(1j * phase))
        stroke = np.real(out["stroke_Q_m"][0] * np.exp(1j * phase))
        assert fm.road_holding.lift_off_probability["Q"] == pytest.approx(np.mean(force < -static), abs=1e-5)
        assert fm.working_space.stroke_exceedance["Q"] == pytest.approx(np.mean(np.abs(stroke) > 0.05), abs=1e-5)
        assert fm.road_holding.tyre_force_rms_n["Q"] == pytest.approx(np.sqrt(np.mean(force ** 2)), rel=1e-9)
    assert harmonic_merit(model, 8.6, {"Q": 0.03}).road_holding.lift_off_probability["Q"] > 0.2


def test_random_probabilities_are_gaussian(models):
    fm = expected_merit(models["full"], RoadSpectrum.from_class("F"), 30.0, max_stroke_m=0.08)
    for c in models["full"].corner_names:
        sigma_f = fm.road_holding.tyre_force_rms_n[c]
        static = fm.road_holding.static_load_n[c]
        assert fm.road_holding.lift_off_probability[c] == pytest.approx(norm.cdf(-static / sigma_f), rel=1e-12)
        assert fm.road_holding.tyre_load_ratio[c] == pytest.approx(sigma_f / static, rel=1e-15)
        sigma_s = fm.working_space.stroke_rms_m[c]
        assert fm.working_space.stroke_exceedance[c] == pytest.approx(2 * norm.cdf(-0.08 / sigma_s), rel=1e-12)
    flat = fm.flat()
    assert tuple(flat) == FLAT_NAMES
    assert 1e-3 < flat["lift_off_probability_max"] < 0.5 and 1e-3 < flat["stroke_exceedance_max"] < 1


def test_static_loads_follow_the_cog():
    params = ParameterSet(ParameterSet().vehicle.with_cog("c"), ParameterSet().harvester)
    vehicle = params.vehicle  # l_f 0.8, l_b 2.4 of 3.2; l_l 1.05, l_r 0.35 of 1.4
    loads = static_corner_loads_n(build_model("full", params))
    g, mb, mw = GRAVITY_M_PER_S2, vehicle.body_mass_kg, vehicle.wheel_mass_kg
    assert loads["FL"] == pytest.approx((mb * 0.75 * 0.25 + mw) * g, rel=1e-14)
    assert loads["RR"] == pytest.approx((mb * 0.25 * 0.75 + mw) * g, rel=1e-14)
    assert sum(loads.values()) == pytest.approx((mb + 4 * mw) * g, rel=1e-14)
    half = static_corner_loads_n(build_model("half", params))
    assert half == pytest.approx({"F": (mb / 2 * 0.75 + mw) * g, "R": (mb / 2 * 0.25 + mw) * g}, rel=1e-14)
    assert static_corner_loads_n(build_model("quarter", params)) == pytest.approx({"Q": (mb / 4 + mw) * g})


def test_standing_still_and_the_comfort_band(models):
    for name in MODELS:
        fm = expected_merit(models[name], CLASS_C, 0.0, seat_m=(0.0, 0.0))
        flat = fm.flat()
        assert all(value in (0.0, None) for value in flat.values()), flat
        assert fm.comfort.comfort_band == "not uncomfortable"
    # The paper's car at 20 m/s on class C: a_w about 0.6 m/s^2, fairly uncomfortable at worst.
    fm = expected_merit(models["full"], CLASS_C, 20.0)
    assert fm.comfort.comfort_band == "a little uncomfortable to fairly uncomfortable"
    assert fm.comfort.weighted_acceleration_rms_m_per_s2 < fm.comfort.body_acceleration_rms_m_per_s2


def test_simpson_weights_are_scipys():
    rng = np.random.default_rng(1)
    for n in (3, 4, 7, 10, 4001):
        x = np.cumsum(rng.uniform(0.1, 1.0, n))
        y = rng.normal(size=n)
        assert simpson_weights(x) @ y == pytest.approx(simpson(y, x=x), rel=1e-12, abs=1e-12)


# --------------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("call, match", [
    (lambda m: expected_merit(m, CLASS_C, 20.0, seat_m=(1.7, 0.0)),
     r"^seat_m = \(1.7, 0.0\): must lie on the body: x in \[-1.6, 1.6\] m .* y in \[-0.7, 0.7\] m"),
    (lambda m: expected_merit(m, CLASS_C, 20.0, seat_m=(0.0, -0.71)), r"^seat_m = \(0.0, -0.71\): must lie on the body"),
    (lambda m: expected_merit(m, CLASS_C, 20.0, seat_m=(math.nan, 0.0)), r"^seat_m = \(nan, 0.0\): must lie on the body"),
    (lambda m: expected_merit(m, CLASS_C, 20.0, seat_m=(1.0,)), r"^seat_m = \(1.0,\): must be two numbers"),
    (lambda m: expected_merit(m, CLASS_C, 20.0, max_stroke_m=0.0), r"^max_stroke_m = 0.0: must be a finite number > 0"),
    (lambda m: harmonic_merit(m, 2.0, "Q", max_stroke_m=-0.1), r"^max_stroke_m = -0.1: must be a finite number > 0"),
    (lambda m: expected_merit(m, CLASS_C, 20.0, max_stroke_m=math.nan), r"^max_stroke_m = nan: must be"),
    (lambda m: expected_merit(m, CLASS_C, math.nan), r"^speed_m_per_s = nan: must lie in \[0, 150\] m/s"),
    (lambda m: expected_merit_grid(m, CLASS_C, [5.0, -1.0]), r"^speeds_m_per_s\[1\] = -1.0: must lie in \[0, 150\]"),
    (lambda m: expected_merit(m, CLASS_C, 20.0, n_tracks=3), r"^n_tracks = 3: must be 1 or 2$"),
    (lambda m: expected_merit_grid(m, CLASS_C, [20.0], ("Z",)), r"^road class = 'Z': must be one of A, B"),
    (lambda m: harmonic_merit(m, 0.0, "Q"), r"^frequency_hz = 0.0: must lie in \(0, 1e\+12\] Hz"),
    (lambda m: harmonic_merit(m, math.nan, "Q"), r"^frequency_hz = nan: must lie in"),
    (lambda m: harmonic_merit(m, 2.0, {"Q": math.nan}), r"^amplitude of wheel Q = \(nan\+0j\): must be a finite"),
    (lambda m: sine_road_merit(m, SineRoad(0.01, 1.0), 0.0), r"^speed_m_per_s = 0.0: must be > 0 m/s"),
])
def test_bad_input_is_refused_in_one_line(models, call, match):
    with pytest.raises(InputError, match=match) as info:
        call(models["quarter"])
    assert "\n" not in str(info.value)


def test_seat_limits_follow_the_cog():
    params = ParameterSet(ParameterSet().vehicle.with_cog("c"), ParameterSet().harvester)
    model = build_model("full", params)
    expected_merit(model, CLASS_C, 10.0, seat_m=(0.8, 1.05))  # the front left wheel: on the body
    with pytest.raises(InputError, match=r"x in \[-2.4, 0.8\] m .* y in \[-0.35, 1.05\] m"):
        expected_merit(model, CLASS_C, 10.0, seat_m=(0.81, 0.0))
    assert dataclasses.is_dataclass(expected_merit(model, CLASS_C, 10.0))

"""Time-domain properties over the parameter space (issue 9, item 3).

* The energy account of a run closes (road work = dissipation + harvest + change of stored
  energy), every dissipated and harvested term is non-negative, and the harvested energy
  never exceeds the road's work plus the energy stored at the start.
* Frequency and time domains agree in steady state: a run started on the harmonic steady
  state of a sine road stays on it (mean power over whole periods, final state).
* Scaling the road by a scales every energy by a^2; a full model whose left and right
  wheels see the same road is two half models.
* The expected power on an ISO 8608 road equals the simulated mean over one period of a
  periodic realization (see that test for why the interval is a quadrature tolerance).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.fft
from hypothesis import assume, example, given, strategies as st

from parameter_space import examples, parameter_sets, slowest_decay_rate
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.parameters import ParameterSet, VehicleParameters
from regensus.excitation.profiles import RoadProfile, generate_road
from regensus.excitation.sine_road import SineRoad
from regensus.excitation.wheel_inputs import harmonic_wheel_inputs, wheel_inputs
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.modal import modal_analysis
from regensus.solvers.frequency import harmonic_response
from regensus.solvers.stochastic import expected_power
from regensus.solvers.timedomain import TimeDomainSimulator

models_names = st.sampled_from(MODEL_NAMES)
seeds = st.integers(0, 2 ** 32 - 1)
speeds = st.floats(5.0, 30.0)
ENERGY_FIELDS = ("road_work_j", "tyre_damping_j", "shock_damping_j", "loss_damping_j",
                 "coil_resistance_j", "harvested_j", "stored_initial_j", "stored_final_j")
SPECTRUM_C = RoadSpectrum.from_class("C")


def fastest_mode_hz(model) -> float:
    """Natural frequency of the fastest oscillatory mechanical mode [Hz]."""
    return max(mode.natural_frequency_hz for mode in modal_analysis(model).oscillatory_modes)


def resolving_step_s(model, road_hz: float, samples_per_period: float = 20.0) -> float:
    """A step with `samples_per_period` samples of the fastest mode and the road's top frequency."""
    return 1.0 / (samples_per_period * max(fastest_mode_hz(model), road_hz))


def random_state(model, rng: np.random.Generator) -> np.ndarray:
    """A start away from rest: displacements ~1 cm, rates ~1 cm/s, currents ~10 mA."""
    return 1e-2 * rng.standard_normal(model.n_states)


def short_drive(model, seed: int, speed: float, duration_s: float = 1.5):
    """A class C road long enough for `duration_s` at `speed`, and a step resolving it."""
    length = speed * duration_s + model.vehicle.wheelbase_m + 1.0
    road = generate_road(SPECTRUM_C, length, 0.05, rng=seed)
    step = resolving_step_s(model, speed * SPECTRUM_C.n_max_cycles_per_m)
    return road, step


@examples(0.5)
@given(parameter_sets(), models_names, speeds, seeds)
def test_energy_account_closes_and_harvest_is_bounded_by_the_road_work(params, name, speed, seed):
    model = build_model(name, params)
    road, step = short_drive(model, seed, speed)
    x0 = random_state(model, np.random.default_rng(seed))
    energy = TimeDomainSimulator(model, step).run_drive(road, speed, 1.5, x0=x0).energy
    # Exact integrals of quadratic forms: the account closes to rounding (about 1e-11 is
    # seen over the parameter space; 1e-9 leaves room for longer or stiffer runs).
    assert energy.relative_imbalance < 1e-9, energy.to_dict()
    for field in ("tyre_damping_j", "shock_damping_j", "loss_damping_j", "coil_resistance_j",
                  "harvested_j", "stored_initial_j", "stored_final_j"):
        assert getattr(energy, field) >= 0, (field, energy.to_dict())
    # What is harvested came from the road or from what was stored at the start.
    slack = 1e-9 * max(abs(energy.road_work_j), energy.stored_initial_j)
    assert energy.harvested_j <= energy.road_work_j + energy.stored_initial_j + slack


@examples(0.5)
@given(parameter_sets(), models_names, st.floats(math.log(0.3), math.log(30.0)).map(math.exp),
       st.floats(0.0, 2 * math.pi))
def test_run_started_on_the_harmonic_steady_state_stays_on_it(params, name, frequency_hz, phase):
    model = build_model(name, params)
    road, speed = SineRoad(0.01, 1.0, phase), frequency_hz  # 1 m wavelength: f = v
    harmonic = harmonic_wheel_inputs(model, road, speed)
    response = harmonic_response(model, [frequency_hz], harmonic.amplitudes_m)
    # Samples per period: at least 100, and 20 per period of the fastest mode.
    per_period = max(100, math.ceil(20 * fastest_mode_hz(model) / frequency_hz))
    periods = 4
    step = 1.0 / (frequency_hz * per_period)
    t = step * np.arange(periods * per_period + 1)
    # The piecewise-linear (first-order-hold) input carries the sine scaled by
    # sinc^2(1/N) at N samples per period; its steady state is the harmonic one scaled alike.
    sampled = np.sinc(1.0 / per_period) ** 2
    omega = 2 * np.pi * frequency_hz
    Q, I = response.displacement[0], response.current_a[0]
    phasor = sampled * np.concatenate([Q, 1j * omega * Q, I])
    # reduce=False: the exact path; the default reduction is compared with it below.
    run = TimeDomainSimulator(model, step, reduce=False).run(
        wheel_inputs(model, road, speed, t), x0=phasor.real, keep_series=False)
    p_time = np.array([run.mean_per_rsa_power_w[c] for c in model.corner_names])
    p_freq = response.mean_harvested_power_w[0] * sampled ** 2
    # What is left: the input's harmonics at (kN +- 1) f and the small transient they start,
    # O(1/N^2) of the fundamental's effect at most; up to 1.6e-6 is seen, the bound is 2e-5.
    assert np.all(np.abs(p_time / p_freq - 1) < 2e-5), (p_time, p_freq)
    expected_final = (phasor * np.exp(1j * omega * t[-1])).real
    for part in (model.displacement_slice, model.velocity_slice, model.current_slice):
        scale = np.abs(phasor[part]).max()
        assert np.abs(run.final_state[part] - expected_final[part]).max() < 1e-4 * scale


@examples(0.5)
@given(parameter_sets(), models_names, speeds, seeds, st.floats(1e-2, 1e2))
def test_scaling_the_road_by_a_scales_every_energy_by_a_squared(params, name, speed, seed, a):
    model = build_model(name, params)
    road, step = short_drive(model, seed, speed)
    scaled_road = RoadProfile(road.spacing_m, a * road.elevation_m, a * road.slope,
                              road.max_spatial_frequency_cycles_per_m)
    simulator = TimeDomainSimulator(model, step)
    one = simulator.run_drive(road, speed, 1.5)
    scaled = simulator.run_drive(scaled_road, speed, 1.5)
    scale = max(abs(one.energy.road_work_j), one.energy.stored_final_j)
    for field in ENERGY_FIELDS:
        assert abs(getattr(scaled.energy, field) - a ** 2 * getattr(one.energy, field)) \
            <= 1e-9 * a ** 2 * scale, field
    for corner, power in one.mean_per_rsa_power_w.items():
        assert abs(scaled.mean_per_rsa_power_w[corner] / (a ** 2 * power) - 1) < 1e-9


@examples(0.25)
@given(parameter_sets(centred=True), speeds, seeds)
def test_full_model_on_one_track_is_two_half_models_in_the_time_domain(params, speed, seed):
    half, full = build_model("half", params), build_model("full", params)
    road, step = short_drive(full, seed, speed)
    step = min(step, short_drive(half, seed, speed)[1])
    p_half = TimeDomainSimulator(half, step).run_drive(road, speed, 1.5)
    # reduce=False: the full 4-wheel system, not the simulator's reduction of equal wheels.
    p_full = TimeDomainSimulator(full, step, reduce=False).run_drive(road, speed, 1.5)
    for full_corner, half_corner in (("FL", "F"), ("FR", "F"), ("RL", "R"), ("RR", "R")):
        assert abs(p_full.mean_per_rsa_power_w[full_corner]
                   / p_half.mean_per_rsa_power_w[half_corner] - 1) < 1e-7
    for field in ENERGY_FIELDS:
        reference = 2 * getattr(p_half.energy, field)
        assert abs(getattr(p_full.energy, field) - reference) <= 1e-7 * abs(2 * p_half.energy.road_work_j)


def periodic_road(spectrum: RoadSpectrum, spacing_m: float, seed: int, periods: int) -> tuple:
    """A realization of `spectrum` repeated `periods` times, and its period [m].

    :func:`generate_road` makes the realization periodic over its FFT length, the smallest
    fast FFT size of at least 50 lines per n_min; a road exactly that long ends where it
    starts, and repeating it gives the same lines over a longer road.
    """
    n_fft = scipy.fft.next_fast_len(math.ceil(50 / spectrum.n_min_cycles_per_m / spacing_m), real=True)
    one = generate_road(spectrum, n_fft * spacing_m, spacing_m, rng=seed)
    assert one.elevation_m[0, 0] == one.elevation_m[0, -1] and one.slope[0, 0] == one.slope[0, -1]

    def repeat(rows):
        return np.concatenate([np.tile(rows[:, :-1], (1, periods)), rows[:, -1:]], axis=1)

    road = RoadProfile(spacing_m, repeat(one.elevation_m), repeat(one.slope),
                       one.max_spatial_frequency_cycles_per_m)
    return road, n_fft * spacing_m


@examples(0.125)
@given(parameter_sets(), models_names, st.floats(10.0, 30.0), st.sampled_from("ABCD"), seeds)
def test_expected_power_equals_the_simulated_mean_over_one_road_period(params, name, speed,
                                                                        letter, seed):
    """The expected power against the exact mean over one period of a periodic road.

    A generated road is a sum of lines n_k = k / L with random phases and amplitudes a_k
    whose squares are the exact integrals of Gd over each line's cell. Over one period
    L / v of the periodic steady state the cross terms of different lines integrate to
    zero, so the mean harvested power is sum_k a_k^2 / 2 P_unit(v n_k) for every choice
    of phases: the mean over a period has no sampling spread, and its "interval" around
    the expected power (the integral of Gd P_unit) is a quadrature error. With line
    spacing v / L far below the width of the resonances, that is 6e-4 at the paper's
    values and at most 2e-3 over 40 random vehicles; the bound is 1 %. It covers the
    quadrature and the input's sampling too (a first-order hold
    at >= 40 samples per period of the fastest mode and the road's top frequency).
    The transient from rest is left to decay for 15 of the slowest time constants first.
    """
    model = build_model(name, params)
    # A band up to 1 cycle/m keeps the step, and so the run, short.
    spectrum = RoadSpectrum.from_class(letter, n_max_cycles_per_m=1.0)
    decay = slowest_decay_rate(model)
    road_hz = spectrum.n_max_cycles_per_m * speed
    period_m = periodic_road(spectrum, 0.1, seed, 1)[1]
    period_s = period_m / speed
    per_period = math.ceil(period_s / resolving_step_s(model, road_hz, samples_per_period=40.0))
    step = period_s / per_period
    settle = math.ceil(15.0 / decay / step)
    # Bounded work: at most 2 million samples per example (seconds per run).
    assume(settle + per_period <= 2_000_000)
    periods = math.ceil((speed * step * (settle + per_period) + model.vehicle.wheelbase_m) / period_m) + 1
    road, _ = periodic_road(spectrum, 0.1, seed, periods)
    run = TimeDomainSimulator(model, step).run_drive(road, speed, (settle + per_period) * step,
                                                      averaging_start_s=settle * step)
    assert run.averaging_stop_s - run.averaging_start_s == pytest.approx(period_s, rel=1e-9)
    expected = expected_power(model, spectrum, speed)
    assert abs(run.mean_total_power_w / expected.total_power_w - 1) < 1e-2
    for corner, value in expected.per_rsa_power_w.items():
        assert abs(run.mean_per_rsa_power_w[corner] / value - 1) < 1e-2, corner


#: Found by the steady-state property above (HYPOTHESIS_PROFILE=thorough) with the default
#: reduction: the paper's vehicle with the COG shifted to the right (the paper's position
#: "a"), whose full model on a one-track road the simulator reduces to the states the
#: shared inputs reach. The reduced run's per-RSA powers were off by ~1e-7 to 2e-6 from rest on
#: a random road, up to 1.4e-4 in a 0.37 Hz sine steady state, and its energy account
#: closed only to ~1e-8 (1e-12 without the reduction), until reachable_basis judged its
#: invariance residual row by row. Then, still, 1 vehicle with a sideways COG offset in
#: about 70 was off by 1e-9 to 2.6e-9: the four coil poles, distinct but 1e-8 apart, were
#: taken as one eigenvalue, and of the three directions the two shared inputs reach through
#: them only two were kept (14 states instead of 15). reachable_basis now keeps what the
#: poles' spread reaches (the cluster's Krylov space) and accepts a residual of 1e-9, not
#: 1e-7; over 700 such random vehicles the worst difference is then 3e-10 (7e-11 typical).
#: This vehicle now reduces to 15 states (all but the warp mode's wheel and coil states),
#: so the example runs the reduced path; before, the check refused its subspace.
COG_RIGHT = ParameterSet(VehicleParameters().with_cog("a"))


@examples(0.125)
@given(parameter_sets(), speeds, seeds)
@example(COG_RIGHT, 20.0, 5)
def test_reduced_simulation_equals_the_full_one(params, speed, seed):
    """The simulator's reduction (left = right on a one-track road) changes nothing but cost.

    1e-9 of the run's total power (or road work): the reduction accepts a subspace whose
    invariance residual is at most 1e-9 of each row of A, and the powers then differ by
    about 1e-2 of that (3e-10 at worst over 700 random vehicles); the differences seen
    before the fixes were 1e-9 to 1.4e-4. Per corner the error is judged against the total,
    the scale of the subspace's residual, not against a corner's share.
    """
    model = build_model("full", params)
    road, step = short_drive(model, seed, speed, duration_s=5.0)
    reduced = TimeDomainSimulator(model, step).run_drive(road, speed, 5.0)
    exact = TimeDomainSimulator(model, step, reduce=False).run_drive(road, speed, 5.0)
    total = exact.mean_total_power_w
    for corner, power in exact.mean_per_rsa_power_w.items():
        assert abs(reduced.mean_per_rsa_power_w[corner] - power) < 1e-9 * total, corner
    assert reduced.energy.relative_imbalance < 1e-9
    scale = abs(exact.energy.road_work_j)
    for field in ENERGY_FIELDS:
        assert abs(getattr(reduced.energy, field) - getattr(exact.energy, field)) <= 1e-9 * scale, field

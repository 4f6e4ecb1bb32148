"""Tests of the time-domain simulator (:mod:`regensus.solvers.timedomain`).

The exact FOH solver (:mod:`regensus.solvers.lti`) is tested here only through the simulator's
public API. The checks are chosen to expose a wrong model or a wrong solver, not only a
crash:

* steady state on a sine road against the frequency domain (mean harvested power per RSA
  and the complex stroke amplitude), including the known effect of sampling the input:
  a piecewise-linear input scales a sine of N samples per period by sinc^2(1/N), so the
  time-domain power is the frequency-domain power times sinc^4(1/N) up to the decay of
  the start-up transient;
* the output series against two independent references, ``scipy.signal.lsim`` (FOH) and
  a stiff Radau integration of the same piecewise-linear input;
* the energy account: closure, signs, the harvested/dissipated terms against quadrature of
  the output series, the stored energy against its own formula, free decay;
* totals-only mode, chunking and chaining of runs give the same numbers;
* bad input raises :class:`regensus.errors.InputError` naming the problem.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from regensus.errors import InputError
from regensus.solvers.frequency import harmonic_response
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import generate_road
from regensus.excitation.sine_road import SineRoad
from regensus.solvers.timedomain import TimeDomainSimulator, simulate
from regensus.excitation.speed import SpeedTrace
from regensus.excitation.wheel_inputs import harmonic_wheel_inputs, wheel_inputs

SINE = SineRoad(0.03, 1.0)
SAMPLES_PER_PERIOD = 200
SETTLE_S = 12.0  # slowest decay rate ~0.72 1/s: the start-up envelope is ~2e-4 by then


@pytest.fixture(scope="module")
def random_road_one_track():
    return generate_road(RoadSpectrum.from_class("C"), 400.0, 0.05, rng=7)


@pytest.fixture(scope="module")
def random_road_two_tracks():
    return generate_road(RoadSpectrum.from_class("C"), 200.0, 0.05, rng=11, n_tracks=2,
                         track_width_m=1.4)


def grid(duration_s: float, step_s: float) -> np.ndarray:
    return step_s * np.arange(int(round(duration_s / step_s)) + 1)


def random_state(model, rng, scale: float = 1e-2) -> np.ndarray:
    """A non-zero state: displacements ~1 cm, velocities ~1 cm/s, currents ~10 mA."""
    x = np.zeros(model.n_states)
    x[model.displacement_slice] = scale * rng.standard_normal(model.n_dofs)
    x[model.velocity_slice] = scale * rng.standard_normal(model.n_dofs)
    x[model.current_slice] = scale * rng.standard_normal(model.n_corners)
    return x


def stored_energy_j(model, x: np.ndarray, road_m: np.ndarray) -> float:
    """Stored energy written out from its parts (not from the solver's quadratic form).

    Body, wheels and inerters (kinetic), suspension springs, tyres, coil inductances.
    """
    nb = len(model.body_dofs)
    q, qd = x[model.displacement_slice], x[model.velocity_slice]
    current = x[model.current_slice]
    inertia = {"heave": model.body_mass_kg, "pitch": model.pitch_inertia_kg_m2,
               "roll": model.roll_inertia_kg_m2}
    energy = sum(0.5 * inertia[d] * qd[j] ** 2 for j, d in enumerate(model.body_dofs))
    p, h = model.vehicle, model.harvester
    for i, corner in enumerate(model.corners):
        arms = {"heave": 1.0, "pitch": corner.x_m, "roll": corner.y_m}
        body = sum(arms[d] * q[j] for j, d in enumerate(model.body_dofs))
        body_rate = sum(arms[d] * qd[j] for j, d in enumerate(model.body_dofs))
        wheel, wheel_rate = q[nb + i], qd[nb + i]
        stroke, stroke_rate = wheel - body, wheel_rate - body_rate
        energy += 0.5 * p.wheel_mass_kg * wheel_rate ** 2
        energy += 0.5 * model.equivalent_mass_kg * stroke_rate ** 2
        energy += 0.5 * p.suspension_stiffness_n_per_m * stroke ** 2
        energy += 0.5 * p.tyre_stiffness_n_per_m * (wheel - road_m[i]) ** 2
        energy += 0.5 * h.coil_inductance_h * current[i] ** 2
    return float(energy)


# --------------------------------------------------------------------------------------------
# 1. Steady state on a sine road: time domain against frequency domain
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sine_runs(models):
    """One steady-state run per model and speed, with its frequency-domain counterpart."""
    cache = {}

    def get(name, speed):
        key = (name, speed)
        if key not in cache:
            model = models[name]
            f = speed / SINE.wavelength_m
            period = 1.0 / f
            step = period / SAMPLES_PER_PERIOD
            settle_periods = math.ceil(SETTLE_S / period)
            average_periods = max(10, math.ceil(2.0 / period))
            n = (settle_periods + average_periods) * SAMPLES_PER_PERIOD
            t = step * np.arange(n + 1)
            inputs = wheel_inputs(model, SINE, speed, t)
            run = TimeDomainSimulator(model, step).run(
                inputs, averaging_start_s=settle_periods * period)
            h = harmonic_wheel_inputs(model, SINE, speed)
            response = harmonic_response(model, [h.frequency_hz], h.amplitudes_m)
            cache[key] = (model, f, t, settle_periods * SAMPLES_PER_PERIOD, run, response)
        return cache[key]

    return get


SPEEDS = (2.5, 8.6, 20.0)  # 8.6 m/s on a 1 m wavelength: the wheel-hop power peak


@pytest.mark.parametrize("speed", SPEEDS)
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_sine_mean_power_per_rsa_matches_frequency_domain(sine_runs, name, speed):
    model, f, t, k0, run, response = sine_runs(name, speed)
    assert run.averaging_start_s == pytest.approx(t[k0], abs=1e-9)
    assert run.averaging_stop_s == pytest.approx(t[-1], abs=1e-9)
    p_time = np.array([run.mean_per_rsa_power_w[c] for c in model.corner_names])
    p_freq = response.mean_harvested_power_w[0]
    assert np.all(p_freq > 0)
    # The brief's tolerance: 0.5 %; the sampled input makes it ~1.6e-4 at 200 samples/period.
    assert np.max(np.abs(p_time / p_freq - 1)) < 5e-3
    # Sharper: the FOH input carries the sine scaled by sinc^2(1/N), the power by sinc^4.
    # What is left is the start-up transient (~1e-6 after 12 s).
    sampled = np.sinc(1.0 / SAMPLES_PER_PERIOD) ** 4
    assert np.max(np.abs(p_time / (p_freq * sampled) - 1)) < 1e-5
    assert run.mean_total_power_w == pytest.approx(p_time.sum(), rel=1e-12)
    # Averaging the series over whole periods gives the same mean (rectangle rule on a
    # periodic signal, N samples per period).
    series_mean = np.mean(run.series["total_harvested_power_w"][k0:-1])
    assert series_mean == pytest.approx(run.mean_total_power_w, rel=1e-6)


@pytest.mark.parametrize("speed", SPEEDS)
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_sine_steady_stroke_matches_frequency_domain(sine_runs, name, speed):
    model, f, t, k0, run, response = sine_runs(name, speed)
    tt = t[k0:-1]
    phasor = np.exp(-2j * np.pi * f * tt)
    expected = response.stroke_m[0]
    for i, c in enumerate(model.corner_names):
        stroke = run.series[f"stroke_{c}_m"][k0:-1]
        # Steady-state amplitude: the largest |stroke| over the last periods.
        amplitude = np.max(np.abs(stroke[-5 * SAMPLES_PER_PERIOD:]))
        assert amplitude == pytest.approx(abs(expected[i]), rel=1e-3)
        # Complex amplitude (magnitude and phase) by projection over whole periods.
        measured = 2.0 * np.mean(stroke * phasor)
        target = expected[i] * np.sinc(1.0 / SAMPLES_PER_PERIOD) ** 2
        assert abs(measured - target) < 1e-5 * abs(expected[i])
        # The same for the stroke rate and the current (the harvested power's source).
        rate = 2.0 * np.mean(run.series[f"stroke_rate_{c}_m_per_s"][k0:-1] * phasor)
        target_rate = response.stroke_rate_m_per_s[0, i] * np.sinc(1.0 / SAMPLES_PER_PERIOD) ** 2
        assert abs(rate - target_rate) < 1e-5 * abs(target_rate)
        current = 2.0 * np.mean(run.series[f"current_{c}_a"][k0:-1] * phasor)
        target_current = response.current_a[0, i] * np.sinc(1.0 / SAMPLES_PER_PERIOD) ** 2
        assert abs(current - target_current) < 1e-5 * abs(target_current)


def test_sine_energy_account_over_steady_runs(sine_runs):
    for name in MODEL_NAMES:
        *_, run, _ = sine_runs(name, 8.6)
        assert run.energy.relative_imbalance < 1e-6


# --------------------------------------------------------------------------------------------
# 2. Independent references: scipy.signal.lsim and a stiff Radau integration
# --------------------------------------------------------------------------------------------


def _relative_channel_errors(result, reference: np.ndarray, names) -> dict:
    errors = {}
    for k, name in enumerate(names):
        scale = np.max(np.abs(reference[:, k]))
        assert scale > 0, name
        errors[name] = np.max(np.abs(result.series[name] - reference[:, k])) / scale
    return errors


@pytest.mark.parametrize("name", ["quarter", "full"])
def test_series_match_scipy_lsim(models, random_road_two_tracks, name):
    model = models[name]
    step = 1e-3
    t = grid(0.5, step)
    inputs = wheel_inputs(model, random_road_two_tracks, 20.0, t)
    x0 = random_state(model, np.random.default_rng(3))
    run = TimeDomainSimulator(model, step).run(inputs, x0=x0)
    _, y, x = scipy.signal.lsim(model.state_space.to_scipy(), inputs.stacked, t, X0=x0,
                                interp=True)
    errors = _relative_channel_errors(run, y, model.state_space.output_names)
    assert max(errors.values()) < 1e-8, errors
    scale = np.max(np.abs(x), axis=0)
    assert np.max(np.abs(run.final_state - x[-1]) / scale) < 1e-8
    np.testing.assert_array_equal(run.time_s, t)


@pytest.mark.parametrize("name", ["quarter", "full"])
def test_series_match_radau_on_piecewise_linear_input(models, random_road_two_tracks, name):
    model = models[name]
    ss = model.state_space
    step = 1e-3
    n_steps = 30
    t = grid(n_steps * step, step)
    u = wheel_inputs(model, random_road_two_tracks, 20.0, grid(0.5, step)).stacked[: n_steps + 1]
    x0 = random_state(model, np.random.default_rng(5))
    # Integrate each step on its own: the input is linear inside a step, with a kink at
    # every sample, which a single adaptive integration would smear.
    states = [x0]
    xk = x0.copy()
    for k in range(n_steps):
        u0, slope = u[k], (u[k + 1] - u[k]) / step

        def rhs(time, state, u0=u0, slope=slope, tk=t[k]):
            return ss.A @ state + ss.B @ (u0 + slope * (time - tk))

        sol = scipy.integrate.solve_ivp(rhs, (t[k], t[k + 1]), xk, method="Radau",
                                        rtol=1e-10, atol=1e-16, jac=ss.A)
        assert sol.success
        xk = sol.y[:, -1]
        states.append(xk)
    X = np.array(states)
    Y = X @ ss.C.T + u @ ss.D.T
    run = TimeDomainSimulator(model, step).run(u, x0=x0)
    errors = _relative_channel_errors(run, Y, ss.output_names)
    assert max(errors.values()) < 1e-8, errors
    assert np.max(np.abs(run.final_state - X[-1]) / np.max(np.abs(X), axis=0)) < 1e-8


def test_simulate_function_equals_simulator(models):
    model = models["half"]
    t = grid(1.0, 1e-3)
    inputs = wheel_inputs(model, SINE, 5.0, t)
    a = simulate(model, inputs, averaging_start_s=0.5)
    b = TimeDomainSimulator(model, 1e-3).run(inputs, averaging_start_s=0.5)
    assert a.mean_per_rsa_power_w == pytest.approx(b.mean_per_rsa_power_w, rel=1e-12)
    assert a.energy.harvested_j == pytest.approx(b.energy.harvested_j, rel=1e-12)
    np.testing.assert_allclose(a.final_state, b.final_state, rtol=1e-12, atol=1e-15)


# --------------------------------------------------------------------------------------------
# 3. Energy account
# --------------------------------------------------------------------------------------------

TERMS = ("road_work_j", "tyre_damping_j", "shock_damping_j", "loss_damping_j",
         "coil_resistance_j", "harvested_j", "stored_initial_j", "stored_final_j")


@pytest.fixture(scope="module")
def energy_runs(models, random_road_two_tracks):
    """Fine-step runs on a sine road and a random class C road (two tracks), per model."""
    out = {}
    for name, model in models.items():
        for kind, road, speed, step in (("sine", SINE, 10.0, 1e-4),
                                        ("random", random_road_two_tracks, 20.0, 2e-4)):
            t = grid(5.0, step)
            inputs = wheel_inputs(model, road, speed, t)
            out[name, kind] = (model, inputs, TimeDomainSimulator(model, step).run(inputs))
    return out


@pytest.mark.parametrize("kind", ["sine", "random"])
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_energy_account_closes_and_terms_are_non_negative(energy_runs, name, kind):
    model, inputs, run = energy_runs[name, kind]
    e = run.energy
    assert e.relative_imbalance < 1e-6
    for term in TERMS:
        assert getattr(e, term) >= 0.0, term
    assert e.road_work_j > 0 and e.harvested_j > 0
    # From rest: only the tyres hold energy, compressed by the road under the wheels.
    assert e.stored_initial_j == pytest.approx(
        stored_energy_j(model, np.zeros(model.n_states), inputs.displacement_m[0]),
        rel=1e-12, abs=1e-300)
    assert e.dissipated_j == pytest.approx(
        e.tyre_damping_j + e.shock_damping_j + e.loss_damping_j + e.coil_resistance_j, rel=1e-14)
    d = e.to_dict()
    assert d["stored_change_j"] == pytest.approx(e.stored_final_j - e.stored_initial_j)
    assert d["relative_imbalance"] == e.relative_imbalance


@pytest.mark.parametrize("kind", ["sine", "random"])
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_energy_terms_match_quadrature_of_the_series(energy_runs, name, kind):
    model, inputs, run = energy_runs[name, kind]
    e, t, s = run.energy, run.time_s, run.series
    simpson = scipy.integrate.simpson
    harvested = simpson(s["total_harvested_power_w"], x=t)
    assert harvested == pytest.approx(e.harvested_j, rel=1e-6)
    per_rsa = sum(simpson(s[f"harvested_power_{c}_w"], x=t) for c in model.corner_names)
    assert per_rsa == pytest.approx(e.harvested_j, rel=1e-6)
    h = model.harvester
    rate2 = sum(simpson(s[f"stroke_rate_{c}_m_per_s"] ** 2, x=t) for c in model.corner_names)
    current2 = sum(simpson(s[f"current_{c}_a"] ** 2, x=t) for c in model.corner_names)
    assert model.vehicle.shock_damping_n_s_per_m * rate2 == pytest.approx(e.shock_damping_j, rel=1e-6)
    assert model.loss_damping_n_s_per_m * rate2 == pytest.approx(e.loss_damping_j, rel=1e-6)
    assert h.coil_resistance_ohm * current2 == pytest.approx(e.coil_resistance_j, rel=1e-6)
    assert h.load_resistance_ohm * current2 == pytest.approx(e.harvested_j, rel=1e-6)
    # Road work: the tyre force times the road rate (the solver uses the slope of the
    # piecewise-linear displacement for the spring part, the same to O(step^2)).
    road_work = sum(simpson(s[f"tyre_force_{c}_n"] * inputs.rate_m_per_s[:, i], x=t)
                    for i, c in enumerate(model.corner_names))
    assert road_work == pytest.approx(e.road_work_j, rel=1e-3)
    # Averaging from t = 0: the mean power times the duration is the harvested energy.
    assert run.mean_total_power_w * (t[-1] - t[0]) == pytest.approx(e.harvested_j, rel=1e-12)


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_stored_energy_matches_its_formula(energy_runs, name):
    model, inputs, run = energy_runs[name, "random"]
    expected = stored_energy_j(model, run.final_state, inputs.displacement_m[-1])
    assert run.energy.stored_final_j == pytest.approx(expected, rel=1e-9)


def test_harvest_windows_match_quadrature(energy_runs):
    model, inputs, _ = energy_runs["half", "random"]
    sim = TimeDomainSimulator(model, inputs.step_s)
    run = sim.run(inputs, harvest_windows_s=[(0.0, 5.0), (1.0, 2.0), (2.5, 4.9)])
    t, p = run.time_s, run.series["total_harvested_power_w"]
    assert run.window_harvested_j[0] == pytest.approx(run.energy.harvested_j, rel=1e-12)
    for (a, b), value in zip([(1.0, 2.0), (2.5, 4.9)], run.window_harvested_j[1:]):
        inside = (t >= a - 1e-9) & (t <= b + 1e-9)
        assert value == pytest.approx(scipy.integrate.simpson(p[inside], x=t[inside]), rel=1e-6)


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_free_decay_from_an_initial_state(models, name):
    model = models[name]
    step = 1e-3
    n = 3001
    x0 = random_state(model, np.random.default_rng(17))
    run = TimeDomainSimulator(model, step).run(np.zeros((n, 2 * model.n_corners)), x0=x0)
    e = run.energy
    assert e.road_work_j == 0.0
    assert e.stored_initial_j == pytest.approx(stored_energy_j(model, x0, np.zeros(model.n_corners)),
                                               rel=1e-12)
    assert e.stored_final_j == pytest.approx(
        stored_energy_j(model, run.final_state, np.zeros(model.n_corners)), rel=1e-9)
    assert e.stored_initial_j - e.stored_final_j == pytest.approx(e.dissipated_j + e.harvested_j,
                                                                  rel=1e-9)
    assert e.relative_imbalance < 1e-9
    assert e.stored_final_j < e.stored_initial_j
    for term in TERMS:
        assert getattr(e, term) >= 0.0, term


# --------------------------------------------------------------------------------------------
# 4. Totals-only mode, chunking, chaining
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def half_random(models, random_road_one_track):
    model = models["half"]
    step = 1e-3
    inputs = wheel_inputs(model, random_road_one_track, 20.0, grid(3.0, step))
    sim = TimeDomainSimulator(model, step)
    return model, inputs, sim, sim.run(inputs, averaging_start_s=1.0)


def _same_totals(a, b, rel=1e-12):
    assert a.mean_per_rsa_power_w.keys() == b.mean_per_rsa_power_w.keys()
    for c in a.mean_per_rsa_power_w:
        assert a.mean_per_rsa_power_w[c] == pytest.approx(b.mean_per_rsa_power_w[c], rel=rel)
    assert a.mean_total_power_w == pytest.approx(b.mean_total_power_w, rel=rel)
    for term in TERMS:
        x, y = getattr(a.energy, term), getattr(b.energy, term)
        assert x == pytest.approx(y, rel=rel, abs=1e-300), term
    scale = np.max(np.abs(b.final_state))
    assert np.max(np.abs(a.final_state - b.final_state)) <= rel * scale
    assert a.averaging_start_s == b.averaging_start_s
    assert a.averaging_stop_s == b.averaging_stop_s


def test_totals_only_mode_equals_full_mode(half_random):
    model, inputs, sim, full = half_random
    lite = sim.run(inputs, averaging_start_s=1.0, keep_series=False)
    assert lite.series == {}
    assert lite.time_s is None
    assert full.series and full.time_s is not None
    _same_totals(lite, full)
    assert lite.energy.relative_imbalance < 1e-6


@pytest.mark.parametrize("chunk_size", [1, 7, 256, 1000, 100_000])
def test_chunk_size_does_not_change_results(half_random, chunk_size):
    model, inputs, sim, full = half_random
    for keep in (True, False):
        run = sim.run(inputs, averaging_start_s=1.0, chunk_size=chunk_size, keep_series=keep)
        _same_totals(run, full)
        if keep:
            assert run.series.keys() == full.series.keys()
            for key, values in full.series.items():
                scale = max(np.max(np.abs(values)), 1e-300)
                assert np.max(np.abs(run.series[key] - values)) <= 1e-12 * scale, key


def test_chained_runs_equal_one_run(half_random):
    model, inputs, sim, full = half_random
    u = inputs.stacked
    x, harvested, work = None, 0.0, 0.0
    for k in range(3):
        part = sim.run(u[k * 1000:(k + 1) * 1000 + 1], x0=x)
        if k > 0:
            assert part.energy.stored_initial_j == pytest.approx(previous_final, rel=1e-12)
        previous_final = part.energy.stored_final_j
        x = part.final_state
        assert part.energy.relative_imbalance < 1e-6
        harvested += part.energy.harvested_j
        work += part.energy.road_work_j
    assert np.max(np.abs(x - full.final_state)) <= 1e-10 * np.max(np.abs(full.final_state))
    assert harvested == pytest.approx(full.energy.harvested_j, rel=1e-10)
    assert work == pytest.approx(full.energy.road_work_j, rel=1e-10)


def test_simulator_is_reusable_across_runs(half_random):
    model, inputs, sim, full = half_random
    again = sim.run(inputs, averaging_start_s=1.0)
    _same_totals(again, full, rel=0.0)


def test_raw_array_input_equals_wheel_inputs(half_random):
    model, inputs, sim, full = half_random
    raw = sim.run(inputs.stacked, averaging_start_s=1.0)
    _same_totals(raw, full)
    np.testing.assert_allclose(raw.time_s, full.time_s - inputs.time_s[0])


def test_reported_times_follow_the_inputs_time_grid(models):
    """Inputs sampled from t = 100 s: averaging_start_s counts from the first sample (like
    harvest_windows_s); the result reports times on the inputs' own clock, like time_s."""
    model = models["quarter"]
    t = grid(2.0, 1e-3) + 100.0
    inputs = wheel_inputs(model, SINE, SpeedTrace([100.0, 102.0], [5.0, 5.0]), t)
    run = TimeDomainSimulator(model, 1e-3).run(inputs, averaging_start_s=1.0)
    np.testing.assert_allclose(run.time_s, t, rtol=0, atol=1e-9)
    assert run.averaging_start_s == pytest.approx(101.0, abs=1e-9)
    assert run.averaging_stop_s == pytest.approx(102.0, abs=1e-9)
    p = run.series["total_harvested_power_w"]
    later = t >= 101.0 - 1e-9
    mean = scipy.integrate.simpson(p[later], x=t[later])
    assert run.mean_total_power_w == pytest.approx(mean, rel=1e-5)


def test_averaging_start_selects_the_interval(half_random):
    model, inputs, sim, full = half_random
    p = full.series["total_harvested_power_w"]
    t = full.time_s
    later = t >= 1.0 - 1e-9
    mean = scipy.integrate.simpson(p[later], x=t[later]) / (t[-1] - 1.0)
    assert full.mean_total_power_w == pytest.approx(mean, rel=1e-4)
    whole = sim.run(inputs, keep_series=False)
    assert whole.mean_total_power_w * 3.0 == pytest.approx(full.energy.harvested_j, rel=1e-12)
    # The energy account covers the whole run whatever the averaging start.
    assert whole.energy.harvested_j == pytest.approx(full.energy.harvested_j, rel=1e-12)


# --------------------------------------------------------------------------------------------
# 6. Bad input to the simulator
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def half_sim(models):
    model = models["half"]
    t = grid(0.1, 1e-3)
    return model, TimeDomainSimulator(model, 1e-3), wheel_inputs(model, SINE, 10.0, t)


@pytest.mark.parametrize("shape", [(100, 3), (100,), (100, 4, 1), (100, 8)])
def test_run_rejects_mismatched_input_shapes(half_sim, shape):
    model, sim, _ = half_sim
    with pytest.raises(InputError, match=r"^inputs = <ndarray of shape .*>: must have shape \(N, 4\)"):
        sim.run(np.zeros(shape))


def test_run_rejects_wheel_inputs_of_another_model_or_step(half_sim, models):
    model, sim, _ = half_sim
    t = grid(0.1, 1e-3)
    with pytest.raises(InputError, match=r"^inputs.corner_names = \('FL', .*: must be the half model's wheels"):
        sim.run(wheel_inputs(models["full"], SINE, 10.0, t))
    with pytest.raises(InputError, match="^inputs.step_s = 0.002: must equal the simulator's step 0.001 s"):
        sim.run(wheel_inputs(model, SINE, 10.0, grid(0.1, 2e-3)))


@pytest.mark.parametrize("start", [-0.01, 0.1, 0.5, math.nan, math.inf])
def test_run_rejects_averaging_start_outside_the_run(half_sim, start):
    model, sim, inputs = half_sim
    with pytest.raises(InputError, match=r"^averaging_start_s = .*: must (be a number|lie in \[0, 0.1\) s)"):
        sim.run(inputs, averaging_start_s=start)


def test_run_rejects_bad_initial_state_and_inputs(half_sim):
    model, sim, inputs = half_sim
    with pytest.raises(InputError, match=r"^x0 = <ndarray of shape \(3,\)>: must have"):
        sim.run(inputs, x0=np.zeros(3))
    with pytest.raises(InputError, match=r"^x0\[0\] = nan: must be a finite number"):
        sim.run(inputs, x0=np.full(model.n_states, np.nan))
    with pytest.raises(InputError, match="^x0 = 'rest': must be a state vector"):
        sim.run(inputs, x0="rest")
    u = inputs.stacked.copy()
    u[5, 1] = np.nan
    with pytest.raises(InputError, match=r"^u\[5, 1\] = nan: must be a finite number"):
        sim.run(u)
    with pytest.raises(InputError, match=r"^harvest window = \(0.05, 0.2\): must lie inside the run"):
        sim.run(inputs, harvest_windows_s=[(0.05, 0.2)])


@pytest.mark.parametrize("step", [0.0, -1e-3, math.nan])
def test_simulator_rejects_bad_step(models, step):
    with pytest.raises(InputError, match="^step_s = .*: must be a finite number > 0 s"):
        TimeDomainSimulator(models["quarter"], step)


# --------------------------------------------------------------------------------------------
# Identical wheel inputs: the reduced (reachable-subspace) simulation equals the full one
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("x0", [None, "equilibrium"])
def test_reduced_simulation_equals_full_state_simulation(x0):
    from regensus.excitation.iso8608 import RoadSpectrum
    from regensus.excitation.profiles import generate_road

    model = build_model("full")
    road = generate_road(RoadSpectrum.from_class("C"), 80.0, 0.05, rng=7)
    time_s = 1e-3 * np.arange(3001)
    inputs = wheel_inputs(model, road, 15.0, time_s)
    # One track: left and right wheels share their inputs, so the reduction applies.
    reduced = TimeDomainSimulator(model, 1e-3, reduce=True)
    plain = TimeDomainSimulator(model, 1e-3, reduce=False)
    a = reduced.run(inputs, x0=x0, averaging_start_s=1.0)
    b = plain.run(inputs, x0=x0, averaging_start_s=1.0)
    assert reduced._reduced, "the reduced system was not used"
    (entry,) = reduced._reduced.values()
    assert entry is not None and entry.basis.shape == (18, 10)  # heave, pitch, 2 wheels, 2 coils
    for name, series in b.series.items():
        # Roll is zero by symmetry: judge its rounding noise on the pitch scale.
        reference = b.series["pitch_acceleration_rad_per_s2"] if name.startswith("roll") else series
        scale = max(np.max(np.abs(reference)), 1e-300)
        assert np.max(np.abs(a.series[name] - series)) <= 1e-9 * scale, name
    for c in model.corner_names:
        assert a.mean_per_rsa_power_w[c] == pytest.approx(b.mean_per_rsa_power_w[c], rel=1e-9)
    for key, value in b.energy.to_dict().items():
        if key != "relative_imbalance":
            assert a.energy.to_dict()[key] == pytest.approx(value, rel=1e-9, abs=1e-12)
    assert a.energy.relative_imbalance < 1e-9
    np.testing.assert_allclose(a.final_state, b.final_state, rtol=0, atol=1e-9 * np.abs(b.final_state).max())


def test_two_track_inputs_are_not_reduced():
    from regensus.excitation.iso8608 import RoadSpectrum
    from regensus.excitation.profiles import generate_road

    model = build_model("full")
    road = generate_road(RoadSpectrum.from_class("C"), 60.0, 0.05, rng=7, n_tracks=2, track_width_m=1.4)
    inputs = wheel_inputs(model, road, 15.0, 1e-3 * np.arange(1001))
    sim = TimeDomainSimulator(model, 1e-3)
    sim.run(inputs)
    assert sim._reduced == {}


def test_static_equilibrium_is_at_rest():
    model = build_model("half")
    sim = TimeDomainSimulator(model, 1e-3)
    u0 = np.array([0.02, -0.01, 0.0, 0.0])
    x0 = sim.static_equilibrium(u0)
    ss = model.state_space
    assert np.allclose(ss.A @ x0 + ss.B @ u0, 0.0, atol=1e-12)
    # Wheels sit on the road heights deflected by nothing dynamic: zero rates and currents.
    assert np.allclose(x0[model.velocity_slice], 0.0) and np.allclose(x0[model.current_slice], 0.0)
    # A constant road from equilibrium: nothing moves, nothing is harvested.
    u = np.tile(u0, (500, 1))
    run = sim.run(u, x0="equilibrium")
    assert abs(run.energy.harvested_j) < 1e-15
    assert np.allclose(run.final_state, x0, rtol=0, atol=1e-11)


# --------------------------------------------------------------------------------------------
# Streaming drives: inputs made chunk by chunk, memory independent of the drive's length
# --------------------------------------------------------------------------------------------


def test_streamed_drive_equals_array_run():
    from regensus.excitation.cycles import load_cycle
    from regensus.excitation.iso8608 import RoadSpectrum
    from regensus.excitation.profiles import generate_road

    model = build_model("full")
    cycle = load_cycle("NEDC")
    road = generate_road(RoadSpectrum.from_class("C"), 3000.0, 0.05, rng=3)
    sim = TimeDomainSimulator(model, 1e-3)
    duration = 200.0
    time_s = 1e-3 * np.arange(int(round(duration / 1e-3)) + 1)
    a = sim.run(wheel_inputs(model, road, cycle, time_s), x0="equilibrium", keep_series=True)
    b = sim.run_drive(road, cycle, duration, x0="equilibrium", keep_series=True, chunk_size=7000)
    for c in model.corner_names:
        assert b.mean_per_rsa_power_w[c] == pytest.approx(a.mean_per_rsa_power_w[c], rel=1e-12)
    assert b.energy.harvested_j == pytest.approx(a.energy.harvested_j, rel=1e-12)
    np.testing.assert_allclose(b.series["stroke_FR_m"], a.series["stroke_FR_m"], rtol=0, atol=1e-15)
    assert b.energy.relative_imbalance < 1e-9


def test_streamed_drive_memory_does_not_grow_with_length():
    import tracemalloc

    from regensus.excitation.iso8608 import RoadSpectrum
    from regensus.excitation.profiles import generate_road

    model = build_model("quarter")
    road = generate_road(RoadSpectrum.from_class("C"), 73000.0, 0.05, rng=5)
    sim = TimeDomainSimulator(model, 1e-3)
    peaks = []
    for duration in (900.0, 3600.0):  # up to one hour at 1 kHz
        tracemalloc.start()
        run = sim.run_drive(road, 20.0, duration)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        assert run.series == {} and run.time_s is None
    # Four times the drive, (almost) the same peak; far below one dense input array.
    assert peaks[1] < 1.25 * peaks[0]
    dense_input_bytes = 3_600_001 * 2 * model.n_corners * 8
    assert peaks[1] < 0.2 * dense_input_bytes


@pytest.mark.parametrize("duration", [0.0005, math.nan, math.inf, "10 s"])
def test_streamed_drive_rejects_a_drive_shorter_than_one_step(duration):
    sim = TimeDomainSimulator(build_model("quarter"), 1e-3)
    with pytest.raises(InputError, match=r"^duration_s = .*: must be a (finite )?number"):
        sim.run_drive(SINE, 10.0, duration)


def test_static_equilibrium_needs_a_height_and_a_rate_per_wheel():
    sim = TimeDomainSimulator(build_model("half"), 1e-3)
    with pytest.raises(InputError, match=r"^u0 = <ndarray of shape \(2,\)>: must have 4 values"):
        sim.static_equilibrium([0.01, 0.02])


def test_streamed_drive_checks_the_road_length_first():
    from regensus.excitation.iso8608 import RoadSpectrum
    from regensus.excitation.profiles import generate_road

    model = build_model("half")
    road = generate_road(RoadSpectrum.from_class("A"), 100.0, 0.05, rng=1)
    with pytest.raises(InputError, match="shorter than the distance driven"):
        TimeDomainSimulator(model, 1e-3).run_drive(road, 20.0, 10.0)

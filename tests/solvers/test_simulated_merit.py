"""Tests of the figures of merit of simulated runs (:mod:`regensus.solvers.simulated_merit`
through :meth:`regensus.solvers.timedomain.TimeDomainSimulator.run` with ``merit=``).

References:

* on a sine road, the exact harmonic figures of :func:`regensus.solvers.merit.sine_road_merit`
  times the known effect of the piecewise-linear input (a sine of N samples per period is
  scaled by sinc^2(1/N), so an RMS by that and a power by sinc^4(1/N)), and for the weighted
  acceleration the digital Wk filter's own gain (:func:`scipy.signal.sosfreqz`) in place of
  the analog one; the exact fractions ``arccos(level / amplitude) / pi`` of the period;
  ``VDV = (3/8 a^4 T)^(1/4)`` and crest factor sqrt(2) of a sine of amplitude a over T;
* on a random road, :func:`regensus.solvers.merit.expected_merit` within four standard
  deviations of the estimator over the window, computed from the output's PSD for a Gaussian
  road (conservative for the random-phase road, whose line amplitudes are fixed);
* the kept series, filtered and counted here with scipy and NumPy;
* the full simulation for the reduced one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from regensus.errors import InputError
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import generate_road
from regensus.excitation.sine_road import SineRoad
from regensus.excitation.wheel_inputs import wheel_inputs
from regensus.model.assembly import build_model
from regensus.model.outputs import static_corner_loads_n
from regensus.solvers.merit import FLAT_NAMES, expected_merit, output_amplitudes, sine_road_merit
from regensus.solvers.simulated_merit import MeritRequest, SignalStatistics
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.solvers.weighting import discretize, weighting

STEP_S = 1e-3
SPEED = 10.0
WAVELENGTH_M = 5.0  # 2 Hz at 10 m/s: N = 500 samples per period
N_PER_PERIOD = round(WAVELENGTH_M / SPEED / STEP_S)
SETTLE_S = 30.0  # slowest decay ~0.72 1/s: the start-up envelope is ~4e-10 of it by then
AVERAGE_S = 10.0  # 20 whole periods
SEAT = {"quarter": None, "half": (0.8, 0.0), "full": (0.8, 0.4)}


def sinc(x: float) -> float:
    return math.sin(math.pi * x) / (math.pi * x)


def grid(duration_s: float) -> np.ndarray:
    return STEP_S * np.arange(int(round(duration_s / STEP_S)) + 1)


def sine_case(name: str):
    """A sine road lifting every wheel off, an allowed stroke the stroke exceeds, and the run."""
    model = build_model(name)
    unit = sine_road_merit(model, SineRoad(0.01, WAVELENGTH_M), SPEED)
    ratio = max(unit.road_holding.tyre_load_ratio.values())
    # tyre force amplitude 1.6 times the static load at the worst corner
    amplitude = 0.01 * 1.6 / (math.sqrt(2.0) * ratio)
    road = SineRoad(amplitude, WAVELENGTH_M)
    max_stroke = amplitude / 0.01 * max(unit.working_space.stroke_rms_m.values()) * math.sqrt(2) / 1.3
    request = MeritRequest(SEAT[name], max_stroke)
    inputs = wheel_inputs(model, road, SPEED, grid(SETTLE_S + AVERAGE_S))
    run = TimeDomainSimulator(model, STEP_S).run(inputs, averaging_start_s=SETTLE_S,
                                                 keep_series=False, merit=request)
    exact = sine_road_merit(model, road, SPEED, SEAT[name], max_stroke)
    return model, run, exact


@pytest.fixture(scope="module", params=("quarter", "half", "full"))
def sine(request):
    return sine_case(request.param)


def test_sine_road_rms_and_energy_flow_equal_the_harmonic_figures(sine):
    """Every RMS within 1e-7 and every power within 1e-7 (relative) of the harmonic figures
    times the FOH input's sinc factor (which is 1.3e-5 here): the rest is the transient's
    decay and the input's harmonics near the sampling rate."""
    model, run, exact = sine
    sim = run.merit
    assert sim.kind == "simulated"
    rms, power = sinc(1 / N_PER_PERIOD) ** 2, sinc(1 / N_PER_PERIOD) ** 4
    pairs = [(sim.comfort.body_acceleration_rms_m_per_s2,
              exact.comfort.body_acceleration_rms_m_per_s2 * rms)]
    if model.name != "quarter":
        pairs.append((sim.comfort.pitch_acceleration_rms_rad_per_s2,
                      exact.comfort.pitch_acceleration_rms_rad_per_s2 * rms))
    for c in model.corner_names:
        pairs.append((sim.road_holding.tyre_force_rms_n[c], exact.road_holding.tyre_force_rms_n[c] * rms))
        pairs.append((sim.working_space.stroke_rms_m[c], exact.working_space.stroke_rms_m[c] * rms))
        pairs.append((sim.energy_flow.harvested_per_rsa_w[c],
                      exact.energy_flow.harvested_per_rsa_w[c] * power))
    for name in ("road_input_w", "tyre_damping_w", "shock_damping_w", "loss_damping_w", "coil_w",
                 "harvested_w"):
        pairs.append((getattr(sim.energy_flow, name), getattr(exact.energy_flow, name) * power))
    got, want = np.array(pairs).T
    np.testing.assert_allclose(got, want, rtol=1e-7)
    # one-track road: the full model does not roll (rounding of the reduced run only)
    if model.name == "full":
        assert sim.comfort.roll_acceleration_rms_rad_per_s2 < 1e-9 * sim.comfort.body_acceleration_rms_m_per_s2


def test_sine_road_weighted_acceleration_vdv_and_crest_factor(sine):
    """a_w equals the harmonic a_w within 5e-5 (relative): the digital Wk filter's gain is
    1.2e-5 below the analog one at 2 Hz and 1 ms (checked here), and the sampled acceleration
    differs from the harmonic by about 1e-5 (the FOH input's sinc^2 and the inerter passing
    its harmonics near the sampling rate, which alias onto the samples). Over whole periods
    of a sampled sine VDV = (3/8 a^4 T)^(1/4) exactly, and the crest factor is sqrt(2) to
    within the sampling of the peak, 1 - cos(pi / N)."""
    model, run, exact = sine
    sos = discretize("Wk", STEP_S)
    f = SPEED / WAVELENGTH_M
    digital = abs(signal.sosfreqz(sos, worN=[f], fs=1 / STEP_S)[1][0])
    assert digital / weighting("Wk").magnitude(f) == pytest.approx(1.0, abs=2e-5)
    comfort = run.merit.comfort
    points = [(comfort.weighted_acceleration_rms_m_per_s2, comfort.vibration_dose_value_m_per_s1_75,
               comfort.crest_factor, exact.comfort.weighted_acceleration_rms_m_per_s2)]
    if SEAT[model.name] is not None:
        points.append((comfort.seat_weighted_acceleration_rms_m_per_s2,
                       comfort.seat_vibration_dose_value_m_per_s1_75, comfort.seat_crest_factor,
                       exact.comfort.seat_weighted_acceleration_rms_m_per_s2))
    else:
        assert comfort.seat_vibration_dose_value_m_per_s1_75 is None
    duration = run.averaging_stop_s - run.averaging_start_s
    for aw, vdv, crest, aw_exact in points:
        assert aw == pytest.approx(aw_exact, rel=5e-5)
        amplitude = math.sqrt(2.0) * aw
        assert vdv == pytest.approx((3.0 / 8.0 * amplitude ** 4 * duration) ** 0.25, rel=1e-9)
        assert math.sqrt(2.0) * math.cos(math.pi / N_PER_PERIOD) - 1e-12 <= crest <= math.sqrt(2.0) + 1e-12
    assert comfort.comfort_band == exact.comfort.comfort_band


def test_sine_road_counted_fractions_equal_the_arcsine_fractions(sine):
    """Lift-off and exceedance counted over the samples are the exact fractions of the
    period within the sampling resolution 1/N; the levels are reached by construction."""
    model, run, exact = sine
    sim = run.merit
    for c in model.corner_names:
        lift, lift_exact = sim.road_holding.lift_off_probability[c], exact.road_holding.lift_off_probability[c]
        over, over_exact = sim.working_space.stroke_exceedance[c], exact.working_space.stroke_exceedance[c]
        assert abs(lift - lift_exact) <= 1.0 / N_PER_PERIOD + 1e-12
        assert abs(over - over_exact) <= 2.0 / N_PER_PERIOD + 1e-12  # two intervals per period
        assert over_exact > 0.3
    assert max(sim.road_holding.lift_off_probability.values()) > 0.1
    assert sim.road_holding.static_load_n == static_corner_loads_n(model)


def test_sine_road_energy_flow_adds_up(sine):
    """Over the window, road input = the four losses + harvested + change of stored energy, to
    rounding; over whole periods the stored energy returns (change ~0)."""
    _, run, _ = sine
    flow = run.merit.energy_flow
    assert flow.road_input_w == pytest.approx(flow.dissipated_w + flow.stored_change_w, rel=1e-10)
    assert abs(flow.stored_change_w) < 1e-8 * flow.road_input_w
    assert 0 < flow.efficiency < 1


def test_vdv_and_crest_factor_of_known_signals_through_the_accumulator():
    """A sampled cosine over whole periods: VDV (3/8 a^4 T)^(1/4), RMS a/sqrt(2), crest
    sqrt(2); a square wave: crest 1, VDV (a^4 T)^(1/4); zero: crest 0. Chunked feeding and
    the window bounds are honoured."""
    h, n, periods, a = 1e-3, 100, 7, 2.5
    k = np.arange(n * periods + 40)
    cosine = a * np.cos(2 * np.pi * (k - 40) / n)
    square = np.where((k // 25) % 2 == 0, a, -a)
    values = np.column_stack([cosine, square, np.zeros_like(cosine)])
    values[:40] = 1e3  # before the window: must not count
    stats = SignalStatistics(3, h, 40, 40 + n * periods)
    for start in range(0, k.size, 77):
        stats.feed(start, values[start:start + 77].T)
    T = n * periods * h
    np.testing.assert_allclose(stats.vdv[:2], [(3 / 8 * a ** 4 * T) ** 0.25, (a ** 4 * T) ** 0.25],
                               rtol=1e-12)
    np.testing.assert_allclose(stats.rms, [a / math.sqrt(2), a, 0.0], rtol=1e-12)
    np.testing.assert_allclose(stats.crest_factor, [math.sqrt(2), 1.0, 0.0], rtol=1e-12)


@pytest.fixture(scope="module")
def full_one_track_run():
    """The full model on a one-track class C road, simulated reduced and in full, series kept."""
    model = build_model("full")
    road = generate_road(RoadSpectrum.from_class("C"), 400.0, 0.05, rng=3)
    inputs = wheel_inputs(model, road, 20.0, grid(16.0))
    request = MeritRequest((0.5, -0.3), 0.01)
    runs = {reduce: TimeDomainSimulator(model, STEP_S, reduce=reduce).run(
        inputs, averaging_start_s=4.0, keep_series=True, chunk_size=997, merit=request)
        for reduce in (True, False)}
    return model, request, runs


def test_reduced_run_gives_the_full_runs_figures(full_one_track_run):
    """Left = right: the reduced simulation gives every figure of the full one (1e-8 relative,
    roll and its share of the seat against the body's scale)."""
    _, _, runs = full_one_track_run
    reduced, full = runs[True].merit, runs[False].merit
    a, b = reduced.flat(), full.flat()
    scale = b["body_acceleration_rms_m_per_s2"]
    for name in FLAT_NAMES:
        if name == "roll_acceleration_rms_rad_per_s2":
            assert abs(a[name] - b[name]) < 1e-8 * scale
        else:
            assert a[name] == pytest.approx(b[name], rel=1e-8, abs=1e-300), name
    for attribute in ("seat_weighted_acceleration_rms_m_per_s2", "vibration_dose_value_m_per_s1_75",
                      "crest_factor", "seat_vibration_dose_value_m_per_s1_75", "seat_crest_factor"):
        assert getattr(reduced.comfort, attribute) == pytest.approx(getattr(full.comfort, attribute),
                                                                    rel=1e-8)
    assert reduced.working_space.stroke_exceedance == full.working_space.stroke_exceedance


def test_streamed_statistics_equal_those_of_the_kept_series(full_one_track_run):
    """Streamed in chunks of 997 samples, the weighted statistics and the counted fractions
    equal those computed here on the whole kept series (to rounding; counts exactly); the
    exact-integral RMS values agree with the samples' RMS to the quadrature error of the
    samples (1e-3 at 1 ms for content up to 57 Hz)."""
    model, request, runs = full_one_track_run
    run = runs[True]
    s = run.series
    a, b = round(run.averaging_start_s / STEP_S), s["heave_acceleration_m_per_s2"].size - 1
    x, y = request.seat_m
    seat = (s["heave_acceleration_m_per_s2"] + x * s["pitch_acceleration_rad_per_s2"]
            + y * s["roll_acceleration_rad_per_s2"])
    sos = discretize("Wk", STEP_S)
    comfort = run.merit.comfort
    for accel, (rms, vdv, crest) in (
            (s["heave_acceleration_m_per_s2"], (comfort.weighted_acceleration_rms_m_per_s2,
                                                comfort.vibration_dose_value_m_per_s1_75,
                                                comfort.crest_factor)),
            (seat, (comfort.seat_weighted_acceleration_rms_m_per_s2,
                    comfort.seat_vibration_dose_value_m_per_s1_75, comfort.seat_crest_factor))):
        aw = signal.sosfilt(sos, accel)[a:b]
        want_rms = math.sqrt(np.mean(aw ** 2))
        assert rms == pytest.approx(want_rms, rel=1e-11)
        assert vdv == pytest.approx((np.sum(aw ** 4) * STEP_S) ** 0.25, rel=1e-11)
        assert crest == pytest.approx(np.max(np.abs(aw)) / want_rms, rel=1e-11)
    static = static_corner_loads_n(model)
    for c in model.corner_names:
        force, stroke = s[f"tyre_force_{c}_n"][a:b], s[f"stroke_{c}_m"][a:b]
        assert run.merit.road_holding.lift_off_probability[c] == np.mean(force < -static[c])
        assert run.merit.working_space.stroke_exceedance[c] == np.mean(np.abs(stroke) > request.max_stroke_m)
        assert run.merit.working_space.stroke_rms_m[c] == pytest.approx(math.sqrt(np.mean(stroke ** 2)), rel=1e-3)
        assert run.merit.road_holding.tyre_force_rms_n[c] == pytest.approx(math.sqrt(np.mean(force ** 2)), rel=1e-3)
    assert 0.01 < max(run.merit.working_space.stroke_exceedance.values()) < 0.9
    assert run.merit.comfort.body_acceleration_rms_m_per_s2 == pytest.approx(
        math.sqrt(np.mean(s["heave_acceleration_m_per_s2"][a:b] ** 2)), rel=1e-3)
    flow = run.merit.energy_flow
    assert flow.road_input_w == pytest.approx(flow.dissipated_w + flow.stored_change_w, rel=1e-9)


def estimator_sd(psd: np.ndarray, df: float, duration_s: float, level: float | None = None) -> float:
    """Standard deviation of a time average over `duration_s` of a Gaussian process of one-sided
    PSD `psd` (grid step `df`): of its mean square when `level` is None (exact for a Gaussian:
    ``var = int S^2 df / T``), else of the fraction of time it is below -level, bounded by
    Gebelein's inequality (a function of a Gaussian pair correlates at most |rho|):
    ``var <= 2 p (1 - p) int |rho(tau)| dtau / T``."""
    variance = np.sum(psd) * df
    if level is None:
        return math.sqrt(np.sum(psd ** 2) * df / duration_s)
    from scipy.stats import norm
    p = norm.cdf(-level / math.sqrt(variance))
    n = psd.size
    correlation = np.fft.irfft(psd, 2 * (n - 1)) * (n - 1) / np.sum(psd)  # rho at tau = k / (2 n df)
    tau_step = 1.0 / (2 * (n - 1) * df)
    integral = np.sum(np.abs(correlation[:n - 1])) * tau_step
    return math.sqrt(2 * p * (1 - p) * integral / duration_s)


def test_random_road_rms_and_fractions_agree_with_the_expected_figures():
    """Quarter model, class E at 20 m/s for 600 s: each simulated RMS (squared) and power, the
    lift-off and stroke exceedance fractions, within 4 standard deviations of the Gaussian
    estimator (from the output's PSD) of the expected values, plus 0.5 % for the road's
    interpolation and the FOH input."""
    model, v, duration = build_model("quarter"), 20.0, 600.0
    spectrum = RoadSpectrum.from_class("E")
    settle = 12.0
    road = generate_road(spectrum, v * (settle + duration) + 10.0, 0.05, rng=2024)
    inputs = wheel_inputs(model, road, v, grid(settle + duration))
    run = TimeDomainSimulator(model, STEP_S).run(inputs, averaging_start_s=settle,
                                                 keep_series=False, merit=True)
    sim, exact = run.merit, expected_merit(model, spectrum, v)
    df = 0.005
    f = np.arange(1, int(v * spectrum.n_max_cycles_per_m / df) + 2) * df
    road_psd = spectrum.psd(f / v) / v  # temporal one-sided PSD [m^2/Hz]
    amplitudes = output_amplitudes(model, f, "Q")
    checks = [("body_acceleration_m_per_s2", sim.comfort.body_acceleration_rms_m_per_s2,
               exact.comfort.body_acceleration_rms_m_per_s2),
              ("tyre_force_Q_n", sim.road_holding.tyre_force_rms_n["Q"],
               exact.road_holding.tyre_force_rms_n["Q"]),
              ("stroke_Q_m", sim.working_space.stroke_rms_m["Q"], exact.working_space.stroke_rms_m["Q"])]
    for name, got, want in checks:
        psd = np.abs(amplitudes[name]) ** 2 * road_psd
        tolerance = 4 * estimator_sd(psd, df, duration) / want ** 2 + 5e-3
        assert abs(got ** 2 / want ** 2 - 1) < tolerance, name
        assert tolerance < 0.2
    weighted = np.abs(amplitudes["body_acceleration_m_per_s2"]) ** 2 * road_psd * weighting("Wk").magnitude(f) ** 2
    want = exact.comfort.weighted_acceleration_rms_m_per_s2
    tolerance = 4 * estimator_sd(weighted, df, duration) / want ** 2 + 5e-3
    assert abs(sim.comfort.weighted_acceleration_rms_m_per_s2 ** 2 / want ** 2 - 1) < tolerance
    for level, psd_name, got, want in (
            (static_corner_loads_n(model)["Q"], "tyre_force_Q_n",
             sim.road_holding.lift_off_probability["Q"], exact.road_holding.lift_off_probability["Q"]),
            (0.1, "stroke_Q_m", sim.working_space.stroke_exceedance["Q"] / 2,
             exact.working_space.stroke_exceedance["Q"] / 2)):
        psd = np.abs(amplitudes[psd_name]) ** 2 * road_psd
        sd = estimator_sd(psd, df, duration, level)
        assert abs(got - want) < 4 * sd + 5e-3 * want, psd_name
        assert want > 0.03
    flow, flow_exact = sim.energy_flow, exact.energy_flow
    # mean squares of rates, broader-band than the stroke: within the stroke's 4-sd tolerance
    assert flow.harvested_w == pytest.approx(flow_exact.harvested_w, rel=0.05)
    assert flow.road_input_w == pytest.approx(flow_exact.road_input_w, rel=0.05)
    assert flow.road_input_w == pytest.approx(flow.dissipated_w + flow.stored_change_w, rel=1e-9)


def test_merit_off_by_default_and_bad_requests_refused():
    """No merit unless asked; a coarse step (the Wk filter) or a transient shorter than the
    filter's start-up, a bad allowed stroke or a seat off the body: one-line errors."""
    model = build_model("quarter")
    inputs = wheel_inputs(model, SineRoad(0.01, WAVELENGTH_M), SPEED, grid(6.0))
    sim = TimeDomainSimulator(model, STEP_S)
    assert sim.run(inputs, keep_series=False).merit is None
    assert sim.run(inputs, averaging_start_s=0.0, keep_series=False, merit=True).merit is not None
    with pytest.raises(InputError, match=r"^averaging_start_s = 1.0: must be 0 or >= 3.94 s"):
        sim.run(inputs, averaging_start_s=1.0, merit=True)
    with pytest.raises(InputError, match=r"^step_s = 0.002: must be <= 0.00125 s for Wk"):
        coarse = wheel_inputs(model, SineRoad(0.01, WAVELENGTH_M), SPEED, 0.002 * np.arange(100))
        TimeDomainSimulator(model, 0.002).run(coarse, merit=True)
    with pytest.raises(InputError, match=r"^max_stroke_m = 0"):
        MeritRequest(max_stroke_m=0.0)
    with pytest.raises(InputError, match=r"^seat_m = "):
        sim.run(inputs, merit=MeritRequest(seat_m=(5.0, 0.0)))
    with pytest.raises(InputError, match=r"^merit = "):
        sim.run(inputs, merit="yes")


def test_run_drive_and_the_blocked_path_give_the_same_figures():
    """The streamed drive (inputs made chunk by chunk) and the blocked propagation (no modal
    basis) give the figures of the array run on the modal path, to rounding."""
    model = build_model("half")
    road = SineRoad(0.02, 3.0)
    request = MeritRequest((0.5, 0.0), 0.01)
    duration = 8.0
    reference = TimeDomainSimulator(model, STEP_S).run(
        wheel_inputs(model, road, SPEED, grid(duration)), averaging_start_s=4.0,
        keep_series=False, merit=request).merit.flat()
    drive = TimeDomainSimulator(model, STEP_S).run_drive(
        road, SPEED, duration, averaging_start_s=4.0, chunk_size=1234, merit=request).merit
    blocked = TimeDomainSimulator(model, STEP_S, method="blocked").run(
        wheel_inputs(model, road, SPEED, grid(duration)), averaging_start_s=4.0,
        keep_series=False, merit=request).merit
    for figures in (drive, blocked):
        got = figures.flat()
        for name in FLAT_NAMES:
            if reference[name] is not None:
                assert got[name] == pytest.approx(reference[name], rel=1e-9, abs=1e-12), name
    assert reference["stroke_exceedance_max"] > 0

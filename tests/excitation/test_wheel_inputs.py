"""Tests of the road-to-wheel path (:mod:`regensus.excitation.wheel_inputs`).

A wheel a distance d behind the front axle sees the road at start + s(t) - d, s(t) the
distance travelled; its rate input is the road slope times the speed. The checks:
delays in time at constant speed and in distance with a varying speed (against a Hermite
interpolation of the front wheel's own input), rate consistency, frozen roads, the
harmonic (phasor) form of a sine road, the fast sampler, two-track roads and bad input.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from regensus.excitation.cycles import load_cycle
from regensus.errors import InputError
from regensus.model.assembly import MODEL_NAMES
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import RoadProfile, generate_road
from regensus.excitation.sine_road import SineRoad
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.excitation.speed import ConstantSpeed, SpeedTrace, as_speed_profile
from regensus.excitation.wheel_inputs import (
    DriveSampler,
    check_time_grid,
    harmonic_wheel_inputs,
    road_bandwidth_cycles_per_m,
    wheel_inputs,
)

SINE = SineRoad(0.03, 1.0)
WHEELBASE = 3.2


@pytest.fixture(scope="module")
def road_one():
    return generate_road(RoadSpectrum.from_class("C"), 600.0, 0.05, rng=21)


@pytest.fixture(scope="module")
def road_two():
    return generate_road(RoadSpectrum.from_class("C"), 600.0, 0.05, rng=22, n_tracks=2,
                         track_width_m=1.4)


def grid(duration_s: float, step_s: float, start_s: float = 0.0) -> np.ndarray:
    return start_s + step_s * np.arange(int(round(duration_s / step_s)) + 1)


def fourth_order_derivative(y: np.ndarray, h: float) -> np.ndarray:
    """Central difference of 4th order, at samples 2 .. N-3."""
    return (-y[4:] + 8 * y[3:-1] - 8 * y[1:-3] + y[:-4]) / (12 * h)


# --------------------------------------------------------------------------------------------
# Geometry and delays
# --------------------------------------------------------------------------------------------


def test_default_start_puts_the_rear_axle_at_the_road_origin(models):
    t = grid(1.0, 1e-3)
    for name, model in models.items():
        inputs = wheel_inputs(model, SINE, 10.0, t)
        expected = 0.0 if name == "quarter" else WHEELBASE
        assert inputs.front_axle_position_m[0] == pytest.approx(expected, abs=1e-12)
        np.testing.assert_allclose(inputs.front_axle_position_m, expected + 10.0 * t,
                                   rtol=0, atol=1e-12)
        np.testing.assert_array_equal(inputs.speed_m_per_s, np.full(t.size, 10.0))
        assert inputs.corner_names == model.corner_names
        assert inputs.step_s == pytest.approx(1e-3, rel=1e-12)
        assert inputs.displacement_m.shape == inputs.rate_m_per_s.shape == (t.size, model.n_corners)
        np.testing.assert_array_equal(inputs.stacked,
                                      np.hstack([inputs.displacement_m, inputs.rate_m_per_s]))


@pytest.mark.parametrize("road_name", ["sine", "random"])
@pytest.mark.parametrize("name", ["half", "full"])
def test_rear_wheel_is_the_front_delayed_by_wheelbase_over_speed(models, road_one, name, road_name):
    model = models[name]
    road = SINE if road_name == "sine" else road_one
    speed, step = 16.0, 1e-3          # wheelbase / speed = 0.2 s = 200 steps
    lag = 200
    t = grid(10.0, step)
    inputs = wheel_inputs(model, road, speed, t)
    front = [i for i, c in enumerate(model.corners) if c.behind_front_axle_m == 0]
    rear = [i for i, c in enumerate(model.corners) if c.behind_front_axle_m > 0]
    assert len(front) == len(rear) == model.n_corners // 2
    scale = np.max(np.abs(inputs.displacement_m))
    rate_scale = np.max(np.abs(inputs.rate_m_per_s))
    for f, r in zip(front, rear):
        np.testing.assert_allclose(inputs.displacement_m[lag:, r], inputs.displacement_m[:-lag, f],
                                   rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(inputs.rate_m_per_s[lag:, r], inputs.rate_m_per_s[:-lag, f],
                                   rtol=0, atol=1e-10 * rate_scale)
        # And not a smaller or larger delay.
        assert np.max(np.abs(inputs.displacement_m[lag + 1:, r]
                             - inputs.displacement_m[:-lag - 1, f])) > 1e-3 * scale


def test_quarter_wheel_is_the_front_wheel_of_the_half_model(models, road_one):
    t = grid(5.0, 1e-3)
    quarter = wheel_inputs(models["quarter"], road_one, 20.0, t, start_m=WHEELBASE)
    half = wheel_inputs(models["half"], road_one, 20.0, t)
    np.testing.assert_array_equal(quarter.displacement_m[:, 0], half.displacement_m[:, 0])
    np.testing.assert_array_equal(quarter.rate_m_per_s[:, 0], half.rate_m_per_s[:, 0])


def _front_at_time(inputs, column: int) -> CubicHermiteSpline:
    """The front wheel's input as a function of time (its rate is its exact derivative)."""
    return CubicHermiteSpline(inputs.time_s, inputs.displacement_m[:, column],
                              inputs.rate_m_per_s[:, column])


def test_speed_trace_delays_in_distance(models):
    """Accelerating 2 -> 12 m/s: the rear at t sees the front's input at tau, s(tau) = s(t) - d."""
    model = models["half"]
    step = 2e-3
    t = grid(20.0, step)
    trace = SpeedTrace([0.0, 20.0], [2.0, 12.0])
    inputs = wheel_inputs(model, SINE, trace, t)
    s = 2.0 * t + 0.25 * t ** 2           # the exact distance of the linear speed ramp
    np.testing.assert_allclose(inputs.front_axle_position_m, WHEELBASE + s, rtol=0, atol=1e-9)
    np.testing.assert_allclose(inputs.speed_m_per_s, 2.0 + 0.5 * t, rtol=1e-14)
    ok = s >= WHEELBASE
    tau = (-2.0 + np.sqrt(4.0 + (s[ok] - WHEELBASE))) / 0.5
    spline = _front_at_time(inputs, 0)
    rear = inputs.displacement_m[ok, 1]
    assert np.max(np.abs(rear - spline(tau))) < 1e-5 * SINE.amplitude_m
    # The rate is the road slope times the speed *now*: the front's rate at tau rescaled.
    v_t, v_tau = 2.0 + 0.5 * t[ok], 2.0 + 0.5 * tau
    rate_scale = np.max(np.abs(inputs.rate_m_per_s))
    assert np.max(np.abs(inputs.rate_m_per_s[ok, 1] - spline(tau, 1) * v_t / v_tau)) \
        < 1e-4 * rate_scale
    # A time delay of wheelbase / v(t) is a different (wrong) answer: the test can tell.
    wrong = t[ok] - WHEELBASE / v_t
    assert np.max(np.abs(rear - spline(np.clip(wrong, 0.0, None)))) > 0.3 * SINE.amplitude_m


def test_driving_cycle_delays_in_distance(models):
    """NEDC, first 200 s (stops, accelerations): rear at t = front at tau, s(tau) = s(t) - d."""
    model = models["full"]
    cycle = load_cycle("NEDC")
    step = 5e-3
    t = grid(200.0, step)
    inputs = wheel_inputs(model, SINE, cycle, t)
    np.testing.assert_array_equal(inputs.speed_m_per_s, cycle.speed_at(t))
    np.testing.assert_allclose(inputs.front_axle_position_m, WHEELBASE + cycle.position_at(t),
                               rtol=0, atol=1e-9)
    target = inputs.front_axle_position_m - WHEELBASE
    ok = target >= inputs.front_axle_position_m[0]
    assert ok.sum() > 0.5 * t.size
    # Invert the cycle's distance by bisection (vectorized).
    lo, hi = np.zeros(ok.sum()), t[ok].copy()
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ahead = WHEELBASE + cycle.position_at(mid) > target[ok]
        hi, lo = np.where(ahead, mid, hi), np.where(ahead, lo, mid)
    tau = 0.5 * (lo + hi)
    names = model.corner_names
    for front_name, rear_name in (("FL", "RL"), ("FR", "RR")):
        spline = _front_at_time(inputs, names.index(front_name))
        rear = inputs.displacement_m[ok, names.index(rear_name)]
        assert np.max(np.abs(rear - spline(tau))) < 1e-4 * SINE.amplitude_m
    # While stopped, nothing changes under any wheel.
    stopped = inputs.speed_m_per_s == 0
    assert stopped.sum() > 1000
    assert np.all(inputs.rate_m_per_s[stopped] == 0)
    first_stop = t <= 11.0   # NEDC stands still for its first 11 s
    assert np.ptp(inputs.displacement_m[first_stop], axis=0).max() == 0.0


def test_speed_trace_need_not_start_at_zero(models):
    model = models["half"]
    t = grid(5.0, 1e-3, start_s=10.0)
    trace = SpeedTrace([10.0, 15.0], [8.0, 8.0])
    a = wheel_inputs(model, SINE, trace, t)
    b = wheel_inputs(model, SINE, 8.0, t - 10.0)
    np.testing.assert_allclose(a.front_axle_position_m, b.front_axle_position_m, atol=1e-12)
    np.testing.assert_allclose(a.displacement_m, b.displacement_m, atol=1e-12)
    np.testing.assert_allclose(a.rate_m_per_s, b.rate_m_per_s, atol=1e-12)
    np.testing.assert_array_equal(a.time_s, t)


def test_constant_trace_equals_constant_speed(models, road_one):
    model = models["full"]
    t = grid(10.0, 1e-3)
    a = wheel_inputs(model, road_one, SpeedTrace([0.0, 10.0], [20.0, 20.0]), t)
    b = wheel_inputs(model, road_one, ConstantSpeed(20.0), t)
    np.testing.assert_allclose(a.displacement_m, b.displacement_m, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.rate_m_per_s, b.rate_m_per_s, rtol=0, atol=1e-10)


# --------------------------------------------------------------------------------------------
# Rate = slope x speed
# --------------------------------------------------------------------------------------------


def test_sine_rate_is_slope_times_speed_exactly(models):
    model = models["full"]
    t = grid(20.0, 2e-3)
    trace = SpeedTrace([0.0, 20.0], [2.0, 12.0])
    inputs = wheel_inputs(model, SINE, trace, t)
    k = 2 * np.pi / SINE.wavelength_m
    v = 2.0 + 0.5 * t
    for i, corner in enumerate(model.corners):
        s = inputs.front_axle_position_m - corner.behind_front_axle_m
        np.testing.assert_allclose(inputs.displacement_m[:, i], SINE.amplitude_m * np.sin(k * s),
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(inputs.rate_m_per_s[:, i],
                                   SINE.amplitude_m * k * np.cos(k * s) * v, rtol=0, atol=1e-10)
    derivative = fourth_order_derivative(inputs.displacement_m, inputs.step_s)
    scale = np.max(np.abs(inputs.rate_m_per_s))
    assert np.max(np.abs(derivative - inputs.rate_m_per_s[2:-2])) < 1e-4 * scale


@pytest.mark.parametrize("speed", [10.0, "cycle"])
def test_random_road_rate_is_slope_times_speed(models, road_one, speed):
    model = models["half"]
    step = 1e-3
    if speed == "cycle":
        profile = load_cycle("HWFET")
        t = grid(20.0, step, start_s=100.0)
    else:
        profile = speed
        t = grid(20.0, step)
    inputs = wheel_inputs(model, road_one, profile, t)
    for i, corner in enumerate(model.corners):
        z, slope = road_one.evaluate(inputs.front_axle_position_m - corner.behind_front_axle_m, 0)
        np.testing.assert_array_equal(inputs.displacement_m[:, i], z)
        np.testing.assert_allclose(inputs.rate_m_per_s[:, i], slope * inputs.speed_m_per_s,
                                   rtol=1e-15, atol=0)
    derivative = fourth_order_derivative(inputs.displacement_m, step)
    scale = np.max(np.abs(inputs.rate_m_per_s))
    assert np.max(np.abs(derivative - inputs.rate_m_per_s[2:-2])) < 2e-3 * scale


# --------------------------------------------------------------------------------------------
# Stopped vehicle
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_stopped_vehicle_sees_a_frozen_road_and_decays(models, road_one, name):
    model = models[name]
    step = 1e-3
    t = grid(0.1, step)
    inputs = wheel_inputs(model, road_one, 0.0, t)
    np.testing.assert_array_equal(inputs.rate_m_per_s, 0.0)
    for i, corner in enumerate(model.corners):
        start = inputs.front_axle_position_m[0] - corner.behind_front_axle_m
        z, _ = road_one.evaluate(np.array([start]), corner.track)
        np.testing.assert_array_equal(inputs.displacement_m[:, i], z[0])
    np.testing.assert_array_equal(inputs.front_axle_position_m, inputs.front_axle_position_m[0])
    # Released from a disturbed state, the stored energy never grows and dies away.
    rng = np.random.default_rng(1)
    x = np.zeros(model.n_states)
    x[model.displacement_slice] = 0.02 * rng.standard_normal(model.n_dofs)
    x[model.velocity_slice] = 0.1 * rng.standard_normal(model.n_dofs)
    sim = TimeDomainSimulator(model, step)
    energies = []
    for _ in range(100):           # 100 runs of 0.1 s, each from the last one's final state
        run = sim.run(inputs, x0=x, keep_series=False)
        assert run.energy.road_work_j == 0.0
        assert run.energy.relative_imbalance < 1e-9
        if energies:
            assert run.energy.stored_initial_j == pytest.approx(energies[-1], rel=1e-12)
        else:
            energies.append(run.energy.stored_initial_j)
        energies.append(run.energy.stored_final_j)
        x = run.final_state
    energies = np.array(energies)
    assert energies[0] > 0
    assert np.all(np.diff(energies) <= 1e-15 * energies[0])
    assert energies[-1] < 1e-4 * energies[0]


# --------------------------------------------------------------------------------------------
# The harmonic form of a sine road
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("start_m, phase", [(None, 0.0), (7.3, 0.0), (4.0, 1.1)])
@pytest.mark.parametrize("name", MODEL_NAMES)
def test_harmonic_wheel_inputs_are_the_phasors_of_the_sampled_inputs(models, name, start_m, phase):
    model = models[name]
    road = SineRoad(0.02, 1.7, phase)
    speed = 12.0
    t = grid(2.0, 1e-3)
    inputs = wheel_inputs(model, road, speed, t, start_m=start_m)
    h = harmonic_wheel_inputs(model, road, speed, start_m=start_m)
    assert h.frequency_hz == pytest.approx(speed / road.wavelength_m, rel=1e-15)
    w = 2 * np.pi * h.frequency_hz
    e = np.exp(1j * w * t)[:, None]
    np.testing.assert_allclose(inputs.displacement_m, np.real(h.amplitudes_m[None] * e),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(inputs.rate_m_per_s, np.real(1j * w * h.amplitudes_m[None] * e),
                               rtol=0, atol=1e-10)
    assert np.allclose(np.abs(h.amplitudes_m), road.amplitude_m, rtol=1e-14)
    # A rear wheel lags the front one by the phase 2 pi wheelbase / wavelength.
    for i, corner in enumerate(model.corners):
        if corner.behind_front_axle_m > 0:
            front = model.corner_names.index("F" + corner.name[1:])
            ratio = h.amplitudes_m[i] / h.amplitudes_m[front]
            assert ratio == pytest.approx(np.exp(-2j * np.pi * WHEELBASE / road.wavelength_m),
                                          abs=1e-12)


def test_harmonic_wheel_inputs_need_a_sine_road(models, road_one):
    with pytest.raises(InputError, match="sine road"):
        harmonic_wheel_inputs(models["half"], road_one, 10.0)
    with pytest.raises(InputError, match="speed"):
        harmonic_wheel_inputs(models["half"], SINE, -1.0)


# --------------------------------------------------------------------------------------------
# DriveSampler and two-track roads
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("speed", [20.0, "cycle"])
@pytest.mark.parametrize("tracks", [1, 2])
def test_drive_sampler_equals_wheel_inputs_exactly(models, road_one, road_two, tracks, speed):
    road = road_one if tracks == 1 else road_two
    if speed == "cycle":
        profile = load_cycle("UDDS")
        t = grid(30.0, 1e-3, start_s=20.0)
    else:
        profile = speed
        t = grid(10.0, 1e-3)
    start = 5.0
    sampler = DriveSampler(t, profile, road.spacing_m, road.n_points, start_m=start)
    for model in models.values():
        a = sampler.inputs(model, road)
        b = wheel_inputs(model, road, profile, t, start_m=start)
        np.testing.assert_array_equal(a.displacement_m, b.displacement_m)
        np.testing.assert_array_equal(a.rate_m_per_s, b.rate_m_per_s)
        np.testing.assert_array_equal(a.front_axle_position_m, b.front_axle_position_m)
        np.testing.assert_array_equal(a.speed_m_per_s, b.speed_m_per_s)
        np.testing.assert_array_equal(a.time_s, b.time_s)
        assert a.step_s == b.step_s
        assert a.corner_names == b.corner_names


def test_drive_sampler_reuses_weights_across_realizations(models):
    t = grid(10.0, 1e-3)
    spectrum = RoadSpectrum.from_class("C")
    roads = [generate_road(spectrum, 300.0, 0.05, rng=seed) for seed in (1, 2)]
    sampler = DriveSampler(t, 20.0, 0.05, roads[0].n_points, start_m=WHEELBASE)
    model = models["half"]
    for road in roads:
        np.testing.assert_array_equal(sampler.inputs(model, road).displacement_m,
                                      wheel_inputs(model, road, 20.0, t).displacement_m)
    other = generate_road(spectrum, 300.0, 0.025, rng=3)
    with pytest.raises(InputError, match="grid"):
        sampler.inputs(model, other)


def test_two_track_road_puts_left_and_right_wheels_on_tracks_0_and_1(models, road_two):
    t = grid(10.0, 1e-3)
    full = wheel_inputs(models["full"], road_two, 20.0, t)
    names = full.corner_names
    for corner in models["full"].corners:
        expected_track = 0 if corner.name.endswith("L") else 1
        assert corner.track == expected_track
        z, slope = road_two.evaluate(full.front_axle_position_m - corner.behind_front_axle_m,
                                     expected_track)
        i = names.index(corner.name)
        np.testing.assert_array_equal(full.displacement_m[:, i], z)
        np.testing.assert_array_equal(full.rate_m_per_s[:, i], slope * 20.0)
    left, right = full.displacement_m[:, names.index("FL")], full.displacement_m[:, names.index("FR")]
    assert np.max(np.abs(left - right)) > 0.1 * np.max(np.abs(left))
    # The correlated tracks are not independent either.
    assert np.corrcoef(left, right)[0, 1] > 0.3
    # The half and quarter models run on their corners' track.
    for name in ("quarter", "half"):
        model = models[name]
        inputs = wheel_inputs(model, road_two, 20.0, t)
        for i, corner in enumerate(model.corners):
            z, _ = road_two.evaluate(inputs.front_axle_position_m - corner.behind_front_axle_m,
                                     corner.track)
            np.testing.assert_array_equal(inputs.displacement_m[:, i], z)


def test_one_track_road_is_the_same_under_left_and_right(models, road_one):
    t = grid(5.0, 1e-3)
    full = wheel_inputs(models["full"], road_one, 20.0, t)
    names = full.corner_names
    for a, b in (("FL", "FR"), ("RL", "RR")):
        np.testing.assert_array_equal(full.displacement_m[:, names.index(a)],
                                      full.displacement_m[:, names.index(b)])


def test_road_bandwidth_of_each_road_type(road_one):
    assert road_bandwidth_cycles_per_m(SineRoad(0.01, 0.25)) == pytest.approx(4.0)
    assert road_bandwidth_cycles_per_m(road_one) == pytest.approx(2.83)
    measured = RoadProfile.from_samples(0.1 * np.arange(50), np.zeros(50))
    assert road_bandwidth_cycles_per_m(measured) == pytest.approx(5.0)


# --------------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------------


def _times_with(index, value):
    t = grid(0.1, 1e-3)
    t[index] = value
    return t


@pytest.mark.parametrize("times, fragment", [
    (_times_with(5, np.nan), r"time_s\[5\] = .*nan.*must be finite"),
    (_times_with(7, np.inf), r"time_s\[7\] = .*inf.*must be finite"),
    (grid(0.1, 1e-3)[::-1], "sorted and strictly increasing"),
    (np.r_[grid(0.1, 1e-3)[:5], grid(0.1, 1e-3)[4:]], "sorted and strictly increasing"),
    (np.r_[grid(0.1, 1e-3)[[0, 1, 3, 2]], grid(0.1, 1e-3)[4:]], "sorted and strictly increasing"),
    (np.r_[grid(0.05, 1e-3), 0.05 + grid(0.05, 1.5e-3)[1:]], "uniform time step"),
    (np.array([0.0]), "at least 2 samples"),
    (np.zeros((3, 3)), "at least 2 samples"),
])
def test_bad_time_grids(models, times, fragment):
    with pytest.raises(InputError, match=fragment):
        wheel_inputs(models["half"], SINE, 10.0, times)
    with pytest.raises(InputError, match=fragment):
        check_time_grid(times)


def test_step_too_coarse_for_the_road_content(models):
    # 20 m/s on a 0.1 m wavelength: 200 Hz, a 1 ms step gives 5 samples per period.
    with pytest.raises(InputError, match=r"too coarse for the road content at 200 Hz.*"
                                         r"use a step of 0\.00025 s or less"):
        wheel_inputs(models["half"], SineRoad(0.01, 0.1), 20.0, grid(0.1, 1e-3))
    # A random road: its band edge 2.83 cycle/m at 30 m/s is ~85 Hz.
    road = generate_road(RoadSpectrum.from_class("C"), 200.0, 0.05, rng=1)
    with pytest.raises(InputError, match=r"road content at 84\.9 Hz.*use a step of"):
        wheel_inputs(models["half"], road, 30.0, grid(1.0, 2e-3))
    # check_step=False lets the caller take the risk.
    wheel_inputs(models["half"], SineRoad(0.01, 0.1), 20.0, grid(0.1, 1e-3), check_step=False)


@pytest.mark.parametrize("speed", [0.0, 0.1])
def test_step_too_coarse_for_the_fastest_mechanical_mode(models, speed):
    for model in models.values():
        with pytest.raises(InputError, match=rf"too coarse for the {model.name} model's fastest "
                                             r"mechanical mode at 8\.6.. Hz.*use a step of"):
            wheel_inputs(model, SINE, speed, grid(1.0, 0.02))


@pytest.mark.parametrize("speed", [-5.0, -1e-9, math.nan, math.inf, 150.000001, 1e6])
def test_bad_constant_speed(models, speed):
    with pytest.raises(InputError, match=r"speed_m_per_s = .*: must lie in \[0, 150\] m/s"):
        wheel_inputs(models["half"], SINE, speed, grid(0.1, 1e-3))
    with pytest.raises(InputError, match="speed"):
        ConstantSpeed(speed)


def test_bad_speed_objects(models):
    with pytest.raises(InputError, match="must be a number"):
        as_speed_profile("fast")
    # The driving cycle's own sample checks, naming the speed trace.
    with pytest.raises(InputError, match=r"^speed trace speed_m_per_s\[1\] = -1.0: must be >= 0$"):
        SpeedTrace([0.0, 1.0], [1.0, -1.0])
    with pytest.raises(InputError, match=r"^speed trace time_s\[1\] = 0.0: must be greater than "
                                         r"time_s\[0\] = 0.0 \(times must increase strictly\)$"):
        SpeedTrace([0.0, 0.0], [1.0, 1.0])
    with pytest.raises(InputError, match=r"^speed trace speed_m_per_s length = 2: must equal the 3 "
                                         r"samples of time_s$"):
        SpeedTrace([0.0, 1.0, 2.0], [1.0, 1.0])
    with pytest.raises(InputError, match=r"^speed trace speed_m_per_s\[0\] = nan: must be finite$"):
        SpeedTrace([0.0, 1.0], [float("nan"), 1.0])


def test_speed_trace_shorter_than_the_requested_times(models):
    model = models["half"]
    with pytest.raises(InputError, match=r"requested time_s = 0 to 0\.1 s: must lie inside the "
                                         r"speed trace, which covers 0 to 0\.05 s"):
        wheel_inputs(model, SINE, SpeedTrace([0.0, 0.05], [10.0, 10.0]), grid(0.1, 1e-3))
    with pytest.raises(InputError, match="which covers 0.02 to 1 s"):
        wheel_inputs(model, SINE, SpeedTrace([0.02, 1.0], [10.0, 10.0]), grid(0.1, 1e-3))
    cycle = load_cycle("NEDC")
    with pytest.raises(InputError, match="must lie inside cycle 'NEDC'"):
        wheel_inputs(model, SINE, cycle, grid(1200.0, 0.01))


def test_road_shorter_than_the_distance_driven(models):
    road = generate_road(RoadSpectrum.from_class("C"), 50.0, 0.05, rng=1)
    t = grid(5.0, 1e-3)
    with pytest.raises(InputError, match=r"road length_m = 50: shorter than the distance driven, "
                                         r"must be >= 103\.2 m"):
        wheel_inputs(models["half"], road, 20.0, t)
    with pytest.raises(InputError, match="shorter than the distance driven"):
        DriveSampler(t, 20.0, road.spacing_m, road.n_points, start_m=WHEELBASE)
    with pytest.raises(InputError, match="before the road's start"):
        wheel_inputs(models["half"], road, 1.0, grid(0.1, 1e-3), start_m=1.0)
    with pytest.raises(InputError, match="start_m"):
        wheel_inputs(models["half"], road, 1.0, grid(0.1, 1e-3), start_m=math.nan)


def test_speed_trace_at_negative_times(models):
    trace = SpeedTrace([-10.0, -1.0], [5.0, 5.0])
    assert trace.speed_at(-1.0) == pytest.approx(5.0)
    t = np.linspace(-10.0, -1.0, 901)
    inputs = wheel_inputs(models["half"], SINE, trace, t)
    np.testing.assert_allclose(inputs.front_axle_position_m, WHEELBASE + 5.0 * (t + 10.0),
                               atol=1e-9)

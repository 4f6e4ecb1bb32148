"""Tests of regensus.excitation.profiles: generated roads (spectrum, seeds, tracks) and gridded
profiles (Hermite evaluation, measured samples)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import scipy.signal

from regensus.errors import InputError, ParameterError
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import RoadProfile, generate_road
from regensus.excitation.sine_road import Road, SineRoad

SPACING_M = 0.05
FS_PER_M = 1.0 / SPACING_M
TRACK_WIDTH_M = 1.4  # l_l + l_r of the full model


@pytest.fixture(scope="module")
def class_c() -> RoadSpectrum:
    return RoadSpectrum.from_class("C")


@pytest.fixture(scope="module")
def long_two_track(class_c: RoadSpectrum) -> RoadProfile:
    # 50 km: long enough that Welch estimates average ~240 segments (not flaky).
    return generate_road(
        class_c, 50_000.0, SPACING_M, rng=2024, n_tracks=2, track_width_m=TRACK_WIDTH_M
    )


# --------------------------------------------------------------------------------------------
# Generated roads
# --------------------------------------------------------------------------------------------


def test_welch_psd_matches_target(long_two_track: RoadProfile, class_c: RoadSpectrum) -> None:
    # 12 log-spaced bins over the whole band (no edge bin excluded); each bin compares the
    # mean Welch estimate with the mean target at the same frequencies.
    edges = np.geomspace(class_c.n_min_cycles_per_m, class_c.n_max_cycles_per_m, 13)
    for track in (0, 1):
        f, p = scipy.signal.welch(long_two_track.elevation_m[track], fs=FS_PER_M,
                                  nperseg=2**14)
        ratios = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (f >= lo) & (f < hi)
            assert sel.sum() >= 4
            ratios.append(p[sel].mean() / class_c.psd(f[sel]).mean())
        print(f"track {track} Welch/target per bin:", np.round(ratios, 3))
        np.testing.assert_allclose(ratios, 1.0, atol=0.10)
        # Above the band nothing but window leakage.
        above = f > 1.5 * class_c.n_max_cycles_per_m
        assert p[above].max() < 1e-3 * class_c.psd(class_c.n_max_cycles_per_m)


def test_variance_equals_band_integral(class_c: RoadSpectrum) -> None:
    # 18 km at 5 cm is exactly one FFT period (360000 is a fast FFT size): the mean square
    # over the period is the band integral to rounding, and the last point repeats the first.
    road = generate_road(class_c, 18_000.0, SPACING_M, rng=7)
    z = road.elevation_m[0]
    assert road.length_m == pytest.approx(18_000.0) and z.size == 360_001
    assert np.mean(z[:-1] ** 2) == pytest.approx(class_c.variance_m2(), rel=1e-9)
    assert abs(np.mean(z[:-1])) < 1e-12
    assert z[-1] == pytest.approx(z[0], abs=1e-15)
    # A length that is not a fast FFT size: nearly a full period, variance within 2 %.
    other = generate_road(class_c, 12_345.67, SPACING_M, rng=7).elevation_m[0]
    assert np.mean(other**2) == pytest.approx(class_c.variance_m2(), rel=0.02)


def test_short_road_low_end_resolution(class_c: RoadSpectrum) -> None:
    # A 30 m road still comes from a period >= 50 / n_min, so it is a piece of a road with
    # the right spectrum; the variance over many short roads averages to the band integral.
    squares = [np.mean(generate_road(class_c, 30.0, SPACING_M, rng=s).elevation_m ** 2)
               for s in range(200)]
    # The mean square about zero of short pieces: unbiased, random (low-n waves are long).
    assert np.mean(squares) == pytest.approx(class_c.variance_m2(), rel=0.15)


def test_seed_reproducibility(class_c: RoadSpectrum) -> None:
    a = generate_road(class_c, 2_000.0, rng=11)
    b = generate_road(class_c, 2_000.0, rng=11)
    c = generate_road(class_c, 2_000.0, rng=np.random.default_rng(11))
    d = generate_road(class_c, 2_000.0, rng=12)
    np.testing.assert_array_equal(a.elevation_m, b.elevation_m)
    np.testing.assert_array_equal(a.slope, b.slope)
    np.testing.assert_array_equal(a.elevation_m, c.elevation_m)
    assert not np.allclose(a.elevation_m, d.elevation_m)
    e = generate_road(class_c, 2_000.0, rng=None)
    f = generate_road(class_c, 2_000.0, rng=None)
    assert not np.allclose(e.elevation_m, f.elevation_m)


def test_class_scaling_exact() -> None:
    a = generate_road(RoadSpectrum.from_class("A"), 3_000.0, rng=5, n_tracks=2,
                      track_width_m=TRACK_WIDTH_M)
    c = generate_road(RoadSpectrum.from_class("C"), 3_000.0, rng=5, n_tracks=2,
                      track_width_m=TRACK_WIDTH_M)
    np.testing.assert_allclose(c.elevation_m, 4.0 * a.elevation_m, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(c.slope, 4.0 * a.slope, rtol=1e-12, atol=1e-18)


def test_two_track_coherence(long_two_track: RoadProfile, class_c: RoadSpectrum) -> None:
    f, coh = scipy.signal.coherence(long_two_track.elevation_m[0],
                                    long_two_track.elevation_m[1], fs=FS_PER_M,
                                    nperseg=2**13)
    for n in (0.03, 0.05, 0.1, 0.2):
        sel = (f > n / 1.15) & (f < n * 1.15)
        target = float(class_c.coherence(n, TRACK_WIDTH_M)) ** 2
        print(f"n = {n}: estimated coherence {coh[sel].mean():.4f}, rho^2 {target:.4f}")
        assert coh[sel].mean() == pytest.approx(target, abs=0.05)
    # Each track carries the target variance (the right one in expectation).
    var = class_c.variance_m2()
    assert np.mean(long_two_track.elevation_m[0] ** 2) == pytest.approx(var, rel=0.02)
    assert np.mean(long_two_track.elevation_m[1] ** 2) == pytest.approx(var, rel=0.05)


def test_two_track_left_is_one_track_road(class_c: RoadSpectrum) -> None:
    one = generate_road(class_c, 1_000.0, rng=3)
    two = generate_road(class_c, 1_000.0, rng=3, n_tracks=2, track_width_m=TRACK_WIDTH_M)
    assert one.n_tracks == 1 and two.n_tracks == 2
    np.testing.assert_array_equal(two.elevation_m[0], one.elevation_m[0])
    assert not np.allclose(two.elevation_m[1], two.elevation_m[0])
    # Zero track width: fully coherent, right = left.
    same = generate_road(class_c, 1_000.0, rng=3, n_tracks=2, track_width_m=0.0)
    np.testing.assert_allclose(same.elevation_m[1], same.elevation_m[0], rtol=0, atol=1e-15)


def test_generated_slope_is_derivative(class_c: RoadSpectrum) -> None:
    road = generate_road(class_c, 500.0, rng=1, n_tracks=2, track_width_m=TRACK_WIDTH_M)
    rng = np.random.default_rng(0)
    s = rng.uniform(1.0, 499.0, 2_000)
    delta = 1e-4
    for track in (0, 1):
        z, dz = road.evaluate(s, track)
        zp, _ = road.evaluate(s + delta, track)
        zm, _ = road.evaluate(s - delta, track)
        fd = (zp - zm) / (2.0 * delta)
        scale = np.sqrt(np.mean(dz**2))
        assert np.max(np.abs(fd - dz)) < 1e-3 * scale
    # Grid slopes (spectral derivative) agree with central differences of grid elevations;
    # on a 1 cm grid the difference error is (2 pi n h)^2 / 6 <= 0.5 % at n_max.
    fine = generate_road(class_c, 200.0, 0.01, rng=1)
    grid_fd = np.gradient(fine.elevation_m[0], fine.spacing_m)
    rms_err = np.sqrt(np.mean((grid_fd[1:-1] - fine.slope[0, 1:-1]) ** 2))
    assert rms_err < 0.005 * np.sqrt(np.mean(fine.slope[0] ** 2))


def test_profile_length_rounds_up_to_grid(class_c: RoadSpectrum) -> None:
    road = generate_road(class_c, 100.02, SPACING_M, rng=0)
    assert road.length_m == pytest.approx(100.05)
    road.evaluate(np.array([100.02]), 0)
    exact = generate_road(class_c, 100.0, SPACING_M, rng=0)
    assert exact.n_points == 2001


def test_generation_time_18km(class_c: RoadSpectrum) -> None:
    generate_road(class_c, 1_000.0, rng=0)  # warm up FFT plans
    for n_tracks in (1, 2):
        start = time.perf_counter()
        generate_road(class_c, 18_000.0, SPACING_M, rng=0, n_tracks=n_tracks,
                      track_width_m=TRACK_WIDTH_M)
        elapsed = time.perf_counter() - start
        print(f"generate_road 18 km at 5 cm, {n_tracks} track(s): {elapsed * 1e3:.1f} ms")


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"length_m": 0.0}, "length_m"),
        ({"length_m": -5.0}, "length_m"),
        ({"length_m": math.nan}, "length_m"),
        ({"length_m": math.inf}, "length_m"),
        ({"spacing_m": 0.0}, "spacing_m"),
        ({"spacing_m": -0.05}, "spacing_m"),
        ({"spacing_m": 0.2}, r"spacing_m = 0.2: must be <= .*0.1767 m"),
        ({"n_tracks": 2}, "track_width_m = None"),
        ({"n_tracks": 2, "track_width_m": -1.0}, "track_width_m"),
        ({"n_tracks": 3}, "n_tracks"),
        ({"rng": "seed"}, "rng"),
        ({"rng": -1}, "rng"),
        ({"rng": 1.5}, "rng"),
        ({"length_m": 1e12}, "too large"),
    ],
)
def test_generate_road_errors(class_c: RoadSpectrum, kwargs: dict, name: str) -> None:
    args = {"spectrum": class_c, "length_m": 100.0, **kwargs}
    with pytest.raises(ParameterError, match=name) as info:
        generate_road(**args)
    assert "\n" not in str(info.value)


def test_generate_road_rejects_non_spectrum() -> None:
    with pytest.raises(ParameterError, match="spectrum"):
        generate_road("C", 100.0)  # type: ignore[arg-type]


def test_nyquist_spacing_accepted(class_c: RoadSpectrum) -> None:
    road = generate_road(class_c, 200.0, 1.0 / (2.0 * class_c.n_max_cycles_per_m), rng=0)
    assert np.all(np.isfinite(road.elevation_m))


# --------------------------------------------------------------------------------------------
# RoadProfile
# --------------------------------------------------------------------------------------------


def test_hermite_reproduces_sine_road() -> None:
    sine = SineRoad(0.03, 1.0, phase_rad=0.3)
    h = 0.05  # 20 points per wavelength
    grid = h * np.arange(2001)
    z, dz = sine.evaluate(grid)
    profile = RoadProfile(spacing_m=h, elevation_m=z, slope=dz)
    assert isinstance(profile, Road)
    assert profile.length_m == pytest.approx(100.0) and profile.n_tracks == 1
    s = np.random.default_rng(1).uniform(0.0, 100.0, 5_000)
    z_i, dz_i = profile.evaluate(s, 1)
    z_e, dz_e = sine.evaluate(s)
    k = 2.0 * math.pi
    # Hermite error bound (k h)^4 / 384 of the amplitude: 2.5e-5.
    assert np.max(np.abs(z_i - z_e)) < 3e-5 * 0.03
    assert np.max(np.abs(dz_i - dz_e)) < 2e-3 * 0.03 * k
    # Exact at the grid points.
    z_g, dz_g = profile.evaluate(grid[::7])
    np.testing.assert_allclose(z_g, z[::7], rtol=0, atol=1e-14)
    np.testing.assert_allclose(dz_g, dz[::7], rtol=0, atol=1e-13)


def test_hermite_is_exact_for_cubics() -> None:
    def cubic(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return 1e-3 * (s**3 - 4 * s**2 + s - 2), 1e-3 * (3 * s**2 - 8 * s + 1)

    grid = 0.5 * np.arange(9)
    z, dz = cubic(grid)
    profile = RoadProfile(0.5, np.vstack([z, -z]), np.vstack([dz, -dz]))
    s = np.linspace(0.0, 4.0, 101).reshape(1, 101)
    z_i, dz_i = profile.evaluate(s, 0)
    z_r, dz_r = profile.evaluate(s, 1)
    z_e, dz_e = cubic(s)
    assert z_i.shape == (1, 101)
    np.testing.assert_allclose(z_i, z_e, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dz_i, dz_e, rtol=0, atol=1e-14)
    np.testing.assert_allclose(z_r, -z_e, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dz_r, -dz_e, rtol=0, atol=1e-14)


def test_profile_is_read_only() -> None:
    z = np.zeros(5)
    profile = RoadProfile(1.0, z, z)
    z[0] = 1.0  # the profile holds a copy
    assert profile.elevation_m[0, 0] == 0.0
    with pytest.raises(ValueError):
        profile.elevation_m[0, 0] = 1.0
    assert "elevation_m" not in repr(profile)


def test_from_samples_slope_and_start_offset() -> None:
    sine = SineRoad(0.03, 2.0)
    h = 0.05  # 40 points per wavelength
    s = 250.0 + h * np.arange(801)
    z, dz = sine.evaluate(s)
    profile = RoadProfile.from_samples(s, z)
    assert profile.spacing_m == pytest.approx(h)
    assert profile.length_m == pytest.approx(40.0)
    # np.gradient 2nd order: relative error about (k h)^2 / 6 = 4e-3 (a bit more at the ends).
    k = math.pi
    assert np.max(np.abs(profile.slope[0] - dz)) < 1e-2 * 0.03 * k
    assert np.max(np.abs(profile.slope[0, 1:-1] - dz[1:-1])) < 5e-3 * 0.03 * k
    # The road starts at the first sample: road position 0 is measured position 250 m.
    z0, _ = profile.evaluate(np.array([0.0, 40.0]))
    np.testing.assert_allclose(z0, [z[0], z[-1]], atol=1e-15)
    two = RoadProfile.from_samples(s, np.vstack([z, 2 * z]))
    assert two.n_tracks == 2
    np.testing.assert_allclose(two.evaluate(s[:3] - 250.0, 1)[0], 2 * z[:3], atol=1e-15)


def test_from_samples_errors() -> None:
    s = 0.1 * np.arange(10)
    z = np.zeros(10)
    bumped = s.copy()
    bumped[4] += 0.01
    with pytest.raises(InputError, match=r"position_m\[4\].*uniform"):
        RoadProfile.from_samples(bumped, z)
    with pytest.raises(InputError, match="position_m.*increase"):
        RoadProfile.from_samples(s[::-1], z)
    with pytest.raises(InputError, match="position_m"):
        RoadProfile.from_samples(np.array([0.0, np.nan, 0.2]), z[:3])
    with pytest.raises(InputError, match="elevation_m shape"):
        RoadProfile.from_samples(s, z[:9])
    with pytest.raises(InputError, match="elevation_m"):
        RoadProfile.from_samples(s, np.full(10, np.inf))


def test_profile_construction_errors() -> None:
    z = np.zeros((2, 5))
    with pytest.raises(InputError, match="slope shape"):
        RoadProfile(0.1, z, z[:1])
    with pytest.raises(InputError, match="elevation_m shape"):
        RoadProfile(0.1, np.zeros((3, 5)), np.zeros((3, 5)))
    with pytest.raises(InputError, match="elevation_m shape"):
        RoadProfile(0.1, np.zeros(1), np.zeros(1))
    with pytest.raises(InputError, match="slope"):
        RoadProfile(0.1, z, np.full((2, 5), np.nan))
    with pytest.raises(ParameterError, match="spacing_m"):
        RoadProfile(0.0, z, z)


def test_evaluate_off_road_names_length_and_position(class_c: RoadSpectrum) -> None:
    road = generate_road(class_c, 100.0, rng=0)
    with pytest.raises(InputError, match=r"position_m = 150\.0: .*length_m = 100\.0"):
        road.evaluate(np.array([10.0, 150.0]), 0)
    with pytest.raises(InputError, match=r"position_m = -1\.0: .*length_m = 100\.0"):
        road.evaluate(np.array([-1.0]), 0)
    with pytest.raises(InputError, match="track = 2"):
        road.evaluate(np.array([1.0]), 2)
    with pytest.raises(InputError, match="track"):
        road.evaluate(np.array([1.0]), True)  # type: ignore[arg-type]
    # The ends are on the road; a rounding overshoot of the end is tolerated.
    z_end, _ = road.evaluate(np.array([0.0, 100.0, 100.0 * (1 + 1e-12)]), 0)
    assert z_end[1] == pytest.approx(road.elevation_m[0, -1], abs=1e-15)
    assert z_end[2] == pytest.approx(road.elevation_m[0, -1], abs=1e-12)
    # One-track profile: both wheels see the same road.
    s = np.linspace(0.0, 100.0, 37)
    np.testing.assert_array_equal(road.evaluate(s, 0)[0], road.evaluate(s, 1)[0])
    empty_z, empty_dz = road.evaluate(np.array([]), 0)
    assert empty_z.shape == (0,) and empty_dz.shape == (0,)

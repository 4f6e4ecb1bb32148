"""The fast path of the expected figures of merit against two slow references, and its caches.

:func:`regensus.solvers.merit.expected_merit` caches what depends on the road, the grid and
the wheels' geometry only (the wheel inputs' factors, |Wk|^2 on the grid), builds the modal
amplitudes in one product and the sum over frequency by BLAS. Two references, computed here:

* the evaluation as it was before those changes, step by step (no cache, the amplitudes by
  elementwise sums over the wheels, ``(c z) @ z^H``), from the public plan: every figure to
  1e-12 relative;
* an independent route: the direct harmonic solve (no eigenvectors) under each wheel and
  ``scipy.integrate.simpson`` of ``Re(W G W^H)`` over the same grid: to 1e-9, the accuracy of
  the modal route against the direct solve (test_merit.py).

Each case is evaluated after others sharing the caches (a sweep varies the harvester on one
road), and every input a cache is keyed on is changed once, so a stale entry would show.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.stats import norm

from regensus.excitation.iso8608 import RoadSpectrum
from regensus.model.assembly import build_model
from regensus.model.outputs import merit_output_rows, static_corner_loads_n
from regensus.parameters import ParameterSet
from regensus.solvers.frequency import harmonic_response
from regensus.solvers.merit import FLAT_NAMES, expected_merit, expected_merit_grid
from regensus.solvers.spectral_moments import cross_spectrum_factors, moment_plan, simpson_weights
from regensus.solvers.stochastic import spatial_grid, wheel_input_cross_spectrum
from regensus.solvers.weighting import weighting

SEAT_M = (-0.3, 0.35)
MAX_STROKE_M = 0.1
_WEIGHTED = ("body_acceleration_m_per_s2", "seat_acceleration_m_per_s2")


def _plan(model, seat_m):
    outputs = merit_output_rows(model, seat_m)
    return moment_plan(model, outputs, [n for n in _WEIGHTED if n in outputs.names])


def _old_moments(plan, f, inputs, weights, wk2):
    """second_moments as it was: the modal amplitudes by sums over the wheels."""
    nf, nc, r = inputs.shape
    jw = 2j * np.pi * f
    lam, drive_y, drive_rate = plan.modal
    by_y = sum(drive_y[:, j, None, None] * inputs[None, :, j, :] for j in range(nc))
    by_rate = sum(drive_rate[:, j, None, None] * inputs[None, :, j, :] for j in range(nc))
    state = (by_y + jw[None, :, None] * by_rate) / (jw[None, :] - lam[:, None])[:, :, None]
    y = inputs.transpose(1, 0, 2)
    jw3 = jw[None, :, None]
    z = np.concatenate([state, y, jw3 * y, jw3 * jw3 * y], axis=0).reshape(-1, nf * r)
    column_weights = np.repeat(weights, r)
    cov = np.real(plan.basis @ ((z * column_weights) @ z.conj().T) @ plan.basis.conj().T)
    amplitude = (plan.rows[list(plan.weighted)] @ plan.basis) @ z
    weighted = (np.abs(amplitude) ** 2 * (column_weights * np.repeat(wk2, r))).sum(axis=1)
    return cov, weighted


def _direct_moments(plan, model, spectrum, v, n, n_tracks):
    """Independent: direct solve per wheel, scipy's Simpson over f of Re(W G W^H)."""
    f = v * n
    W = np.stack([harmonic_response(model, f, c).extended_amplitudes() for c in model.corner_names],
                 axis=2)  # (nf, size, wheel)
    G = wheel_input_cross_spectrum(model, spectrum, v, n, n_tracks)
    cov = simpson(np.real(np.einsum("fsj,fjl,ftl->fst", W, G, W.conj())), x=f, axis=0)
    out = np.einsum("ks,fsj->fkj", plan.rows[list(plan.weighted)], W)
    psd = np.real(np.einsum("fkj,fjl,fkl->fk", out, G, out.conj()))
    weighted = simpson(psd * weighting("Wk").magnitude(f)[:, None] ** 2, x=f, axis=0)
    return cov, weighted


def _flat(plan, cov, weighted, model) -> dict:
    """The 13 flat figures and the seat's a_w from E[w w^T], as the module defines them."""
    rms = {name: math.sqrt(max(float(row @ cov @ row), 0.0)) for name, row in zip(plan.names, plan.rows)}
    power = {name: max(0.0, float(np.sum(form * cov))) for name, form in plan.forms.items()}
    static = static_corner_loads_n(model)
    corners = model.corner_names
    force = [rms[f"tyre_force_{c}_n"] for c in corners]
    stroke = [rms[f"stroke_{c}_m"] for c in corners]
    harvested = sum(power[f"harvested_{c}"] for c in corners)
    dissipated = sum(power[k] for k in ("tyre_damping", "shock_damping", "loss_damping",
                                        "coil_resistance")) + harvested
    out = {
        "harvested_power_w": harvested,
        "road_input_power_w": power["road_input"],
        "dissipated_power_w": dissipated,
        "harvest_efficiency": harvested / dissipated,
        "body_acceleration_rms_m_per_s2": rms["body_acceleration_m_per_s2"],
        "weighted_acceleration_rms_m_per_s2": math.sqrt(weighted[0]),
        "pitch_acceleration_rms_rad_per_s2": rms.get("pitch_acceleration_rad_per_s2"),
        "roll_acceleration_rms_rad_per_s2": rms.get("roll_acceleration_rad_per_s2"),
        "tyre_force_rms_max_n": max(force),
        "tyre_load_ratio_max": max(F / static[c] for F, c in zip(force, corners)),
        "lift_off_probability_max": max(norm.sf(static[c] / F) for F, c in zip(force, corners)),
        "stroke_rms_max_m": max(stroke),
        "stroke_exceedance_max": max(2 * norm.sf(MAX_STROKE_M / s) for s in stroke),
    }
    out["seat"] = math.sqrt(weighted[1]) if len(weighted) > 1 else None
    return out


def reference(model, spectrum, v, n_tracks=1, seat_m=None, points=4001, track_width_m=None,
              direct=False) -> dict:
    plan = _plan(model, seat_m)
    n = spatial_grid(spectrum, points)
    if direct:
        cov, weighted = _direct_moments(plan, model, spectrum, v, n, n_tracks)
    else:
        cross = wheel_input_cross_spectrum(model, spectrum, 1.0, n, n_tracks, track_width_m)
        inputs = cross_spectrum_factors(cross)
        cov, weighted = _old_moments(plan, v * n, inputs, simpson_weights(n),
                                     weighting("Wk").magnitude(v * n) ** 2)
    return _flat(plan, cov, weighted, model)


def figures(fm) -> dict:
    out = fm.flat()
    out["seat"] = fm.comfort.seat_weighted_acceleration_rms_m_per_s2
    return out


def assert_agree(got: dict, want: dict, rtol: float):
    assert got.keys() == want.keys()
    for key in got:
        if want[key] is None:
            assert got[key] is None, key
        elif key in ("lift_off_probability_max", "stroke_exceedance_max"):
            # Phi(-x) turns a relative error e of sigma into about x^2 e (x = level / sigma):
            # the figure's own conditioning; below 1e-300 both have underflowed.
            x = norm.isf(max(want[key] / (2 if key == "stroke_exceedance_max" else 1), 1e-300))
            assert got[key] == pytest.approx(want[key], rel=rtol * (1 + x * x), abs=1e-300), key
        elif key == "roll_acceleration_rms_rad_per_s2" and want[key] < 1e-6 * want[
                "pitch_acceleration_rms_rad_per_s2"]:
            # A symmetric car on one track does not roll: both are rounding (1e-9 rad/s^2).
            assert got[key] < 1e-6 * want["pitch_acceleration_rms_rad_per_s2"], key
        else:
            assert got[key] == pytest.approx(want[key], rel=rtol, abs=0.0), key


def test_designs_sharing_a_road_agree_with_the_old_evaluation():
    """A small sweep of harvesters and dampers on one road (every design after the first
    reuses the cached inputs): each equals the old evaluation to 1e-12."""
    road = RoadSpectrum.from_class("C")
    for load, gear, damping in [(10.0, 1.0, 620.0), (2.0, 3.0, 620.0), (40.0, 0.5, 150.0)]:
        params = ParameterSet().updated({"harvester": {"load_resistance_ohm": load, "gear_ratio": gear},
                                         "vehicle": {"shock_damping_n_s_per_m": damping}})
        model = build_model("full", params)
        assert_agree(figures(expected_merit(model, road, 20.0)), reference(model, road, 20.0), 1e-12)


@pytest.mark.parametrize("name", ["quarter", "half", "full"])
@pytest.mark.parametrize("n_tracks", [1, 2])
def test_every_model_agrees_with_the_old_evaluation(models, name, n_tracks):
    model = models[name]
    for letter, v, seat in [("A", 5.0, None), ("C", 20.0, SEAT_M), ("E", 37.5, SEAT_M)]:
        road = RoadSpectrum.from_class(letter)
        got = figures(expected_merit(model, road, v, n_tracks=n_tracks, seat_m=seat))
        assert_agree(got, reference(model, road, v, n_tracks, seat), 1e-12)


def test_grid_of_classes_and_speeds_agrees_with_the_old_evaluation(models):
    model = models["full"]
    speeds = (8.0, 30.0)
    grid = expected_merit_grid(model, RoadSpectrum.from_class("A"), speeds, ("B", "G"), n_tracks=2,
                               seat_m=SEAT_M)
    for letter, row in grid.items():
        for v, fm in zip(speeds, row):
            want = reference(model, RoadSpectrum.from_class(letter), v, 2, SEAT_M)
            assert_agree(figures(fm), want, 1e-12)


@pytest.mark.parametrize("name", ["half", "full"])
def test_agrees_with_simpson_over_the_direct_solve(models, name):
    model, road = models[name], RoadSpectrum.from_class("C")
    for n_tracks in (1, 2):
        got = figures(expected_merit(model, road, 20.0, n_tracks=n_tracks, seat_m=SEAT_M, points=801))
        want = reference(model, road, 20.0, n_tracks, SEAT_M, points=801, direct=True)
        assert_agree(got, want, 1e-9)


def _changed(values: dict):
    return build_model("full", ParameterSet().updated({"vehicle": values}))


# Each changes one input a cache is keyed on (or one it must not be keyed on alone).
CHANGES = {
    "wheelbase (delays)": lambda: (_changed({"wheelbase_m": 3.1}), RoadSpectrum.from_class("C"), {}),
    "track width": lambda: (_changed({"track_width_m": 1.9}), RoadSpectrum.from_class("C"), {}),
    "track width given": lambda: (build_model("full"), RoadSpectrum.from_class("C"),
                                  {"track_width_m": 0.8}),
    "one track": lambda: (build_model("full"), RoadSpectrum.from_class("C"), {"n_tracks": 1}),
    "road class": lambda: (build_model("full"), RoadSpectrum.from_class("D"), {}),
    "waviness": lambda: (build_model("full"), RoadSpectrum.from_class("C", waviness=2.5), {}),
    "band low": lambda: (build_model("full"), RoadSpectrum.from_class("C", n_min_cycles_per_m=0.02), {}),
    "band high": lambda: (build_model("full"), RoadSpectrum.from_class("C", n_max_cycles_per_m=2.0), {}),
    "points": lambda: (build_model("full"), RoadSpectrum.from_class("C"), {"points": 1001}),
    "speed": lambda: (build_model("full"), RoadSpectrum.from_class("C"), {"speed": 21.0}),
    "body mass": lambda: (_changed({"body_mass_kg": 900.0}), RoadSpectrum.from_class("C"), {}),
}


@pytest.mark.parametrize("change", CHANGES)
def test_changing_what_a_cache_depends_on_changes_the_result(change):
    """After the base case is cached, each changed input gives its own (reference) result."""
    base_model, base_road = build_model("full"), RoadSpectrum.from_class("C")
    base = figures(expected_merit(base_model, base_road, 20.0, n_tracks=2, seat_m=SEAT_M))
    model, road, options = CHANGES[change]()
    v = options.pop("speed", 20.0)
    options = {"n_tracks": 2, **options}
    got = figures(expected_merit(model, road, v, seat_m=SEAT_M, **options))
    assert_agree(got, reference(model, road, v, seat_m=SEAT_M, **options), 1e-12)
    assert got["harvested_power_w"] != base["harvested_power_w"]
    assert got["weighted_acceleration_rms_m_per_s2"] != base["weighted_acceleration_rms_m_per_s2"]
    # Back to the base: still the base's numbers (the other entry did not replace it).
    assert figures(expected_merit(base_model, base_road, 20.0, n_tracks=2, seat_m=SEAT_M)) == base

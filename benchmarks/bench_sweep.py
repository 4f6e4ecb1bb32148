"""Benchmark of a design sweep: 40 x 40 designs of the full model, class C road, 20 m/s.

Run as a plain script::

    python benchmarks/bench_sweep.py                       # 40 x 40, baseline on 10 x 10
    python benchmarks/bench_sweep.py --points 20 --baseline-designs 25

In one process it times, on ``harvester.load_resistance_ohm = 0.5 .. 200 ohm`` x
``harvester.gear_ratio = 5 .. 80`` (log ranges) with all 13 figures of merit (expected
values on one track, no simulation; the goal of issue 11 is under 10 s on 2 cores):

* regensus' :func:`regensus.studies.design.sweep` on the default executor (every core),
  the whole grid; and again on one worker over a 10 x 10 sub-grid (every fourth value each
  way), for the per-design cost;
* a baseline on that sub-grid, one after the other in this process: each design's
  parameters and model, then the expected figures as they were computed before the sweep
  caches (:func:`baseline_figures`, a copy of that evaluation: the wheel inputs' cross
  spectrum factored and Wk evaluated for every design, the BLAS libraries looked up for
  every call, the modal amplitudes by sums over the wheels, one form per power);

and prints the times, the per-design ratio and the largest relative difference of the 13
figures between the sweep and the baseline on the designs both ran.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import time

import numpy as np
from threadpoolctl import threadpool_limits

from regensus.excitation.iso8608 import RoadSpectrum
from regensus.model.assembly import build_model
from regensus.model.outputs import merit_output_rows, static_corner_loads_n
from regensus.parameters import ParameterSet
from regensus.solvers.merit import FLAT_NAMES
from regensus.solvers.spectral_moments import cross_spectrum_factors, moment_plan, simpson_weights
from regensus.solvers.stochastic import spatial_grid, wheel_input_cross_spectrum
from regensus.solvers.weighting import weighting
from regensus.studies.design import sweep
from regensus.studies.executor import LocalExecutor, active_executor, use_executor
from regensus.studies.scenario import Scenario
from regensus.studies.variation import Variation, design_parameters

SPEED_M_PER_S = 20.0
ROAD_CLASS = "C"


def variations(points: int) -> list:
    return [Variation.from_text(f"harvester.load_resistance_ohm=0.5:200:{points}:log"),
            Variation.from_text(f"harvester.gear_ratio=5:80:{points}:log")]


def _old_moments(plan, f, inputs, weights, wk2):
    """The second moments as they were: amplitudes by sums over the wheels, (c z) z^H."""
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


def baseline_figures(model, spectrum, v, max_stroke_m, points=4001) -> dict:
    """The 13 flat figures of one design on a random road, evaluated as before the caches."""
    outputs = merit_output_rows(model)
    plan = moment_plan(model, outputs, ["body_acceleration_m_per_s2"])
    forms = plan.forms  # one form per power, as then
    static = static_corner_loads_n(model)
    n = spatial_grid(spectrum, points)
    inputs = cross_spectrum_factors(wheel_input_cross_spectrum(model, spectrum, 1.0, n))
    wk2 = weighting("Wk").magnitude(v * n) ** 2
    with threadpool_limits(1):
        cov, weighted = _old_moments(plan, v * n, inputs, simpson_weights(n), wk2)
        rms = {k: math.sqrt(max(float(r @ cov @ r), 0.0)) for k, r in zip(plan.names, plan.rows)}
        power = {k: max(0.0, float(np.sum(q * cov))) for k, q in forms.items()}
    corners = model.corner_names
    force = {c: rms[f"tyre_force_{c}_n"] for c in corners}
    stroke = {c: rms[f"stroke_{c}_m"] for c in corners}
    harvested = sum(power[f"harvested_{c}"] for c in corners)
    dissipated = harvested + sum(power[k] for k in ("tyre_damping", "shock_damping",
                                                    "loss_damping", "coil_resistance"))
    return {
        "harvested_power_w": harvested,
        "road_input_power_w": power["road_input"],
        "dissipated_power_w": dissipated,
        "harvest_efficiency": harvested / dissipated if dissipated > 0 else 0.0,
        "body_acceleration_rms_m_per_s2": rms["body_acceleration_m_per_s2"],
        "weighted_acceleration_rms_m_per_s2": math.sqrt(max(float(weighted[0]), 0.0)),
        "pitch_acceleration_rms_rad_per_s2": rms.get("pitch_acceleration_rad_per_s2"),
        "roll_acceleration_rms_rad_per_s2": rms.get("roll_acceleration_rad_per_s2"),
        "tyre_force_rms_max_n": max(force.values()),
        "tyre_load_ratio_max": max(force[c] / static[c] for c in corners),
        "lift_off_probability_max": max(0.5 * math.erfc(static[c] / (force[c] * math.sqrt(2)))
                                        for c in corners),
        "stroke_rms_max_m": max(stroke.values()),
        "stroke_exceedance_max": max(math.erfc(max_stroke_m / (stroke[c] * math.sqrt(2)))
                                     for c in corners),
    }


def baseline(designs, keys) -> list:
    params, spectrum = ParameterSet(), RoadSpectrum.from_class(ROAD_CLASS)
    out = []
    for values in designs:
        p = design_parameters(params, keys, values)
        out.append(baseline_figures(build_model("full", p), spectrum, SPEED_M_PER_S,
                                    p.vehicle.max_stroke_m))
    return out


def largest_difference(table, reference: list, keys) -> float:
    """Largest relative difference of the 13 figures, rows matched by the varied values (the
    roll left out where both are rounding, 1e-9 rad/s^2 against a pitch of about 1)."""
    rows = {tuple(row[k] for k in keys): row for row in table.to_dict("records")}
    worst = 0.0
    for values, want in reference:
        got = rows[tuple(float(v) for v in values)]
        for name in FLAT_NAMES:
            a, b = got[name], want[name]
            if b is None:
                assert math.isnan(a), name
                continue
            scale = max(abs(a), abs(b))
            if name.startswith("roll") and scale < 1e-6 * want["pitch_acceleration_rms_rad_per_s2"]:
                continue  # a symmetric car on one track does not roll: both are rounding
            if scale > 0:
                worst = max(worst, abs(a - b) / scale)
    return worst


def timed(function, *args):
    t0 = time.perf_counter()
    result = function(*args)
    return result, time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=40, help="values per varied parameter")
    parser.add_argument("--baseline-designs", type=int, default=100,
                        help="designs (a square sub-grid) the baseline and the one-worker "
                             "sweep run")
    args = parser.parse_args(argv)
    scenario = Scenario(kind="random", speed_m_per_s=SPEED_M_PER_S, road_class=ROAD_CLASS)
    full = variations(args.points)
    keys = tuple(v.key for v in full)
    designs = args.points ** 2
    executor = active_executor()
    print(f"Design sweep: full model, class {ROAD_CLASS} road at {SPEED_M_PER_S:g} m/s, "
          f"{args.points} x {args.points} = {designs} designs, 13 figures of merit each")
    result, whole = timed(sweep, full, scenario, ("full",))
    assert len(result.table) == designs and not result.skipped
    print(f"  regensus sweep, {executor.description:22s} {whole:7.2f} s "
          f"({whole / designs * 1e3:.2f} ms per design)")
    # A sub-grid spanning the same ranges (every few values each way), as listed values.
    side = max(1, min(args.points, math.isqrt(args.baseline_designs)))
    listed = [Variation.from_text(f"{v.key}=" + ",".join(
        repr(float(x)) for x in v.values[::max(1, args.points // side)][:side])) for v in full]
    small = list(itertools.product(*(v.values for v in listed)))
    with use_executor(LocalExecutor(1)):
        serial, serial_s = timed(sweep, listed, scenario, ("full",))
    reference, baseline_s = timed(baseline, small, keys)
    per_new, per_old = serial_s / len(small), baseline_s / len(small)
    print(f"  on {len(small)} of them, one after the other in one process:")
    print(f"    regensus sweep, 1 worker       {per_new * 1e3:7.2f} ms per design")
    print(f"    baseline (uncached evaluation) {per_old * 1e3:7.2f} ms per design")
    print(f"    speed-up per design            {per_old / per_new:7.1f} x")
    print(f"    baseline's time for all {designs} designs on {executor.workers} worker(s): "
          f"{per_old * designs / executor.workers:.1f} s at best")
    print(f"  largest relative difference of the 13 figures: "
          f"{largest_difference(serial.table, list(zip(small, reference)), keys):.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

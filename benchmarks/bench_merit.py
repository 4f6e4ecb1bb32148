"""Benchmark of the expected figures of merit: 3 models x 8 road classes x 30 speeds.

Run as a plain script::

    python benchmarks/bench_merit.py                 # best of 3, one track, then two tracks
    python benchmarks/bench_merit.py --repeats 1

In one process it times, on the same cases (ISO 8608 classes A to H, 30 speeds from 5 to
40 m/s, a seat at (-0.3, 0.35) m, every figure of merit):

* regensus' :func:`regensus.solvers.merit.expected_merit_grid`: one integral per model and
  speed, every class scaled from it exactly (variances and powers with Gd(n0));
* a naive baseline: :func:`regensus.solvers.merit.expected_merit` called for every model,
  class and speed on that class's own spectrum (no class scaling);

and prints both times, their ratio and the largest relative difference of the flat figures
(:meth:`regensus.solvers.merit.FiguresOfMerit.flat`) between the two.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from regensus.excitation.iso8608 import ROAD_CLASSES, RoadSpectrum
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.solvers.merit import expected_merit, expected_merit_grid

SPEEDS_M_PER_S = np.linspace(5.0, 40.0, 30)
SEAT_M = (-0.3, 0.35)


def ours(models, n_tracks: int) -> dict:
    """Every case, keyed (model, class, speed index), the grid way."""
    out = {}
    reference = RoadSpectrum.from_class("A")
    for model in models:
        grid = expected_merit_grid(model, reference, SPEEDS_M_PER_S, tuple(ROAD_CLASSES),
                                   n_tracks=n_tracks, seat_m=SEAT_M)
        for letter, figures in grid.items():
            for k, fm in enumerate(figures):
                out[(model.name, letter, k)] = fm
    return out


def baseline(models, n_tracks: int) -> dict:
    """Every case on its own: one expected_merit call per model, class and speed."""
    out = {}
    for model in models:
        for letter in ROAD_CLASSES:
            spectrum = RoadSpectrum.from_class(letter)
            for k, v in enumerate(SPEEDS_M_PER_S):
                out[(model.name, letter, k)] = expected_merit(model, spectrum, float(v),
                                                              n_tracks=n_tracks, seat_m=SEAT_M)
    return out


def largest_difference(a: dict, b: dict) -> float:
    worst = 0.0
    for key, fm in a.items():
        for name, value in fm.flat().items():
            other = b[key].flat()[name]
            if value is None or other is None:
                assert value is other, (key, name)
                continue
            scale = max(abs(value), abs(other))
            if scale > 0:
                worst = max(worst, abs(value - other) / scale)
    return worst


def timed(function, *args, repeats: int = 1):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = function(*args)
        times.append(time.perf_counter() - t0)
    return result, times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of the grid (best is shown)")
    args = parser.parse_args(argv)
    models = [build_model(name) for name in MODEL_NAMES]
    cases = len(models) * len(ROAD_CLASSES) * SPEEDS_M_PER_S.size
    print(f"Expected figures of merit: {len(models)} models x {len(ROAD_CLASSES)} classes x "
          f"{SPEEDS_M_PER_S.size} speeds = {cases} cases, 4001 points each")
    for n_tracks in (1, 2):
        grid, grid_times = timed(ours, models, n_tracks, repeats=args.repeats)
        naive, naive_times = timed(baseline, models, n_tracks)
        print(f"  {n_tracks} track(s):")
        print(f"    regensus expected_merit_grid   {min(grid_times):7.3f} s (best of "
              f"{len(grid_times)}; first {grid_times[0]:.3f} s)")
        print(f"    baseline, one call per case    {naive_times[0]:7.3f} s")
        print(f"    speed-up                       {naive_times[0] / min(grid_times):7.1f} x")
        print(f"    largest relative difference of the flat figures: "
              f"{largest_difference(grid, naive):.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

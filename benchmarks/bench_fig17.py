"""Benchmark of the Fig. 17 study: 3 road classes x 3 cycles x 3 models, N realizations.

Run as a plain script::

    python benchmarks/bench_fig17.py                    # N = 100, baseline on 2 realizations
    python benchmarks/bench_fig17.py --realizations 20 --baseline-realizations 1

In one process it times

* regensus' study (:func:`regensus.studies.cycle.cycle_study`): one simulation
  per realization, cycle and model at the reference class (the other classes follow by
  the exact Gd(n0) scaling of a linear model), interpolation weights computed once per
  cycle, exact discretizations cached, identical left/right inputs reduced to the
  reachable states, realizations spread over the cores;
* a straightforward baseline: for every class, cycle, model and realization, a new road,
  wheel inputs through the general road-to-wheel path, a new simulator, the full state,
  1 ms step, one process; timed on a few realizations and scaled to N;

and prints both times, their ratio, and how far the two estimates of the mean power are
apart on the realizations both ran (the baseline uses a 1 ms step, the study 1.25 ms).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from regensus.excitation.cycles import load_cycle
from regensus.model.assembly import build_model
from regensus.studies.montecarlo import realization_seeds
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import generate_road
from regensus.studies.cycle import PAPER_CLASSES, PAPER_CYCLES, cycle_study
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.studies.specs import MonteCarloSpec
from regensus.excitation.wheel_inputs import wheel_inputs

MODELS = ("quarter", "half", "full")


def baseline_realization(seq, cycles, step_s=1e-3) -> dict:
    """Mean total power of every (class, cycle, model) case for one realization, naively."""
    out = {}
    longest = max(c.distance_m for c in cycles)
    for letter in PAPER_CLASSES:
        road = generate_road(RoadSpectrum.from_class(letter), longest + 4.2, 0.05,
                             rng=np.random.default_rng(seq))
        for cycle in cycles:
            time_s = step_s * np.arange(int(np.floor(cycle.duration_s / step_s + 1e-9)) + 1)
            for name in MODELS:
                model = build_model(name)
                inputs = wheel_inputs(model, road, cycle, time_s, start_m=3.2)
                sim = TimeDomainSimulator(model, step_s, reduce=False)
                run = sim.run(inputs, x0="equilibrium", keep_series=False)
                out[(letter, cycle.name, name)] = run.energy.harvested_j / time_s[-1]
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realizations", type=int, default=100)
    parser.add_argument("--baseline-realizations", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)

    cycles = [load_cycle(name) for name in PAPER_CYCLES]
    t0 = time.perf_counter()
    study = cycle_study(monte_carlo=MonteCarloSpec(args.realizations, args.seed,
                                                 workers=args.workers))
    ours_s = time.perf_counter() - t0

    k = args.baseline_realizations
    seeds = realization_seeds(args.seed, args.realizations)[:k]
    t0 = time.perf_counter()
    rows = [baseline_realization(seq, cycles) for seq in seeds]
    baseline_k_s = time.perf_counter() - t0
    baseline_s = baseline_k_s * args.realizations / k

    worst = 0.0
    for key in rows[0]:
        ours = study.cases[key].realizations_w[:k]
        theirs = np.array([row[key] for row in rows])
        worst = max(worst, float(np.max(np.abs(ours / theirs - 1))))

    print(f"Fig. 17 study: 3 classes x 3 cycles x 3 models, N = {args.realizations} realizations")
    print(f"  regensus study            {ours_s:9.1f} s")
    print(f"  baseline ({k} realization(s) timed, scaled to N = {args.realizations})"
          f" {baseline_s:9.1f} s  ({baseline_k_s:.1f} s measured)")
    print(f"  speed-up                  {baseline_s / ours_s:9.1f} x")
    print(f"  largest relative difference of per-realization mean power (1.25 ms vs 1 ms step): "
          f"{worst:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark of the executor: the local fork pool against a Dask LocalCluster, and Fig. 17.

Run as a plain script::

    python benchmarks/bench_executor.py                      # everything, Fig. 17 at N = 100
    python benchmarks/bench_executor.py --fig17-realizations 0   # without Fig. 17 (~1 min)
    python benchmarks/bench_executor.py --optimize-only --optimize-rounds 3

In one process it times

* the cost of an engine: starting it (the fork pool's first map of 2 items, which starts and
  stops its processes; a ``LocalCluster`` of 2 worker processes started, connected and
  closed) and the scheduling cost per task (the time per item of a map of trivial items,
  one item per task, less that of a map of 2 items), and per item in batches (the default:
  a few batches per worker);
* a cycle Monte Carlo (NEDC, three models, a few realizations) serially, on the fork pool
  and on the LocalCluster, checking the numbers are identical;
* an optimization (``regensus.optimize``: 4 harvester and damper parameters, a class C road
  at 20 m/s, about 34 maps of up to 40 designs of a few ms each) on 1 worker, on 2 workers
  forked once for all its maps (the executor's kept pool), and on 2 workers forked for every
  map (as before the pool was kept), checking the numbers are identical;
* Fig. 17 (3 classes x 3 cycles x 3 models, N realizations, as ``regensus figure 17``
  runs it) through the executor (the fork pool, the default) and through the fork pool as
  it was before the executor existed (:func:`previous_run_realizations`, kept here as the
  baseline), checking the numbers are identical.
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from unittest import mock

import regensus.studies.drive as drive_module
from regensus.studies.cycle import cycle_study
from regensus.studies.executor import DaskExecutor, LocalExecutor, use_executor
from regensus.studies.montecarlo import realization_seeds
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

# --------------------------------------------------------------------------------------------
# The baseline: run_realizations as it was before the executor (its fork pool, verbatim but
# for the store, which the benchmark does not use)
# --------------------------------------------------------------------------------------------

_TASK = None


def _run_block(indices_and_seeds):
    return [(r, _TASK(seq)) for r, seq in indices_and_seeds]


def _start_worker() -> None:
    import signal

    from threadpoolctl import threadpool_limits

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threadpool_limits(1)


def previous_run_realizations(task, seed, n, workers=None, progress=None, store=None):
    """The realizations over forked processes, blocks of up to 4, as before the executor."""
    global _TASK
    seeds = realization_seeds(seed, n)
    results = [None] * n
    workers = min(workers or os.cpu_count() or 1, n)
    if workers == 1:
        return [task(s) for s in seeds]
    _TASK = task
    block = max(1, min(4, n // (4 * workers) or 1))
    blocks = [[(r, seeds[r]) for r in range(i, min(i + block, n))] for i in range(0, n, block)]
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"),
                               initializer=_start_worker)
    try:
        done = 0
        for future in as_completed([pool.submit(_run_block, b) for b in blocks]):
            for r, value in future.result():
                results[r] = value
                done += 1
                if progress is not None:
                    progress(done)
    finally:
        pool.shutdown(wait=True)
        _TASK = None
    return results


# --------------------------------------------------------------------------------------------


def _nothing(x):
    return x


def engine_costs(executor, items: int) -> dict:
    """Start-up (the fork pool's) and per-task and per-item scheduling cost [s]."""
    t0 = time.perf_counter()
    executor.map(_nothing, range(2), largest_batch=1)
    small = time.perf_counter() - t0
    t0 = time.perf_counter()
    executor.map(_nothing, range(items), largest_batch=1)
    one_each = time.perf_counter() - t0
    t0 = time.perf_counter()
    executor.map(_nothing, range(items))
    batched = time.perf_counter() - t0
    return {"map of 2": small, "per task": (one_each - small) / (items - 2),
            "per item, batched": batched / items}


def cycle_numbers(study) -> list:
    return [study.cases[k].realizations_w.tolist() for k in sorted(study.cases)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--items", type=int, default=2000, help="trivial tasks per map")
    parser.add_argument("--cycle-realizations", type=int, default=8)
    parser.add_argument("--fig17-realizations", type=int, default=100,
                        help="0 leaves Fig. 17 out (each run takes about 100 s here)")
    parser.add_argument("--fig17-rounds", type=int, default=1,
                        help="Fig. 17 timed this many times each way, alternating; the best kept")
    parser.add_argument("--fig17-only", action="store_true", help="only Fig. 17")
    parser.add_argument("--optimize-rounds", type=int, default=1,
                        help="the optimization timed this many times each way; the best kept")
    parser.add_argument("--optimize-only", action="store_true", help="only the optimization")
    args = parser.parse_args(argv)
    if args.optimize_only:
        same = optimization(args.optimize_rounds)
        print(f"(load average at the end {os.getloadavg()[0]:.1f})")
        return 0 if same else 1
    same = args.fig17_only or (engines(args) and optimization(args.optimize_rounds))
    if args.fig17_realizations:
        same = fig17(args.fig17_realizations, args.fig17_rounds) and same
    print(f"(load average at the end {os.getloadavg()[0]:.1f})")
    return 0 if same else 1


def engines(args) -> bool:
    """The engines' costs and a cycle Monte Carlo on each; whether the numbers agree."""
    from distributed import LocalCluster

    local = LocalExecutor(2)
    print(f"Executor engines, 2 workers each ({os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f})")
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                           dashboard_address=":0")
    dask = DaskExecutor(cluster.scheduler_address)
    dask_start = time.perf_counter() - t0
    costs = {"fork pool": engine_costs(local, args.items), "LocalCluster": engine_costs(dask, args.items)}
    print(f"  {'':28s} {'fork pool':>12s} {'LocalCluster':>13s}")
    print(f"  {'start (cluster + client)':28s} {'-':>12s} {dask_start:12.2f} s")
    for key, unit, scale in (("map of 2", "s", 1), ("per task", "ms", 1e3),
                             ("per item, batched", "ms", 1e3)):
        print(f"  {key:28s} {costs['fork pool'][key] * scale:10.3f} {unit} "
              f"{costs['LocalCluster'][key] * scale:10.3f} {unit}")

    n = args.cycle_realizations
    spec = dict(roads=RoadSpec("C"), drives=DriveSpec(cycle="NEDC"),
                monte_carlo=MonteCarloSpec(n, 1), simulated_merit=False)
    times, numbers = {}, {}
    for name, engine in (("serial", LocalExecutor(1)), ("fork pool", local), ("LocalCluster", dask)):
        with use_executor(engine):
            t0 = time.perf_counter()
            numbers[name] = cycle_numbers(cycle_study(**spec))
            times[name] = time.perf_counter() - t0
    same = numbers["fork pool"] == numbers["serial"] == numbers["LocalCluster"]
    print(f"Cycle Monte Carlo: NEDC, class C, 3 models, N = {n} "
          f"(numbers identical on all three: {same})")
    for name, seconds in times.items():
        print(f"  {name:28s} {seconds:9.1f} s")
    t0 = time.perf_counter()
    dask.close()
    cluster.close()
    print(f"  LocalCluster closed in {time.perf_counter() - t0:.2f} s")

    return same


def optimization(rounds: int) -> bool:
    """An optimization's many small maps on 1 worker, on 2 kept and on 2 forked per map."""
    import regensus
    import regensus.studies.executor as executor_module
    from regensus.studies.design import Scenario

    vary = ["harvester.gear_ratio=5:60:log", "harvester.generator_constant_v_s_per_rad=0.005:0.2:log",
            "harvester.load_resistance_ohm=1:100:log", "vehicle.shock_damping_n_s_per_m=0:1500"]
    scenario = Scenario("random", speed_m_per_s=20.0, road_class="C")
    forks = [0]
    real_pool = executor_module._ForkPool

    class Counted(real_pool):
        def __init__(self, *args, **kwargs):
            forks[0] += 1
            super().__init__(*args, **kwargs)

    ways = {"1 worker": (1, False), "2 workers, kept": (2, False),
            "2 workers, forked per map": (2, True)}
    times: dict = {way: [] for way in ways}
    results, forked = {}, {}
    regensus.optimize(vary[:1], scenario, "max:harvested_power_w", max_evaluations=30)  # warm
    for _ in range(max(1, rounds)):
        for way, (workers, per_map) in ways.items():
            forks[0] = 0
            serves = (mock.patch.object(real_pool, "serves", lambda *a: False) if per_map
                      else contextlib.nullcontext())
            with mock.patch.object(executor_module, "_ForkPool", Counted), serves, \
                    use_executor(LocalExecutor(workers)):
                t0 = time.perf_counter()
                result = regensus.optimize(vary, scenario, "max:harvested_power_w",
                                           ["weighted_acceleration_rms_m_per_s2<=baseline"])
                times[way].append(time.perf_counter() - t0)
            results[way], forked[way] = result.to_dict(), forks[0]
    same = all(r == results["1 worker"] for r in results.values())
    print(f"Optimization: full model, class C at 20 m/s, 4 parameters, "
          f"{results['1 worker']['evaluations']} evaluations, best of {max(1, rounds)} "
          f"(numbers identical: {same}; load average {os.getloadavg()[0]:.1f})")
    for way, values in times.items():
        print(f"  {way:28s} {min(values):7.2f} s  {_all(values)}  pools forked: {forked[way]}")
    return same


def fig17(n: int, rounds: int) -> bool:
    """Fig. 17 through the executor and through the previous fork pool, alternating."""
    spec = dict(monte_carlo=MonteCarloSpec(n, 1), simulated_merit=False)
    times: dict = {"new": [], "old": []}
    numbers = {}
    # Untimed first: whichever of the two runs first in a process is slower (70 s against
    # 49 s at N = 40, whichever it is), which would bias the comparison.
    cycle_study(monte_carlo=MonteCarloSpec(4, 1), simulated_merit=False)
    for _ in range(max(1, rounds)):
        for which in ("new", "old"):
            patch = (mock.patch.object(drive_module, "run_realizations", previous_run_realizations)
                     if which == "old" else contextlib.nullcontext())
            with patch:
                t0 = time.perf_counter()
                numbers[which] = cycle_numbers(cycle_study(**spec))
                times[which].append(time.perf_counter() - t0)
    new_s, old_s = min(times["new"]), min(times["old"])
    same = numbers["new"] == numbers["old"]
    print(f"Fig. 17: 3 classes x 3 cycles x 3 models, N = {n}, best of {max(1, rounds)} "
          f"(numbers identical: {same})")
    print(f"  through the executor (fork pool, default) {new_s:9.1f} s  {_all(times['new'])}")
    print(f"  the previous fork pool (baseline)         {old_s:9.1f} s  {_all(times['old'])}")
    print(f"  ratio                                     {new_s / old_s:9.3f}")
    return same


def _all(values) -> str:
    return "(" + ", ".join(f"{v:.1f}" for v in values) + " s)"


if __name__ == "__main__":
    sys.exit(main())

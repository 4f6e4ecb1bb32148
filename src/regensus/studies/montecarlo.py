"""Monte Carlo over road realizations: seeds, parallel workers, confidence intervals.

Realization ``r`` always draws its road from ``SeedSequence(seed).spawn(N)[r]``, so a seed
gives the same numbers on any number of workers. Work is split over processes by
realization; each worker returns its rows and the parent puts them back in order.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
import multiprocessing

import numpy as np
from scipy import stats

from regensus import checks

__all__ = ["ConfidenceInterval", "confidence_interval", "realization_seeds", "check_realizations",
           "check_confidence", "check_seed", "run_realizations", "default_workers"]


@dataclass(frozen=True)
class ConfidenceInterval:
    """Mean of N samples with its Student-t confidence interval.

    Parameters
    ----------
    mean : float
        Sample mean.
    low, high : float
        Ends of the two-sided interval of the mean.
    confidence : float
        Its level, in (0, 1).
    n : int
        Number of samples.
    std : float
        Sample standard deviation (ddof = 1).
    """

    mean: float
    low: float
    high: float
    confidence: float
    n: int
    std: float


def check_realizations(n, minimum: int = 2) -> int:
    """Validate a number of realizations (at least `minimum`, for an interval).

    Parameters
    ----------
    n : int
        The number of realizations (a Python or NumPy integer, not a float).
    minimum : int, optional
        Fewest accepted; default 2.

    Returns
    -------
    int
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < minimum:
        why = " (a confidence interval needs at least two)" if minimum == 2 else ""
        raise checks.invalid("realizations", n, f"must be an integer >= {minimum}{why}")
    return int(n)


def check_seed(seed) -> int:
    """Validate the seed of a Monte Carlo run: a non-negative integer.

    Parameters
    ----------
    seed : int
        The seed (a Python or NumPy integer, not a float).

    Returns
    -------
    int
    """
    return checks.integer("seed", seed, minimum=0)


def check_confidence(confidence) -> float:
    """Validate a confidence level in (0, 1).

    Parameters
    ----------
    confidence : float
        The level, e.g. 0.99.

    Returns
    -------
    float
    """
    c = checks.real("confidence", confidence)
    if not math.isfinite(c) or not 0 < c < 1:
        raise checks.invalid("confidence", c, "must lie strictly between 0 and 1 (e.g. 0.99)")
    return c


def confidence_interval(samples, confidence: float = 0.99) -> ConfidenceInterval:
    """Mean and two-sided Student-t confidence interval of the mean.

    Parameters
    ----------
    samples : array_like
        At least two samples.
    confidence : float, optional
        Level of the interval, in (0, 1); default 0.99.

    Returns
    -------
    ConfidenceInterval
    """
    x = np.asarray(samples, dtype=float)
    n = check_realizations(x.size)
    c = check_confidence(confidence)
    mean = float(x.mean())
    std = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.5 + c / 2, n - 1)) * std / math.sqrt(n)
    return ConfidenceInterval(mean, mean - half, mean + half, c, n, std)


def realization_seeds(seed: int, n: int) -> list[np.random.SeedSequence]:
    """One independent seed sequence per realization, fixed by `seed`.

    Parameters
    ----------
    seed : int
        Non-negative seed.
    n : int
        Number of realizations.

    Returns
    -------
    list of numpy.random.SeedSequence
        ``SeedSequence(seed).spawn(n)``.
    """
    return np.random.SeedSequence(check_seed(seed)).spawn(int(n))


def default_workers() -> int:
    """Worker processes to use by default: the machine's cores, at most 8."""
    return max(1, min(8, os.cpu_count() or 1))


_TASK = None


def _run_block(indices_and_seeds):
    return [(r, _TASK(seq)) for r, seq in indices_and_seeds]


def _limit_threads() -> None:
    # Each worker does single-threaded BLAS: the processes already fill the cores.
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover - threadpoolctl is a declared dependency
        pass


def run_realizations(task, seed: int, n: int, workers: int | None = None, progress=None) -> list:
    """Evaluate ``task(seed_sequence)`` for every realization, in order.

    Parameters
    ----------
    task : callable
        Takes a :class:`numpy.random.SeedSequence`, returns a picklable result.
    seed : int
        Seed of the realizations (:func:`realization_seeds`).
    n : int
        Number of realizations.
    workers : int, optional
        Processes (default :func:`default_workers`); 1 runs in this process.
    progress : callable, optional
        Called with the number of realizations done so far.
    """
    global _TASK
    seeds = realization_seeds(seed, n)
    workers = default_workers() if workers is None else max(1, int(workers))
    workers = min(workers, n)
    results: list = [None] * n
    if workers == 1 or "fork" not in multiprocessing.get_all_start_methods():
        for r, seq in enumerate(seeds):
            results[r] = task(seq)
            if progress is not None:
                progress(r + 1)
        return results
    _TASK = task  # inherited by the forked workers
    try:
        # Small blocks keep the progress display moving and the load balanced.
        block = max(1, min(4, n // (4 * workers) or 1))
        blocks = [[(r, seeds[r]) for r in range(i, min(n, i + block))] for i in range(0, n, block)]
        context = multiprocessing.get_context("fork")
        done = 0
        with ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                 initializer=_limit_threads) as pool:
            for rows in pool.map(_run_block, blocks):
                for r, value in rows:
                    results[r] = value
                done += len(rows)
                if progress is not None:
                    progress(done)
    finally:
        _TASK = None
    return results

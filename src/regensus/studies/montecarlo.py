"""Monte Carlo over road realizations: seeds, parallel workers, confidence intervals.

Every quantity estimated here (a mean harvested power) is non-negative, so its interval is
taken on the log scale (:func:`confidence_interval`): the Student-t interval of
``ln(mean)`` by the delta method, ``mean * exp(+-t s / (mean sqrt(N)))``. It never reaches
below zero, is closed-form and deterministic (no resampling, no extra seed), tends to the
plain Student-t interval when it is narrow, and on skewed samples (gamma, lognormal) covers
the true mean at least as often as the plain Student-t interval does (a bootstrap
undercovers at the few realizations such runs use). :func:`separation_warnings` says when
two models' intervals overlap and how many realizations would separate them.

Realization ``r`` always draws its road from ``SeedSequence(seed).spawn(N)[r]``, so a seed
gives the same numbers on any number of workers. The realizations go through the active
executor (:mod:`regensus.studies.executor`: local processes or a Dask cluster); the parent
puts the rows back in order, saving each into a
:class:`~regensus.studies.pieces.RealizationStore` when one is in use, so an interrupted run
continues with only the missing realizations. Workers ignore Ctrl-C; the parent stops them
on ``KeyboardInterrupt``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from regensus import checks
from regensus.limits import largest_fitting
from regensus.studies.executor import LocalExecutor, active_executor
from regensus.studies.pieces import active_store

__all__ = ["ConfidenceInterval", "confidence_interval", "realization_seeds", "check_realizations",
           "check_confidence", "check_seed", "run_realizations",
           "realizations_to_separate", "separation_warnings", "SAME_POWER_RTOL",
           "SEPARATION_POWER"]

#: Two models whose mean powers agree to this relative tolerance give the same power by
#: construction (a full model on one track is two half models): no number of realizations
#: separates them, so they are not compared.
SAME_POWER_RTOL = 1e-9


@dataclass(frozen=True)
class ConfidenceInterval:
    """Mean of N non-negative samples with its log-scale Student-t confidence interval.

    Parameters
    ----------
    mean : float
        Sample mean.
    low, high : float
        Ends of the two-sided interval of the mean, ``0 <= low <= mean <= high``.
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
    """Mean of non-negative samples and its two-sided confidence interval, on the log scale.

    The interval is ``mean * exp(-r)`` to ``mean * exp(r)`` with
    ``r = t_{N-1} s / (mean sqrt(N))``: the Student-t interval of ``ln(mean)`` (its standard
    error by the delta method, ``s / (mean sqrt(N))``). It never reaches below zero, holds
    the mean, and tends to the plain Student-t interval ``mean +- t s / sqrt(N)`` as ``r``
    tends to 0. All samples zero give ``[0, 0]``.

    Parameters
    ----------
    samples : array_like
        At least two finite samples, each >= 0 (powers, variances, RMS values).
    confidence : float, optional
        Level of the interval, in (0, 1); default 0.99.

    Returns
    -------
    ConfidenceInterval

    Raises
    ------
    regensus.errors.InputError
        Fewer than two samples, a negative or non-finite sample, a level outside (0, 1),
        or an upper end too large for a float (a level near 1 on two wildly different
        samples).
    """
    x = np.asarray(samples, dtype=float)
    n = check_realizations(x.size)
    c = check_confidence(confidence)
    bad = np.flatnonzero(~np.isfinite(x) | (x < 0))
    if bad.size:
        raise checks.invalid(f"samples[{bad[0]}]", float(x.flat[bad[0]]),
                             "must be a finite number >= 0 (the quantity is non-negative)")
    mean = float(x.mean())
    std = float(x.std(ddof=1))
    if mean == 0:
        return ConfidenceInterval(0.0, 0.0, 0.0, c, n, std)
    r = float(stats.t.ppf(0.5 + c / 2, n - 1)) * std / (mean * math.sqrt(n))
    try:
        high = mean * math.exp(r)
    except OverflowError:
        high = math.inf
    if not math.isfinite(high):
        raise checks.invalid("confidence", c, f"must be lower for {n} samples this far apart "
                             "(the upper end of the interval is not a finite number)")
    return ConfidenceInterval(mean, mean * math.exp(-r), high, c, n, std)


#: The realizations :func:`realizations_to_separate` asks for separate the two intervals in
#: this share of runs (not only in a run whose means land on the expected ones).
SEPARATION_POWER = 0.9


def _separation_margin(cv_sum: float, cv_rss: float, n: int, confidence: float) -> float:
    """Log-scale distance two means need at `n` realizations to be apart in
    :data:`SEPARATION_POWER` of runs: both half-widths plus the spread of their distance."""
    t = float(stats.t.ppf(0.5 + confidence / 2, n - 1))
    return (t * cv_sum + float(stats.norm.ppf(SEPARATION_POWER)) * cv_rss) / math.sqrt(n)


def realizations_to_separate(a: ConfidenceInterval, b: ConfidenceInterval,
                             scale_a: float = 1.0, scale_b: float = 1.0) -> int | None:
    """The fewest realizations at which the intervals of `a` and `b` would not overlap.

    On the log scale two intervals are apart when ``d = |ln(mean_a / mean_b)|`` exceeds
    the sum of their half-widths, ``t_{N-1} (cv_a + cv_b) / sqrt(N)`` (``cv = std / mean``,
    taken as it is now). So that a new run of N realizations separates them in
    :data:`SEPARATION_POWER` (90 %) of runs, not only when its means land exactly where they
    are now, the spread of ``d`` itself, ``z_0.9 sqrt(cv_a^2 + cv_b^2) / sqrt(N)``
    (independent estimates: a paired run spreads less), is added: N is the smallest with
    ``(t_{N-1} (cv_a + cv_b) + z_0.9 sqrt(cv_a^2 + cv_b^2)) / sqrt(N) < d``; it grows as
    ``1 / d^2``.

    Parameters
    ----------
    a, b : ConfidenceInterval
        The two intervals, at one level (that of `a` is used).
    scale_a, scale_b : float, optional
        Factors > 0 the means are compared at (e.g. 4 quarter models to one full vehicle);
        default 1.

    Returns
    -------
    int or None
        The number of realizations (at least 2), or None when the scaled means agree to
        :data:`SAME_POWER_RTOL` or a mean is 0 (no number of realizations separates them).
    """
    mean_a, mean_b = scale_a * a.mean, scale_b * b.mean
    if mean_a <= 0 or mean_b <= 0 or math.isclose(mean_a, mean_b, rel_tol=SAME_POWER_RTOL):
        return None
    distance = abs(math.log(mean_a / mean_b))
    cv_a, cv_b = a.std / a.mean, b.std / b.mean
    cv_sum, cv_rss = cv_a + cv_b, math.hypot(cv_a, cv_b)

    def apart(n: int) -> bool:
        return _separation_margin(cv_sum, cv_rss, n, a.confidence) < distance

    if apart(2):
        return 2
    low, high = 2, 4  # not apart at `low`, then apart at `high`
    while not apart(high):
        low, high = high, 2 * high
    while high - low > 1:
        mid = (low + high) // 2
        if apart(mid):
            high = mid
        else:
            low = mid
    return high


def separation_warnings(intervals, scales=None, fits=None) -> list[str]:
    """One line for each pair of models whose confidence intervals overlap.

    Parameters
    ----------
    intervals : mapping of str to ConfidenceInterval
        Each model's interval, all from the same realizations and level.
    scales : mapping of str to float, optional
        Factor each model's interval is compared at (its ``vehicle_scale``: a vehicle's
        power); default 1 for all.
    fits : callable, optional
        ``fits(n) -> bool``: whether n realizations of this request fit the work limits; a
        number needed beyond them is said to be so, with the most that fit.

    Returns
    -------
    list of str
        E.g. ``"the 99 % intervals of 4 x quarter and 1 x full overlap: about 250
        realizations would separate them (5 now)"`` (N from :func:`realizations_to_separate`);
        empty when every pair is apart. Pairs of the same power (:data:`SAME_POWER_RTOL`)
        are not compared.
    """
    names = list(intervals)
    scales = {name: 1.0 for name in names} if scales is None else scales
    lines = []
    for i, first in enumerate(names):
        for second in names[i + 1:]:
            a, b, sa, sb = intervals[first], intervals[second], scales[first], scales[second]
            if sa * a.low > sb * b.high or sb * b.low > sa * a.high:
                continue
            needed = realizations_to_separate(a, b, sa, sb)
            if needed is None:
                continue
            line = (f"the {100 * a.confidence:g} % intervals of {sa:g} x {first} and "
                    f"{sb:g} x {second} overlap: about {needed} realizations would "
                    f"separate them ({a.n} now)")
            if fits is not None and not fits(needed):
                most = largest_fitting(fits, a.n, needed)
                line += (f"; more than the work limits allow for this request (at most "
                         f"{most}): a longer run lowers the spread")
            lines.append(line)
    return lines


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


def run_realizations(task, seed: int, n: int, workers: int | None = None, progress=None,
                     store=None) -> list:
    """Evaluate ``task(seed_sequence)`` for every realization, in order.

    Parameters
    ----------
    task : callable
        Takes a :class:`numpy.random.SeedSequence`, returns a picklable result (with a
        store: a number or an array of numbers).
    seed : int
        Seed of the realizations (:func:`realization_seeds`).
    n : int
        Number of realizations.
    workers : int, optional
        Local processes; 1 runs in this process. Default None: the active executor
        (:func:`regensus.studies.executor.active_executor`: local processes, one per core
        by default, or a Dask cluster). Given, it replaces a local active executor's
        workers; a Dask cluster's are its own.
    progress : callable, optional
        Called with the number of realizations done so far (those loaded from the store
        included).
    store : regensus.studies.pieces.RealizationStore, optional
        Where each finished realization is saved as it finishes, and from which those saved
        by an interrupted run are loaded instead of run again (bitwise the same numbers:
        realization ``r`` always has seed ``r``). Default None: the store of the enclosing
        :func:`regensus.studies.pieces.realization_store` block, if any.

    Returns
    -------
    list
        The results in realization order (those loaded from a store as numpy arrays).

    Notes
    -----
    On Ctrl-C (``KeyboardInterrupt``) or an error the worker processes are terminated and
    waited for (on a Dask cluster: the tasks not yet run are cancelled) before the exception
    goes on: none is left running.
    """
    seeds = realization_seeds(seed, n)
    store = active_store() if store is None else store
    pieces = store.open_run(seed, n) if store is not None else None
    results: list = [None] * n
    if pieces is not None:
        for r, value in pieces.load().items():
            results[r] = value
    todo = [r for r in range(n) if results[r] is None]
    state = {"done": n - len(todo)}

    def finished(k: int, value) -> None:
        r = todo[k]
        results[r] = value
        if pieces is not None:
            pieces.save(r, value)
        state["done"] += 1
        if progress is not None:
            progress(state["done"])

    if progress is not None and state["done"]:
        progress(state["done"])
    executor = active_executor()
    if workers is not None and isinstance(executor, LocalExecutor):
        executor = LocalExecutor(max(1, int(workers)))
    # With a store, one realization per task: each is saved the moment it finishes, so an
    # interruption loses at most the realizations under way. Else small batches keep the
    # progress display moving and the load balanced.
    executor.map(task, [seeds[r] for r in todo], on_result=finished,
                 largest_batch=1 if pieces is not None else 4)
    return results

"""Limits on the work one request may ask for, shared by every layer that sizes a run."""

from __future__ import annotations

from collections.abc import Callable

from regensus import checks

__all__ = ["MAX_MEMORY_BYTES", "MAX_SAMPLES", "MAX_SPEEDS", "MAX_TOTAL_SAMPLES", "MAX_WORKERS",
           "check_sample_count", "largest_fitting"]

#: Largest number of samples one run may ask for in memory-bound callers (about 8 h at 1 kHz).
MAX_SAMPLES = 30_000_000

#: Most samples one whole request may simulate: every run of every realization, a generated
#: road grid point counted as one sample (:mod:`regensus.studies.workload`). About 1.4 h on
#: 2 workers at the estimate's conservative throughput (half an hour at the measured one);
#: the paper's Fig. 17 at 100 realizations is 9.5e8, so 2,099 realizations fit.
MAX_TOTAL_SAMPLES = 20_000_000_000

#: Most memory one request's estimate may reach [bytes]. A fixed number, not a share of this
#: machine's memory, so that whether a request is accepted does not depend on where it runs
#: (a test, a reproduction, a colleague's laptop: 4 GiB fits one with 8 GiB beside the
#: system). The paper's Fig. 17 needs about 1 GiB per worker; default workers are cut to
#: those that fit, so the limit refuses only what one worker cannot hold.
MAX_MEMORY_BYTES = 4 * 2**30

#: Most speeds of one sine-road study (about 70 us per speed and model with the exact steady
#: state: 100,000 speeds take about 20 s; the dense curve of Fig. 10 has 591).
MAX_SPEEDS = 100_000

#: Most worker processes one Monte Carlo run may ask for: more than any machine's cores do no
#: work (the default is one per core, at most 8), and a typo such as 10**30 is refused.
MAX_WORKERS = 256


def check_sample_count(n: int, what: str, fits: str = "") -> int:
    """Reject a run whose sample count would not fit in memory, naming what asked for it.

    Parameters
    ----------
    n : int
        Number of time samples the run needs.
    what : str
        What asked for them, for the message ("sine road at 20 m/s").
    fits : str, optional
        What smaller request would fit, for the message ("at step_s = 0.001 a duration_s
        <= 2.99e+04 s fits"); default: shorten the run or use a coarser step.

    Returns
    -------
    int
        `n`, when it is within :data:`MAX_SAMPLES`.

    Raises
    ------
    regensus.errors.InputError
        ``WHAT, samples = N: must be at most 3e+07 (...)`` when `n` is larger.
    """
    if n > MAX_SAMPLES:
        # ``sine road at 20 m/s, wavelength 1 m, samples = 40000000: must be at most ...``;
        # a count of hundreds of digits (a step of 1e-300) is shown in three.
        shown = int(n) if n < 1e16 else float(f"{float(n):.3g}")
        raise checks.invalid(f"{what}, samples", shown,
                             f"must be at most {MAX_SAMPLES:.3g} "
                             f"({fits or 'shorten the run or use a coarser step'})")
    return n


def largest_fitting(fits: Callable[[int], bool], low: int, high: int) -> int:
    """The largest n in [low, high] with ``fits(n)``, by bisection.

    Parameters
    ----------
    fits : callable
        ``fits(n) -> bool``, true up to some n and false beyond (monotone).
    low, high : int
        The range searched.

    Returns
    -------
    int
        That n, or ``low - 1`` when not even `low` fits.
    """
    if not fits(low):
        return low - 1
    while high - low > 1:
        mid = (low + high) // 2
        if fits(mid):
            low = mid
        else:
            high = mid
    return high if fits(high) else low

"""Limits on the work one request may ask for, shared by every layer that sizes a run."""

from __future__ import annotations

from regensus import checks

__all__ = ["MAX_SAMPLES", "check_sample_count"]

#: Largest number of samples one run may ask for in memory-bound callers (about 8 h at 1 kHz).
MAX_SAMPLES = 30_000_000


def check_sample_count(n: int, what: str) -> int:
    """Reject a run whose sample count would not fit in memory, naming what asked for it.

    Parameters
    ----------
    n : int
        Number of time samples the run needs.
    what : str
        What asked for them, for the message ("sine road at 20 m/s").

    Returns
    -------
    int
        `n`, when it is within :data:`MAX_SAMPLES`.

    Raises
    ------
    regensus.errors.InputError
        ``WHAT, samples = N: must be at most 3e+07 ...`` when `n` is larger.
    """
    if n > MAX_SAMPLES:
        # ``sine road at 20 m/s, wavelength 1 m, samples = 40000000: must be at most ...``
        raise checks.invalid(f"{what}, samples", int(n),
                             f"must be at most {MAX_SAMPLES:.3g} (shorten the run or use a "
                             "coarser step)")
    return n

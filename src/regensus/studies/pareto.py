"""Pareto fronts: the non-dominated rows of a table of figures.

A row is dominated when another is at least as good in every column and better in one
(larger for a ``"max"`` column, smaller for a ``"min"`` one). Rows equal in every column
do not dominate each other, so duplicates on the front are all kept; a row with a NaN is
never on the front (a figure the model lacks cannot be compared).

Two columns (power against comfort, the common case) take a sort and one pass,
O(n log n); more columns compare every row with every other, in blocks of rows, O(n^2 k).
A short method of our own rather than pymoo's ``NonDominatedSorting``: its handling of ties
is undocumented, and the exact rule above is what the tests check against a brute force.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from regensus import checks

__all__ = ["dominates", "pareto_front"]

# Rows compared at once with every row in the general method (memory ~ block x n x k).
_BLOCK = 256


def _as_minimized(values, senses: Sequence[str]) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 2:
        raise checks.invalid("values", values, "must be a 2-D array (rows, figures)")
    senses = tuple(senses)
    if len(senses) != array.shape[1]:
        raise checks.invalid("senses", senses, f"must give one sense per column "
                             f"({array.shape[1]})")
    sign = np.array([-1.0 if checks.one_of("sense", s, ("max", "min")) == "max" else 1.0
                     for s in senses])
    return array * sign


def dominates(a, b, senses: Sequence[str]) -> bool:
    """Whether row `a` dominates row `b`: as good in every column and better in one.

    Parameters
    ----------
    a, b : array_like
        Two rows of figures.
    senses : sequence of {"max", "min"}
        Which way each column is better.

    Returns
    -------
    bool
    """
    x, y = _as_minimized(np.array([a, b], dtype=float), senses)
    return bool(np.all(x <= y) and np.any(x < y))


def pareto_front(values, senses: Sequence[str]) -> np.ndarray:
    """Indices of the non-dominated rows, in increasing order.

    Parameters
    ----------
    values : array_like, shape (n, k)
        One row of k figures per point.
    senses : sequence of {"max", "min"}
        Which way each column is better (k of them).

    Returns
    -------
    numpy.ndarray of int
        Rows dominated by no other row; rows holding a NaN are left out, duplicates of a
        non-dominated row are all kept.
    """
    f = _as_minimized(values, senses)
    finite = np.flatnonzero(~np.isnan(f).any(axis=1))
    g = f[finite]
    if g.shape[0] == 0:
        return np.zeros(0, dtype=int)
    keep = _front_2d(g) if g.shape[1] == 2 else _front_general(g)
    return np.sort(finite[keep])


def _front_2d(g: np.ndarray) -> np.ndarray:
    """Both columns minimized: sorted by the first, then the second, a row is on the front
    when its second value is its group's least (the rows of equal first value) and below
    every second value of the groups before (any of those with an equal one dominates it)."""
    order = np.lexsort((g[:, 1], g[:, 0]))
    a, b = g[order, 0], g[order, 1]
    keep = np.zeros(a.size, dtype=bool)
    best_before = np.inf
    start = 0
    while start < a.size:
        stop = start + 1
        while stop < a.size and a[stop] == a[start]:
            stop += 1
        least = b[start]  # sorted: the group's least second value
        if least < best_before:
            keep[start:stop] = b[start:stop] == least
            best_before = least
        start = stop
    return order[keep]


def _front_general(g: np.ndarray) -> np.ndarray:
    n = g.shape[0]
    keep = np.ones(n, dtype=bool)
    for start in range(0, n, _BLOCK):
        rows = g[start:start + _BLOCK]
        # [i, j]: row j is at least as good as row i everywhere and better somewhere.
        no_worse = np.all(g[None, :, :] <= rows[:, None, :], axis=2)
        better = np.any(g[None, :, :] < rows[:, None, :], axis=2)
        keep[start:start + _BLOCK] = ~np.any(no_worse & better, axis=1)
    return np.flatnonzero(keep)

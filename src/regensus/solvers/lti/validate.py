"""Input checks of the LTI solver: system matrices, time step, quadratic forms, sample indices.

Every check returns the cleaned value and raises :class:`~regensus.errors.InputError` with
one line in the project's style ``NAME = VALUE: RULE`` (:mod:`regensus.checks`), e.g.
``A[0, 0] = nan: must be a finite number``. The other modules of
:mod:`regensus.solvers.lti` validate their arguments here, so each rule is stated once.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from regensus import checks

__all__ = [
    "real_matrix",
    "system_matrices",
    "time_step",
    "symmetric_form",
    "named_forms",
    "sample_index",
    "sample_windows",
    "intervals_inside",
    "chunk_length",
    "initial_state",
]


def real_matrix(name: str, value: Any, shape: tuple[int | None, int | None],
                rule: str = "to match the other system matrices") -> np.ndarray:
    """`value` as a finite float 2-D array of the given shape.

    Parameters
    ----------
    name : str
        Name of the matrix in the error message ("A", "C", ...).
    value : array_like
        The matrix.
    shape : tuple of (int or None, int or None)
        Required number of rows and columns; None accepts any length.
    rule : str, optional
        Why the lengths are required, appended to the message; default "to match the other
        system matrices".

    Returns
    -------
    ndarray, shape (rows, columns)
        A new float array.
    """
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise checks.invalid(name, value, "must be a real matrix") from exc
    if arr.ndim != 2:
        raise checks.invalid(name, arr, "must be a 2-D matrix")
    for axis, want in enumerate(shape):
        if want is not None and arr.shape[axis] != want:
            what = "rows" if axis == 0 else "columns"
            raise checks.invalid(name, arr, f"must have {want} {what} {rule}")
    if not np.all(np.isfinite(arr)):
        row, col = (int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise checks.invalid(f"{name}[{row}, {col}]", arr[row, col], "must be a finite number")
    return arr


def time_step(step_s: Any) -> float:
    """`step_s` as a finite float > 0.

    Parameters
    ----------
    step_s : float
        Sample step, s.

    Returns
    -------
    float
    """
    return checks.positive("step_s", step_s, unit="s")


def system_matrices(A: Any, B: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` checked: ``A`` square with at least one state, ``B`` with as many rows.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix, 1/s.
    B : array_like, shape (n, m)
        Input matrix, at least one column.

    Returns
    -------
    A, B : ndarray
    """
    A = real_matrix("A", A, (None, None))
    n = A.shape[0]
    if A.shape[1] != n or n == 0:
        raise checks.invalid("A", A, "must be square with at least one state")
    B = real_matrix("B", B, (n, None))
    if B.shape[1] == 0:
        raise checks.invalid("B", B, "must have at least one column (input)")
    return A, B


def symmetric_form(name: str, Q: Any, size: int) -> np.ndarray:
    """`Q` checked to be a symmetric (size, size) matrix, returned exactly symmetrized.

    Parameters
    ----------
    name : str
        Name of the form in the error message.
    Q : array_like, shape (size, size)
        The weight of a quadratic form; asymmetry up to 1e-12 of its largest entry is
        rounding and is removed.
    size : int
        Required size (``n + 2m`` for a form on ``w = [x; u; d]``).

    Returns
    -------
    ndarray, shape (size, size)
        ``(Q + Q^T) / 2``.
    """
    label = f"quadratic form {name!r}"
    Q = real_matrix(label, Q, (size, size), "(n + 2m, for w = [x; u; d])")
    scale = float(np.max(np.abs(Q))) if Q.size else 0.0
    asym = float(np.max(np.abs(Q - Q.T))) if Q.size else 0.0
    if asym > 1e-12 * scale:
        raise checks.invalid(label, Q, f"must be symmetric (max |Q - Q^T| is {asym:.3g})")
    return 0.5 * (Q + Q.T)


def named_forms(quadratic_forms: Any, size: int) -> dict[str, np.ndarray]:
    """A mapping of names to quadratic forms, each checked by :func:`symmetric_form`.

    Parameters
    ----------
    quadratic_forms : mapping of str to array_like, or None
        Named weights on ``w = [x; u; d]``; None gives no forms.
    size : int
        Size ``n + 2m`` of every form.

    Returns
    -------
    dict of str to ndarray
    """
    if quadratic_forms is None:
        return {}
    if not isinstance(quadratic_forms, Mapping):
        raise checks.invalid("quadratic_forms", quadratic_forms,
                             f"must be a mapping of names to symmetric ({size}, {size}) matrices")
    forms = {}
    for name, Q in quadratic_forms.items():
        if not isinstance(name, str):
            raise checks.invalid("quadratic form name", name, "must be a str")
        forms[name] = symmetric_form(name, Q, size)
    return forms


def sample_index(name: str, value: Any, allow_none: bool = False) -> int | None:
    """`value` as a sample index (an integer >= 0).

    Parameters
    ----------
    name : str
        Name of the index in the error message.
    value : int or None
        The index.
    allow_none : bool, optional
        Accept None (returned as is), default False.

    Returns
    -------
    int or None
    """
    if value is None and allow_none:
        return None
    return checks.integer(name, value, minimum=0)


def chunk_length(chunk_size: Any) -> int:
    """`chunk_size` as an integer >= 1 (samples per processing chunk).

    Parameters
    ----------
    chunk_size : int
        Samples per chunk.

    Returns
    -------
    int
    """
    return checks.integer("chunk_size", chunk_size, minimum=1)


def initial_state(x0: Any, n: int) -> np.ndarray:
    """`x0` as a finite float vector of `n` entries; None gives zeros (at rest).

    Parameters
    ----------
    x0 : array_like, shape (n,) or (n, 1) or (1, n), or None
        Initial state.
    n : int
        Number of states.

    Returns
    -------
    ndarray, shape (n,)
        A new array.
    """
    if x0 is None:
        return np.zeros(n)
    try:
        x0 = np.array(x0, dtype=float)
    except (TypeError, ValueError) as exc:
        raise checks.invalid("x0", x0, f"must be {n} real numbers (the initial state)") from exc
    if x0.ndim not in (1, 2) or x0.size != n or (x0.ndim == 2 and 1 not in x0.shape):
        raise checks.invalid("x0", x0, f"must have {n} entries (the initial state)")
    x0 = x0.reshape(n)
    if not np.all(np.isfinite(x0)):
        bad = int(np.flatnonzero(~np.isfinite(x0))[0])
        raise checks.invalid(f"x0[{bad}]", x0[bad], "must be a finite number")
    return x0


def sample_windows(windows: Any) -> list[tuple[int, int | None]]:
    """`windows` as a list of ``(start, stop)`` sample-index pairs with ``stop > start``.

    Parameters
    ----------
    windows : iterable of (int, int or None), or None
        Intervals of whole steps; ``stop=None`` means the last sample. None gives none.

    Returns
    -------
    list of (int, int or None)
    """
    checked: list[tuple[int, int | None]] = []
    for item in () if windows is None else windows:
        try:
            a, b = item
        except (TypeError, ValueError) as exc:
            raise checks.invalid("window", item, "must be a (start, stop) pair of sample indices") from exc
        a = sample_index("window start", a)
        b = sample_index("window stop", b, allow_none=True)
        if b is not None and b <= a:
            raise checks.invalid("window", (a, b), "must have stop > start (at least one step)")
        checked.append((a, b))
    return checked


def intervals_inside(start: int, windows: list[tuple[int, int | None]], n_samples: int) -> None:
    """Refuse an interval that does not lie inside a run of `n_samples` samples.

    Parameters
    ----------
    start : int
        First sample of the main interval (``integrate_from_index``).
    windows : list of (int, int or None)
        The extra windows, from :func:`sample_windows`.
    n_samples : int
        Number of samples of the run.
    """
    last = n_samples - 1
    if start >= last:
        raise checks.invalid("integrate_from_index", start,
                             f"must be < N - 1 = {last} (leave at least one step)")
    for a, b in windows:
        if a >= last or (b is not None and b > last):
            raise checks.invalid("window", (a, b),
                                 f"must satisfy start < stop <= N - 1 = {last} (inside the run)")

"""Input sources of the LTI simulator: arrays, streams of chunks and callables, in chunks.

Every source becomes an iterator of validated ``(L, m)`` float chunks of at most
``chunk_size`` rows, so a long drive is never held in memory: an array is sliced, a
callable ``u(start, stop)`` is called chunk by chunk, and an iterable of pieces of any
length is coalesced or split (:func:`rechunk`).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np

from regensus import checks

__all__ = ["DEFAULT_CHUNK_SIZE", "check_chunk", "rechunk", "input_source", "require_one_step"]

#: Samples processed per chunk: large enough to amortise the per-chunk Python work, small
#: enough to keep the reused temporaries near 12 MB for an 18-state, 8-input model
#: (measured fastest among 2**12 .. 2**16).
DEFAULT_CHUNK_SIZE = 2**14


def check_chunk(chunk: Any, m: int, offset: int, name: str) -> np.ndarray:
    """One chunk of input samples as a finite float (L, m) array.

    Parameters
    ----------
    chunk : array_like, shape (L, m), or (L,) when ``m == 1``
        Input samples.
    m : int
        Number of inputs (columns of ``B``).
    offset : int
        Index of the chunk's first sample in the run (names a bad sample ``u[k, j]``).
    name : str
        What the chunk is, for the error message ("u[0:100]", "input chunk at sample 0").

    Returns
    -------
    ndarray, shape (L, m)
    """
    try:
        arr = np.asarray(chunk, dtype=float)
    except (TypeError, ValueError) as exc:
        raise checks.invalid(name, chunk, f"must be a real array of shape (samples, {m})") from exc
    if arr.ndim == 1 and m == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] != m:
        raise checks.invalid(name, arr, f"must have shape (samples, {m}) to match the {m} "
                                        f"columns of B")
    finite = np.isfinite(arr)
    if not finite.all():
        row, col = (int(i) for i in np.argwhere(~finite)[0])
        raise checks.invalid(f"u[{offset + row}, {col}]", arr[row, col], "must be a finite number")
    return arr


def rechunk(pieces: Iterable[np.ndarray], chunk_size: int) -> Iterator[np.ndarray]:
    """Coalesce or split pieces into chunks of ``chunk_size`` rows (the last may be shorter).

    Parameters
    ----------
    pieces : iterable of ndarray, shape (L_i, m)
        Validated pieces of any length.
    chunk_size : int
        Rows per chunk, >= 1.

    Yields
    ------
    ndarray, shape (chunk_size, m)
        A piece itself when it is exactly one chunk (no copy), else a concatenation.
    """
    buffer: list[np.ndarray] = []
    held = 0
    for piece in pieces:
        start = 0
        while start < piece.shape[0]:
            take = min(chunk_size - held, piece.shape[0] - start)
            buffer.append(piece[start:start + take])
            held += take
            start += take
            if held == chunk_size:
                yield buffer[0] if len(buffer) == 1 else np.concatenate(buffer)
                buffer, held = [], 0
    if held:
        yield buffer[0] if len(buffer) == 1 else np.concatenate(buffer)


def input_source(
    u: Any, m: int, n_samples: int | None, chunk_size: int
) -> tuple[Iterator[np.ndarray], int | None]:
    """The input of a run as validated chunks, and its number of samples when known.

    Parameters
    ----------
    u : array_like (N, m), iterable of (L_i, m) chunks, or callable ``u(start, stop)``
        Input samples (see :meth:`regensus.solvers.lti.simulate.LTISimulator.simulate`).
        Lists and tuples are taken as arrays; any other iterable as a stream of chunks.
    m : int
        Number of inputs.
    n_samples : int or None
        Number of samples; required for a callable, checked against an array, the
        promised length of a stream.
    chunk_size : int
        Rows per chunk, >= 1.

    Returns
    -------
    chunks : iterator of ndarray, shape (L, m)
        Chunks of at most `chunk_size` rows, each checked when it is produced.
    total : int or None
        Number of samples, None for a stream of unknown length.
    """
    if callable(u) and not isinstance(u, np.ndarray):
        if n_samples is None:
            raise checks.invalid("n_samples", None, "must be given with a callable input "
                                                    "u(start, stop): the number of samples it gives")
        total = _sample_count(n_samples)
        return _callable_chunks(u, m, total, chunk_size), total
    if isinstance(u, (np.ndarray, list, tuple)):
        try:
            arr = np.asarray(u, dtype=float)
        except (TypeError, ValueError) as exc:
            raise checks.invalid("u", u, f"must be a real array of shape (N, {m})") from exc
        if arr.ndim == 1 and m == 1:
            arr = arr[:, None]
        if arr.ndim != 2 or arr.shape[1] != m:
            raise checks.invalid("u", arr, f"must have shape (N, {m}) to match the {m} columns of B")
        if n_samples is not None and _sample_count(n_samples) != arr.shape[0]:
            raise checks.invalid("n_samples", n_samples,
                                 f"must equal the {arr.shape[0]} rows of u (or be None)")
        return _array_chunks(arr, m, chunk_size), arr.shape[0]
    if isinstance(u, Iterable) and not isinstance(u, (str, bytes)):
        total = None if n_samples is None else _sample_count(n_samples)
        return rechunk(_stream_pieces(iter(u), m), chunk_size), total
    raise checks.invalid("u", u, "must be an array, an iterable of chunks or a callable "
                                 "u(start, stop)")


def require_one_step(count: int) -> None:
    """Refuse a run of fewer than 2 samples (no step to take).

    Parameters
    ----------
    count : int
        Number of input samples.
    """
    if count < 2:
        raise checks.invalid("number of input samples", count, "must be at least 2 (one step)")


def _callable_chunks(u: Any, m: int, total: int, chunk_size: int) -> Iterator[np.ndarray]:
    for start in range(0, total, chunk_size):
        stop = min(start + chunk_size, total)
        name = f"u({start}, {stop})"
        arr = check_chunk(u(start, stop), m, start, name)
        if arr.shape[0] != stop - start:
            raise checks.invalid(name, arr, f"must have stop - start = {stop - start} rows")
        yield arr


def _array_chunks(arr: np.ndarray, m: int, chunk_size: int) -> Iterator[np.ndarray]:
    for start in range(0, arr.shape[0], chunk_size):
        stop = min(start + chunk_size, arr.shape[0])
        yield check_chunk(arr[start:stop], m, start, f"u[{start}:{stop}]")


def _stream_pieces(iterator: Iterator[Any], m: int) -> Iterator[np.ndarray]:
    offset = 0
    for piece in iterator:
        arr = check_chunk(piece, m, offset, f"input chunk at sample {offset}")
        offset += arr.shape[0]
        if arr.shape[0]:
            yield arr


def _sample_count(n_samples: Any) -> int:
    return checks.integer("n_samples", n_samples, minimum=2)

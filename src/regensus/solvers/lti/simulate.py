"""The exact FOH simulator of ``x' = A x + B u``, ``y = C x + D u``.

:class:`LTISimulator` discretizes once (:mod:`~regensus.solvers.lti.discretize`) and then
runs any number of inputs: each run streams its input in chunks
(:mod:`~regensus.solvers.lti.stream`), advances the state over every chunk
(:mod:`~regensus.solvers.lti.propagate`: NumPy products and :func:`scipy.signal.lfilter`
on the modal path, a blocked Python loop over NumPy products otherwise) and, when asked, accumulates the exact integrals of
quadratic forms (:mod:`~regensus.solvers.lti.moments`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np

from regensus import checks
from regensus.solvers.lti.discretize import DEFAULT_CONDITION_LIMIT, DiscreteFOH
from regensus.solvers.lti.moments import IntervalIntegrals, MomentAccumulator, form_values
from regensus.solvers.lti.propagate import Propagator
from regensus.solvers.lti.stream import DEFAULT_CHUNK_SIZE, input_source, require_one_step
from regensus.solvers.lti.validate import (
    chunk_length,
    initial_state,
    intervals_inside,
    named_forms,
    real_matrix,
    sample_index,
    sample_windows,
    symmetric_form,
)

__all__ = ["LTIResult", "LTISimulator", "OutputObserver", "simulate_lti"]


class OutputObserver(NamedTuple):
    """Extra outputs ``z_k = C x_k + D u_k`` handed, chunk by chunk, to a callback.

    For statistics of outputs that must stream (memory not growing with the run), e.g.
    filters carried across chunks or counts: ``callback(first, z)`` is called once per chunk
    in order, with ``z`` of shape (q, L) the outputs at samples ``first .. first + L - 1``,
    one row per output (contiguous, for fast reductions along time; the first call holds
    sample 0 alone). Copy what must outlive the call.

    Attributes
    ----------
    C : ndarray, shape (q, n)
        Against the state.
    D : ndarray, shape (q, m)
        Against the input.
    callback : callable
        ``callback(first: int, z: ndarray)``.
    """

    C: np.ndarray
    D: np.ndarray
    callback: Callable[[int, np.ndarray], None]


@dataclass(frozen=True, eq=False)
class LTIResult:
    """Result of :meth:`LTISimulator.simulate`.

    Attributes
    ----------
    outputs : ndarray, shape (N, p), or None
        ``y_k = C x_k + D u_k`` at every sample (None when not kept).
    states : ndarray, shape (N, n), or None
        ``x_k`` at every sample (None when not kept).
    final_state : ndarray, shape (n,)
        ``x`` at the last sample.
    n_samples : int
        Number of input samples ``N`` (``N - 1`` steps).
    step_s, duration_s : float
        Sample step and ``(N - 1) * step_s``, s.
    method : str
        ``"modal"`` or ``"blocked"``.
    interval : IntervalIntegrals or None
        Integrals from ``integrate_from_index`` to the last sample (None when no
        quadratic forms or windows were requested).
    windows : tuple of IntervalIntegrals
        One per requested window, in the order given.
    initial_vector, final_vector : ndarray, shape (n + 2m,)
        ``w`` at the first sample (slope of the first step) and at the last sample
        (slope of the last step).
    initial_values, final_values : Mapping[str, float]
        Named quadratic forms evaluated on those vectors.
    """

    outputs: np.ndarray | None
    states: np.ndarray | None
    final_state: np.ndarray
    n_samples: int
    step_s: float
    duration_s: float
    method: str
    interval: IntervalIntegrals | None
    windows: tuple[IntervalIntegrals, ...]
    initial_vector: np.ndarray
    final_vector: np.ndarray
    initial_values: Mapping[str, float]
    final_values: Mapping[str, float]

    @property
    def times_s(self) -> np.ndarray:
        """Sample times ``k * step_s`` from the first sample, s, shape (N,)."""
        return np.arange(self.n_samples) * self.step_s

    @property
    def integrals(self) -> Mapping[str, float]:
        """Named integrals over :attr:`interval` (empty mapping when none)."""
        return self.interval.integrals if self.interval is not None else MappingProxyType({})

    @property
    def means(self) -> Mapping[str, float]:
        """Named time means over :attr:`interval` (empty mapping when none)."""
        return self.interval.means if self.interval is not None else MappingProxyType({})

    def evaluate_initial(self, Q: Any) -> float:
        """``w^T Q w`` at the first sample.

        Parameters
        ----------
        Q : array_like, shape (n + 2m, n + 2m)
            Symmetric weight on ``w = [x; u; d]``.

        Returns
        -------
        float
        """
        return self._value_at(self.initial_vector, Q)

    def evaluate_final(self, Q: Any) -> float:
        """``w^T Q w`` at the last sample.

        Parameters
        ----------
        Q : array_like, shape (n + 2m, n + 2m)
            Symmetric weight on ``w = [x; u; d]``.

        Returns
        -------
        float
        """
        return self._value_at(self.final_vector, Q)

    @staticmethod
    def _value_at(vector: np.ndarray, Q: Any) -> float:
        """``w^T Q w`` at `vector`, with `Q` checked against its size."""
        Q = symmetric_form("Q", Q, vector.size)
        return float(vector @ Q @ vector)



class LTISimulator:
    """Cached exact FOH simulator of ``x' = A x + B u``, ``y = C x + D u``.

    The discretisation (matrix exponential, modal basis, step quadratic matrices) is
    computed once and reused by every :meth:`simulate` call, e.g. across a Monte Carlo
    study with the same model and step.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix, 1/s.
    B : array_like, shape (n, m)
        Input matrix.
    C : array_like, shape (p, n)
        Output matrix.
    D : array_like, shape (p, m), or None
        Feedthrough (None means zero).
    step_s : float
        Sample step, s.
    method : {"auto", "modal", "blocked"}
        See :meth:`DiscreteFOH.from_continuous`.
    condition_limit : float
        Largest modal-basis condition number accepted by ``"auto"``.

    Attributes
    ----------
    discrete : DiscreteFOH
        The discretization.
    C, D : ndarray
        Output and feedthrough matrices (``D`` zeros when given as None).
    propagator : Propagator
        Advances the state over a chunk.
    """

    def __init__(
        self,
        A: Any,
        B: Any,
        C: Any,
        D: Any,
        step_s: float,
        *,
        method: str = "auto",
        condition_limit: float = DEFAULT_CONDITION_LIMIT,
    ) -> None:
        self.discrete = DiscreteFOH.from_continuous(A, B, step_s, method=method,
                                                    condition_limit=condition_limit)
        n, m = self.discrete.n_states, self.discrete.n_inputs
        self.C = real_matrix("C", C, (None, n))
        p = self.C.shape[0]
        self.D = np.zeros((p, m)) if D is None else real_matrix("D", D, (p, m))
        self.propagator = Propagator(self.discrete)
        # Output maps of the propagated coordinates, shared by every run.
        self._CT = self.C @ self.propagator.T
        self._CDT = np.hstack([self._CT, self.D]).T  # y = [xi; u] @ CDT, one product per chunk
        self._has_D = bool(np.any(self.D))

    @property
    def method(self) -> str:
        """Propagation method in use: ``"modal"`` or ``"blocked"``."""
        return self.discrete.method

    @property
    def step_s(self) -> float:
        """Sample step, s."""
        return self.discrete.step_s

    def simulate(
        self,
        u: Any,
        x0: Any = None,
        *,
        n_samples: int | None = None,
        quadratic_forms: Mapping[str, Any] | None = None,
        integrate_from_index: int = 0,
        windows: Iterable[tuple[int, int | None]] | None = None,
        keep_outputs: bool = True,
        keep_states: bool = False,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        observer: OutputObserver | None = None,
    ) -> LTIResult:
        """Simulate from ``x0`` under the FOH input ``u``.

        Parameters
        ----------
        u : array_like (N, m), iterable of (L_i, m) chunks, or callable
            Input samples at ``t_k = k * step_s`` (1-D allowed when ``m == 1``). A
            callable is called as ``u(start, stop)`` and must return samples
            ``start .. stop - 1``; it needs ``n_samples``. Lists and tuples are taken
            as arrays; any other iterable (generator, iterator) as a stream of chunks.
        x0 : array_like (n,), optional
            Initial state (zero when omitted).
        n_samples : int, optional
            Number of samples; required for a callable input.
        quadratic_forms : mapping of str to array_like (n + 2m, n + 2m), optional
            Named symmetric weights on ``w = [x; u; d]``; their exact integrals and
            means are returned. Giving any mapping (even empty) or ``windows`` turns on
            the moment accumulation so :meth:`IntervalIntegrals.integral` works.
        integrate_from_index : int
            First sample of :attr:`LTIResult.interval` (e.g. to skip a transient).
        windows : iterable of (start, stop), optional
            Extra intervals ``[t_start, t_stop]`` of whole steps (sample indices,
            ``stop=None`` for the last sample).
        keep_outputs, keep_states : bool
            Store the output / state time series. With both False only running totals
            are kept, and memory does not grow with the run length.
        chunk_size : int
            Samples per processing chunk.
        observer : OutputObserver, optional
            Extra outputs streamed to a callback chunk by chunk (default none).

        Returns
        -------
        LTIResult
        """
        disc = self.discrete
        chunk_size = chunk_length(chunk_size)
        x0 = initial_state(x0, disc.n_states)
        forms = named_forms(quadratic_forms, disc.n_augmented)
        start = sample_index("integrate_from_index", integrate_from_index)
        extra = sample_windows(windows)
        source, total = input_source(u, disc.n_inputs, n_samples, chunk_size)
        if total is not None:
            require_one_step(total)
            intervals_inside(start, extra, total)
        moments = None
        if quadratic_forms is not None or windows is not None:
            moments = MomentAccumulator(disc.n_states, disc.n_inputs, [(start, None)] + extra)
        run = _Run(self, x0, total, chunk_size, moments, keep_outputs, keep_states)
        if observer is not None:
            run.observe(observer)
        for chunk in source:
            run.feed(chunk)
        run.close(start, extra)
        return run.result(forms)


class _Series:
    """A time series filled chunk by chunk: one array when its length is known, else pieces."""

    def __init__(self, total: int | None, width: int) -> None:
        self.width = width
        self.array = np.empty((total, width)) if total is not None else None
        self.pieces: list[np.ndarray] = []

    def block(self, row: int, length: int) -> np.ndarray:
        """Rows ``row .. row + length - 1`` to write into."""
        if self.array is not None:
            return self.array[row:row + length]
        piece = np.empty((length, self.width))
        self.pieces.append(piece)
        return piece

    def put(self, row: int, data: np.ndarray) -> None:
        """Store `data` (rows) from `row` on."""
        if self.array is not None:
            self.array[row:row + data.shape[0]] = data
        else:
            self.pieces.append(data)

    def collect(self) -> np.ndarray:
        """The whole series, shape (N, width)."""
        if self.array is not None:
            return self.array
        return np.concatenate(self.pieces) if self.pieces else np.empty((0, self.width))


class _Run:
    """One simulation while its input streams by: carried state, series, buffers, moments.

    :meth:`feed` takes the chunks in order; :meth:`close` checks the run's length;
    :meth:`result` builds the :class:`LTIResult`.
    """

    def __init__(self, sim: LTISimulator, x0: np.ndarray, total: int | None, chunk_size: int,
                 moments: MomentAccumulator | None, keep_outputs: bool, keep_states: bool) -> None:
        disc = sim.discrete
        self.sim = sim
        self.disc = disc
        self.n, self.m, self.h = disc.n_states, disc.n_inputs, disc.step_s
        self.prop = sim.propagator
        self.x0 = x0
        self.xi = self.prop.Tinv @ x0 if disc.method == "modal" else x0.copy()
        self.total = total
        self.moments = moments
        p = sim.C.shape[0]
        self.outputs = _Series(total, p) if keep_outputs else None
        self.states = _Series(total, self.n) if keep_states else None
        self.CT, self.CDT, self.has_D = sim._CT, sim._CDT, sim._has_D
        self.count = 0  # samples consumed
        self.u_first: np.ndarray | None = None
        self.u_last: np.ndarray | None = None
        self.d_first: np.ndarray | None = None
        self.d_last: np.ndarray | None = None
        self.observer: tuple | None = None
        self._allocate(min(chunk_size, total) if total is not None else chunk_size)

    def observe(self, observer: OutputObserver) -> None:
        """Stream the observer's outputs, its rows taken onto the propagated coordinates."""
        C = real_matrix("observer.C", observer.C, (None, self.n))
        D = real_matrix("observer.D", observer.D, (C.shape[0], self.m))
        # one product per chunk: z = [C T, D] @ [xi; u]
        self.observer = (np.hstack([C @ self.prop.T, D]), observer.callback)

    def _allocate(self, capacity: int) -> None:
        """Buffers reused by every chunk of up to `capacity` steps."""
        self.capacity = capacity
        self.ws = self.prop.workspace(capacity, self.m)
        self.work = np.empty((self.n + self.m, capacity))
        self.omega = (np.empty((self.n + 2 * self.m, capacity)) if self.moments is not None
                      else None)

    def feed(self, chunk: np.ndarray) -> None:
        """Advance over the steps that end at the samples of `chunk` (L, m)."""
        if self.u_last is None:
            chunk = self._first_sample(chunk)
            if chunk.shape[0] == 0:
                return
        L = chunk.shape[0]
        if self.total is not None and self.count + L > self.total:
            raise checks.invalid("n_samples", self.total, "must equal the number of samples the "
                                                          "input stream gives (it gives more)")
        if L > self.capacity:  # a stream chunk never exceeds chunk_size; guard anyway
            self._allocate(L)
        pairs = self.ws["pairs"][:L]  # [u_k, u_{k+1}] of each step
        pairs[0, :self.m] = self.u_last
        pairs[1:, :self.m] = chunk[:-1]
        pairs[:, self.m:] = chunk
        stacked = self.work[:, :L]
        xi_new = stacked[:self.n]  # (n, L): samples count .. count + L - 1
        self.prop.advance(self.xi, pairs, xi_new, self.ws)
        self._store(stacked, chunk)
        if self.observer is not None:
            rows, callback = self.observer
            stacked[self.n:] = chunk.T
            callback(self.count, rows @ stacked)
        self._slopes(pairs)
        if self.moments is not None:
            self._accumulate(pairs, xi_new)
        self.xi = xi_new[:, -1].copy()
        self.u_last = chunk[-1].copy()
        self.count += L

    def _first_sample(self, chunk: np.ndarray) -> np.ndarray:
        """Store outputs and state at t_0; return the rest of the chunk."""
        self.u_first = chunk[0].copy()
        y0 = self.sim.C @ self.x0 + self.sim.D @ self.u_first
        if self.outputs is not None:
            self.outputs.put(0, y0[None, :])
        if self.states is not None:
            self.states.put(0, self.x0[None, :])
        if self.observer is not None:
            rows, callback = self.observer
            callback(0, (rows @ np.concatenate([self.xi, self.u_first]))[:, None])
        self.u_last = self.u_first
        self.count = 1
        return chunk[1:]

    def _store(self, stacked: np.ndarray, chunk: np.ndarray) -> None:
        """Outputs and states at the chunk's samples, from ``stacked = [xi_new; free rows]``."""
        L, n = chunk.shape[0], self.n
        xi_new = stacked[:n]
        if self.outputs is not None:
            y = self.outputs.block(self.count, L)
            if self.has_D:
                stacked[n:] = chunk.T
                np.matmul(stacked.T, self.CDT, out=y)
            else:
                np.matmul(xi_new.T, self.CT.T, out=y)
        if self.states is not None:
            np.matmul(xi_new.T, self.prop.T.T, out=self.states.block(self.count, L))

    def _slopes(self, pairs: np.ndarray) -> None:
        """Input slopes of the run's first step and of the latest step."""
        m, h = self.m, self.h
        du = (pairs[-1, m:] - pairs[-1, :m]) / h
        if self.d_first is None:
            self.d_first = (pairs[0, m:] - pairs[0, :m]) / h
        self.d_last = du

    def _accumulate(self, pairs: np.ndarray, xi_new: np.ndarray) -> None:
        """Add the chunk's ``w_k = [xi_k; u_k; d_k]`` to the moment sums; record bounds."""
        n, m, L = self.n, self.m, pairs.shape[0]
        omega = self.omega[:, :L]
        omega[:n, 0] = self.xi
        omega[:n, 1:] = xi_new[:, : L - 1]
        omega[n:n + m] = pairs[:, :m].T
        np.subtract(pairs[:, m:].T, pairs[:, :m].T, out=omega[n + m:])
        omega[n + m:] /= self.h
        self.moments.add(self.count - 1, omega)
        self.moments.record(self.count - 1, self.prop.T, self.xi, xi_new, pairs, omega[n + m:].T)

    def close(self, start: int, extra: list[tuple[int, int | None]]) -> None:
        """Check the run's length once the input is exhausted."""
        require_one_step(self.count)
        if self.total is not None and self.count != self.total:
            raise checks.invalid("n_samples", self.total, f"must equal the number of samples the "
                                                          f"input stream gives ({self.count})")
        if self.total is None:
            intervals_inside(start, extra, self.count)

    def result(self, forms: Mapping[str, np.ndarray]) -> LTIResult:
        """The :class:`LTIResult` of the finished run."""
        final_state = self.prop.T @ self.xi
        last = self.count - 1
        initial_vector = np.concatenate([self.x0, self.u_first, self.d_first])
        final_vector = np.concatenate([final_state, self.u_last, self.d_last])
        interval, windows = None, []
        if self.moments is not None:
            windows = self.moments.results(self.disc, self.prop.T, forms, last,
                                           (final_state, self.u_last, self.d_last))
            interval = windows.pop(0)
        return LTIResult(
            outputs=self.outputs.collect() if self.outputs is not None else None,
            states=self.states.collect() if self.states is not None else None,
            final_state=final_state,
            n_samples=self.count,
            step_s=self.h,
            duration_s=last * self.h,
            method=self.disc.method,
            interval=interval,
            windows=tuple(windows),
            initial_vector=initial_vector,
            final_vector=final_vector,
            initial_values=form_values(initial_vector, forms),
            final_values=form_values(final_vector, forms),
        )


def simulate_lti(
    A: Any,
    B: Any,
    C: Any,
    D: Any,
    u: Any,
    step_s: float,
    x0: Any = None,
    *,
    method: str = "auto",
    n_samples: int | None = None,
    quadratic_forms: Mapping[str, Any] | None = None,
    integrate_from_index: int = 0,
    windows: Iterable[tuple[int, int | None]] | None = None,
    keep_outputs: bool = True,
    keep_states: bool = False,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
) -> LTIResult:
    """Simulate ``x' = A x + B u``, ``y = C x + D u`` exactly for FOH inputs.

    One-shot form of ``LTISimulator(A, B, C, D, step_s, method=method).simulate(...)``;
    build an :class:`LTISimulator` to reuse the discretisation across runs.

    Parameters
    ----------
    A, B, C, D : array_like
        State-space matrices, shapes (n, n), (n, m), (p, n), (p, m); ``D`` may be None
        for zero.
    u : array_like (N, m), iterable of chunks, or callable ``u(start, stop)``
        Input samples on the uniform grid ``t_k = k * step_s``.
    step_s : float
        Sample step, s.
    x0 : array_like (n,), optional
        Initial state (zero when omitted).
    method : {"auto", "modal", "blocked"}
        Propagation method (see :meth:`DiscreteFOH.from_continuous`).
    n_samples, quadratic_forms, integrate_from_index, windows, keep_outputs, keep_states, chunk_size
        As in :meth:`LTISimulator.simulate`.

    Returns
    -------
    LTIResult
    """
    return LTISimulator(A, B, C, D, step_s, method=method).simulate(
        u, x0, n_samples=n_samples, quadratic_forms=quadratic_forms,
        integrate_from_index=integrate_from_index, windows=windows,
        keep_outputs=keep_outputs, keep_states=keep_states, chunk_size=chunk_size)

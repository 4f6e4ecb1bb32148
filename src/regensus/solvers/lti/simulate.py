"""The exact FOH simulator of ``x' = A x + B u``, ``y = C x + D u``.

:class:`LTISimulator` discretizes once (:mod:`~regensus.solvers.lti.discretize`) and then
runs any number of inputs: each run streams its input in chunks
(:mod:`~regensus.solvers.lti.stream`), advances the state over every chunk in compiled code
(:mod:`~regensus.solvers.lti.propagate`) and, when asked, accumulates the exact integrals of
quadratic forms (:mod:`~regensus.solvers.lti.moments`).
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import scipy.linalg

from regensus.checks import format_value
from regensus.errors import InputError
from regensus.solvers.lti.discretize import DEFAULT_CONDITION_LIMIT, DiscreteFOH
from regensus.solvers.lti.moments import IntervalIntegrals, MomentAccumulator, form_values
from regensus.solvers.lti.propagate import Propagator
from regensus.solvers.lti.stream import DEFAULT_CHUNK_SIZE, input_source, require_one_step
from regensus.solvers.lti.validate import named_forms, real_matrix, sample_index, symmetric_form

__all__ = ["LTIResult", "LTISimulator", "simulate_lti"]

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
        """``w^T Q w`` at the first sample."""
        Q = symmetric_form("Q", Q, self.initial_vector.size)
        return float(self.initial_vector @ Q @ self.initial_vector)

    def evaluate_final(self, Q: Any) -> float:
        """``w^T Q w`` at the last sample."""
        Q = symmetric_form("Q", Q, self.final_vector.size)
        return float(self.final_vector @ Q @ self.final_vector)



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
        self._prop = Propagator(self.discrete)
        self._CT = self.C @ self._prop.T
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

        Returns
        -------
        LTIResult
        """
        disc = self.discrete
        n, m = disc.n_states, disc.n_inputs
        h = disc.step_s
        if (isinstance(chunk_size, bool) or not isinstance(chunk_size, numbers.Integral)
                or chunk_size < 1):
            raise InputError(f"chunk_size={format_value(chunk_size)} is invalid; "
                             f"it must be an integer >= 1")
        chunk_size = int(chunk_size)
        if x0 is None:
            x0 = np.zeros(n)
        else:
            try:
                x0 = np.array(x0, dtype=float)
            except (TypeError, ValueError) as exc:
                raise InputError(f"x0={format_value(x0)} is not numeric; "
                                 f"it must be {n} real numbers") from exc
            if x0.ndim not in (1, 2) or x0.size != n or (x0.ndim == 2 and 1 not in x0.shape):
                raise InputError(f"x0 has shape {x0.shape}; "
                                 f"the initial state must have {n} entries")
            x0 = x0.reshape(n)
            if not np.all(np.isfinite(x0)):
                raise InputError(f"x0={format_value(x0.tolist())} is not finite; "
                                 f"the initial state must be finite")
        forms = named_forms(quadratic_forms, disc.n_augmented)
        start0 = sample_index("integrate_from_index", integrate_from_index)
        win_list: list[tuple[int, int | None]] = []
        if windows is not None:
            for item in windows:
                try:
                    a, b = item
                except (TypeError, ValueError) as exc:
                    raise InputError(f"window {format_value(item)} is not a (start, stop) pair of sample "
                                     f"indices") from exc
                a = sample_index("window start", a)
                b = sample_index("window stop", b, allow_none=True)
                if b is not None and b <= a:
                    raise InputError(f"window ({a}, {b}) is empty; stop must be > start")
                win_list.append((a, b))
        moments_on = quadratic_forms is not None or windows is not None

        source, total = input_source(u, m, n_samples, chunk_size)
        if total is not None:
            require_one_step(total)
            self._check_bounds(start0, win_list, total)

        moments = None
        if moments_on:
            bounds = [start0] + [a for a, _ in win_list] + [b for _, b in win_list if b is not None]
            moments = MomentAccumulator(n, m, bounds, bounds)

        prop = self._prop
        T = prop.T
        CT = self._CT
        D = self.D
        xi = prop.Tinv @ x0 if disc.method == "modal" else x0.copy()
        outputs: np.ndarray | list | None = None
        states: np.ndarray | list | None = None
        if keep_outputs:
            outputs = np.empty((total, CT.shape[0])) if total is not None else []
        if keep_states:
            states = np.empty((total, n)) if total is not None else []

        count = 0  # samples consumed
        u_last: np.ndarray | None = None
        d_first = d_last = None
        u_first = None
        p = CT.shape[0]
        CDT = np.hstack([CT, D]).T  # y = [xi; u] @ CDT, one product per chunk
        capacity = min(chunk_size, total) if total is not None else chunk_size
        ws = prop.workspace(capacity, m)
        work = np.empty((n + m, capacity))
        omega_buf = np.empty((n + 2 * m, capacity)) if moments is not None else None
        for chunk in source:
            if u_last is None:
                # First sample: outputs/state at t_0, then propagate the rest.
                u_first = chunk[0].copy()
                y0 = self.C @ x0 + D @ u_first
                self._store(outputs, states, 0, y0[None, :], x0[None, :], total)
                u_last = u_first
                count = 1
                chunk = chunk[1:]
                if chunk.shape[0] == 0:
                    continue
            L = chunk.shape[0]
            if total is not None and count + L > total:
                raise InputError(f"input stream gives more than n_samples={total} samples; "
                                 f"it must give exactly n_samples")
            if L > capacity:  # a stream chunk never exceeds chunk_size; guard anyway
                capacity = L
                ws = prop.workspace(capacity, m)
                work = np.empty((n + m, capacity))
                omega_buf = np.empty((n + 2 * m, capacity)) if moments is not None else None
            pairs = ws["pairs"][:L]  # [u_k, u_{k+1}] of each step
            pairs[0, :m] = u_last
            pairs[1:, :m] = chunk[:-1]
            pairs[:, m:] = chunk
            stacked = work[:, :L]
            xi_new = stacked[:n]  # (n, L): samples count .. count + L - 1
            prop.advance(xi, pairs, xi_new, ws)
            if outputs is not None:
                y = outputs[count:count + L] if total is not None else np.empty((L, p))
                if self._has_D:
                    stacked[n:] = chunk.T
                    np.matmul(stacked.T, CDT, out=y)
                else:
                    np.matmul(xi_new.T, CT.T, out=y)
                if total is None:
                    outputs.append(y)
            if states is not None:
                xs = states[count:count + L] if total is not None else np.empty((L, n))
                np.matmul(xi_new.T, T.T, out=xs)
                if total is None:
                    states.append(xs)
            du = (pairs[-1, m:] - pairs[-1, :m]) / h
            if d_first is None:
                d_first = (pairs[0, m:] - pairs[0, :m]) / h
            d_last = du
            if moments is not None:
                omega = omega_buf[:, :L]  # w_k = [xi_k; u_k; d_k] per step
                omega[:n, 0] = xi
                omega[:n, 1:] = xi_new[:, : L - 1]
                omega[n:n + m] = pairs[:, :m].T
                np.subtract(pairs[:, m:].T, pairs[:, :m].T, out=omega[n + m:])
                omega[n + m:] /= h
                moments.add(count - 1, omega)

                def x_of(offset: int, _xi0=xi, _new=xi_new) -> np.ndarray:
                    return T @ (_xi0 if offset == 0 else _new[:, offset - 1])

                moments.record(count - 1, L, x_of, pairs, omega[n + m:].T)
            xi = xi_new[:, -1].copy()
            u_last = chunk[-1].copy()
            count += L

        require_one_step(count)
        if total is not None and count != total:
            raise InputError(f"input stream gave {count} samples but n_samples={total}; "
                             f"it must give exactly n_samples")
        if total is None:
            self._check_bounds(start0, win_list, count)
            if outputs is not None:
                outputs = np.concatenate(outputs) if outputs else np.empty((0, CT.shape[0]))
            if states is not None:
                states = np.concatenate(states) if states else np.empty((0, n))
        final_state = T @ xi
        last = count - 1
        initial_vector = np.concatenate([x0, u_first, d_first])
        final_vector = np.concatenate([final_state, u_last, d_last])

        interval = None
        results: list[IntervalIntegrals] = []
        if moments is not None:
            # The last sample is the carried one; record it (it may be a window bound).
            moments.samples.setdefault(last, [final_state, u_last, d_last, None])
            Taug = scipy.linalg.block_diag(T, np.eye(2 * m))
            for a, b in [(start0, None)] + win_list:
                stop = last if b is None else b
                S_xi = moments.interval_moment(a, b)
                S = Taug @ S_xi @ Taug.T
                S = 0.5 * (S + S.T)
                results.append(moments.interval(disc, a, stop, S, forms))
            interval = results.pop(0)

        return LTIResult(
            outputs=outputs,
            states=states,
            final_state=final_state,
            n_samples=count,
            step_s=h,
            duration_s=last * h,
            method=disc.method,
            interval=interval,
            windows=tuple(results),
            initial_vector=initial_vector,
            final_vector=final_vector,
            initial_values=form_values(initial_vector, forms),
            final_values=form_values(final_vector, forms),
        )

    # -- helpers -----------------------------------------------------------------

    @staticmethod
    def _store(outputs: Any, states: Any, row: int, y: np.ndarray | None,
               x: np.ndarray | None, total: int | None) -> None:
        for target, data in ((outputs, y), (states, x)):
            if target is None or data is None:
                continue
            if total is None:
                target.append(data)
            else:
                target[row:row + data.shape[0]] = data

    @staticmethod
    def _check_bounds(start0: int, windows: list[tuple[int, int | None]], total: int) -> None:
        last = total - 1
        if start0 >= last:
            raise InputError(f"integrate_from_index={start0} leaves no step; it must be < "
                             f"N - 1 = {last}")
        for a, b in windows:
            if a >= last or (b is not None and b > last):
                raise InputError(f"window ({a}, {b}) is outside the run; indices must satisfy "
                                 f"start < stop <= N - 1 = {last}")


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

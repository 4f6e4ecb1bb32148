"""Exact integrals of quadratic forms of ``w = [x; u; d]`` over a run and its windows.

For a symmetric ``Q`` the integral of ``w^T Q w`` over one step is ``w_k^T G w_k`` with
``G = int_0^h expm(F^T s) Q expm(F s) ds``
(:meth:`~regensus.solvers.lti.discretize.DiscreteFOH.step_quadratic_matrix`), so the
integral over any set of whole steps is ``trace(G S)`` with ``S = sum_k w_k w_k^T``.
:class:`MomentAccumulator` sums ``S`` per segment between interval bounds while the run
streams by; :class:`IntervalIntegrals` holds the result of one interval.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import scipy.linalg

from regensus import checks
from regensus.solvers.lti.discretize import DiscreteFOH
from regensus.solvers.lti.validate import real_matrix, symmetric_form

__all__ = ["IntervalIntegrals", "MomentAccumulator", "form_values", "output_quadratic_form"]


def form_values(vector: np.ndarray, forms: Mapping[str, np.ndarray]) -> Mapping[str, float]:
    """``w^T Q w`` of each named form at one vector, as a read-only mapping.

    Parameters
    ----------
    vector : ndarray, shape (n + 2m,)
        ``w = [x; u; d]``.
    forms : mapping of str to ndarray, shape (n + 2m, n + 2m)
        Symmetric weights.

    Returns
    -------
    Mapping[str, float]
    """
    return _readonly({k: float(vector @ Q @ vector) for k, Q in forms.items()})


def _readonly(mapping: Mapping[str, float]) -> Mapping[str, float]:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True, eq=False)
class IntervalIntegrals:
    """Exact integrals of quadratic forms of ``w = [x; u; d]`` over whole steps.

    The interval is ``[t_start, t_stop]`` with ``t_i = i * step_s`` (time from the first
    sample), i.e. steps ``start_index .. stop_index - 1``.

    Attributes
    ----------
    start_index, stop_index : int
        Sample indices bounding the interval.
    start_s, stop_s, duration_s : float
        Interval bounds and length, s.
    sample_moment : ndarray, shape (n + 2m, n + 2m)
        ``sum_k w_k w_k^T`` over the steps (``w_k`` at the start of step ``k``).
    integrals : Mapping[str, float]
        ``int w^T Q w dt`` for each named form (form units times s).
    means : Mapping[str, float]
        ``integrals / duration_s``.
    start_vector, stop_vector : ndarray, shape (n + 2m,)
        ``w(t_start+)`` (slope of the first step) and ``w(t_stop-)`` (slope of the last).
    start_values, stop_values : Mapping[str, float]
        ``w^T Q w`` at those two instants, e.g. stored energy for an energy balance.
    """

    start_index: int
    stop_index: int
    start_s: float
    stop_s: float
    duration_s: float
    sample_moment: np.ndarray
    integrals: Mapping[str, float]
    means: Mapping[str, float]
    start_vector: np.ndarray
    stop_vector: np.ndarray
    start_values: Mapping[str, float]
    stop_values: Mapping[str, float]
    _discrete: DiscreteFOH = field(repr=False)

    def integral(self, Q: Any) -> float:
        """Exact ``int w^T Q w dt`` over the interval for any symmetric ``Q``.

        Parameters
        ----------
        Q : array_like, shape (n + 2m, n + 2m)
            Symmetric weight on ``w = [x; u; d]``.

        Returns
        -------
        float
            In the form's units times s.
        """
        G = self._discrete.step_quadratic_matrix(Q)
        return float(np.sum(G * self.sample_moment))

    def mean(self, Q: Any) -> float:
        """Time mean of ``w^T Q w`` over the interval.

        Parameters
        ----------
        Q : array_like, shape (n + 2m, n + 2m)
            Symmetric weight on ``w = [x; u; d]``.

        Returns
        -------
        float
        """
        return self.integral(Q) / self.duration_s

    def second_moment(self) -> np.ndarray:
        """Exact ``int w w^T dt`` over the interval, shape (n + 2m, n + 2m)."""
        return self._discrete.second_moment(self.sample_moment)



def output_quadratic_form(C: Any, D: Any, weight: Any = None) -> np.ndarray:
    """Quadratic form on ``w = [x; u; d]`` equal to ``y^T W y`` with ``y = C x + D u``.

    Parameters
    ----------
    C : array_like, shape (p, n)
    D : array_like, shape (p, m), or None for zero
    weight : array_like, shape (p, p), optional
        Symmetric output weight ``W`` (identity when omitted). For the product of
        outputs ``i`` and ``j`` use ``W[i, j] = W[j, i] = 0.5``.

    Returns
    -------
    ndarray, shape (n + 2m, n + 2m)
    """
    C = real_matrix("C", C, (None, None))
    p, n = C.shape
    if D is None:
        raise checks.invalid("D", None, "must be a (p, m) matrix here (zeros when there is no "
                                        "feedthrough): None does not tell m")
    D = real_matrix("D", D, (p, None))
    m = D.shape[1]
    W = np.eye(p) if weight is None else symmetric_form("weight", weight, p)
    H = np.hstack([C, D, np.zeros((p, m))])
    Q = H.T @ W @ H
    return 0.5 * (Q + Q.T)


class MomentAccumulator:
    """``sum_k w_k w_k^T`` per segment between interval bounds, summed while a run streams by.

    The run is cut at every bound of the requested intervals, so the moment sum of any of
    them is a sum of whole segments. The state, input and both slopes at every bound are
    recorded too (:meth:`record`), for the stored energy at an interval's ends.

    Parameters
    ----------
    n_states, n_inputs : int
        ``n`` and ``m``; ``w = [xi; u; d]`` has ``n + 2m`` entries.
    intervals : sequence of (int, int or None)
        ``(start, stop)`` sample indices of each interval wanted, ``stop=None`` for the
        last sample of the run.
    """

    def __init__(self, n_states: int, n_inputs: int,
                 intervals: Sequence[tuple[int, int | None]]) -> None:
        self.intervals = list(intervals)
        bounds = ([a for a, _ in self.intervals]
                  + [b for _, b in self.intervals if b is not None])
        self.cuts = np.array(sorted(set(bounds) | {0}), dtype=np.int64)
        size = n_states + 2 * n_inputs
        self.S = np.zeros((self.cuts.size, size, size))
        self.capture = np.array(sorted(set(bounds)), dtype=np.int64)
        # sample index -> [x, u, slope of the step before, slope of the step after]
        self.samples: dict[int, list[Any]] = {}

    def add(self, k0: int, omega: np.ndarray) -> None:
        """Accumulate the steps ``k0 .. k0 + L - 1``.

        Parameters
        ----------
        k0 : int
            Index of the first step.
        omega : ndarray, shape (n + 2m, L)
            ``w_k = [xi_k; u_k; d_k]`` of each step, one column per step.
        """
        L = omega.shape[1]
        first = int(np.searchsorted(self.cuts, k0, side="right")) - 1
        k = k0
        seg = first
        while k < k0 + L:
            end = int(self.cuts[seg + 1]) if seg + 1 < self.cuts.size else k0 + L
            end = min(end, k0 + L)
            if end > k:
                part = omega[:, k - k0:end - k0]
                self.S[seg] += part @ part.T
            k = end
            seg += 1

    def record(self, j: int, basis: np.ndarray, xi_start: np.ndarray, xi_new: np.ndarray,
               pairs: np.ndarray, du: np.ndarray) -> None:
        """Capture ``x, u, d_left, d_right`` at the bounds among samples ``j .. j + L``.

        Parameters
        ----------
        j : int
            Index of the chunk's first step (and of its start sample).
        basis : ndarray, shape (n, n)
            ``x = basis @ xi``.
        xi_start : ndarray, shape (n,)
            ``xi`` at sample ``j``.
        xi_new : ndarray, shape (n, L)
            ``xi`` at samples ``j + 1 .. j + L``.
        pairs : ndarray, shape (L, 2m)
            ``[u_k, u_{k+1}]`` of steps ``k = j .. j + L - 1``.
        du : ndarray, shape (L, m)
            Slopes ``d_k`` of those steps.
        """
        L = pairs.shape[0]
        m = pairs.shape[1] // 2
        lo = int(np.searchsorted(self.capture, j, side="left"))
        hi = int(np.searchsorted(self.capture, j + L, side="right"))
        for c in self.capture[lo:hi]:
            c = int(c)
            rec = self.samples.get(c)
            if rec is None:
                u_c = pairs[c - j, :m] if c - j < L else pairs[L - 1, m:]
                x_c = basis @ (xi_start if c == j else xi_new[:, c - j - 1])
                rec = [x_c, u_c.copy(), None, None]
                self.samples[c] = rec
            if c - j - 1 >= 0 and rec[2] is None:
                rec[2] = du[c - j - 1].copy()
            if c - j < L:
                rec[3] = du[c - j].copy()

    def interval_moment(self, start: int, stop: int | None) -> np.ndarray:
        """Moment sum (in the propagated coordinates) of samples ``start .. stop``.

        Parameters
        ----------
        start : int
            First sample, one of the interval bounds.
        stop : int or None
            Last sample, one of the bounds, or None for the end of the run.

        Returns
        -------
        ndarray, shape (n + 2m, n + 2m)
        """
        i0 = int(np.searchsorted(self.cuts, start))
        i1 = self.cuts.size if stop is None else int(np.searchsorted(self.cuts, stop))
        return self.S[i0:i1].sum(axis=0)

    def results(self, discrete: DiscreteFOH, basis: np.ndarray, forms: Mapping[str, np.ndarray],
                last: int, final_sample: tuple[np.ndarray, np.ndarray, np.ndarray]
                ) -> list[IntervalIntegrals]:
        """The integrals over each requested interval, in the order given.

        Parameters
        ----------
        discrete : DiscreteFOH
            The discretization of the run.
        basis : ndarray, shape (n, n)
            ``x = basis @ xi`` (the moments were summed in ``xi``).
        forms : mapping of str to ndarray
            Named symmetric forms on ``w = [x; u; d]`` to integrate.
        last : int
            Index of the run's last sample.
        final_sample : tuple of ndarray
            ``(x, u, d)`` at the last sample, ``d`` the slope of the last step.

        Returns
        -------
        list of IntervalIntegrals
        """
        # The last sample is the carried one, never recorded by a chunk; it may be a bound.
        self.samples.setdefault(last, [*final_sample, None])
        Taug = scipy.linalg.block_diag(basis, np.eye(2 * discrete.n_inputs))
        results = []
        for a, b in self.intervals:
            stop = last if b is None else b
            S = Taug @ self.interval_moment(a, b) @ Taug.T
            S = 0.5 * (S + S.T)
            results.append(self._integrals(discrete, a, stop, S, forms))
        return results

    def _integrals(self, discrete: DiscreteFOH, a: int, b: int, S: np.ndarray,
                   forms: Mapping[str, np.ndarray]) -> IntervalIntegrals:
        """The integrals over samples ``a .. b`` whose moment sum (in ``x``) is ``S``."""
        h = discrete.step_s
        duration = (b - a) * h
        integrals = {k: float(np.sum(discrete.step_quadratic_matrix(Q) * S)) for k, Q in forms.items()}
        start_rec = self.samples[a]
        stop_rec = self.samples[b]
        start_vec = np.concatenate([start_rec[0], start_rec[1],
                                    start_rec[3] if start_rec[3] is not None else start_rec[2]])
        stop_vec = np.concatenate([stop_rec[0], stop_rec[1],
                                   stop_rec[2] if stop_rec[2] is not None else stop_rec[3]])
        return IntervalIntegrals(
            start_index=a,
            stop_index=b,
            start_s=a * h,
            stop_s=b * h,
            duration_s=duration,
            sample_moment=S,
            integrals=_readonly(integrals),
            means=_readonly({k: v / duration for k, v in integrals.items()}),
            start_vector=start_vec,
            stop_vector=stop_vec,
            start_values=form_values(start_vec, forms),
            stop_values=form_values(stop_vec, forms),
            _discrete=discrete,
        )

"""Second moments of a model's outputs and powers from a spectrum or a harmonic response, exactly.

Everything is a second moment of the extended vector ``w = [x; u; u']`` of
:mod:`regensus.model.energy`. With ``W(f)`` its complex amplitude per unit road displacement
under each wheel and ``G(f)`` the wheel inputs' one-sided cross spectrum,

    E[w w^T] = integral_0^inf Re(W G W^H) df,

the mean square of an output row ``r`` (:mod:`regensus.model.outputs`) is
``r E[w w^T] r^T`` and the mean of a power form ``Q`` (:mod:`regensus.model.energy`) is
``trace(Q E[w w^T])``; a frequency weighting puts ``|Wk(f)|^2`` in the integrand. For a
harmonic response ``w(t) = Re(W e^{i w t})`` the time mean ``Re(W W^H) / 2`` takes the
integral's place. :func:`second_moments` takes both as a sum ``sum_f c_f W_f L_f L_f^H W_f^H``
with ``L_f L_f^H`` the input's (cross) spectrum or ``Y Y^H / 2``, and Simpson weights c_f
(:func:`simpson_weights`) or 1. What does not depend on the model (the input columns, their
weights and their own block of the sum) is built by :func:`input_columns`, once for every
model on the same road, grid and speed; :func:`column_moments` does the rest per model.

``W(f)`` comes from the state matrix's eigenvectors, ``x = V diag(1 / (i w - lambda)) V^-1
B u``: a few array products per frequency grid instead of a linear solve per frequency.
When the eigenvectors are ill-conditioned (:data:`MODAL_CONDITION_LIMIT`) each frequency is
solved by :func:`regensus.solvers.frequency.harmonic_response` instead.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import zgemm

from regensus.model.assembly import SuspensionModel
from regensus.model.energy import ExtendedLayout, dissipation_terms, harvested_power_terms, road_power_term
from regensus.model.outputs import OutputRows
from regensus.solvers.frequency import harmonic_response

__all__ = [
    "MODAL_CONDITION_LIMIT",
    "InputColumns",
    "MomentPlan",
    "Moments",
    "column_moments",
    "input_columns",
    "moment_plan",
    "second_moments",
    "simpson_weights",
    "cross_spectrum_factors",
]

#: Largest condition number of the state matrix's eigenvectors for which the response is
#: built from them; beyond it (a nearly defective model) each frequency is solved directly.
MODAL_CONDITION_LIMIT = 1e8

# Eigenvalues of a cross spectrum below this fraction of the largest are rounding (a
# one-track road's spectrum has rank 1).
_RANK_RTOL = 1e-12


@dataclass(frozen=True)
class MomentPlan:
    """What :func:`second_moments` computes for a model, built once by :func:`moment_plan`.

    Attributes
    ----------
    model : SuspensionModel
        The model.
    names : tuple of str
        The outputs, in order.
    rows : ndarray, shape (n_outputs, size)
        Their rows on ``w``.
    weighted : tuple of int
        Indices of the outputs whose frequency-weighted mean square is wanted too.
    terms : dict of str to PowerTerm
        The powers: ``road_input``, the four dissipation terms of
        :data:`regensus.model.energy.DISSIPATION_TERMS`, ``harvested_<corner>``
        (:class:`regensus.model.energy.PowerTerm`; :attr:`forms` gives them as forms on ``w``).
    basis : ndarray, complex, shape (size, n_states + 3 n_corners)
        ``w = basis z`` with ``z = [xi; y; i w y; -w^2 y]``, xi the modal coordinates (or the
        state when `modal` is None).
    modal : tuple or None
        ``(eigenvalues, V^-1 B_y, V^-1 B_y')``, or None to solve each frequency directly.
    """

    model: SuspensionModel
    names: tuple
    rows: np.ndarray
    weighted: tuple
    terms: dict
    basis: np.ndarray
    modal: tuple | None

    @property
    def forms(self) -> dict:
        """Each power as a symmetric form ``Q`` on ``w`` (mean power ``trace(Q E[w w^T])``)."""
        return {name: term.form() for name, term in self.terms.items()}

    @functools.cached_property
    def _stacked_terms(self) -> tuple:
        # Every product c_k (a_k . w)(b_k . w) of every power in one array, and which power
        # each belongs to: the means are then two array products, not one form per power.
        terms = list(self.terms.values())
        left = np.concatenate([t.left for t in terms])
        right = np.concatenate([t.right for t in terms])
        coefficients = np.concatenate([t.coefficients for t in terms])
        owner = np.repeat(np.arange(len(terms)), [t.coefficients.size for t in terms])
        return left, right, coefficients, owner


@dataclass(frozen=True)
class Moments:
    """Second moments of one case (multiply by a spectrum's scale to rescale them all).

    Attributes
    ----------
    mean_square : ndarray, shape (n_outputs,)
        Mean square of each output of the plan.
    weighted : ndarray, shape (len(plan.weighted),)
        Frequency-weighted mean square of the weighted outputs.
    powers : dict of str to float
        Mean of each power of the plan [W].
    """

    mean_square: np.ndarray
    weighted: np.ndarray
    powers: dict


def moment_plan(model: SuspensionModel, outputs: OutputRows, weighted_names=()) -> MomentPlan:
    """The plan for `outputs` and every power of the energy account of `model`.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    outputs : OutputRows
        The outputs whose mean squares are wanted.
    weighted_names : sequence of str, optional
        Those of `outputs` whose frequency-weighted mean square is wanted too; default none.

    Returns
    -------
    MomentPlan
    """
    weighted = tuple(outputs.index(name) for name in weighted_names)
    terms = {"road_input": road_power_term(model)}
    terms.update(dissipation_terms(model))
    for corner, term in harvested_power_terms(model).items():
        terms[f"harvested_{corner}"] = term
    basis, modal = _basis(model)
    return MomentPlan(model, outputs.names, outputs.extended(model), weighted, terms, basis, modal)


def _basis(model: SuspensionModel):
    ss = model.state_space
    at = ExtendedLayout(model)
    ns, nc = model.n_states, model.n_corners
    lam, V = np.linalg.eig(ss.A)
    modal = None
    with np.errstate(all="ignore"):
        usable = bool(np.all(np.isfinite(V)) and np.linalg.cond(V) <= MODAL_CONDITION_LIMIT)
    if usable:
        Vinv = np.linalg.inv(V)
        modal = (lam, Vinv @ ss.B[:, :nc], Vinv @ ss.B[:, nc:])
    basis = np.zeros((at.size, ns + 3 * nc), dtype=complex)
    basis[:ns, :ns] = V if usable else np.eye(ns)
    eye = np.eye(nc)
    basis[at.road, ns:ns + nc] = eye
    basis[at.road_rate, ns + nc:ns + 2 * nc] = eye
    basis[at.road_slope, ns + nc:ns + 2 * nc] = eye
    basis[at.road_rate_slope, ns + 2 * nc:] = eye
    return basis, modal


@dataclass(frozen=True)
class InputColumns:
    """The inputs of :func:`column_moments` as columns of ``z``, independent of the model.

    Built by :func:`input_columns` once per road, grid and speed and shared by every model
    on them (a design sweep).

    Attributes
    ----------
    frequency_hz : ndarray, shape (N,)
        Each column's frequency [Hz]; ``N = nf r``, column ``f r + k`` is the input's
        factor column k at the f-th frequency.
    y : ndarray, complex, shape (3 n_corners, N)
        The input part of ``z``: ``[Y; i w Y; -w^2 Y]`` per column [m, m/s, m/s^2].
    weights : ndarray, shape (N,)
        Each column's quadrature weight.
    weighted_weights : ndarray, shape (N,)
        The weights times ``|W(f)|^2`` of the frequency weighting.
    sigma_y : ndarray, complex, shape (3 n_corners, 3 n_corners)
        ``sum_columns weights y y^H``: the input block of ``sum c z z^H``, the same for
        every model.
    """

    frequency_hz: np.ndarray
    y: np.ndarray
    weights: np.ndarray
    weighted_weights: np.ndarray
    sigma_y: np.ndarray


def input_columns(frequency_hz, inputs, weights, weighting_squared) -> InputColumns:
    """The model-independent part of :func:`second_moments`, built once for many models.

    Parameters
    ----------
    frequency_hz, inputs, weights, weighting_squared
        As in :func:`second_moments`.

    Returns
    -------
    InputColumns
        Its arrays are read-only (they may be shared through a cache).
    """
    nf, nc, r = inputs.shape
    frequency = np.repeat(np.asarray(frequency_hz, dtype=float), r)
    jw = 2j * np.pi * frequency
    y = np.empty((3 * nc, nf * r), dtype=complex)
    y[:nc] = inputs.transpose(1, 0, 2).reshape(nc, nf * r)
    np.multiply(jw, y[:nc], out=y[nc:2 * nc])
    np.multiply(jw * jw, y[:nc], out=y[2 * nc:])
    column_weights = np.repeat(np.asarray(weights, dtype=float), r)
    weighted = column_weights * np.repeat(weighting_squared, r)
    arrays = (frequency, y, column_weights, weighted, _weighted_gram(y, column_weights, y))
    for array in arrays:
        array.flags.writeable = False
    return InputColumns(*arrays)


def _weighted_gram(a: np.ndarray, weights: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``sum_columns weights a b^H``."""
    return _gram(a * weights, b)


def _gram(weighted_a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``weighted_a b^H`` by one zgemm, no conjugated copy: zgemm gives
    ``conj(b) weighted_a^T``, its transpose (``b.T`` is ``b``'s memory in Fortran order)."""
    return zgemm(1.0, b.T, weighted_a.T, trans_a=2).T


def _state_amplitudes(plan: MomentPlan, columns: InputColumns) -> np.ndarray:
    """The state part of ``z``, shape (n_states, N): modal coordinates or the state."""
    nc = plan.model.n_corners
    if plan.modal is not None:
        lam, drive_y, drive_rate = plan.modal
        # xi = (V^-1 B_y Y + i w V^-1 B_y' Y) / (i w - lambda): one thin product over the
        # wheels' [Y; i w Y] (one BLAS thread, see expected_merit_grid), one division.
        drive = np.concatenate([drive_y, drive_rate], axis=1)
        jw = 2j * np.pi * columns.frequency_hz
        state = drive @ columns.y[:2 * nc]
        return np.divide(state, np.subtract(jw, lam[:, None]), out=state)
    response = harmonic_response(plan.model, columns.frequency_hz, columns.y[:nc].T)
    return np.ascontiguousarray(response.extended_amplitudes()[:, :plan.model.n_states].T)


def column_moments(plan: MomentPlan, columns: InputColumns) -> Moments:
    """Second moments of the plan's outputs and powers from prepared input columns.

    The same as :func:`second_moments` (to rounding), with the model-independent part
    (:func:`input_columns`) built once.

    Parameters
    ----------
    plan : MomentPlan
        What to compute.
    columns : InputColumns
        The inputs, weights and weighting.

    Returns
    -------
    Moments
    """
    state = _state_amplitudes(plan, columns)
    # sum c z z^H by blocks, z = [state; y]: the y block is the columns' own.
    weighted_state = state * columns.weights
    s_ss, s_sy = _gram(weighted_state, state), _gram(weighted_state, columns.y)
    sigma_z = np.block([[s_ss, s_sy], [s_sy.conj().T, columns.sigma_y]])
    cov = np.real(plan.basis @ sigma_z @ plan.basis.conj().T)
    mean_square = np.einsum("ks,st,kt->k", plan.rows, cov, plan.rows)
    ns = state.shape[0]
    picks = plan.rows[list(plan.weighted)] @ plan.basis
    amplitude = picks[:, :ns] @ state + picks[:, ns:] @ columns.y
    weighted = (np.abs(amplitude) ** 2 * columns.weighted_weights).sum(axis=1)
    left, right, coefficients, owner = plan._stacked_terms
    products = coefficients * ((left @ cov) * right).sum(axis=1)
    means = np.bincount(owner, weights=products, minlength=len(plan.terms))
    powers = {name: float(mean) for name, mean in zip(plan.terms, means)}
    return Moments(mean_square, weighted, powers)


def second_moments(plan: MomentPlan, frequency_hz, inputs, weights, weighting_squared) -> Moments:
    """Second moments of the plan's outputs and powers.

    ``E[w w^T] = sum_f weights_f Re(W_f L_f L_f^H W_f^H)`` with ``W_f`` the response per unit
    road displacement at ``frequency_hz[f]``.

    Parameters
    ----------
    plan : MomentPlan
        What to compute.
    frequency_hz : ndarray, shape (nf,)
        Frequencies [Hz], > 0.
    inputs : ndarray, complex, shape (nf, n_corners, r)
        ``L_f``: a factor of the wheel inputs' spectrum [m^2/Hz] (or per unit of what the
        weights integrate) at each frequency (:func:`cross_spectrum_factors`), or
        ``Y / sqrt(2)`` for a harmonic input of amplitudes Y [m].
    weights : ndarray, shape (nf,)
        Quadrature weights (the integral's), or 1 for a single harmonic.
    weighting_squared : ndarray, shape (nf,)
        ``|W(f)|^2`` of the frequency weighting applied to the weighted outputs.

    Returns
    -------
    Moments
    """
    return column_moments(plan, input_columns(frequency_hz, inputs, weights, weighting_squared))


def simpson_weights(x) -> np.ndarray:
    """Weights ``c`` with ``c @ y`` equal to ``scipy.integrate.simpson(y, x=x)`` (to rounding).

    Simpson's rule for uneven spacing on pairs of intervals; for an even number of points
    the last interval is corrected as scipy does (Cartwright).

    Parameters
    ----------
    x : array_like, shape (N,)
        Strictly increasing abscissae, N >= 3.

    Returns
    -------
    ndarray, shape (N,)
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    last = n if n % 2 else n - 1  # points covered by whole pairs of intervals
    h = np.diff(x[:last])
    h0, h1 = h[0::2], h[1::2]
    hsum = h0 + h1
    c = np.zeros(n)
    c[0:last - 2:2] += hsum / 6.0 * (2.0 - h1 / h0)
    c[1:last - 1:2] += hsum / 6.0 * (hsum * hsum / (h0 * h1))
    c[2:last:2] += hsum / 6.0 * (2.0 - h0 / h1)
    if n % 2 == 0:
        g0, g1 = x[-2] - x[-3], x[-1] - x[-2]
        c[-1] += (2 * g1 ** 2 + 3 * g0 * g1) / (6 * (g1 + g0))
        c[-2] += (g1 ** 2 + 3.0 * g0 * g1) / (6 * g0)
        c[-3] -= g1 ** 3 / (6 * g0 * (g0 + g1))
    return c


def cross_spectrum_factors(cross) -> np.ndarray:
    """``L`` with ``L L^H`` the Hermitian cross spectrum, frequency by frequency.

    From the eigendecomposition; eigenvalues below 1e-12 of the largest are dropped, so a
    one-track road's rank-1 spectrum gives one column.

    Parameters
    ----------
    cross : ndarray, complex, shape (nf, n, n)
        Hermitian positive semi-definite matrices (a cross spectrum).

    Returns
    -------
    ndarray, complex, shape (nf, n, r)
        r the largest rank found (at least 1).
    """
    values, vectors = np.linalg.eigh(cross)
    values = np.clip(values, 0.0, None)
    largest = values.max(axis=1, keepdims=True)
    kept = values > _RANK_RTOL * np.maximum(largest, np.finfo(float).tiny)
    rank = max(int(kept.sum(axis=1).max()), 1)
    # eigh sorts ascending: the kept eigenvalues are the last `rank`.
    return vectors[:, :, -rank:] * np.sqrt(values[:, None, -rank:])

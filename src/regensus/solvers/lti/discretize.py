"""Exact first-order-hold (FOH) discretization of ``x' = A x + B u``.

Over step ``k`` the input is ``u(t) = u_k + (t - t_k) d_k`` with the slope
``d_k = (u_{k+1} - u_k) / h``, so the step map is exact::

    x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 u_{k+1}

where ``Phi``, ``Gamma0`` and ``Gamma1`` come from one matrix exponential of the augmented
generator ``F = [[A, B, 0], [0, 0, I], [0, 0, 0]]`` acting on ``w = [x; u; d]``. Exact
integrals of quadratic forms of ``w`` over a step come from Van Loan's block exponential
(:meth:`DiscreteFOH.step_quadratic_matrix`). The real modal basis of ``A``
(:class:`ModalBasis`) lets :mod:`regensus.solvers.lti.propagate` run each mode's recursion
on its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from regensus import checks
from regensus.solvers.lti.validate import symmetric_form, system_matrices, time_step

__all__ = ["DEFAULT_CONDITION_LIMIT", "METHODS", "ModalBasis", "DiscreteFOH"]

#: Largest acceptable condition number of the (equilibrated) modal basis.
DEFAULT_CONDITION_LIMIT = 1e6
#: Propagation methods accepted by :meth:`DiscreteFOH.from_continuous`.
METHODS = ("auto", "modal", "blocked")

# Relative residual of the modal reconstruction of Phi above which "auto" falls back.
_MODAL_RESIDUAL_LIMIT = 1e-10
# Van Loan sub-step: ||F delta||_1 <= this keeps the block exponential free of the
# huge growing terms expm(-F^T h) would have for a stiff pole; then double up to h.
_VAN_LOAN_NORM = 0.5


def _gramian_integral(F: np.ndarray, Q: np.ndarray, step_s: float) -> np.ndarray:
    """``int_0^h expm(F^T s) Q expm(F s) ds`` by Van Loan's method plus doubling.

    Van Loan's block exponential holds ``expm(-F^T h)``; for a stiff pole that is
    ~e^{+200} and the final product cancels catastrophically. Computing the integral
    over a sub-step where ``||F delta|| <= 0.5`` and doubling with
    ``G(2 delta) = G(delta) + E^T G(delta) E`` only ever adds well-scaled terms.
    """
    scale = float(np.max(np.abs(Q)))
    if scale == 0.0:
        return np.zeros_like(Q)
    Qn = Q / scale
    norm = float(np.linalg.norm(F, 1)) * step_s
    doublings = max(0, math.ceil(math.log2(norm / _VAN_LOAN_NORM))) if norm > 0 else 0
    delta = step_s / 2.0**doublings
    size = F.shape[0]
    M = np.zeros((2 * size, 2 * size))
    M[:size, :size] = -F.T
    M[:size, size:] = Qn
    M[size:, size:] = F
    E = scipy.linalg.expm(M * delta)
    Ed = E[size:, size:]
    G = Ed.T @ E[:size, size:]
    for _ in range(doublings):
        G = G + Ed.T @ G @ Ed
        Ed = Ed @ Ed
    return 0.5 * (G + G.T) * scale


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Real modal coordinates ``xi`` of a diagonalisable ``A``, with ``x = basis @ xi``.

    Real modes come first, then for each complex-conjugate pair kept (positive
    imaginary part) its real parts, then the imaginary parts of those pairs:
    ``xi = [z_real; Re z_c; Im z_c]``, ``x = V_r z_r + 2 Re(V_c z_c)`` up to scaling.

    Attributes
    ----------
    eigenvalues : ndarray, complex, shape (n_real + n_complex,)
        Continuous-time eigenvalues of ``A`` kept, 1/s.
    multipliers : ndarray, complex, shape (n_real + n_complex,)
        Discrete multipliers ``lambda`` (about ``exp(eigenvalue * h)``), taken from
        ``Phi`` itself so the modal path reproduces the exact step map.
    n_real, n_complex : int
        Number of real modes and of complex-conjugate pairs.
    basis, inverse_basis : ndarray, shape (n, n)
        ``x = basis @ xi`` and ``xi = inverse_basis @ x``.
    condition : float
        2-norm condition number of the eigenvector matrix with unit columns (equal to
        that of the real basis with suitably scaled columns).
    residual : float
        Relative max-norm residual of ``basis @ Lambda @ inverse_basis - Phi``.
    """

    eigenvalues: np.ndarray
    multipliers: np.ndarray
    n_real: int
    n_complex: int
    basis: np.ndarray
    inverse_basis: np.ndarray
    condition: float
    residual: float



def _exact_step(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Phi``, the weight of ``u_k`` and the weight of ``u_{k+1} - u_k`` over one step."""
    n, m = B.shape
    # Same augmented matrix as scipy.signal.lsim(interp=True): third block is
    # u_{k+1} - u_k (not the slope) so the exponential does not see a 1/h factor.
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * h
    M[:n, n:n + m] = B * h
    M[n:n + m, n + m:] = np.eye(m)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below
        E = scipy.linalg.expm(M)
    if not np.all(np.isfinite(E)):
        raise checks.invalid("step_s", h, "must be small enough that expm(A * step_s) is finite "
                                          "(a pole grows too fast for this step)")
    return E[:n, :n].copy(), E[:n, n:n + m].copy(), E[:n, n + m:].copy()


def _modal_rejection(modal: ModalBasis, condition_limit: float) -> str:
    """Why "auto" must not use `modal` (empty when it may)."""
    if modal.condition > condition_limit:
        return (f"modal basis condition {modal.condition:.3g} exceeds "
                f"condition_limit {float(condition_limit):.3g}")
    if not modal.residual <= _MODAL_RESIDUAL_LIMIT:
        return (f"modal reconstruction residual {modal.residual:.3g} exceeds "
                f"{_MODAL_RESIDUAL_LIMIT:.0e}")
    return ""

def _modal_basis(A: np.ndarray, phi: np.ndarray) -> tuple[ModalBasis | None, str]:
    """Diagonalise ``A``; return (basis, "") or (None, why it is unusable)."""
    n = A.shape[0]
    try:
        mu, V = scipy.linalg.eig(A)
    except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - LAPACK failure
        return None, f"eigendecomposition failed ({exc})"
    if not (np.all(np.isfinite(mu)) and np.all(np.isfinite(V))):
        return None, "eigendecomposition is not finite"
    real = np.flatnonzero(mu.imag == 0.0)
    upper = np.flatnonzero(mu.imag > 0.0)
    if 2 * upper.size + real.size != n:
        return None, "eigenvalues do not come in exact conjugate pairs"
    # Sort for reproducibility (slowest first); LAPACK order is not meaningful.
    real = real[np.argsort(-mu[real].real, kind="stable")]
    upper = upper[np.argsort(np.abs(mu[upper]), kind="stable")]
    Vr = V[:, real].real
    Vc = V[:, upper]
    # A common scale for the Re/Im columns of a pair keeps the 2x2 rotation structure.
    basis = np.hstack([Vr, math.sqrt(2.0) * Vc.real, -math.sqrt(2.0) * Vc.imag])
    # Conditioning of the eigenvector matrix with unit columns, in the caller's units
    # (the real basis has the same condition: it is V times a unitary matrix).
    with np.errstate(all="ignore"):
        condition = float(np.linalg.cond(V / np.linalg.norm(V, axis=0)[None, :]))
    if not math.isfinite(condition) or condition > 1e14:
        return None, f"eigenvector matrix is singular (condition {condition:.3g}); A is defective"
    try:
        inverse = np.linalg.inv(basis)
    except np.linalg.LinAlgError:  # pragma: no cover - caught by the condition test
        return None, "eigenvector matrix is singular; A is defective"
    # Multipliers from Phi itself (Rayleigh quotient with left eigenvectors): consistent
    # with the exact step map to rounding, unlike exp(mu h) which carries the eigenvalue
    # error of A (relative eps*||A||, large next to a stiff pole).
    proj = inverse @ phi @ basis
    nr, nc = real.size, upper.size
    lam_r = np.diag(proj)[:nr].astype(complex)
    re = 0.5 * (np.diag(proj)[nr:nr + nc] + np.diag(proj)[nr + nc:])
    im = 0.5 * (np.diag(proj[nr + nc:, nr:nr + nc]) - np.diag(proj[nr:nr + nc, nr + nc:]))
    multipliers = np.concatenate([lam_r, re + 1j * im])
    lam_real = np.zeros((n, n))
    lam_real[:nr, :nr] = np.diag(lam_r.real)
    lam_real[nr:nr + nc, nr:nr + nc] = np.diag(re)
    lam_real[nr + nc:, nr + nc:] = np.diag(re)
    lam_real[nr:nr + nc, nr + nc:] = -np.diag(im)
    lam_real[nr + nc:, nr:nr + nc] = np.diag(im)
    rebuilt = basis @ lam_real @ inverse
    residual = float(np.max(np.abs(rebuilt - phi)) / max(float(np.max(np.abs(phi))), 1e-300))
    modal = ModalBasis(
        eigenvalues=np.concatenate([mu[real], mu[upper]]),
        multipliers=multipliers,
        n_real=int(nr),
        n_complex=int(nc),
        basis=basis,
        inverse_basis=inverse,
        condition=condition,
        residual=residual,
    )
    return modal, ""


@dataclass(frozen=True, eq=False)
class DiscreteFOH:
    """Exact FOH discretisation of ``x' = A x + B u`` on a uniform step.

    Build with :meth:`from_continuous`. The step map is
    ``x_{k+1} = phi x_k + gamma0 u_k + gamma1 u_{k+1}``, equivalently
    ``x_{k+1} = phi x_k + gamma_u u_k + gamma_d d_k`` with ``d_k = (u_{k+1} - u_k)/h``.

    Attributes
    ----------
    A : ndarray, shape (n, n)
        Continuous state matrix, 1/s.
    B : ndarray, shape (n, m)
        Continuous input matrix (state units per input unit per second).
    step_s : float
        Sample step ``h``, s.
    phi : ndarray, shape (n, n)
        ``expm(A h)``.
    gamma0, gamma1 : ndarray, shape (n, m)
        Weights of ``u_k`` and ``u_{k+1}`` in the step map.
    gamma_u, gamma_d : ndarray, shape (n, m)
        Weights of ``u_k`` and of the slope ``d_k`` (``gamma_d = h * gamma1``).
    method : str
        Propagation used: ``"modal"`` or ``"blocked"``.
    modal : ModalBasis or None
        Modal data (also computed, for information, when the blocked path is chosen
        because it is ill-conditioned; None if ``A`` could not be diagonalised).
    reason : str
        Why the method was chosen (empty when modal was usable).
    """

    A: np.ndarray
    B: np.ndarray
    step_s: float
    phi: np.ndarray
    gamma0: np.ndarray
    gamma1: np.ndarray
    gamma_u: np.ndarray
    gamma_d: np.ndarray
    method: str
    modal: ModalBasis | None
    reason: str
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_continuous(
        cls,
        A: Any,
        B: Any,
        step_s: float,
        *,
        method: str = "auto",
        condition_limit: float = DEFAULT_CONDITION_LIMIT,
    ) -> DiscreteFOH:
        """Discretise ``(A, B)`` exactly for FOH inputs on step ``step_s``.

        Parameters
        ----------
        A : array_like, shape (n, n)
            State matrix, 1/s.
        B : array_like, shape (n, m)
            Input matrix.
        step_s : float
            Sample step, s (finite, > 0).
        method : {"auto", "modal", "blocked"}
            ``"auto"`` uses the modal path when the eigenvector matrix (unit columns)
            has condition <= ``condition_limit`` and the modal form reproduces ``Phi``
            to 1e-10 (relative), else the blocked recursion. ``"modal"`` raises
            :class:`~regensus.errors.InputError` when ``A`` cannot be diagonalised at all.
        condition_limit : float
            Largest eigenvector condition number accepted by ``"auto"``.

        Returns
        -------
        DiscreteFOH
        """
        A, B = system_matrices(A, B)
        h = time_step(step_s)
        method = checks.one_of("method", method, METHODS)
        limit = checks.real("condition_limit", condition_limit)
        if not limit >= 1.0:  # inf accepted: always modal when A is diagonalisable
            raise checks.invalid("condition_limit", limit, "must be a number >= 1")
        phi, g_u, g_delta = _exact_step(A, B, h)
        modal, why = _modal_basis(A, phi)
        reason = why if modal is None else _modal_rejection(modal, limit)
        if method == "modal" and modal is None:
            raise checks.invalid("method", method, f"must be 'auto' or 'blocked' for this A ({why})")
        chosen = method if method != "auto" else ("modal" if not reason else "blocked")
        return cls(
            A=A, B=B, step_s=h, phi=phi,
            gamma0=g_u - g_delta, gamma1=g_delta,
            gamma_u=g_u, gamma_d=g_delta * h,
            method=chosen, modal=modal, reason=reason if chosen == "blocked" else "",
        )

    @property
    def n_states(self) -> int:
        """Number of states ``n``."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of inputs ``m``."""
        return self.B.shape[1]

    @property
    def n_augmented(self) -> int:
        """Size ``n + 2 m`` of the augmented vector ``w = [x; u; d]``."""
        return self.n_states + 2 * self.n_inputs

    @property
    def augmented_generator(self) -> np.ndarray:
        """``F = [[A, B, 0], [0, 0, I], [0, 0, 0]]`` with ``w' = F w`` inside a step."""
        n, m = self.n_states, self.n_inputs
        F = np.zeros((n + 2 * m, n + 2 * m))
        F[:n, :n] = self.A
        F[:n, n:n + m] = self.B
        F[n:n + m, n + m:] = np.eye(m)
        return F

    def step_quadratic_matrix(self, Q: Any) -> np.ndarray:
        """``G`` with ``int_{t_k}^{t_k + h} w^T Q w dt = w_k^T G w_k`` (exact).

        Parameters
        ----------
        Q : array_like, shape (n + 2m, n + 2m)
            Symmetric weight on ``w = [x; u; d]``.

        Returns
        -------
        ndarray, shape (n + 2m, n + 2m)
            Symmetric; results are cached per distinct ``Q``.
        """
        Q = symmetric_form("Q", Q, self.n_augmented)
        key = ("G", Q.tobytes())
        G = self._cache.get(key)
        if G is None:
            G = _gramian_integral(self.augmented_generator, Q, self.step_s)
            G.setflags(write=False)
            self._cache[key] = G
        return G

    def second_moment(self, sample_moment: Any) -> np.ndarray:
        """Exact ``int w w^T dt`` over steps whose ``sum w_k w_k^T`` is ``sample_moment``.

        Parameters
        ----------
        sample_moment : array_like, shape (n + 2m, n + 2m)

        Returns
        -------
        ndarray, shape (n + 2m, n + 2m)
            ``int_0^h expm(F s) S expm(F^T s) ds``; ``trace(Q @ result)`` is the integral
            of ``w^T Q w``.
        """
        S = symmetric_form("sample_moment", sample_moment, self.n_augmented)
        return _gramian_integral(self.augmented_generator.T, S, self.step_s)


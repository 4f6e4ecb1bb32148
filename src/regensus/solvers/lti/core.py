"""Exact first-order-hold simulation of linear time-invariant systems.

The continuous system ``x' = A x + B u``, ``y = C x + D u`` is driven by an input
sampled on a uniform grid ``t_k = k h`` and interpolated linearly between samples
(first-order hold, FOH): over step ``k``, ``u(t) = u_k + (t - t_k) d_k`` with the slope
``d_k = (u_{k+1} - u_k) / h``. With that input the step map is exact::

    x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 u_{k+1}

where ``Phi``, ``Gamma0`` and ``Gamma1`` come from one matrix exponential of the
augmented generator ``F = [[A, B, 0], [0, 0, I], [0, 0, 0]]`` acting on
``w = [x; u; d]``. No sub-steps are taken, so a stiff pole (e.g. an electrical pole
at -2e5 1/s next to mechanical modes of a few hertz) costs nothing extra.

Propagation runs in compiled code, never a Python loop per sample:

* ``"modal"``: ``A`` is diagonalised (one of each complex-conjugate pair kept), the
  FOH forcing is projected on the modes with one matrix product per chunk and each
  mode's first-order recursion ``z_{k+1} = lambda z_k + f_k`` runs in
  :func:`scipy.signal.lfilter`.
* ``"blocked"``: the plain exact recursion, evaluated block-wise (all blocks advance
  together in a short loop over the position inside a block, then the block start
  states are chained). Used when the eigenvectors are ill-conditioned or ``A`` is
  defective; it gives the same numbers as the modal path to rounding.

The input is processed in chunks with the state carried across, so a long drive never
needs dense copies that are not kept. Energies and mean powers are exact: for a
symmetric ``Q`` on ``w`` the integral over one step is ``w_k^T G w_k`` with
``G = int_0^h expm(F^T s) Q expm(F s) ds`` (Van Loan's block exponential), so the
integral over a run is ``trace(G S)`` with ``S = sum_k w_k w_k^T`` accumulated per chunk.

The module knows nothing about vehicles.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import scipy.linalg
import scipy.signal

from regensus.errors import InputError

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "DEFAULT_CONDITION_LIMIT",
    "METHODS",
    "ModalBasis",
    "DiscreteFOH",
    "IntervalIntegrals",
    "LTIResult",
    "LTISimulator",
    "simulate_lti",
    "output_quadratic_form",
    "reachable_basis",
]

#: Samples processed per chunk: large enough to amortise the per-chunk Python work, small
#: enough to keep the reused temporaries near 12 MB for an 18-state, 8-input model
#: (measured fastest among 2**12 .. 2**16).
DEFAULT_CHUNK_SIZE = 2**14
#: Largest acceptable condition number of the (equilibrated) modal basis.
DEFAULT_CONDITION_LIMIT = 1e6
#: Propagation methods accepted by :meth:`DiscreteFOH.from_continuous`.
METHODS = ("auto", "modal", "blocked")

# Relative residual of the modal reconstruction of Phi above which "auto" falls back.
_MODAL_RESIDUAL_LIMIT = 1e-10
# Block length of the blocked recursion: ~sqrt(chunk) balances its two short loops.
_BLOCK_LENGTH = 256
# A real mode whose multiplier squared is below this needs no recursion (stiff poles).
_NEGLIGIBLE_MULTIPLIER_SQ = 1e-17
# Van Loan sub-step: ||F delta||_1 <= this keeps the block exponential free of the
# huge growing terms expm(-F^T h) would have for a stiff pole; then double up to h.
_VAN_LOAN_NORM = 0.5


# --------------------------------------------------------------------------- checks


def _fmt(value: Any) -> str:
    """Short one-line rendering of a value for an error message."""
    if isinstance(value, np.ndarray) or (isinstance(value, (list, tuple)) and len(value) > 4):
        return f"<{type(value).__name__} of shape {np.shape(value)}>"
    text = " ".join(repr(value).split())
    return text if len(text) <= 60 else text[:57] + "..."


def _matrix(name: str, value: Any, shape: tuple[int | None, int | None],
            rule: str = "to match the other system matrices") -> np.ndarray:
    """Return ``value`` as a finite float 2-D array of the given shape (None = any)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}={_fmt(value)} is not numeric; it must be a real matrix") from exc
    if arr.ndim != 2:
        raise InputError(f"{name} has shape {arr.shape}; it must be a 2-D matrix")
    for axis, want in enumerate(shape):
        if want is not None and arr.shape[axis] != want:
            raise InputError(
                f"{name} has shape {arr.shape}; axis {axis} must have length {want} {rule}"
            )
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise InputError(f"{name}[{bad[0]}, {bad[1]}]={float(arr[bad])!r} is not finite; "
                         f"system matrices must be finite")
    return arr


def _step(step_s: Any) -> float:
    if isinstance(step_s, bool) or not isinstance(step_s, numbers.Real):
        raise InputError(f"step_s={_fmt(step_s)} is not a real number; "
                         f"it must be a finite time step > 0 s")
    value = float(step_s)
    if not math.isfinite(value) or value <= 0.0:
        raise InputError(f"step_s={value!r} is invalid; the time step must be finite and > 0 s")
    return value


def _system(A: Any, B: Any) -> tuple[np.ndarray, np.ndarray]:
    A = _matrix("A", A, (None, None))
    n = A.shape[0]
    if A.shape[1] != n or n == 0:
        raise InputError(f"A has shape {A.shape}; it must be square with at least one state")
    B = _matrix("B", B, (n, None))
    if B.shape[1] == 0:
        raise InputError(f"B has shape {B.shape}; the system needs at least one input column")
    return A, B


def _quadratic_form(name: str, Q: Any, size: int) -> np.ndarray:
    Q = _matrix(f"quadratic form {name!r}", Q, (size, size), "(n + 2m for w = [x; u; d])")
    scale = float(np.max(np.abs(Q))) if Q.size else 0.0
    asym = float(np.max(np.abs(Q - Q.T))) if Q.size else 0.0
    if asym > 1e-12 * scale:
        raise InputError(
            f"quadratic form {name!r} is not symmetric (max |Q - Q^T| = {asym:.3g}); "
            f"it must be symmetric, size n + 2m = {size}"
        )
    return 0.5 * (Q + Q.T)


# ----------------------------------------------------------------- discretisation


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
            :class:`InputError` when ``A`` cannot be diagonalised at all.
        condition_limit : float
            Largest eigenvector condition number accepted by ``"auto"``.

        Returns
        -------
        DiscreteFOH
        """
        A, B = _system(A, B)
        h = _step(step_s)
        if method not in METHODS:
            raise InputError(f"method={method!r} is unknown; it must be one of {METHODS}")
        if not (isinstance(condition_limit, numbers.Real) and condition_limit >= 1.0):
            raise InputError(f"condition_limit={_fmt(condition_limit)} is invalid; it must be >= 1")
        n, m = B.shape
        # Same augmented matrix as scipy.signal.lsim(interp=True): third block is
        # u_{k+1} - u_k (not the slope) so the exponential does not see a 1/h factor.
        M = np.zeros((n + 2 * m, n + 2 * m))
        M[:n, :n] = A * h
        M[:n, n:n + m] = B * h
        M[n:n + m, n + m:] = np.eye(m)
        E = scipy.linalg.expm(M)
        if not np.all(np.isfinite(E)):
            raise InputError(f"expm(A*h) overflows for step_s={h!r}; the system grows too fast "
                             f"for this step (unstable pole times step too large)")
        phi = E[:n, :n].copy()
        g_u = E[:n, n:n + m].copy()
        g_delta = E[:n, n + m:].copy()
        modal, why = _modal_basis(A, phi)
        if modal is None:
            reason = why
        elif modal.condition > condition_limit:
            reason = (f"modal basis condition {modal.condition:.3g} exceeds "
                      f"condition_limit {float(condition_limit):.3g}")
        elif not modal.residual <= _MODAL_RESIDUAL_LIMIT:
            reason = (f"modal reconstruction residual {modal.residual:.3g} exceeds "
                      f"{_MODAL_RESIDUAL_LIMIT:.0e}")
        else:
            reason = ""
        if method == "modal" and modal is None:
            raise InputError(f"method='modal' is impossible: {why}; use 'auto' or 'blocked'")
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
        Q = _quadratic_form("Q", Q, self.n_augmented)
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
        S = _quadratic_form("sample_moment", sample_moment, self.n_augmented)
        return _gramian_integral(self.augmented_generator.T, S, self.step_s)


# ------------------------------------------------------------------- propagation


class _Propagator:
    """Advance the real coordinates ``xi`` (``x = T xi``) over one chunk.

    A chunk of ``L`` steps is described by ``pairs`` of shape (L, 2m): row ``k`` holds
    ``[u_k, u_{k+1}]``, so the forcing of every step is one matrix product.
    """

    def __init__(self, discrete: DiscreteFOH) -> None:
        self.n = n = discrete.n_states
        gammas = np.hstack([discrete.gamma0, discrete.gamma1])
        if discrete.method == "modal":
            modal = discrete.modal
            assert modal is not None
            self.T = modal.basis
            self.Tinv = modal.inverse_basis
            self.nr, self.nc = modal.n_real, modal.n_complex
            self.P = self.Tinv @ gammas
            # lfilter denominators 1 - lambda q^-1, one per kept mode.
            self.lam = modal.multipliers.copy()
            self.lam[: self.nr] = self.lam[: self.nr].real
            self.den = [np.array([1.0, -lam.real]) if j < self.nr else np.array([1.0, -lam])
                        for j, lam in enumerate(self.lam)]
            self.fast = np.abs(self.lam) ** 2 <= _NEGLIGIBLE_MULTIPLIER_SQ
            self.advance = self._advance_modal
        else:
            self.T = np.eye(n)
            self.Tinv = np.eye(n)
            self.P = gammas
            self.phiT = np.ascontiguousarray(discrete.phi.T)
            b = _BLOCK_LENGTH
            powers = np.empty((n, b * n))  # [(Phi^1)^T, (Phi^2)^T, ..., (Phi^b)^T]
            p = np.eye(n)
            for r in range(b):
                p = discrete.phi @ p
                powers[:, r * n:(r + 1) * n] = p.T
            self.powers = powers
            self.phi_block = p  # Phi^b
            self.advance = self._advance_blocked

    def workspace(self, capacity: int, n_inputs: int) -> dict[str, np.ndarray]:
        """Buffers reused by every chunk of one run (fresh large temporaries per chunk
        cost page faults comparable to the arithmetic)."""
        n = self.n
        ws = {"pairs": np.empty((capacity, 2 * n_inputs)), "forcing": np.empty((n, capacity))}
        if self.advance == self._advance_modal:
            ws["complex"] = np.empty(capacity, dtype=complex)
        else:
            b = min(_BLOCK_LENGTH, capacity)
            nb = -(-capacity // b)
            ws["padded"] = np.zeros((nb * b, n))
            ws["partial"] = np.empty((b, nb, n))
            ws["full"] = np.empty((nb, b * n))
        return ws

    def _advance_modal(self, xi0: np.ndarray, pairs: np.ndarray, out: np.ndarray,
                       ws: dict[str, np.ndarray]) -> None:
        """Write states ``xi_1 .. xi_L`` after ``L`` steps from ``xi0`` into ``out`` (n, L)."""
        L = pairs.shape[0]
        f = ws["forcing"][:, :L]
        np.matmul(self.P, pairs.T, out=f)  # rows contiguous for lfilter
        nr, nc = self.nr, self.nc
        lam = self.lam
        for j in range(nr):
            lj = lam[j].real
            if self.fast[j]:
                # |lambda|^2 is below rounding: z_{k+1} = f_k + lambda f_{k-1} is exact.
                out[j, 0] = f[j, 0] + lj * xi0[j]
                np.multiply(f[j, :-1], lj, out=out[j, 1:])
                out[j, 1:] += f[j, 1:]
            else:
                zi = np.array([lj * xi0[j]])
                out[j] = scipy.signal.lfilter(_ONE, self.den[j], f[j], zi=zi)[0]
        if nc:
            fc = ws["complex"][:L]
            for j in range(nc):
                fc.real = f[nr + j]
                fc.imag = f[nr + nc + j]
                zi = np.array([lam[nr + j] * complex(xi0[nr + j], xi0[nr + nc + j])])
                z = scipy.signal.lfilter(_ONE, self.den[nr + j], fc, zi=zi)[0]
                out[nr + j] = z.real
                out[nr + nc + j] = z.imag

    def _advance_blocked(self, xi0: np.ndarray, pairs: np.ndarray, out: np.ndarray,
                         ws: dict[str, np.ndarray]) -> None:
        """Same as the modal path with the plain recursion, block-wise."""
        n = self.n
        L = pairs.shape[0]
        b = min(_BLOCK_LENGTH, L)
        nb = -(-L // b)
        fpad = ws["padded"][: nb * b]
        np.matmul(pairs, self.P.T, out=fpad[:L])
        fpad[L:] = 0.0
        fv = fpad.reshape(nb, b, n).transpose(1, 0, 2)  # (b, nb, n)
        # Zero-start response inside every block, all blocks at once.
        s = ws["partial"][:b, :nb]
        s[0] = fv[0]
        for r in range(1, b):
            np.matmul(s[r - 1], self.phiT, out=s[r])
            s[r] += fv[r]
        # Chain the block start states (nb short steps of length b).
        starts = np.empty((nb, n))
        starts[0] = xi0
        for j in range(1, nb):
            starts[j] = self.phi_block @ starts[j - 1] + s[b - 1, j - 1]
        full = ws["full"][:nb, : b * n]
        np.matmul(starts, self.powers[:, : b * n], out=full)
        x = full.reshape(nb, b, n)
        x += s.transpose(1, 0, 2)
        out[...] = x.reshape(nb * b, n)[:L].T


_ONE = np.ones(1)


# ------------------------------------------------------------------------ results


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
        """Exact ``int w^T Q w dt`` over the interval for any symmetric ``Q``."""
        G = self._discrete.step_quadratic_matrix(Q)
        return float(np.sum(G * self.sample_moment))

    def mean(self, Q: Any) -> float:
        """Time mean of ``w^T Q w`` over the interval."""
        return self.integral(Q) / self.duration_s

    def second_moment(self) -> np.ndarray:
        """Exact ``int w w^T dt`` over the interval, shape (n + 2m, n + 2m)."""
        return self._discrete.second_moment(self.sample_moment)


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
        Q = _quadratic_form("Q", Q, self.initial_vector.size)
        return float(self.initial_vector @ Q @ self.initial_vector)

    def evaluate_final(self, Q: Any) -> float:
        """``w^T Q w`` at the last sample."""
        Q = _quadratic_form("Q", Q, self.final_vector.size)
        return float(self.final_vector @ Q @ self.final_vector)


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
    C = _matrix("C", C, (None, None))
    p, n = C.shape
    if D is None:
        raise InputError("D=None is ambiguous here; pass a (p, m) matrix (zeros if no feedthrough)")
    D = _matrix("D", D, (p, None))
    m = D.shape[1]
    W = np.eye(p) if weight is None else _quadratic_form("weight", weight, p)
    H = np.hstack([C, D, np.zeros((p, m))])
    Q = H.T @ W @ H
    return 0.5 * (Q + Q.T)


# ---------------------------------------------------------------- input streaming


def _check_chunk(chunk: Any, m: int, offset: int, what: str) -> np.ndarray:
    try:
        arr = np.asarray(chunk, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} starting at sample {offset} is not numeric; "
                         f"inputs must be real arrays of shape (samples, {m})") from exc
    if arr.ndim == 1 and m == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] != m:
        raise InputError(f"{what} starting at sample {offset} has shape {arr.shape}; "
                         f"it must be (samples, {m}) to match the {m} columns of B")
    finite = np.isfinite(arr)
    if not finite.all():
        row, col = (int(i) for i in np.argwhere(~finite)[0])
        raise InputError(f"input u[{offset + row}, {col}]={float(arr[row, col])!r} is not finite; "
                         f"inputs must be finite")
    return arr


def _rechunk(pieces: Iterator[np.ndarray], chunk_size: int) -> Iterator[np.ndarray]:
    """Coalesce/split validated pieces into chunks of ``chunk_size`` rows (last shorter)."""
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


def _input_source(
    u: Any, m: int, n_samples: int | None, chunk_size: int
) -> tuple[Iterator[np.ndarray], int | None]:
    """Return (iterator of validated (L, m) chunks, total samples or None if unknown)."""
    if callable(u) and not isinstance(u, np.ndarray):
        if n_samples is None:
            raise InputError("n_samples=None with a callable input; pass n_samples, the number "
                             "of samples u(start, stop) can produce")
        total = _sample_count(n_samples)

        def pieces() -> Iterator[np.ndarray]:
            for start in range(0, total, chunk_size):
                stop = min(start + chunk_size, total)
                arr = _check_chunk(u(start, stop), m, start, "input chunk u(start, stop)")
                if arr.shape[0] != stop - start:
                    raise InputError(
                        f"input chunk u({start}, {stop}) has {arr.shape[0]} rows; "
                        f"it must have stop - start = {stop - start}"
                    )
                yield arr
        return pieces(), total
    if isinstance(u, (np.ndarray, list, tuple)):
        try:
            arr = np.asarray(u, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InputError(f"u={_fmt(u)} is not a numeric array; "
                             f"it must have shape (N, {m})") from exc
        if arr.ndim == 1 and m == 1:
            arr = arr[:, None]
        if arr.ndim != 2 or arr.shape[1] != m:
            raise InputError(f"u has shape {arr.shape}; it must be (N, {m}) to match the "
                             f"{m} columns of B")
        if n_samples is not None and _sample_count(n_samples) != arr.shape[0]:
            raise InputError(f"n_samples={n_samples} but u has {arr.shape[0]} rows; "
                             f"they must be equal (or leave n_samples=None)")

        def slices() -> Iterator[np.ndarray]:
            for start in range(0, arr.shape[0], chunk_size):
                yield _check_chunk(arr[start:start + chunk_size], m, start, "input u")
        return slices(), arr.shape[0]
    if isinstance(u, Iterable) and not isinstance(u, (str, bytes)):
        iterator = iter(u)

        def pieces() -> Iterator[np.ndarray]:
            offset = 0
            for piece in iterator:
                arr = _check_chunk(piece, m, offset, "input chunk")
                offset += arr.shape[0]
                if arr.shape[0]:
                    yield arr
        total = None if n_samples is None else _sample_count(n_samples)
        return _rechunk(pieces(), chunk_size), total
    raise InputError(f"u={_fmt(u)} is not an array, an iterable of chunks or a callable "
                     f"u(start, stop); inputs must be one of these")


def _sample_count(n_samples: Any) -> int:
    if isinstance(n_samples, bool) or not isinstance(n_samples, numbers.Integral):
        raise InputError(f"n_samples={_fmt(n_samples)} is not an integer; it must be >= 2")
    if n_samples < 2:
        raise InputError(f"n_samples={n_samples} is too small; "
                         f"at least 2 samples (one step) are needed")
    return int(n_samples)


# ---------------------------------------------------------- moment accumulation


class _Moments:
    """Per-segment ``sum w w^T`` (segments cut at every interval bound) and samples."""

    def __init__(self, n: int, m: int, bounds: list[int], capture: list[int]) -> None:
        self.cuts = np.array(sorted(set(bounds) | {0}), dtype=np.int64)
        size = n + 2 * m
        self.S = np.zeros((self.cuts.size, size, size))
        self.capture = np.array(sorted(set(capture)), dtype=np.int64)
        self.samples: dict[int, list[Any]] = {}

    def add(self, k0: int, omega: np.ndarray) -> None:
        """Accumulate steps ``k0 .. k0 + L - 1``; ``omega`` is (size, L)."""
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

    def record(self, j: int, L: int, x_of: Callable[[int], np.ndarray], pairs: np.ndarray,
               du: np.ndarray) -> None:
        """Capture ``x, u, d_left, d_right`` at requested samples in ``[j, j + L]``.

        ``pairs`` rows are ``[u_k, u_{k+1}]`` and ``du`` rows ``d_k`` for steps
        ``k = j .. j + L - 1``; ``x_of(o)`` is the state at sample ``j + o``.
        """
        m = pairs.shape[1] // 2
        lo = int(np.searchsorted(self.capture, j, side="left"))
        hi = int(np.searchsorted(self.capture, j + L, side="right"))
        for c in self.capture[lo:hi]:
            c = int(c)
            rec = self.samples.get(c)
            if rec is None:
                u_c = pairs[c - j, :m] if c - j < L else pairs[L - 1, m:]
                rec = [x_of(c - j), u_c.copy(), None, None]
                self.samples[c] = rec
            if c - j - 1 >= 0 and rec[2] is None:
                rec[2] = du[c - j - 1].copy()
            if c - j < L:
                rec[3] = du[c - j].copy()

    def interval_moment(self, start: int, stop: int | None) -> np.ndarray:
        """Sum of the segments from ``start`` to ``stop`` (None: to the end)."""
        i0 = int(np.searchsorted(self.cuts, start))
        i1 = self.cuts.size if stop is None else int(np.searchsorted(self.cuts, stop))
        return self.S[i0:i1].sum(axis=0)


# ----------------------------------------------------------------------- simulator


def _named_forms(quadratic_forms: Any, size: int) -> dict[str, np.ndarray]:
    if quadratic_forms is None:
        return {}
    if not isinstance(quadratic_forms, Mapping):
        raise InputError(f"quadratic_forms={_fmt(quadratic_forms)} is not a mapping; it must map "
                         f"names to symmetric ({size}, {size}) matrices")
    forms = {}
    for name, Q in quadratic_forms.items():
        if not isinstance(name, str):
            raise InputError(f"quadratic form name {name!r} is not a string; names must be str")
        forms[name] = _quadratic_form(name, Q, size)
    return forms


def _index(name: str, value: Any, allow_none: bool = False) -> int | None:
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise InputError(f"{name}={_fmt(value)} is invalid; it must be a sample index >= 0")
    return int(value)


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
        self.C = _matrix("C", C, (None, n))
        p = self.C.shape[0]
        self.D = np.zeros((p, m)) if D is None else _matrix("D", D, (p, m))
        self._prop = _Propagator(self.discrete)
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
            raise InputError(f"chunk_size={_fmt(chunk_size)} is invalid; "
                             f"it must be an integer >= 1")
        chunk_size = int(chunk_size)
        if x0 is None:
            x0 = np.zeros(n)
        else:
            try:
                x0 = np.array(x0, dtype=float)
            except (TypeError, ValueError) as exc:
                raise InputError(f"x0={_fmt(x0)} is not numeric; "
                                 f"it must be {n} real numbers") from exc
            if x0.ndim not in (1, 2) or x0.size != n or (x0.ndim == 2 and 1 not in x0.shape):
                raise InputError(f"x0 has shape {x0.shape}; "
                                 f"the initial state must have {n} entries")
            x0 = x0.reshape(n)
            if not np.all(np.isfinite(x0)):
                raise InputError(f"x0={_fmt(x0.tolist())} is not finite; "
                                 f"the initial state must be finite")
        forms = _named_forms(quadratic_forms, disc.n_augmented)
        start0 = _index("integrate_from_index", integrate_from_index)
        win_list: list[tuple[int, int | None]] = []
        if windows is not None:
            for item in windows:
                try:
                    a, b = item
                except (TypeError, ValueError) as exc:
                    raise InputError(f"window {_fmt(item)} is not a (start, stop) pair of sample "
                                     f"indices") from exc
                a = _index("window start", a)
                b = _index("window stop", b, allow_none=True)
                if b is not None and b <= a:
                    raise InputError(f"window ({a}, {b}) is empty; stop must be > start")
                win_list.append((a, b))
        moments_on = quadratic_forms is not None or windows is not None

        source, total = _input_source(u, m, n_samples, chunk_size)
        if total is not None:
            if total < 2:
                _too_few(total)
            self._check_bounds(start0, win_list, total)

        moments = None
        if moments_on:
            bounds = [start0] + [a for a, _ in win_list] + [b for _, b in win_list if b is not None]
            moments = _Moments(n, m, bounds, bounds)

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

        if count < 2:
            _too_few(count)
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
                results.append(self._interval(a, stop, S, forms, moments))
            interval = results.pop(0)

        def evaluate(vec: np.ndarray) -> Mapping[str, float]:
            return _readonly({k: float(vec @ Q @ vec) for k, Q in forms.items()})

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
            initial_values=evaluate(initial_vector),
            final_values=evaluate(final_vector),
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

    def _interval(self, a: int, b: int, S: np.ndarray, forms: Mapping[str, np.ndarray],
                  moments: _Moments) -> IntervalIntegrals:
        disc = self.discrete
        h = disc.step_s
        duration = (b - a) * h
        integrals = {k: float(np.sum(disc.step_quadratic_matrix(Q) * S)) for k, Q in forms.items()}
        start_rec = moments.samples[a]
        stop_rec = moments.samples[b]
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
            start_values=_readonly({k: float(start_vec @ Q @ start_vec) for k, Q in forms.items()}),
            stop_values=_readonly({k: float(stop_vec @ Q @ stop_vec) for k, Q in forms.items()}),
            _discrete=disc,
        )


def _too_few(count: int) -> None:
    raise InputError(f"input has {count} sample(s); at least 2 samples (one step) are needed")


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


def reachable_basis(A: Any, B: Any, rtol: float = 1e-7, cluster_rtol: float = 1e-3) -> np.ndarray | None:
    """Orthonormal basis of the part of the state space the inputs can reach.

    From rest, ``x(t)`` stays in the span of the eigenvectors of ``A`` whose modes the
    inputs excite (``V^-1 B`` non-zero); simulating ``U^T A U``, ``U^T B`` on that
    subspace gives the trajectory ``x = U x_r`` with fewer states. Eigenvalues closer than
    `cluster_rtol` (relative) are taken together, since their computed eigenvectors mix
    freely: within such a cluster only the directions the inputs reach (an SVD of the
    cluster's input coupling) are kept. A direction counts as reached when its coupling,
    scaled by the eigenvectors' length, exceeds `rtol` times the largest.

    Returns
    -------
    ndarray (n, r) or None
        ``U`` with ``r < n`` orthonormal columns, or None when every mode is reachable, ``A``
        is ill-conditioned, or the subspace fails the invariance check.
    """
    A = _matrix("A", A, (None, None))
    n = A.shape[0]
    B = _matrix("B", B, (n, None))
    lam, V = scipy.linalg.eig(A)
    if np.linalg.cond(V) > DEFAULT_CONDITION_LIMIT:
        return None
    V = V / np.linalg.norm(V, axis=0)
    W = np.linalg.solve(V, B.astype(complex))
    order = np.argsort(lam.real + 1e-3 * lam.imag)
    clusters, current = [], [order[0]]
    for k in order[1:]:
        if abs(lam[k] - lam[current[-1]]) <= cluster_rtol * max(abs(lam[k]), 1e-300):
            current.append(k)
        else:
            clusters.append(current)
            current = [k]
    clusters.append(current)
    pieces, strengths = [], []
    for members in clusters:
        Uw, sw, _ = np.linalg.svd(W[members], full_matrices=False)
        for j, value in enumerate(sw):
            pieces.append(V[:, members] @ Uw[:, j])
            strengths.append(value)
    strengths = np.asarray(strengths)
    if strengths.max() == 0:
        return None
    kept = [p for p, v in zip(pieces, strengths) if v > rtol * strengths.max()]
    r = len(kept)
    if r >= n:
        return None
    stacked = np.column_stack([np.column_stack([p.real for p in kept]),
                               np.column_stack([p.imag for p in kept])])
    U_full, sv, _ = np.linalg.svd(stacked, full_matrices=False)
    U = U_full[:, :r]
    # The subspace must be invariant and hold B, to the accuracy of the computed
    # eigenvectors (about eps ||A|| / gap for close mechanical modes next to a stiff pole).
    Ar = U.T @ A @ U
    scale_a = max(np.linalg.norm(A), np.finfo(float).tiny)
    scale_b = max(np.linalg.norm(B), np.finfo(float).tiny)
    if (np.linalg.norm(A @ U - U @ Ar) > rtol * scale_a
            or np.linalg.norm(B - U @ (U.T @ B)) > rtol * scale_b):
        return None
    return U

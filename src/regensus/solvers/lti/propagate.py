"""Propagation of the exact FOH step map over a chunk of samples.

There is no compiled code of this package's own: the work is done by NumPy matrix
products and SciPy's filter. Two paths give the same numbers to rounding:

* ``"modal"``: ``A`` is diagonalised (one of each complex-conjugate pair kept), the FOH
  forcing is projected on the modes with one matrix product per chunk and each mode's
  first-order recursion ``z_{k+1} = lambda z_k + f_k`` runs in :func:`scipy.signal.lfilter`.
* ``"blocked"``: the plain exact recursion, evaluated block-wise (all blocks advance
  together in a short loop over the position inside a block, then the block start states
  are chained), a Python loop over NumPy products. Used when the eigenvectors are
  ill-conditioned or ``A`` is defective.
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from regensus.solvers.lti.discretize import DiscreteFOH

__all__ = ["Propagator"]

# Block length of the blocked recursion: ~sqrt(chunk) balances its two short loops.
_BLOCK_LENGTH = 256
# A real mode whose multiplier squared is below this needs no recursion (stiff poles).
_NEGLIGIBLE_MULTIPLIER_SQ = 1e-17
# Numerator of every modal lfilter: z_{k+1} = lambda z_k + f_k.
_ONE = np.ones(1)


class Propagator:
    """Advance the real coordinates ``xi`` (``x = T xi``) over one chunk.

    A chunk of ``L`` steps is described by ``pairs`` of shape (L, 2m): row ``k`` holds
    ``[u_k, u_{k+1}]``, so the forcing of every step is one matrix product. Call
    ``advance(xi0, pairs, out, workspace)`` to write ``xi_1 .. xi_L`` into ``out`` (n, L).

    Parameters
    ----------
    discrete : DiscreteFOH
        The discretization; its :attr:`~DiscreteFOH.method` selects the path.

    Attributes
    ----------
    T, Tinv : ndarray, shape (n, n)
        ``x = T xi`` and ``xi = Tinv x`` (the modal basis, or the identity when blocked).
    advance : callable
        ``advance(xi0, pairs, out, workspace)`` of the chosen path.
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
        """Buffers reused by every chunk of one run.

        Fresh large temporaries per chunk cost page faults comparable to the arithmetic.

        Parameters
        ----------
        capacity : int
            Largest chunk (steps) the buffers must hold.
        n_inputs : int
            Number of inputs ``m``.

        Returns
        -------
        dict of str to ndarray
            ``"pairs"`` (capacity, 2m) for the caller to fill, and the path's scratch buffers.
        """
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


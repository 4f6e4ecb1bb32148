"""Model reduction: the part of the state space the inputs can reach."""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from regensus.solvers.lti.discretize import DEFAULT_CONDITION_LIMIT
from regensus.solvers.lti.validate import system_matrices

__all__ = ["reachable_basis"]


def reachable_basis(A: Any, B: Any, rtol: float = 1e-7, cluster_rtol: float = 1e-3) -> np.ndarray | None:
    """Orthonormal basis of the part of the state space the inputs can reach.

    From rest, ``x(t)`` stays in the span of the eigenvectors of ``A`` whose modes the
    inputs excite (``V^-1 B`` non-zero); simulating ``U^T A U``, ``U^T B`` on that
    subspace gives the trajectory ``x = U x_r`` with fewer states. Eigenvalues closer than
    `cluster_rtol` (relative) are taken together, since their computed eigenvectors mix
    freely: within such a cluster only the directions the inputs reach (an SVD of the
    cluster's input coupling) are kept. A direction counts as reached when its coupling,
    scaled by the eigenvectors' length, exceeds `rtol` times the largest.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix, 1/s.
    B : array_like, shape (n, m)
        Input matrix.
    rtol : float, optional
        Relative coupling below which a direction counts as unreached, and relative
        tolerance of the invariance check (each row of ``A U - U U^T A U`` against that
        row of ``A``); default 1e-7.
    cluster_rtol : float, optional
        Relative distance below which eigenvalues are taken together; default 1e-3.

    Returns
    -------
    ndarray (n, r) or None
        ``U`` with ``r < n`` orthonormal columns, or None when every mode is reachable, ``A``
        is ill-conditioned, or the subspace fails the invariance check.
    """
    A, B = system_matrices(A, B)
    n = A.shape[0]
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
    # The residual is judged row by row against that row of A: a global norm is set by the
    # electrical pole (~1e5 1/s) and would pass a residual that is large in the mechanical
    # rows (~1e2 1/s), as it did for a sideways COG offset.
    Ar = U.T @ A @ U
    scale_a = max(np.linalg.norm(A), np.finfo(float).tiny)
    row_scale = np.maximum(np.linalg.norm(A, axis=1), np.finfo(float).eps * scale_a)
    scale_b = max(np.linalg.norm(B), np.finfo(float).tiny)
    if (np.any(np.linalg.norm(A @ U - U @ Ar, axis=1) > rtol * row_scale)
            or np.linalg.norm(B - U @ (U.T @ B)) > rtol * scale_b):
        return None
    return U

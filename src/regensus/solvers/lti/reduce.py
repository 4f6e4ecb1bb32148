"""Model reduction: the part of the state space the inputs can reach."""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg

from regensus.solvers.lti.discretize import DEFAULT_CONDITION_LIMIT
from regensus.solvers.lti.validate import system_matrices

__all__ = ["reachable_basis"]


def reachable_basis(A: Any, B: Any, rtol: float = 1e-10, cluster_rtol: float = 1e-3,
                    residual_rtol: float = 1e-9) -> np.ndarray | None:
    """Orthonormal basis of the part of the state space the inputs can reach.

    From rest, ``x(t)`` stays in the span of the eigenvectors of ``A`` whose modes the
    inputs excite (``V^-1 B`` non-zero); simulating ``U^T A U``, ``U^T B`` on that
    subspace gives the trajectory ``x = U x_r`` with fewer states. Eigenvalues closer than
    `cluster_rtol` (relative) are taken together, since their computed eigenvectors mix
    freely: within such a cluster the directions kept are those the inputs reach through
    the cluster's own dynamics, the Krylov space of its eigenvalues' spread
    ``[W, D W, D^2 W, ...]`` (``W`` its input coupling, ``D`` the eigenvalues minus their
    mean over that mean, :func:`_cluster_reach`). Keeping only the directions of ``W`` itself (its rank) would treat
    distinct eigenvalues as one and drop directions they reach: four coil poles 1e-8 apart
    fed by two inputs reach three directions, not two. A direction counts as reached when
    its coupling, scaled by the eigenvectors' length, exceeds `rtol` times the largest.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix, 1/s.
    B : array_like, shape (n, m)
        Input matrix.
    rtol : float, optional
        Relative coupling below which a direction counts as unreached; default 1e-10.
    cluster_rtol : float, optional
        Relative distance below which eigenvalues are taken together; default 1e-3.
    residual_rtol : float, optional
        Relative tolerance of the subspace check: each row of ``A U - U U^T A U`` against
        that row of ``A``, and ``B - U U^T B`` against ``B``; default 1e-9. The reduced run
        differs from the full one by about 1e-2 of the residual in relative power (seen over
        random vehicles), so 1e-9 keeps it near 1e-11; a subspace the eigenvectors cannot
        give that accurately (about 1 vehicle in 6 over the tests' parameter space) is not
        used, and the run is simulated in full.

    Returns
    -------
    ndarray (n, r) or None
        ``U`` with ``r < n`` orthonormal columns, or None when every mode is reachable, ``A``
        is ill-conditioned, or the subspace fails the check.
    """
    A, B = system_matrices(A, B)
    n = A.shape[0]
    lam, V = scipy.linalg.eig(A)
    if np.linalg.cond(V) > DEFAULT_CONDITION_LIMIT:
        return None
    V = V / np.linalg.norm(V, axis=0)
    W = np.linalg.solve(V, B.astype(complex))
    pieces, strengths = [], []
    for members in _clusters(lam, cluster_rtol):
        directions, reach = _cluster_reach(lam[members], W[members])
        for j, value in enumerate(reach):
            pieces.append(V[:, members] @ directions[:, j])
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
    U = np.linalg.svd(stacked, full_matrices=False)[0][:, :r]
    return U if _holds(A, B, U, residual_rtol) else None


def _clusters(lam: np.ndarray, cluster_rtol: float) -> list:
    """Indices of the eigenvalues in groups of neighbours closer than `cluster_rtol` (relative)."""
    order = np.argsort(lam.real + 1e-3 * lam.imag)
    clusters, current = [], [order[0]]
    for k in order[1:]:
        if abs(lam[k] - lam[current[-1]]) <= cluster_rtol * max(abs(lam[k]), 1e-300):
            current.append(k)
        else:
            clusters.append(current)
            current = [k]
    clusters.append(current)
    return clusters


def _cluster_reach(lam: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal directions (columns, in the cluster's eigenvector coordinates) and strengths.

    The response of the cluster's modes is ``sum_k exp(lam_k t) W_k u``; with
    ``lam_k = mu (1 + d_k)`` it expands in ``d^j W``, so the directions reached are those of
    ``[W, D W, ..., D^(m-1) W]``, each with the strength (singular value) it is reached by.
    For one eigenvalue this is ``W`` itself.
    """
    mu = lam.mean()
    d = (lam - mu) / max(abs(mu), 1e-300)
    krylov = np.column_stack([(d[:, None] ** j) * W for j in range(len(lam))])
    directions, reach, _ = np.linalg.svd(krylov, full_matrices=False)
    return directions, reach


def _holds(A: np.ndarray, B: np.ndarray, U: np.ndarray, residual_rtol: float) -> bool:
    """Whether span(U) is invariant under A and holds B, to `residual_rtol` row by row.

    Each row of the residual is judged against that row of A: a global norm is set by the
    electrical pole (~1e5 1/s) and would pass a residual that is large in the mechanical
    rows (~1e2 1/s), as it did for a sideways COG offset.
    """
    scale_a = max(np.linalg.norm(A), np.finfo(float).tiny)
    row_scale = np.maximum(np.linalg.norm(A, axis=1), np.finfo(float).eps * scale_a)
    scale_b = max(np.linalg.norm(B), np.finfo(float).tiny)
    residual = np.linalg.norm(A @ U - U @ (U.T @ A @ U), axis=1)
    return bool(np.all(residual <= residual_rtol * row_scale)
                and np.linalg.norm(B - U @ (U.T @ B)) <= residual_rtol * scale_b)

"""Modal analysis: natural frequencies and damping ratios of a suspension model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eig, eigh

from regensus.model.assembly import SuspensionModel

__all__ = ["Mode", "ModalAnalysis", "modal_analysis"]


@dataclass(frozen=True)
class Mode:
    """One mode of the damped, coupled system (a complex pole pair or a real pole).

    Attributes
    ----------
    natural_frequency_hz : float
        |lambda| / (2 pi) for the pole lambda [Hz].
    damped_frequency_hz : float
        |Im lambda| / (2 pi) [Hz]; 0 for a real pole.
    damping_ratio : float
        -Re lambda / |lambda|.
    dominant_dof : str
        The generalized coordinate (or ``current``) holding most of the mode's energy
        (kinetic, with the mass matrix, or magnetic, 1/2 L I^2).
    oscillatory : bool
        True for a complex pair.
    """

    natural_frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    dominant_dof: str
    oscillatory: bool


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of a model, oscillatory pairs first by frequency, then real poles.

    Attributes
    ----------
    model_name : str
        The model analysed ("quarter", "half" or "full").
    modes : tuple of Mode
        From the eigenvalues of the full state matrix (damping, inerter and circuit
        included).
    undamped_frequencies_hz : ndarray
        Of the conservative system K v = w^2 M v (no dampers, no circuit).
    """

    model_name: str
    modes: tuple
    undamped_frequencies_hz: np.ndarray

    @property
    def oscillatory_modes(self) -> tuple:
        return tuple(m for m in self.modes if m.oscillatory)


def modal_analysis(model: SuspensionModel) -> ModalAnalysis:
    """Natural frequencies and damping ratios of `model`.

    Parameters
    ----------
    model : SuspensionModel
        The assembled model.

    Returns
    -------
    ModalAnalysis
    """
    ss = model.state_space
    values, vectors = eig(ss.A)
    n = model.n_dofs
    M = model.mass_matrix
    L = model.harvester.coil_inductance_h
    labels = model.dof_names + ("current",)
    modes = []
    for k, lam in enumerate(values):
        if lam.imag < 0 and abs(lam.imag) > 1e-9 * abs(lam):
            continue  # keep one of each conjugate pair
        v = vectors[:, k]
        velocity = v[n:2 * n]
        kinetic = 0.5 * np.real(np.conj(velocity) * (M @ velocity))
        energies = np.append(np.maximum(kinetic, 0.0), 0.5 * L * np.sum(np.abs(v[2 * n:]) ** 2))
        # Kinetic energy per coordinate uses the diagonal share; couplings split evenly.
        dominant = labels[int(np.argmax(energies))]
        oscillatory = abs(lam.imag) > 1e-9 * abs(lam)
        modes.append(Mode(
            natural_frequency_hz=float(abs(lam) / (2 * np.pi)),
            damped_frequency_hz=float(abs(lam.imag) / (2 * np.pi)),
            damping_ratio=float(-lam.real / abs(lam)),
            dominant_dof=dominant,
            oscillatory=bool(oscillatory),
        ))
    modes.sort(key=lambda m: (not m.oscillatory, m.natural_frequency_hz))
    omega2 = eigh(model.stiffness_matrix, M, eigvals_only=True)
    return ModalAnalysis(model.name, tuple(modes), np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi))

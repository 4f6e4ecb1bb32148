"""Energy forms of a suspension model: stored energy, dissipation, harvested power, road work.

Every energy and power of the model is a quadratic form of the extended vector

    w = [x; u; u'],   x = [q; q'; I],   u = [y; y'],

the state (generalized coordinates q, their rates, the coil currents I), the input (road
displacement y and road rate y' under each wheel) and the input's time derivative. The
derivative is needed because the tyre spring does work k_t (y - E q) dy/dt, and the rate
input y' of the tyre damper need not be dy/dt of a sampled road (the time-domain solver
takes dy/dt as the slope of the piecewise-linear y it sees). With the energies of
Eqs. (5), (7), (9) of the paper (see :mod:`regensus.model.assembly`):

    stored energy  1/2 q'^T M q' + 1/2 k_s |S q|^2 + 1/2 k_t |E q - y|^2 + 1/2 L_e |I|^2
    road work      sum_i k_t (y_i - w_i) dy_i/dt + c_t (y'_i - w'_i) y'_i
                 = tyre damping + shock damping + loss damping + coil resistance
                   + harvested + d(stored energy)/dt

with the powers (each twice its Rayleigh dissipation function)

    tyre damping     c_t |y' - E q'|^2        shock damping    c_s |S q'|^2
    loss damping     c_L |S q'|^2             coil resistance  R |I|^2
    harvested        R_e |I|^2 (per RSA).

Each power is a :class:`PowerTerm`, a sum of products of two rates, so the same definition
gives the time-domain quadratic form (:meth:`PowerTerm.form`) and the mean over a period of
a harmonic response (:meth:`PowerTerm.harmonic_mean`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from regensus.model.assembly import SuspensionModel

__all__ = [
    "DISSIPATION_TERMS",
    "PowerTerm",
    "ExtendedLayout",
    "dissipation_terms",
    "harvested_power_terms",
    "road_power_term",
    "kinetic_energy_form",
    "potential_energy_form",
    "magnetic_energy_form",
    "stored_energy_form",
    "energy_forms",
]

#: Names of the dissipation terms, in the order of the energy account.
DISSIPATION_TERMS = ("tyre_damping", "shock_damping", "loss_damping", "coil_resistance")


@dataclass(frozen=True)
class ExtendedLayout:
    """Where each quantity sits in the extended vector ``w = [x; u; u']`` of a model.

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Attributes
    ----------
    size : int
        Length of ``w``: ``n_states + 4 n_corners``.
    q, q_rate : ndarray of int
        Generalized coordinates [m, rad] and their rates.
    current : ndarray of int
        Coil currents [A], one per corner.
    road, road_rate : ndarray of int
        Road displacement [m] and road rate input [m/s] under each wheel.
    road_slope : ndarray of int
        Time derivative of the road displacement [m/s].
    road_rate_slope : ndarray of int
        Time derivative of the road rate input [m/s^2] (enters no energy).
    """

    model: SuspensionModel

    @property
    def size(self) -> int:
        """Length of ``w``."""
        return self.model.n_states + 4 * self.model.n_corners

    @property
    def q(self) -> np.ndarray:
        """Positions of the generalized coordinates."""
        return np.arange(self.model.n_dofs)

    @property
    def q_rate(self) -> np.ndarray:
        """Positions of their rates."""
        return self.model.n_dofs + np.arange(self.model.n_dofs)

    @property
    def current(self) -> np.ndarray:
        """Positions of the coil currents."""
        return 2 * self.model.n_dofs + np.arange(self.model.n_corners)

    @property
    def road(self) -> np.ndarray:
        """Positions of the road displacements."""
        return self.model.n_states + np.arange(self.model.n_corners)

    @property
    def road_rate(self) -> np.ndarray:
        """Positions of the road rate inputs."""
        return self.road + self.model.n_corners

    @property
    def road_slope(self) -> np.ndarray:
        """Positions of the time derivatives of the road displacements."""
        return self.road + 2 * self.model.n_corners

    @property
    def road_rate_slope(self) -> np.ndarray:
        """Positions of the time derivatives of the road rate inputs (in no energy)."""
        return self.road + 3 * self.model.n_corners

    def row(self, indices, values) -> np.ndarray:
        """A linear function of ``w`` as a row: ``row @ w = sum values[k] * w[indices[k]]``.

        Parameters
        ----------
        indices : array_like of int
            Positions in ``w``.
        values : array_like of float
            Their weights (repeated positions add up).

        Returns
        -------
        ndarray, shape (size,)
        """
        v = np.zeros(self.size)
        np.add.at(v, indices, values)
        return v

    def block_form(self, indices, block) -> np.ndarray:
        """A form on ``w`` that is `block` on the entries `indices` and zero elsewhere.

        Parameters
        ----------
        indices : array_like of int
            Positions in ``w`` (e.g. ``q_rate``), one per row and column of `block`.
        block : array_like, shape (len(indices), len(indices))
            The form on those entries.

        Returns
        -------
        ndarray, shape (size, size)
        """
        Q = np.zeros((self.size, self.size))
        Q[np.ix_(indices, indices)] += block
        return Q

    def unit(self, index: int) -> np.ndarray:
        """The row picking one entry of ``w``.

        Parameters
        ----------
        index : int
            Position in ``w`` (e.g. ``current[i]``).

        Returns
        -------
        ndarray, shape (size,)
        """
        return self.row([index], [1.0])

    def stroke_rate(self, corner: int) -> np.ndarray:
        """Row of the stroke rate ``S_i q'`` of a corner [m/s].

        Parameters
        ----------
        corner : int
            Corner index.

        Returns
        -------
        ndarray, shape (size,)
        """
        return self.row(self.q_rate, self.model.stroke_matrix[corner])

    def tyre_deflection(self, corner: int) -> np.ndarray:
        """Row of the tyre deflection ``y_i - E_i q`` of a corner [m].

        Parameters
        ----------
        corner : int
            Corner index.

        Returns
        -------
        ndarray, shape (size,)
        """
        return self.row(np.r_[self.road[corner], self.q], np.r_[1.0, -self.model.wheel_matrix[corner]])

    def tyre_deflection_rate(self, corner: int) -> np.ndarray:
        """Row of ``y'_i - E_i q'``, the rate input minus the wheel rate of a corner [m/s].

        Parameters
        ----------
        corner : int
            Corner index.

        Returns
        -------
        ndarray, shape (size,)
        """
        return self.row(np.r_[self.road_rate[corner], self.q_rate],
                        np.r_[1.0, -self.model.wheel_matrix[corner]])


@dataclass(frozen=True)
class PowerTerm:
    """A power that is a sum of products of two rates: ``sum_k c_k (a_k . w) (b_k . w)`` [W].

    Attributes
    ----------
    name : str
        What the power is ("tyre_damping", "harvested_FL", ...).
    coefficients : ndarray, shape (K,)
        ``c_k``: a damping [N s/m], a resistance [ohm], a stiffness [N/m].
    left, right : ndarray, shape (K, size)
        Rows ``a_k`` and ``b_k`` on ``w = [x; u; u']`` (equal for a dissipation
        ``c_k (a_k . w)^2``).
    """

    name: str
    coefficients: np.ndarray
    left: np.ndarray
    right: np.ndarray

    def form(self) -> np.ndarray:
        """Symmetric ``Q`` with ``w^T Q w`` equal to the power.

        Returns
        -------
        ndarray, shape (size, size)
        """
        size = self.left.shape[1]
        Q = np.zeros((size, size))
        for c, a, b in zip(self.coefficients, self.left, self.right):
            Q += c * _symmetric_outer(a, b)
        return Q

    def harmonic_mean(self, amplitudes: np.ndarray) -> np.ndarray:
        """Mean of the power over a period when ``w(t) = Re(W e^{i omega t})``.

        Parameters
        ----------
        amplitudes : ndarray, complex, shape (nf, size)
            Complex amplitude ``W`` of ``w`` at each of ``nf`` frequencies (its ``u'`` part
            ``i omega`` times the ``u`` part).

        Returns
        -------
        ndarray, shape (nf,)
            ``1/2 sum_k c_k Re((a_k . W) conj(b_k . W))`` [W].
        """
        a = amplitudes @ self.left.T
        b = amplitudes @ self.right.T
        return 0.5 * (np.real(a * np.conj(b)) * self.coefficients).sum(axis=1)


def _symmetric_outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return 0.5 * (np.outer(a, b) + np.outer(b, a))


def _dissipation(name: str, coefficients, rows: list[np.ndarray]) -> PowerTerm:
    rows = np.array(rows)
    return PowerTerm(name, np.asarray(coefficients, dtype=float), rows, rows)


def dissipation_terms(model: SuspensionModel) -> dict[str, PowerTerm]:
    """The dissipated powers of `model`, by name (:data:`DISSIPATION_TERMS`).

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    dict of str to PowerTerm
        ``tyre_damping`` (c_t |y' - E q'|^2), ``shock_damping`` (c_s |S q'|^2),
        ``loss_damping`` (c_L |S q'|^2) and ``coil_resistance`` (R |I|^2), each summed over
        the corners [W].
    """
    at = ExtendedLayout(model)
    nc = model.n_corners
    stroke_rate = [at.stroke_rate(i) for i in range(nc)]
    relative_rate = [at.tyre_deflection_rate(i) for i in range(nc)]
    current = [at.unit(at.current[i]) for i in range(nc)]
    coil = np.full(nc, model.harvester.coil_resistance_ohm)
    return {
        "tyre_damping": _dissipation("tyre_damping", model.tyre_damping, relative_rate),
        "shock_damping": _dissipation("shock_damping", model.shock_damping, stroke_rate),
        "loss_damping": _dissipation("loss_damping", model.loss_damping, stroke_rate),
        "coil_resistance": _dissipation("coil_resistance", coil, current),
    }


def harvested_power_terms(model: SuspensionModel) -> dict[str, PowerTerm]:
    """The power harvested in each RSA's load, ``R_e I_i^2`` [W], by corner name.

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    dict of str to PowerTerm
        Named ``harvested_<corner>``, keyed by the corner name.
    """
    at = ExtendedLayout(model)
    load = model.harvester.load_resistance_ohm
    return {c: _dissipation(f"harvested_{c}", [load], [at.unit(at.current[i])])
            for i, c in enumerate(model.corner_names)}


def road_power_term(model: SuspensionModel) -> PowerTerm:
    """The power the road puts in through the tyres [W].

    ``sum_i k_t (y_i - w_i) dy_i/dt + c_t (y'_i - w'_i) y'_i``: the tyre force on the road
    times the road's velocity, the spring part with the true derivative of the displacement
    input and the damper part with the rate input (see the module docstring).

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    PowerTerm
        Named ``road_work``.
    """
    at = ExtendedLayout(model)
    coefficients, left, right = [], [], []
    for i in range(model.n_corners):
        # Per corner the spring part, then the damper part (the order of the sums of form()).
        coefficients += [model.tyre_stiffness[i], model.tyre_damping[i]]
        left += [at.tyre_deflection(i), at.tyre_deflection_rate(i)]
        right += [at.unit(at.road_slope[i]), at.unit(at.road_rate[i])]
    return PowerTerm("road_work", np.array(coefficients), np.array(left), np.array(right))


def kinetic_energy_form(model: SuspensionModel) -> np.ndarray:
    """``1/2 q'^T M q'``: body, wheels and inerters [J], as a form on ``w``.

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    ndarray, shape (size, size)
    """
    at = ExtendedLayout(model)
    return at.block_form(at.q_rate, 0.5 * model.mass_matrix)


def potential_energy_form(model: SuspensionModel) -> np.ndarray:
    """``1/2 k_s |S q|^2 + 1/2 k_t |E q - y|^2``: suspension springs and tyres [J].

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    ndarray, shape (size, size)
    """
    at = ExtendedLayout(model)
    S = model.stroke_matrix
    Q = at.block_form(at.q, 0.5 * S.T @ (model.suspension_stiffness[:, None] * S))
    for i in range(model.n_corners):
        deflection = at.tyre_deflection(i)
        Q += 0.5 * model.tyre_stiffness[i] * _symmetric_outer(deflection, deflection)
    return Q


def magnetic_energy_form(model: SuspensionModel) -> np.ndarray:
    """``1/2 L_e |I|^2``: the coil inductances [J].

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    ndarray, shape (size, size)
    """
    at = ExtendedLayout(model)
    return at.block_form(at.current, 0.5 * model.harvester.coil_inductance_h * np.eye(model.n_corners))


def stored_energy_form(model: SuspensionModel) -> np.ndarray:
    """Kinetic plus potential plus magnetic energy [J].

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    ndarray, shape (size, size)
    """
    return kinetic_energy_form(model) + potential_energy_form(model) + magnetic_energy_form(model)


def energy_forms(model: SuspensionModel) -> dict[str, np.ndarray]:
    """Every named energy and power of the model's energy account, as forms on ``w``.

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    dict of str to ndarray, shape (size, size)
        ``harvested_<corner>`` for each corner [W], the :data:`DISSIPATION_TERMS` [W],
        ``road_work`` [W] and ``stored_energy`` [J]; symmetric to rounding.
    """
    forms = {term.name: term.form() for term in harvested_power_terms(model).values()}
    forms.update({name: term.form() for name, term in dissipation_terms(model).items()})
    forms["road_work"] = road_power_term(model).form()
    forms["stored_energy"] = stored_energy_form(model)
    return forms

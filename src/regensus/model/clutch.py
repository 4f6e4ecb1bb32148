"""The harvester as built: each RSA's output side coupled to the stroke through clutches.

The paper's arm-teeth RSA drives its flywheel through teeth that engage in compression only
and lets the flywheel spin on in extension; the paper then models it as always engaged, an
inerter ``m_s`` plus dampers. Here each RSA is split (``harvester.transmission``):

* the **input side** always moves with the stroke ``s``: the top plate ``m_tp``, the driving
  arms ``J_am / r^2`` and the loss damper ``c_L`` (it stays on the stroke, where Table 2
  and Eq. (3) put it);
* the **output side** turns at ``omega >= 0``: flywheel, carrier, planets, and sun plus
  generator through the gear, ``J_out = J_FW + J_pcr + 4 (J_P + m_P r_P^2) + (J_s + J_g) i^2``;
  the generator's EMF is ``k i omega``, its coil ``L_e I' + (R + R_e) I = k i omega`` and its
  torque on the output side ``k i I`` (``k`` is ``generator_constant_v_s_per_rad``).

``m_tp + J_am / r^2 + J_out / r^2`` is Eq. (3)'s ``m_s``, and ``k i / r`` its kappa, so the
output side engaged all the time is the paper's model exactly. Each corner is in one state:

* ``ENGAGED`` (``+1``): ``omega = s' / r`` (compression drives the output), clutch torque
  ``T = J_out omega' + k i I >= 0``;
* ``REVERSE`` (``-1``, motion rectifier only): ``omega = -s' / r``, the second clutch drives;
* ``FREE`` (``0``): the clutch transmits nothing, ``J_out omega' = -k i I``;
* ``STOPPED`` (``2``, one-way clutch only): ``omega = 0`` held, should the coil's current ever
  drive the coasting output through zero (a backstop: the output turns one way only).

Engaged, the stroke sees the inerter ``J_out / r^2`` and the force ``sigma kappa I``; the
EMF is ``sigma kappa s'``. A state of all corners is a *mode*, linear in
``z = [q; q'; I; omega of the free corners]``; its guards are the linear functions of
``(z, u)`` whose sign change switches it: an engaged clutch frees when ``T`` would become
negative, a free one engages when its driven speed ``sigma s' / r`` reaches ``omega`` from
below, a coasting output stops when ``omega`` reaches 0, and a driven one that reaches 0
as the stroke turns passes to the rectifier's other clutch or to the backstop. Every mode shares the full vector
``X = [q; q'; I; omega]`` (``omega = sigma s' / r`` when engaged, 0 when stopped), on which
the energy forms are defined. docs/model.md, "The harvester as built: one-way clutch",
states each choice.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from regensus import checks
from regensus.errors import ParameterError
from regensus.model.assembly import SuspensionModel
from regensus.model.energy import energy_forms, magnetic_energy_form, potential_energy_form
from regensus.parameters import TRANSMISSIONS, HarvesterParameters

__all__ = [
    "ENGAGED", "REVERSE", "FREE", "STOPPED", "CORNER_STATE_NAMES", "ClutchSplit", "Guard",
    "HybridMode", "ClutchModel",
]

ENGAGED, REVERSE, FREE, STOPPED = 1, -1, 0, 2
#: The name of each corner state.
CORNER_STATE_NAMES = {ENGAGED: "engaged", REVERSE: "reverse", FREE: "free", STOPPED: "stopped"}

# The corner states each transmission uses.
_STATES = {"linear": (ENGAGED,), "one-way-clutch": (ENGAGED, FREE, STOPPED),
           "motion-rectifier": (ENGAGED, REVERSE, FREE)}
# A guard value this small next to its terms is rounding: its rate decides (mode selection),
# unless the rate is rounding-small too (at a release, the speed difference's rate has the
# sign of the rounding-small torque).
_ROUNDING = 1e-11
_RATE_ROUNDING = 1e-8


@dataclass(frozen=True)
class ClutchSplit:
    """One RSA split into input and output side.

    Parameters
    ----------
    input_mass_kg : float
        ``m_tp + J_am / r^2``, moving with the stroke [kg].
    output_inertia_kg_m2 : float
        ``J_out`` [kg m^2].
    radius_m : float
        The equivalent radius ``r`` coupling stroke rate and output speed [m].
    torque_constant_n_m_per_a : float
        ``k_e i``: EMF per output speed [V s/rad] and torque per current [N m/A].
    """

    input_mass_kg: float
    output_inertia_kg_m2: float
    radius_m: float
    torque_constant_n_m_per_a: float

    @classmethod
    def from_harvester(cls, harvester: HarvesterParameters) -> "ClutchSplit":
        """The split of `harvester`'s RSA.

        Parameters
        ----------
        harvester : HarvesterParameters
            The RSA.

        Returns
        -------
        ClutchSplit
        """
        h = harvester
        r = h.equivalent_radius_m
        output = (h.flywheel_inertia_kg_m2 + h.carrier_inertia_kg_m2
                  + 4.0 * (h.planet_inertia_kg_m2 + h.planet_gear_mass_kg * h.planet_radius_m ** 2)
                  + (h.sun_inertia_kg_m2 + h.generator_inertia_kg_m2) * h.gear_ratio ** 2)
        return cls(h.top_plate_mass_kg + h.arm_inertia_kg_m2 / r ** 2, output, r,
                   h.generator_constant_v_s_per_rad * h.gear_ratio)

    @property
    def output_mass_kg(self) -> float:
        """``J_out / r^2``, the output side seen on the stroke when engaged [kg]."""
        return self.output_inertia_kg_m2 / self.radius_m ** 2


@dataclass(frozen=True, eq=False)
class Guard:
    """A linear function of ``(z, u)`` whose becoming positive switches one corner.

    Parameters
    ----------
    corner : int
        The corner it switches.
    target : int
        The corner's state after the switch.
    kind : str
        ``"release"`` (the clutch torque would become negative), ``"engage"`` (the driven
        speed reaches the output's), ``"stop"`` (the coasting output reaches 0) or ``"turn"``
        (the driven output reaches 0 as the stroke turns: the motion rectifier's other
        clutch, or the one-way clutch's backstop, takes over).
    row : ndarray, shape (n_z + m,)
        Value ``row[:n_z] @ z + row[n_z:] @ u`` (positive: the switch is due) [rad/s or N m].
    rate_row : ndarray, shape (n_z + 2 m,)
        Its time derivative on ``[z; u; d]`` (``d`` the input's slope).
    """

    corner: int
    target: int
    kind: str
    row: np.ndarray
    rate_row: np.ndarray


@dataclass(frozen=True, eq=False)
class HybridMode:
    """One mode: every corner's state fixed, the motion linear, ``z' = A z + B u``.

    Parameters
    ----------
    key : tuple of int
        The state of each corner (:data:`ENGAGED`, :data:`REVERSE`, :data:`FREE`,
        :data:`STOPPED`).
    A, B : ndarray
        State and input matrices of ``z = [q; q'; I; omega of the free corners]``, with
        ``u = [y, y']`` per wheel as in :attr:`SuspensionModel.state_space`.
    lift : ndarray, shape (n_full, n_z)
        ``X = lift @ z``, the full vector ``[q; q'; I; omega]``.
    select : ndarray, shape (n_z, n_full)
        ``z = select @ X``.
    mass_matrix : ndarray
        The mode's mass matrix on q (input sides plus the engaged output sides) [kg, kg m^2].
    guards : tuple of Guard
        What can switch it.
    """

    key: tuple
    A: np.ndarray
    B: np.ndarray
    lift: np.ndarray
    select: np.ndarray
    mass_matrix: np.ndarray
    guards: tuple

    @property
    def n_states(self) -> int:
        """Length of ``z``."""
        return self.A.shape[0]

    def engaged(self) -> np.ndarray:
        """Per corner, whether its output side is driven (engaged either way).

        Returns
        -------
        ndarray of bool
        """
        return np.array([s in (ENGAGED, REVERSE) for s in self.key])


class ClutchModel:
    """A suspension model whose RSAs drive their output sides through clutches.

    Parameters
    ----------
    model : SuspensionModel
        The linear model (its masses, springs, dampers, geometry and harvester).
    transmission : str, optional
        One of :data:`regensus.parameters.TRANSMISSIONS`; default the model's
        ``harvester.transmission``.
    """

    def __init__(self, model: SuspensionModel, transmission: str | None = None) -> None:
        word = model.harvester.transmission if transmission is None else transmission
        self.transmission = checks.one_of("transmission", word, TRANSMISSIONS, ParameterError,
                                          case_sensitive=False)
        self.model = model
        self.split = ClutchSplit.from_harvester(model.harvester)
        self.states = _STATES[self.transmission]
        self._modes: dict[tuple, HybridMode] = {}
        n, nc = model.n_dofs, model.n_corners
        self.n_full = 2 * n + 2 * nc
        self.n_inputs = 2 * nc

    # --- layout of the full vector X = [q; q'; I; omega] -----------------------------
    @property
    def omega_index(self) -> np.ndarray:
        """Positions of the output speeds in ``X``."""
        m = self.model
        return 2 * m.n_dofs + m.n_corners + np.arange(m.n_corners)

    @property
    def initial_key(self) -> tuple:
        """The mode at rest: all engaged for ``linear``, all free otherwise."""
        state = ENGAGED if self.transmission == "linear" else FREE
        return (state,) * self.model.n_corners

    def mode(self, key) -> HybridMode:
        """The mode with corner states `key` (built once).

        Parameters
        ----------
        key : sequence of int
            One state per corner, among those of the transmission.

        Returns
        -------
        HybridMode
        """
        key = tuple(int(s) for s in key)
        found = self._modes.get(key)
        if found is None:
            if len(key) != self.model.n_corners or any(s not in self.states for s in key):
                raise checks.invalid("mode", key, f"must give each of the {self.model.n_corners} "
                                     f"corners one of the {self.transmission} states "
                                     f"{sorted(self.states)}")
            found = self._modes[key] = self._build(key)
        return found

    def mass_matrix(self, engaged) -> np.ndarray:
        """The mass matrix on q with the output sides of the `engaged` corners [kg, kg m^2].

        Parameters
        ----------
        engaged : array_like of float, shape (n_corners,)
            1 for a corner whose output side moves with its stroke, 0 for one that does not.

        Returns
        -------
        ndarray, shape (n_dofs, n_dofs)
        """
        m, sp = self.model, self.split
        S = m.stroke_matrix
        stroke_mass = sp.input_mass_kg + sp.output_mass_kg * np.asarray(engaged, dtype=float)
        return (m.body_inertia_matrix + m.wheel_matrix.T @ (m.vehicle.wheel_mass_kg * m.wheel_matrix)
                + S.T @ (stroke_mass[:, None] * S))

    def _build(self, key: tuple) -> HybridMode:
        m, sp = self.model, self.split
        n, nc = m.n_dofs, m.n_corners
        S = m.stroke_matrix
        sigma = np.array([s if s in (ENGAGED, REVERSE) else 0 for s in key], dtype=float)
        free = [c for c, s in enumerate(key) if s == FREE]
        nz = 2 * n + nc + len(free)
        mass = self.mass_matrix(sigma ** 2)
        Minv = np.linalg.inv(mass)
        kappa = sp.torque_constant_n_m_per_a / sp.radius_m
        L, R = m.harvester.coil_inductance_h, m.total_resistance_ohm
        A = np.zeros((nz, nz))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n, :n] = -Minv @ m.stiffness_matrix
        A[n:2 * n, n:2 * n] = -Minv @ m.damping_matrix
        A[n:2 * n, 2 * n:2 * n + nc] = -Minv @ (S.T * (kappa * sigma)[None, :])
        A[2 * n:2 * n + nc, n:2 * n] = (kappa * sigma / L)[:, None] * S
        A[2 * n:2 * n + nc, 2 * n:2 * n + nc] = -(R / L) * np.eye(nc)
        for j, c in enumerate(free):
            A[2 * n + c, 2 * n + nc + j] = sp.torque_constant_n_m_per_a / L       # EMF k i omega
            A[2 * n + nc + j, 2 * n + c] = -sp.torque_constant_n_m_per_a / sp.output_inertia_kg_m2
        B = np.zeros((nz, 2 * nc))
        B[n:2 * n, :nc] = Minv @ m.input_stiffness_matrix
        B[n:2 * n, nc:] = Minv @ m.input_damping_matrix
        lift = np.zeros((self.n_full, nz))
        lift[:2 * n + nc, :2 * n + nc] = np.eye(2 * n + nc)
        for c in range(nc):
            if sigma[c]:
                lift[self.omega_index[c], n:2 * n] = sigma[c] * S[c] / sp.radius_m
        for j, c in enumerate(free):
            lift[self.omega_index[c], 2 * n + nc + j] = 1.0
        select = np.zeros((nz, self.n_full))
        select[:2 * n + nc, :2 * n + nc] = np.eye(2 * n + nc)
        for j, c in enumerate(free):
            select[2 * n + nc + j, self.omega_index[c]] = 1.0
        guards = self._guards(key, A, B, lift, free)
        return HybridMode(key, A, B, lift, select, mass, guards)

    def _guards(self, key: tuple, A, B, lift, free) -> tuple:
        """Each corner's switching functions in mode `key`, positive when a switch is due."""
        m, sp = self.model, self.split
        n, nc, nz = m.n_dofs, m.n_corners, A.shape[0]
        S = m.stroke_matrix
        guards = []
        if self.transmission == "linear":
            return ()  # never switches: the paper's model
        for c, state in enumerate(key):
            omega = lift[self.omega_index[c]]
            drive = np.zeros(nz)
            drive[n:2 * n] = S[c] / sp.radius_m  # s' / r
            if state in (ENGAGED, REVERSE):
                # -T = -(J_out omega' + k i I), omega' = sigma s'' / r: due when T < 0.
                accel = state * (S[c] / sp.radius_m) @ np.hstack([A[n:2 * n], B[n:2 * n]])
                row = -sp.output_inertia_kg_m2 * accel
                row[2 * n + c] -= sp.torque_constant_n_m_per_a
                guards.append((c, FREE, "release", row))
                # The driven output reaching 0 as the stroke turns: the other clutch (motion
                # rectifier) or the backstop (one-way clutch) takes over, omega >= 0.
                other = -state if REVERSE in self.states else STOPPED
                guards.append((c, other, "turn", np.r_[-state * drive, np.zeros(2 * nc)]))
            elif state == FREE:
                for sigma in (s for s in (ENGAGED, REVERSE) if s in self.states):
                    guards.append((c, sigma, "engage", np.r_[sigma * drive - omega, np.zeros(2 * nc)]))
                if STOPPED in self.states:
                    guards.append((c, STOPPED, "stop", np.r_[-omega, np.zeros(2 * nc)]))
            elif state == STOPPED:
                guards.append((c, ENGAGED, "engage", np.r_[drive, np.zeros(2 * nc)]))
        out = []
        for c, target, kind, row in guards:
            rate = np.r_[row[:nz] @ A, row[:nz] @ B + 0.0, row[nz:]]
            out.append(Guard(c, target, kind, row, rate))
        return tuple(out)

    # --- energy ----------------------------------------------------------------------
    @cached_property
    def full_forms(self) -> dict:
        """The energy account's forms on ``W = [X; u; d]`` (``d`` the input's slope).

        The dissipations, harvested powers and road work are the linear model's
        (:func:`regensus.model.energy.energy_forms`); the stored energy's kinetic part is
        ``1/2 q'^T M_in q' + 1/2 J_out |omega|^2`` (input sides, output sides).

        Returns
        -------
        dict of str to ndarray
            ``harvested_<corner>``, ``tyre_damping``, ``shock_damping``, ``loss_damping``,
            ``coil_resistance``, ``road_work`` [W] and ``stored_energy`` [J].
        """
        m = self.model
        n, nc = m.n_dofs, m.n_corners
        linear = energy_forms(m)
        size_lin = m.n_states + 4 * nc
        P = np.zeros((size_lin, self.n_full + 2 * self.n_inputs))  # W -> the linear layout
        P[:m.n_states, :m.n_states] = np.eye(m.n_states)
        P[m.n_states:, self.n_full:] = np.eye(4 * nc)
        forms = {k: P.T @ Q @ P for k, Q in linear.items() if k != "stored_energy"}
        stored = P.T @ (potential_energy_form(m) + magnetic_energy_form(m)) @ P
        stored[n:2 * n, n:2 * n] += 0.5 * self.mass_matrix(np.zeros(nc))
        stored[self.omega_index, self.omega_index] += 0.5 * self.split.output_inertia_kg_m2
        forms["stored_energy"] = stored
        return forms

    def mode_forms(self, key) -> dict:
        """:attr:`full_forms` on the mode's ``[z; u; d]``.

        Parameters
        ----------
        key : sequence of int
            The mode.

        Returns
        -------
        dict of str to ndarray
        """
        mode = self.mode(key)
        nz, m2 = mode.n_states, 2 * self.n_inputs
        E = np.zeros((self.n_full + m2, nz + m2))
        E[:self.n_full, :nz] = mode.lift
        E[self.n_full:, nz:] = np.eye(m2)
        return {k: E.T @ Q @ E for k, Q in self.full_forms.items()}

    # --- switching -------------------------------------------------------------------
    def consistent_key(self, X: np.ndarray, u: np.ndarray, d: np.ndarray, key) -> tuple:
        """The mode the state `X` (input `u`, slope `d`) must continue in, from `key`.

        A guard due (positive, or rounding-small and rising) switches its corner; the new
        mode's guards are checked in turn, a few times at most (a corner that would switch
        back and forth at once keeps its last state).

        Parameters
        ----------
        X : ndarray, shape (n_full,)
            The full vector at the instant.
        u, d : ndarray, shape (2 n_corners,)
            Input and its slope at the instant.
        key : sequence of int
            The mode so far.

        Returns
        -------
        tuple of int
        """
        key = tuple(key)
        for _ in range(2 * self.model.n_corners + 2):
            mode = self.mode(key)
            z = mode.select @ X
            w = np.concatenate((z, u))
            new = list(key)
            switched = set()
            for g in mode.guards:
                if g.corner in switched:
                    continue
                value = float(g.row @ w)
                scale = float(np.abs(g.row) @ np.abs(w))
                wd = np.concatenate((w, d))
                rising = float(g.rate_row @ wd) > _RATE_ROUNDING * float(np.abs(g.rate_row) @ np.abs(wd))
                if value > _ROUNDING * scale or (abs(value) <= _ROUNDING * scale and rising):
                    new[g.corner] = g.target
                    switched.add(g.corner)
            if tuple(new) == key:
                return key
            key = tuple(new)
        return key

    def engage(self, X: np.ndarray, old_key, new_key) -> np.ndarray:
        """The full vector just after the switch from `old_key` to `new_key`.

        Corners that engage join their output side in a plastic impact that conserves the
        generalized momentum ``M_in q' + sum sigma J_out omega / r S^T`` (their speeds
        match to the event tolerance, so it is a rounding-small loss, kept in the energy
        account); otherwise the state is continuous.

        Parameters
        ----------
        X : ndarray, shape (n_full,)
            Just before.
        old_key, new_key : sequence of int
            The modes.

        Returns
        -------
        ndarray, shape (n_full,)
        """
        new = self.mode(new_key)
        joining = [c for c, (a, b) in enumerate(zip(old_key, new_key))
                   if b in (ENGAGED, REVERSE) and a not in (ENGAGED, REVERSE)]
        X = X.copy()
        if joining:
            m, sp = self.model, self.split
            n = m.n_dofs
            S = m.stroke_matrix
            rate = X[n:2 * n]
            engaged = [c for c, s in enumerate(new_key) if s in (ENGAGED, REVERSE)]
            momentum = self.mass_matrix(np.zeros(m.n_corners)) @ rate
            for c in engaged:
                momentum += new_key[c] * sp.output_inertia_kg_m2 / sp.radius_m * X[self.omega_index[c]] * S[c]
            X[n:2 * n] = np.linalg.solve(new.mass_matrix, momentum)
        return new.lift @ (new.select @ X)

"""Quarter, half and full vehicle models with one regenerative shock absorber per corner.

One assembly serves all three models: a model is a rigid body with some of the freedoms
heave z, pitch theta, roll phi, and a list of corners at positions (x, y) relative to the
centre of gravity (x forward, y to the left). Each corner has a wheel (vertical
displacement w), a tyre (spring k_t, damper c_t) to the road input y, and a suspension
(spring k_s, damper c_s + c_L, inerter m_s, RSA coil) acting on the stroke

    s = w - (z + x theta + y phi),

the wheel displacement minus the body displacement above the wheel (theta > 0 lifts the
front, phi > 0 lifts the left side). With q = [body freedoms, wheels], the stroke is s = S q
and the wheel displacement w = E q. The energies of Eqs. (5), (7), (9),

    T = 1/2 q'^T M_b q' + 1/2 m_w |E q'|^2 + 1/2 m_s |S q'|^2
    W = 1/2 c_t |E q' - y'|^2 + 1/2 (c_s + c_L) |S q'|^2
    V = 1/2 k_t |E q - y|^2 + 1/2 k_s |S q|^2

give through Lagrange's equations (Eq. 2)

    M q'' + C q' + K q = E^T (k_t y + c_t y') - S^T kappa I,
    L_e I' + (R + R_e) I = kappa S q',

with M = M_b + m_w E^T E + m_s S^T S, C = c_t E^T E + (c_s + c_L) S^T S,
K = k_t E^T E + k_s S^T S (per-corner values enter as diagonal matrices). The RSA force
kappa I opposes the stroke; its EMF is kappa s'.

The quarter model carries a quarter of the body mass, the half model half the mass and half
the pitch inertia, so a full model whose left and right wheels see the same road is exactly
two half models (when the COG is on the centre line).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from regensus import checks
from regensus.errors import InputError, ParameterError
from regensus.model.conditioning import check_conditioning
from regensus.parameters import HarvesterParameters, ParameterSet, VehicleParameters

__all__ = [
    "Corner",
    "SuspensionModel",
    "NamedStateSpace",
    "VEHICLE_SCALE",
    "MODEL_NAMES",
    "build_model",
]

#: The model names, smallest first.
MODEL_NAMES: tuple[str, ...] = ("quarter", "half", "full")

#: How many of each model make one vehicle (a quarter model is one corner of four).
VEHICLE_SCALE: dict[str, int] = {"quarter": 4, "half": 2, "full": 1}

_BODY_DOF_UNITS = {"heave": "m", "pitch": "rad", "roll": "rad"}


@dataclass(frozen=True)
class Corner:
    """One suspension corner (wheel, tyre, spring, shock, RSA).

    Attributes
    ----------
    name : str
        ``Q`` (quarter), ``F``/``R`` (half), ``FL``, ``FR``, ``RL``, ``RR`` (full).
    x_m : float
        Longitudinal position relative to the COG, forward positive [m].
    y_m : float
        Lateral position relative to the COG, left positive [m].
    behind_front_axle_m : float
        Distance behind the front axle [m]: the wheel meets the road this much later.
    track : int
        Which road track the wheel runs on: 0 left, 1 right.
    """

    name: str
    x_m: float
    y_m: float
    behind_front_axle_m: float
    track: int


@dataclass(frozen=True)
class NamedStateSpace:
    """A continuous-time state-space model with named states, inputs and outputs.

    ``x' = A x + B u``, ``y = C x + D u``. Usable with ``scipy.signal.StateSpace(A, B, C, D)``
    or ``control.ss(A, B, C, D)``.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        State, input, output and feedthrough matrices (SI units of the named signals).
    state_names, input_names, output_names : tuple of str
        One name per state, input and output, unit in the name (e.g. ``"heave_m"``).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    def output_index(self, name: str) -> int:
        """Position of an output by name.

        Parameters
        ----------
        name : str
            One of :attr:`output_names`.
        """
        return self.output_names.index(checks.one_of("output", name, self.output_names))

    def to_scipy(self):
        """The model as a :class:`scipy.signal.StateSpace`."""
        from scipy.signal import StateSpace

        return StateSpace(self.A, self.B, self.C, self.D)


@dataclass(frozen=True)
class SuspensionModel:
    """A linear suspension model with one RSA per corner, ready for the solvers.

    Build it with :func:`build_model`. All matrices refer to the generalized coordinates
    ``q = [body freedoms..., wheel of each corner...]``.

    Attributes
    ----------
    name : str
        ``quarter``, ``half`` or ``full``.
    parameters : ParameterSet
        The parameters it was built from.
    body_dofs : tuple of str
        Body freedoms, a subset of ``("heave", "pitch", "roll")`` in that order.
    corners : tuple of Corner
    body_mass_kg, pitch_inertia_kg_m2, roll_inertia_kg_m2 : float
        The body's share carried by this model (pitch/roll 0 when not a freedom).
    """

    name: str
    parameters: ParameterSet
    body_dofs: tuple[str, ...]
    corners: tuple[Corner, ...]
    body_mass_kg: float
    pitch_inertia_kg_m2: float
    roll_inertia_kg_m2: float

    # --- sizes and names -------------------------------------------------------------
    @property
    def n_corners(self) -> int:
        return len(self.corners)

    @property
    def n_dofs(self) -> int:
        """Number of mechanical degrees of freedom (2, 4 or 7 for the paper's models)."""
        return len(self.body_dofs) + self.n_corners

    @property
    def n_states(self) -> int:
        """2 per mechanical freedom plus one coil current per corner."""
        return 2 * self.n_dofs + self.n_corners

    @property
    def corner_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.corners)

    @property
    def dof_names(self) -> tuple[str, ...]:
        return self.body_dofs + tuple(f"wheel_{c.name}" for c in self.corners)

    def corner_index(self, name: str) -> int:
        """Index of a corner by name (case-insensitive).

        Parameters
        ----------
        name : str
            A corner name of this model ("Q"; "F", "R"; "FL", "FR", "RL", "RR").

        Returns
        -------
        int
        """
        names = list(self.corner_names)
        try:
            return names.index(checks.one_of("wheel", name, names, case_sensitive=False))
        except InputError:  # say which model's wheels these are
            raise checks.invalid("wheel", name, f"must be one of {', '.join(names)} (the "
                                 f"wheels of the {self.name} model, case-insensitive)") from None

    # --- corner parameters (per corner vectors; identical corners in the paper) --------
    @property
    def vehicle(self) -> VehicleParameters:
        return self.parameters.vehicle

    @property
    def harvester(self) -> HarvesterParameters:
        return self.parameters.harvester

    @cached_property
    def _derived(self):
        return self.harvester.derived()

    @property
    def equivalent_mass_kg(self) -> float:
        return self._derived.equivalent_mass_kg

    @property
    def kappa_v_s_per_m(self) -> float:
        return self._derived.kappa_v_s_per_m

    @property
    def loss_damping_n_s_per_m(self) -> float:
        return self._derived.loss_damping_n_s_per_m

    @property
    def total_resistance_ohm(self) -> float:
        return self._derived.total_resistance_ohm

    def _per_corner(self, value: float) -> np.ndarray:
        return np.full(self.n_corners, float(value))

    @property
    def tyre_stiffness(self) -> np.ndarray:
        return self._per_corner(self.vehicle.tyre_stiffness_n_per_m)

    @property
    def tyre_damping(self) -> np.ndarray:
        return self._per_corner(self.vehicle.tyre_damping_n_s_per_m)

    @property
    def shock_damping(self) -> np.ndarray:
        return self._per_corner(self.vehicle.shock_damping_n_s_per_m)

    @property
    def loss_damping(self) -> np.ndarray:
        return self._per_corner(self.loss_damping_n_s_per_m)

    @property
    def suspension_stiffness(self) -> np.ndarray:
        return self._per_corner(self.vehicle.suspension_stiffness_n_per_m)

    # --- kinematics ---------------------------------------------------------------------
    @cached_property
    def stroke_matrix(self) -> np.ndarray:
        """S: stroke of each corner from q (n_corners x n_dofs)."""
        S = np.zeros((self.n_corners, self.n_dofs))
        nb = len(self.body_dofs)
        for i, corner in enumerate(self.corners):
            arms = {"heave": 1.0, "pitch": corner.x_m, "roll": corner.y_m}
            for j, dof in enumerate(self.body_dofs):
                S[i, j] = -arms[dof]
            S[i, nb + i] = 1.0
        return S

    @cached_property
    def wheel_matrix(self) -> np.ndarray:
        """E: wheel displacement of each corner from q (n_corners x n_dofs)."""
        E = np.zeros((self.n_corners, self.n_dofs))
        E[:, len(self.body_dofs):] = np.eye(self.n_corners)
        return E

    # --- Lagrangian matrices ---------------------------------------------------------------
    @cached_property
    def body_inertia_matrix(self) -> np.ndarray:
        values = {"heave": self.body_mass_kg, "pitch": self.pitch_inertia_kg_m2,
                  "roll": self.roll_inertia_kg_m2}
        Mb = np.zeros((self.n_dofs, self.n_dofs))
        for j, dof in enumerate(self.body_dofs):
            Mb[j, j] = values[dof]
        return Mb

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M from T: body, wheels and the inerter m_s on each stroke."""
        E, S = self.wheel_matrix, self.stroke_matrix
        m_w = self._per_corner(self.vehicle.wheel_mass_kg)
        m_s = self._per_corner(self.equivalent_mass_kg)
        return self.body_inertia_matrix + E.T @ (m_w[:, None] * E) + S.T @ (m_s[:, None] * S)

    @cached_property
    def damping_matrix(self) -> np.ndarray:
        """C from W: tyre dampers and c_s + c_L on each stroke (no electrical part)."""
        E, S = self.wheel_matrix, self.stroke_matrix
        c_suspension = self.shock_damping + self.loss_damping
        return E.T @ (self.tyre_damping[:, None] * E) + S.T @ (c_suspension[:, None] * S)

    @cached_property
    def stiffness_matrix(self) -> np.ndarray:
        """K from V: tyre springs and suspension springs."""
        E, S = self.wheel_matrix, self.stroke_matrix
        return (E.T @ (self.tyre_stiffness[:, None] * E)
                + S.T @ (self.suspension_stiffness[:, None] * S))

    @cached_property
    def input_stiffness_matrix(self) -> np.ndarray:
        """Generalized force per road displacement: E^T diag(k_t) (n_dofs x n_corners)."""
        return self.wheel_matrix.T * self.tyre_stiffness[None, :]

    @cached_property
    def input_damping_matrix(self) -> np.ndarray:
        """Generalized force per road rate: E^T diag(c_t) (n_dofs x n_corners)."""
        return self.wheel_matrix.T * self.tyre_damping[None, :]

    # --- state space --------------------------------------------------------------------
    @cached_property
    def state_space(self) -> NamedStateSpace:
        """State space with x = [q, q', I] and u = [y (per wheel), y' (per wheel)].

        Outputs, per corner in corner order: stroke [m], stroke rate [m/s], coil current
        [A], load voltage [V], dynamic tyre force k_t (y - w) + c_t (y' - w') [N]
        (compression positive); then the body accelerations (heave [m/s^2], pitch and roll
        [rad/s^2], those the model has). Harvested power per RSA is R_e I^2 (quadratic, so
        not an output; see :meth:`harvested_power_w`).
        """
        n, nc = self.n_dofs, self.n_corners
        M, C, K = self.mass_matrix, self.damping_matrix, self.stiffness_matrix
        S = self.stroke_matrix
        kappa = self.kappa_v_s_per_m
        L = self.harvester.coil_inductance_h
        Minv = np.linalg.inv(M)
        A = np.zeros((self.n_states, self.n_states))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n, :n] = -Minv @ K
        A[n:2 * n, n:2 * n] = -Minv @ C
        A[n:2 * n, 2 * n:] = -Minv @ (kappa * S.T)
        A[2 * n:, n:2 * n] = (kappa / L) * S
        A[2 * n:, 2 * n:] = -(self.total_resistance_ohm / L) * np.eye(nc)
        if not np.all(np.isfinite(A)):
            # Usually an extreme circuit (R / L overflows); name those values, the likely cause.
            raise checks.invalid(
                "(harvester.load_resistance_ohm, harvester.coil_inductance_h)",
                (self.harvester.load_resistance_ohm, L),
                f"must give the {self.name} model a finite state matrix (it is not finite: "
                "the parameters are out of any physical range)", ParameterError)
        B = np.zeros((self.n_states, 2 * nc))
        B[n:2 * n, :nc] = Minv @ self.input_stiffness_matrix
        B[n:2 * n, nc:] = Minv @ self.input_damping_matrix

        E = self.wheel_matrix
        zeros_q = np.zeros((nc, n))
        zeros_i = np.zeros((nc, nc))
        rows_C, rows_D = [], []
        rows_C.append(np.hstack([S, zeros_q, zeros_i]))                    # stroke
        rows_D.append(np.zeros((nc, 2 * nc)))
        rows_C.append(np.hstack([zeros_q, S, zeros_i]))                    # stroke rate
        rows_D.append(np.zeros((nc, 2 * nc)))
        rows_C.append(np.hstack([zeros_q, zeros_q, np.eye(nc)]))          # current
        rows_D.append(np.zeros((nc, 2 * nc)))
        rows_C.append(np.hstack([zeros_q, zeros_q,
                                 self.harvester.load_resistance_ohm * np.eye(nc)]))  # voltage
        rows_D.append(np.zeros((nc, 2 * nc)))
        kt, ct = self.tyre_stiffness, self.tyre_damping
        rows_C.append(np.hstack([-kt[:, None] * E, -ct[:, None] * E, zeros_i]))  # tyre force
        rows_D.append(np.hstack([np.diag(kt), np.diag(ct)]))
        nb = len(self.body_dofs)
        rows_C.append(A[n:n + nb, :])                                      # body accelerations
        rows_D.append(B[n:n + nb, :])
        Cmat = np.vstack(rows_C)
        Dmat = np.vstack(rows_D)

        names = self.corner_names
        dof_units = [(d, _BODY_DOF_UNITS[d]) for d in self.body_dofs] + \
                    [(f"wheel_{c}", "m") for c in names]
        state_names = tuple(f"{d}_{u}" for d, u in dof_units) \
            + tuple(f"{d}_rate_{u}_per_s" for d, u in dof_units) \
            + tuple(f"current_{c}_a" for c in names)
        input_names = tuple(f"road_{c}_m" for c in names) + \
            tuple(f"road_rate_{c}_m_per_s" for c in names)
        output_names = tuple(f"stroke_{c}_m" for c in names) \
            + tuple(f"stroke_rate_{c}_m_per_s" for c in names) \
            + tuple(f"current_{c}_a" for c in names) \
            + tuple(f"voltage_{c}_v" for c in names) \
            + tuple(f"tyre_force_{c}_n" for c in names) \
            + tuple(f"{d}_acceleration_{u}_per_s2" for d, u in dof_units[:nb])
        return NamedStateSpace(A, B, Cmat, Dmat, state_names, input_names, output_names)

    # --- slices of the state vector ----------------------------------------------------------
    @property
    def displacement_slice(self) -> slice:
        return slice(0, self.n_dofs)

    @property
    def velocity_slice(self) -> slice:
        return slice(self.n_dofs, 2 * self.n_dofs)

    @property
    def current_slice(self) -> slice:
        return slice(2 * self.n_dofs, self.n_states)

    def harvested_power_w(self, current_a: np.ndarray) -> np.ndarray:
        """Instantaneous harvested power R_e I^2 [W] from currents (any shape).

        Parameters
        ----------
        current_a : array_like
            Coil currents [A].
        """
        return self.harvester.load_resistance_ohm * np.asarray(current_a) ** 2


def _corners_for(name: str, vehicle: VehicleParameters) -> tuple[Corner, ...]:
    lf, lb = vehicle.front_distance_m, vehicle.rear_distance_m
    ll, lr = vehicle.left_distance_m, vehicle.right_distance_m
    base = vehicle.wheelbase_m
    if name == "quarter":
        return (Corner("Q", 0.0, 0.0, 0.0, 1),)
    if name == "half":
        return (Corner("F", lf, 0.0, 0.0, 1), Corner("R", -lb, 0.0, base, 1))
    return (
        Corner("FL", lf, ll, 0.0, 0),
        Corner("FR", lf, -lr, 0.0, 1),
        Corner("RL", -lb, ll, base, 0),
        Corner("RR", -lb, -lr, base, 1),
    )


def build_model(name: str, parameters: ParameterSet | None = None) -> SuspensionModel:
    """Assemble the quarter (2 DOF), half (4 DOF) or full (7 DOF) model.

    Parameters
    ----------
    name : {"quarter", "half", "full"}
        The model.
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's baseline.

    Returns
    -------
    SuspensionModel
        quarter: heave of 1/4 of the body mass on one corner; half: heave and pitch of 1/2
        the mass and 1/2 the pitch inertia on a front and a rear corner at the COG's
        distances (the lateral COG position plays no part); full: heave, pitch and roll of
        the whole body on four corners.

    Raises
    ------
    ParameterError
        For an unknown name, or parameters that make the model ill-conditioned (see
        :func:`regensus.model.conditioning.check_conditioning`).
    """
    key = checks.one_of("model", name, MODEL_NAMES, ParameterError, case_sensitive=False)
    params = parameters if parameters is not None else ParameterSet()
    vehicle = params.vehicle
    if key == "quarter":
        body = ("heave",)
        mass, pitch, roll = vehicle.body_mass_kg / 4, 0.0, 0.0
    elif key == "half":
        body = ("heave", "pitch")
        mass, pitch, roll = vehicle.body_mass_kg / 2, vehicle.pitch_inertia_kg_m2 / 2, 0.0
    else:
        body = ("heave", "pitch", "roll")
        mass, pitch, roll = vehicle.body_mass_kg, vehicle.pitch_inertia_kg_m2, vehicle.roll_inertia_kg_m2
    model = SuspensionModel(key, params, body, _corners_for(key, vehicle), mass, pitch, roll)
    check_conditioning(model)
    return model

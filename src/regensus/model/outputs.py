"""The outputs the figures of merit are made of, as rows of the state space, and static loads.

Every output here is linear in the state ``x = [q; q'; I]`` and the input ``u = [y; y']``
(road displacement and rate under each wheel) of
:attr:`regensus.model.assembly.SuspensionModel.state_space`, ``out = C x + D u``, so a
solver computes it in the time domain, from a harmonic response or from a PSD without
knowing what it is (:class:`OutputRows`, :meth:`OutputRows.extended` for the extended vector
of :mod:`regensus.model.energy`). Signs and conventions (see docs/model.md, "Figures of
merit"):

- body acceleration at a point (x forward, y left of the COG): the vertical acceleration
  ``z'' + x theta'' + y phi''`` of the body there, up positive [m/s^2] (a model without
  pitch or roll ignores that arm);
- pitch and roll angular acceleration [rad/s^2] (theta > 0 lifts the front, phi > 0 the
  left side);
- dynamic tyre force ``k_t (y - w) + c_t (y' - w')`` per corner [N], **compression
  positive**: the change of the force pressing the tyre on the road from its static value,
  so the wheel lifts off when it falls below minus the static load;
- stroke ``s = w - (z + x theta + y phi)`` per corner [m], **positive in compression**
  (the wheel moving up towards the body);
- static corner load (:func:`static_corner_loads_n`): the body share of the corner by the
  COG distances plus the wheel mass, times g.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from regensus import checks
from regensus.model.assembly import SuspensionModel
from regensus.model.energy import ExtendedLayout

__all__ = [
    "GRAVITY_M_PER_S2",
    "OutputRows",
    "state_space_rows",
    "body_point_acceleration_rows",
    "check_body_point",
    "merit_output_rows",
    "static_corner_loads_n",
]

#: Standard gravity [m/s^2] (the static loads).
GRAVITY_M_PER_S2 = 9.80665


@dataclass(frozen=True)
class OutputRows:
    """Linear outputs ``out = C x + D u`` of a model's state space, by name.

    Parameters
    ----------
    names : tuple of str
        One name per output, unit in the name (``"stroke_FL_m"``).
    C : ndarray, shape (n_outputs, n_states)
        Against the state ``x = [q; q'; I]``.
    D : ndarray, shape (n_outputs, 2 n_corners)
        Against the input ``u = [y; y']``.
    """

    names: tuple[str, ...]
    C: np.ndarray
    D: np.ndarray

    def __add__(self, other: "OutputRows") -> "OutputRows":
        return OutputRows(self.names + other.names, np.vstack([self.C, other.C]),
                          np.vstack([self.D, other.D]))

    def index(self, name: str) -> int:
        """Position of an output by name.

        Parameters
        ----------
        name : str
            One of :attr:`names`.
        """
        return self.names.index(checks.one_of("output", name, self.names))

    def extended(self, model: SuspensionModel) -> np.ndarray:
        """The rows on the extended vector ``w = [x; u; u']`` of :mod:`regensus.model.energy`.

        Parameters
        ----------
        model : SuspensionModel
            The model the rows belong to.

        Returns
        -------
        ndarray, shape (n_outputs, n_states + 4 n_corners)
            ``[C, D, 0]``: no output depends on the inputs' time derivatives.
        """
        at = ExtendedLayout(model)
        rows = np.zeros((len(self.names), at.size))
        rows[:, :model.n_states] = self.C
        rows[:, at.road] = self.D[:, :model.n_corners]
        rows[:, at.road_rate] = self.D[:, model.n_corners:]
        return rows


def state_space_rows(model: SuspensionModel, names) -> OutputRows:
    """Outputs of ``model.state_space`` by name, as :class:`OutputRows`.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    names : sequence of str
        Output names of the state space (``"stroke_F_m"``, ``"pitch_acceleration_rad_per_s2"``).

    Returns
    -------
    OutputRows
    """
    ss = model.state_space
    index = [ss.output_index(name) for name in names]
    return OutputRows(tuple(names), ss.C[index], ss.D[index])


def check_body_point(model: SuspensionModel, point_m, name: str = "seat_m") -> tuple[float, float]:
    """A point on the body, ``(x, y)`` metres forward and left of the COG, checked.

    The body spans the vehicle's wheels: ``-l_b <= x <= l_f`` (rear to front axle) and
    ``-l_r <= y <= l_l`` (right to left wheels), with the COG distances of the vehicle, the
    same for every model.

    Parameters
    ----------
    model : SuspensionModel
        Gives the vehicle's geometry.
    point_m : sequence of two float
        ``(x, y)`` [m].
    name : str, optional
        The point's name in an error message; default ``"seat_m"``.

    Returns
    -------
    tuple of float
        ``(x, y)``.

    Raises
    ------
    InputError
        If the point is not two finite numbers, or lies outside the body.
    """
    try:
        x, y = (float(value) for value in point_m)
    except (TypeError, ValueError):
        raise checks.invalid(name, point_m, "must be two numbers (x, y): metres forward and "
                             "left of the COG") from None
    vehicle = model.vehicle
    front, rear = vehicle.front_distance_m, vehicle.rear_distance_m
    left, right = vehicle.left_distance_m, vehicle.right_distance_m
    if not (math.isfinite(x) and math.isfinite(y) and -rear <= x <= front and -right <= y <= left):
        raise checks.invalid(name, point_m, f"must lie on the body: x in [{-rear:g}, {front:g}] m "
                             f"(rear to front axle) and y in [{-right:g}, {left:g}] m (right to "
                             f"left wheels), forward and left of the COG")
    return x + 0.0, y + 0.0


def body_point_acceleration_rows(model: SuspensionModel, x_m: float, y_m: float,
                                 name: str) -> OutputRows:
    """Vertical body acceleration ``z'' + x theta'' + y phi''`` at a point, up positive [m/s^2].

    A model without pitch (quarter) or roll (quarter, half) ignores that arm.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    x_m, y_m : float
        The point, forward and left of the COG [m] (see :func:`check_body_point`).
    name : str
        The output's name.

    Returns
    -------
    OutputRows
        One row.
    """
    arms = {"heave": 1.0, "pitch": float(x_m), "roll": float(y_m)}
    units = {"heave": "m", "pitch": "rad", "roll": "rad"}
    parts = state_space_rows(model, [f"{dof}_acceleration_{units[dof]}_per_s2"
                                     for dof in model.body_dofs])
    weights = np.array([arms[dof] for dof in model.body_dofs])
    return OutputRows((name,), weights[None] @ parts.C, weights[None] @ parts.D)


def merit_output_rows(model: SuspensionModel, seat_m=None) -> OutputRows:
    """Every output a figure of merit needs, in this order.

    ``body_acceleration_m_per_s2`` (vertical, at the COG), ``seat_acceleration_m_per_s2``
    (vertical, at `seat_m`, when given), ``pitch_acceleration_rad_per_s2`` (half, full),
    ``roll_acceleration_rad_per_s2`` (full), then ``tyre_force_<corner>_n`` and
    ``stroke_<corner>_m`` for each corner (signs in the module docstring).

    Parameters
    ----------
    model : SuspensionModel
        The model.
    seat_m : sequence of two float, optional
        A point on the body ``(x, y)`` [m] (checked by :func:`check_body_point`); default none.

    Returns
    -------
    OutputRows
    """
    rows = body_point_acceleration_rows(model, 0.0, 0.0, "body_acceleration_m_per_s2")
    if seat_m is not None:
        x, y = check_body_point(model, seat_m)
        rows = rows + body_point_acceleration_rows(model, x, y, "seat_acceleration_m_per_s2")
    angular = [f"{dof}_acceleration_rad_per_s2" for dof in model.body_dofs if dof != "heave"]
    names = model.corner_names
    return rows + state_space_rows(model, angular + [f"tyre_force_{c}_n" for c in names]
                                   + [f"stroke_{c}_m" for c in names])


def static_corner_loads_n(model: SuspensionModel) -> dict[str, float]:
    """The static load each tyre carries [N], by corner name.

    The body share of the corner plus the wheel mass, times g = 9.80665 m/s^2. The body
    share is the model's body mass (a quarter of the vehicle's, a half, or all of it) split
    between the axles by the COG distances (front ``l_b / L``, rear ``l_f / L``) and, on the
    full model, between the sides the same way (left ``l_r / B``, right ``l_l / B``) on both
    axles. (A body on four springs is statically indeterminate; this split is the elastic
    one of equal corners whenever the COG lies on a centre line, and the usual axle-by-axle
    reading otherwise.) The RSA's equivalent mass is mostly rotary inertia and carries no
    weight here.

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    dict of str to float
    """
    vehicle = model.vehicle
    base, track = vehicle.wheelbase_m, vehicle.track_width_m
    loads = {}
    for corner in model.corners:
        share = 1.0
        if "pitch" in model.body_dofs:  # front corners carry l_b / L, rear ones l_f / L
            share *= (vehicle.rear_distance_m if corner.x_m > 0 else vehicle.front_distance_m) / base
        if "roll" in model.body_dofs:
            share *= (vehicle.right_distance_m if corner.y_m > 0 else vehicle.left_distance_m) / track
        mass = model.body_mass_kg * share + vehicle.wheel_mass_kg
        loads[corner.name] = mass * GRAVITY_M_PER_S2
    return loads

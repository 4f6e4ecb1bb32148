"""The numerical health of an assembled model, checked once when it is built.

Every parameter has a valid range (:mod:`regensus.parameters.ranges`), but values each
inside their range can still combine into a model that double precision cannot solve: a
1000 t body on 0.1 kg wheels, or a soft heavy body on stiff light wheels whose natural
frequencies lie a factor 10^7 apart. :func:`check_conditioning` refuses such a model with
one line naming the parameters behind it:

* the mass matrix M must be finite, symmetric positive definite and of condition number
  at most :data:`MAX_MASS_CONDITION` (the state matrix holds M^-1; 1e10 keeps 6 digits);
* the damping and stiffness matrices must be finite;
* the undamped natural frequencies (K v = w^2 M v) must be positive and lie within a factor
  :data:`MAX_FREQUENCY_SPREAD` of each other (the lowest w^2 then keeps 4 digits next to
  the highest, and a time step that resolves the fastest mode can still cover the slowest);
* the state matrix must be finite and damp every mode: each eigenvalue's decay
  -Re(lambda) / |lambda| (the damping ratio of an oscillatory mode) at least
  :data:`MIN_DAMPING_RATIO`. An undamped mode never reaches a steady state, so neither the
  expected power nor a time average of it exists; every real suspension is far above this
  (the paper's least damped mode has about 0.1).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from regensus import checks
from regensus.errors import ParameterError

if TYPE_CHECKING:  # only for the annotations: assembly imports this module
    from regensus.model.assembly import SuspensionModel

__all__ = ["MAX_MASS_CONDITION", "MAX_FREQUENCY_SPREAD", "MIN_DAMPING_RATIO",
           "check_conditioning"]

#: Largest accepted condition number of the mass matrix M.
MAX_MASS_CONDITION = 1e10
#: Largest accepted ratio of the highest to the lowest undamped natural frequency.
MAX_FREQUENCY_SPREAD = 1e6

#: Smallest accepted decay rate per unit |eigenvalue| of the state matrix: far above the
#: rounding of the eigenvalues (about 1e-16 relative), far below any real vehicle.
MIN_DAMPING_RATIO = 1e-8

#: The parameters that damp the modes.
_DAMPING_PARAMETERS = ("vehicle.tyre_damping_n_s_per_m", "vehicle.shock_damping_n_s_per_m",
                       "harvester.loss_damping_n_s_per_m", "derived.electrical_damping_n_s_per_m")

#: The parameters that set the mass and the stiffness of each kind of freedom.
_FREEDOM_PARAMETERS = {
    "heave": ("vehicle.body_mass_kg", "vehicle.suspension_stiffness_n_per_m"),
    "pitch": ("vehicle.pitch_inertia_kg_m2", "vehicle.wheelbase_m"),
    "roll": ("vehicle.roll_inertia_kg_m2", "vehicle.track_width_m"),
    "wheel": ("vehicle.wheel_mass_kg", "vehicle.tyre_stiffness_n_per_m"),
}


def check_conditioning(model: "SuspensionModel") -> None:
    """Refuse a model that double precision cannot solve reliably.

    Parameters
    ----------
    model : SuspensionModel
        The assembled model (see :func:`regensus.model.assembly.build_model`).

    Raises
    ------
    ParameterError
        One line, ``(PARAMETERS) = (VALUES): must give the MODEL model ...``, naming the
        parameters whose values cause the problem.
    """
    mass, damping, stiffness = model.mass_matrix, model.damping_matrix, model.stiffness_matrix
    for what, matrix in (("mass", mass), ("damping", damping), ("stiffness", stiffness)):
        if not np.all(np.isfinite(matrix)):
            raise _refusal(model, _mass_extremes(model),
                           f"must give the {model.name} model a finite {what} matrix")
    masses = np.linalg.eigvalsh(mass)
    if not masses[0] > 0 or masses[-1] > MAX_MASS_CONDITION * masses[0]:
        condition = masses[-1] / masses[0] if masses[0] > 0 else np.inf
        raise _refusal(model, _mass_extremes(model),
                       f"must give the {model.name} model a mass matrix of condition number <= "
                       f"{MAX_MASS_CONDITION:.0e} (it is {condition:.3g}: these masses differ "
                       "too much for double precision)")
    omega2, vectors = _undamped_modes(mass, stiffness)
    spread = np.sqrt(omega2[-1] / omega2[0]) if omega2[0] > 0 else np.inf
    if not spread <= MAX_FREQUENCY_SPREAD:
        low, high = (_dominant_freedom(model, vectors[:, k]) for k in (0, -1))
        names = tuple(dict.fromkeys(_FREEDOM_PARAMETERS[low] + _FREEDOM_PARAMETERS[high]))
        hz = np.sqrt(np.maximum(omega2[[0, -1]], 0.0)) / (2 * np.pi)
        raise _refusal(model, names,
                       f"must give the {model.name} model natural frequencies within a factor "
                       f"{MAX_FREQUENCY_SPREAD:.0e} of each other (they span {hz[0]:.3g} Hz, "
                       f"{low}, to {hz[1]:.3g} Hz, {high}: too stiff a system for double "
                       "precision)")
    _check_damped(model)


def _check_damped(model: "SuspensionModel") -> None:
    """Refuse a model with a mode that (numerically) does not decay."""
    eigenvalues = np.linalg.eigvals(model.state_space.A)  # state_space checks A is finite
    decay = -eigenvalues.real / np.abs(eigenvalues)
    least = float(np.min(decay))
    if not least >= MIN_DAMPING_RATIO:
        raise _refusal(model, _DAMPING_PARAMETERS,
                       f"must damp every mode of the {model.name} model (the least damped has "
                       f"a decay ratio of {least:.3g} < {MIN_DAMPING_RATIO:.0e}: give the tyre, "
                       "the shock or the RSA some damping)")


def _undamped_modes(mass: np.ndarray, stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """w^2 and mode shapes of K v = w^2 M v, M positive definite (numpy only: no scipy at
    start-up, the CLI assembles models for ``--help``-fast commands too)."""
    lower = np.linalg.cholesky(mass)
    inverse = np.linalg.inv(lower)
    omega2, shapes = np.linalg.eigh(inverse @ stiffness @ inverse.T)
    return omega2, inverse.T @ shapes


def _refusal(model: "SuspensionModel", names: tuple[str, ...], rule: str) -> ParameterError:
    """The one-line error naming `names` with their values in `model`."""
    values = tuple(_value(model, name) for name in names)
    if len(names) == 1:
        return checks.invalid(names[0], values[0], rule, ParameterError)
    # Short renderings of the values: checks.invalid would show a long tuple by its shape.
    shown = ", ".join(checks.format_value(v) for v in values)
    return ParameterError(f"({', '.join(names)}) = ({shown}): {rule}")


def _value(model: "SuspensionModel", dotted: str) -> float:
    section, _, key = dotted.partition(".")
    if section == "derived":
        return getattr(model.harvester.derived(), key)
    return model.parameters.get(dotted)


def _mass_extremes(model: "SuspensionModel") -> tuple[str, ...]:
    """The heaviest and the lightest mass of the model, each as a mass at a wheel [kg]."""
    vehicle = model.vehicle
    arms_x = max((c.x_m ** 2 for c in model.corners), default=0.0)
    arms_y = max((c.y_m ** 2 for c in model.corners), default=0.0)
    candidates = {"vehicle.body_mass_kg": model.body_mass_kg,
                  "vehicle.wheel_mass_kg": vehicle.wheel_mass_kg,
                  "derived.equivalent_mass_kg": model.equivalent_mass_kg}
    if "pitch" in model.body_dofs and arms_x > 0:
        candidates["vehicle.pitch_inertia_kg_m2"] = model.pitch_inertia_kg_m2 / arms_x
    if "roll" in model.body_dofs and arms_y > 0:
        candidates["vehicle.roll_inertia_kg_m2"] = model.roll_inertia_kg_m2 / arms_y
    finite = {k: v for k, v in candidates.items() if np.isfinite(v)} or candidates
    heaviest = max(finite, key=finite.get)
    lightest = min(finite, key=finite.get)
    return (heaviest, lightest) if heaviest != lightest else (heaviest,)


def _dominant_freedom(model: "SuspensionModel", shape: np.ndarray) -> str:
    """The kind of freedom (heave, pitch, roll, wheel) with most kinetic energy in a mode."""
    energy = np.abs(shape) ** 2 * np.diag(model.mass_matrix)
    dof = model.dof_names[int(np.argmax(energy))]
    return "wheel" if dof.startswith("wheel") else dof

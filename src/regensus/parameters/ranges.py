"""The valid range of every parameter, and of the values derived from them, with the reason.

A range is physical, not only "positive": it holds a bench rig, a car and a loaded truck,
and it holds the paper's value divided and multiplied by 100 (the bracket of
``regensus calibrate``), but not a value that makes the model numerically singular or
overflow (1e300 kg). docs/model.md tabulates the ranges with the source of each bound.
Combinations of in-range values
that still give an ill-conditioned model are refused when the model is assembled
(:mod:`regensus.model.conditioning`).
"""

from __future__ import annotations

from dataclasses import dataclass

from regensus import checks
from regensus.errors import ParameterError

__all__ = ["ValidRange", "VALID_RANGES", "DERIVED_RANGES", "TRANSMISSIONS", "valid_range",
           "check_in_range"]


# Below 1 % a stage passes on almost nothing; the bound also keeps the product of the three
# efficiencies (Eq. (3)'s denominator) far from underflow.
_EFFICIENCY = "an efficiency; below 1 % the stage passes on almost nothing"


@dataclass(frozen=True)
class ValidRange:
    """The valid values of one parameter: ``low <= value <= high`` (or ``low < value``).

    Parameters
    ----------
    low, high : float
        The bounds, in the parameter's SI unit.
    unit : str
        The unit, shown in messages ("kg", "N/m").
    reason : str
        Why these bounds, in a few words (shown in the error message).
    low_open : bool, optional
        True when ``low`` itself is invalid (an efficiency of 0); default False.
    """

    low: float
    high: float
    unit: str
    reason: str
    low_open: bool = False

    def check(self, name: str, value) -> float:
        """`value` as a float, or the one-line :class:`ParameterError` naming the range.

        Parameters
        ----------
        name : str
            The parameter's dotted name, the ``NAME`` of the message.
        value : object
            The value to check.

        Returns
        -------
        float
        """
        return checks.in_interval(name, value, self.low, self.high,
                                  closed="right" if self.low_open else "both",
                                  error=ParameterError, unit=self.unit, why=self.reason)

    def to_dict(self) -> dict:
        """The range as plain data: ``low``, ``high``, ``unit``, ``reason``, ``low_open``."""
        return {"low": self.low, "high": self.high, "unit": self.unit, "reason": self.reason,
                "low_open": self.low_open}


_MASS = "a bench rig to a truck"
_INERTIA = "a 1 mm gear to a large flywheel"
_FAST_INERTIA = "a 1 mm gear to a large rotor (it turns i times faster)"

#: The valid range of each primary parameter, by dotted name.
VALID_RANGES: dict[str, ValidRange] = {
    "vehicle.body_mass_kg": ValidRange(0.1, 1e6, "kg", "a bench rig to a 1000 t load"),
    "vehicle.wheel_mass_kg": ValidRange(0.1, 1e4, "kg", "a rig's wheel to a truck axle"),
    "vehicle.tyre_stiffness_n_per_m": ValidRange(100.0, 1e8, "N/m", "a rig spring to a truck tyre"),
    "vehicle.tyre_damping_n_s_per_m": ValidRange(0.0, 1e6, "N s/m", "none to a truck's shock x 10"),
    "vehicle.suspension_stiffness_n_per_m": ValidRange(10.0, 1e8, "N/m", "a rig spring to a truck leaf"),
    "vehicle.shock_damping_n_s_per_m": ValidRange(0.0, 1e6, "N s/m", "none to a truck's shock x 10"),
    "vehicle.wheelbase_m": ValidRange(0.1, 30.0, "m", "a bench rig to a long bus"),
    "vehicle.track_width_m": ValidRange(0.1, 5.0, "m", "a bench rig to a mining truck"),
    "vehicle.pitch_inertia_kg_m2": ValidRange(1e-3, 1e7, "kg m^2", _MASS),
    "vehicle.roll_inertia_kg_m2": ValidRange(1e-3, 1e7, "kg m^2", _MASS),
    # Open at 0: an allowed travel of 0 is exceeded all the time; 1 m either side is beyond
    # any road vehicle's suspension (a car's is about 0.1 m, an off-road truck's 0.3 m).
    "vehicle.max_stroke_m": ValidRange(0.0, 1.0, "m", "travel either side of equilibrium, above "
                                       "0; 1 m is beyond any road vehicle's", low_open=True),
    "harvester.top_plate_mass_kg": ValidRange(1e-3, 1e3, "kg", "a gram to a tonne"),
    "harvester.planet_gear_mass_kg": ValidRange(1e-5, 100.0, "kg", "a 10 mg gear to 100 kg"),
    "harvester.coil_resistance_ohm": ValidRange(1e-3, 1e6, "ohm", "a thick coil to a fine one"),
    "harvester.load_resistance_ohm": ValidRange(1e-3, 1e6, "ohm", "a near short to a near open circuit"),
    "harvester.coil_inductance_h": ValidRange(1e-7, 10.0, "H", "a few turns to a large choke"),
    "harvester.gear_ratio": ValidRange(0.1, 1e4, "", "real gear trains, with margin"),
    "harvester.arm_inertia_kg_m2": ValidRange(1e-10, 100.0, "kg m^2", _INERTIA),
    "harvester.carrier_inertia_kg_m2": ValidRange(1e-10, 100.0, "kg m^2", _INERTIA),
    "harvester.planet_inertia_kg_m2": ValidRange(1e-10, 100.0, "kg m^2", _INERTIA),
    "harvester.generator_inertia_kg_m2": ValidRange(1e-10, 1.0, "kg m^2", _FAST_INERTIA),
    "harvester.sun_inertia_kg_m2": ValidRange(1e-10, 1.0, "kg m^2", _FAST_INERTIA),
    "harvester.flywheel_inertia_kg_m2": ValidRange(1e-10, 100.0, "kg m^2", _INERTIA),
    "harvester.planet_radius_m": ValidRange(1e-4, 1.0, "m", "a 0.1 mm to a 1 m gear"),
    "harvester.equivalent_radius_m": ValidRange(3e-4, 1.0, "m", "a 0.3 mm to a 1 m gear"),
    "harvester.rotor_radius_m": ValidRange(1e-4, 1.0, "m", "a 0.1 mm to a 1 m rotor"),
    "harvester.loss_damping_n_s_per_m": ValidRange(0.0, 1e6, "N s/m", "none to a truck's shock x 10"),
    "harvester.efficiency_top_plate": ValidRange(0.01, 1.0, "", _EFFICIENCY),
    "harvester.efficiency_planetary": ValidRange(0.01, 1.0, "", _EFFICIENCY),
    "harvester.efficiency_generator": ValidRange(0.01, 1.0, "", _EFFICIENCY),
    "harvester.generator_constant_v_s_per_rad": ValidRange(1e-5, 10.0, "V s/rad",
                                                           "a micro generator to a large motor"),
}

#: The valid range of each derived harvester value (:class:`DerivedHarvester` field), by
#: dotted name ``derived.NAME``; checked when the harvester is made.
DERIVED_RANGES: dict[str, ValidRange] = {
    "derived.equivalent_mass_kg": ValidRange(
        1e-3, 1e6, "kg", "Eq. (3) from the harvester's masses, inertias, gear_ratio and "
        "equivalent_radius_m; above 1000 t the inerter locks the stroke"),
    "derived.kappa_v_s_per_m": ValidRange(
        1e-6, 1e5, "V s/m", "k_e i / r from generator_constant_v_s_per_rad, gear_ratio and "
        "equivalent_radius_m"),
    "derived.electrical_pole_1_per_s": ValidRange(
        1e-2, 1e11, "1/s", "(R + R_e) / L_e from the resistances and coil_inductance_h: a "
        "circuit time constant from 10 ps to 100 s"),
    "derived.electrical_damping_n_s_per_m": ValidRange(
        0.0, 1e7, "N s/m", "kappa^2 / (R + R_e); above 1e7 N s/m the circuit locks the stroke"),
    "derived.eq3_loss_damping_n_s_per_m": ValidRange(
        0.0, 1e6, "N s/m", "Eq. (3)'s c_L, bounded as harvester.loss_damping_n_s_per_m"),
}


#: The valid values of ``harvester.transmission`` (a word, not a number), with what each is:
#: how the RSA's rotating output side (flywheel, planetary gear, generator) is coupled to the
#: stroke. See "The harvester as built: one-way clutch" in docs/model.md.
TRANSMISSIONS: dict[str, str] = {
    "linear": "always engaged both ways, the paper's linear inerter and damper (Eq. 3)",
    "one-way-clutch": "engaged in compression only; the output coasts on in extension",
    "motion-rectifier": "two clutches: engaged both ways, the output always turning one way",
}


def valid_range(dotted: str) -> ValidRange:
    """The valid range of a parameter (``vehicle.KEY``, ``harvester.KEY``) or derived value.

    Parameters
    ----------
    dotted : str
        ``section.key``, e.g. ``"harvester.gear_ratio"``, or ``"derived.kappa_v_s_per_m"``.

    Returns
    -------
    ValidRange

    Raises
    ------
    ParameterError
        If `dotted` has no range (the COG distances: they lie strictly between the axles or
        the tracks).
    """
    found = VALID_RANGES.get(dotted) or DERIVED_RANGES.get(dotted)
    if found is None:
        raise checks.invalid("parameter", dotted, "must be a parameter with a valid range: one "
                             f"of {', '.join(VALID_RANGES)}", ParameterError)
    return found


def check_in_range(section: str, values) -> None:
    """Check every ranged field of a parameter dataclass (or derived values) against its range.

    Parameters
    ----------
    section : str
        ``"vehicle"``, ``"harvester"`` or ``"derived"``; selects the ranges ``SECTION.*``.
    values : object
        An object with one attribute per key of the section (a dataclass instance).

    Raises
    ------
    ParameterError
        ``harvester.gear_ratio = 1e+200: must lie in [0.1, 10000] (real gear trains, ...)``
        for the first value outside its range.
    """
    table = DERIVED_RANGES if section == "derived" else VALID_RANGES
    prefix = f"{section}."
    for dotted, limits in table.items():
        if dotted.startswith(prefix):
            limits.check(dotted, getattr(values, dotted[len(prefix):]))

"""Vehicle and harvester parameters: presets, TOML files, overrides and derived values.

The baseline vehicle is the paper's Table 1 and the arm-teeth regenerative shock absorber
(RSA) its Table 2, with these readings of the damaged values:

* the flywheel inertia ``J_FW`` is missing from Table 2; 6.8e-3 kg m^2 puts the quarter
  model's main power peak at the paper's 8.6 Hz (:mod:`regensus.studies.calibration` recovers it);
* the sun-gear inertia printed "2.4E-7E-6" is read as 2.4e-7 kg m^2;
* the loss damping ``c_L`` is Table 2's 100 N s/m; Eq. (3)'s value (about 16.2 N s/m) is
  offered by setting ``loss_damping_n_s_per_m = "eq3"``.

Derived values (equivalent mass, Eq. (3)'s c_L, the electromechanical constant kappa) are
always computed from the primary values, never typed in.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping

from regensus import checks
from regensus.errors import DataFileError, ParameterError
from regensus.parameters.ranges import (
    DERIVED_RANGES,
    TRANSMISSIONS,
    VALID_RANGES,
    ValidRange,
    check_in_range,
    valid_range,
)
from regensus.parameter_input import (
    ParameterChanges,
    ParameterSection,
    file_label,
    invalid_file,
    read_toml,
    split_assignment,
    unknown_parameter,
)

__all__ = [
    "VehicleParameters", "HarvesterParameters", "DerivedHarvester", "ParameterSet",
    "EQ3_LOSS_DAMPING", "COG_POSITIONS", "TRANSMISSIONS", "load_parameters", "parse_assignment",
    "split_dotted", "ValidRange", "VALID_RANGES", "DERIVED_RANGES", "valid_range",
]

#: Value of ``loss_damping_n_s_per_m`` that selects Eq. (3)'s loss damping.
EQ3_LOSS_DAMPING = "eq3"


@dataclass(frozen=True)
class VehicleParameters(ParameterSection):
    """Parameters of the whole vehicle (the paper's Table 1); every corner is identical.

    The quarter model carries a quarter of the body mass, the half model half the body mass
    and half the pitch inertia (see :mod:`regensus.model.assembly`).

    Parameters
    ----------
    body_mass_kg : float
        Sprung mass of the whole vehicle, default 1200 kg.
    wheel_mass_kg : float
        Unsprung mass of one wheel assembly, default 40 kg.
    tyre_stiffness_n_per_m, tyre_damping_n_s_per_m : float
        Tyre stiffness (130 000 N/m) and damping (264.7 N s/m) of one corner.
    suspension_stiffness_n_per_m, shock_damping_n_s_per_m : float
        Suspension spring (26 000 N/m) and viscous shock damping (520 N s/m) of one corner.
    wheelbase_m, track_width_m : float
        Axle distance (3.2 m) and track width (1.4 m).
    pitch_inertia_kg_m2, roll_inertia_kg_m2 : float
        Body inertias about the centre of gravity (3000 and 574 kg m^2).
    cog_to_front_axle_m : float or None
        Longitudinal distance from the centre of gravity (COG) to the front axle; ``None``
        (default) means half the wheelbase.
    cog_to_left_track_m : float or None
        Lateral distance from the COG to the left wheels; ``None`` means half the track.
    max_stroke_m : float
        Allowed suspension travel either side of static equilibrium, default 0.1 m, in
        (0, 1] m. The stroke is measured from static equilibrium, positive in compression
        (wheel towards body); the working-space exceedance is the fraction of time
        ``|stroke| > max_stroke_m``. It changes no motion, only that figure of merit.
    """

    SECTION = "vehicle"
    _OPTIONAL = frozenset({"cog_to_front_axle_m", "cog_to_left_track_m"})

    body_mass_kg: float = 1200.0
    wheel_mass_kg: float = 40.0
    tyre_stiffness_n_per_m: float = 130_000.0
    tyre_damping_n_s_per_m: float = 264.7
    suspension_stiffness_n_per_m: float = 26_000.0
    shock_damping_n_s_per_m: float = 520.0
    wheelbase_m: float = 3.2
    track_width_m: float = 1.4
    pitch_inertia_kg_m2: float = 3000.0
    roll_inertia_kg_m2: float = 574.0
    cog_to_front_axle_m: float | None = None
    cog_to_left_track_m: float | None = None
    max_stroke_m: float = 0.1

    def __post_init__(self) -> None:
        check_in_range("vehicle", self)
        for key, span, between in (("cog_to_front_axle_m", self.wheelbase_m, "axles"),
                                   ("cog_to_left_track_m", self.track_width_m, "tracks")):
            if getattr(self, key) is not None:
                checks.in_interval(f"vehicle.{key}", getattr(self, key), 0.0, span,
                                   closed="neither", error=ParameterError, unit="m",
                                   why=f"the centre of gravity must lie strictly between the {between}")

    @classmethod
    def preset(cls, name: str = "baseline") -> "VehicleParameters":
        """The paper's baseline vehicle (Table 1).

        Parameters
        ----------
        name : str, optional
            The preset; the only one, and the default, is ``"baseline"``.

        Returns
        -------
        VehicleParameters

        Raises
        ------
        ParameterError
            ``vehicle preset = 'x': must be one of baseline`` for another name.
        """
        checks.one_of("vehicle preset", name, ("baseline",), ParameterError)
        return cls()

    @property
    def front_distance_m(self) -> float:
        """COG to front axle, l_f [m]."""
        return self.wheelbase_m / 2 if self.cog_to_front_axle_m is None else self.cog_to_front_axle_m

    @property
    def rear_distance_m(self) -> float:
        """COG to rear axle, l_b [m]."""
        return _decimal_difference(self.wheelbase_m, self.front_distance_m)

    @property
    def left_distance_m(self) -> float:
        """COG to the left wheels, l_l [m]."""
        return self.track_width_m / 2 if self.cog_to_left_track_m is None else self.cog_to_left_track_m

    @property
    def right_distance_m(self) -> float:
        """COG to the right wheels, l_r [m]."""
        return _decimal_difference(self.track_width_m, self.left_distance_m)

    def with_cog(self, position: str) -> "VehicleParameters":
        """Copy with the COG at one of the paper's positions ``centre``, ``a``, ``b``, ``c``.

        The paper's "shifted by 50 %" is read as half the distance from the geometric
        centre to the right track (a), to the front axle (b), or both (c); the inertias
        about the COG are unchanged.

        Parameters
        ----------
        position : {"centre", "a", "b", "c"}
            The COG position (case-insensitive).

        Returns
        -------
        VehicleParameters
        """
        key = checks.one_of("cog", position, COG_POSITIONS, ParameterError, case_sensitive=False)
        front_fraction, left_fraction = COG_POSITIONS[key]
        return dataclasses.replace(
            self,
            cog_to_front_axle_m=_decimal_product(front_fraction, self.wheelbase_m),
            cog_to_left_track_m=_decimal_product(left_fraction, self.track_width_m),
        )


# The COG distances are computed on the decimals the lengths were given as (their shortest
# repr) and rounded once, so they read as meant: 3.2 - 0.8 is 2.4, not 2.4000000000000004,
# and 0.75 x 1.4 is 1.05 (an ulp or so from the float arithmetic's result).
def _decimal_difference(a: float, b: float) -> float:
    return float(Fraction(repr(float(a))) - Fraction(repr(float(b))))


def _decimal_product(fraction: float, length: float) -> float:
    return float(Fraction(fraction) * Fraction(repr(float(length))))


#: COG positions of Fig. 11 as fractions (of wheelbase from the front axle, of track
#: width from the left wheels).
COG_POSITIONS: dict[str, tuple[float, float]] = {
    "centre": (0.5, 0.5),
    "a": (0.5, 0.75),   # right by half of centre-to-right-track: l_r = 0.35, l_l = 1.05
    "b": (0.25, 0.5),   # front by half of centre-to-front-axle: l_f = 0.8, l_b = 2.4
    "c": (0.25, 0.75),  # both
}


@dataclass(frozen=True)
class DerivedHarvester:
    """Values derived from :class:`HarvesterParameters` (never typed in).

    Attributes
    ----------
    equivalent_mass_kg : float
        Eq. (3)'s m_s, the inerter acting on the stroke [kg].
    eq3_loss_damping_n_s_per_m : float
        Eq. (3)'s c_L evaluated on the other parameters [N s/m].
    loss_damping_n_s_per_m : float
        The loss damping the models use (the parameter, or Eq. (3)'s value) [N s/m].
    kappa_v_s_per_m : float
        Electromechanical constant kappa = k_e i / r: EMF per stroke rate [V s/m], and the
        force per current on the stroke [N/A].
    total_resistance_ohm : float
        R + R_e [ohm].
    electrical_pole_1_per_s : float
        (R + R_e) / L_e, the circuit's pole [1/s].
    electrical_damping_n_s_per_m : float
        kappa^2 / (R + R_e), the damping the circuit adds at low frequency [N s/m].
    """

    equivalent_mass_kg: float
    eq3_loss_damping_n_s_per_m: float
    loss_damping_n_s_per_m: float
    kappa_v_s_per_m: float
    total_resistance_ohm: float
    electrical_pole_1_per_s: float
    electrical_damping_n_s_per_m: float


@dataclass(frozen=True)
class HarvesterParameters(ParameterSection):
    """Parameters of one arm-teeth regenerative shock absorber (the paper's Table 2).

    Parameters
    ----------
    top_plate_mass_kg : float
        m_tp, 3.72 kg.
    planet_gear_mass_kg : float
        m_P of one of the 4 planet gears, 0.049 kg.
    coil_resistance_ohm, load_resistance_ohm : float
        R and R_e, 10 ohm each.
    coil_inductance_h : float
        L_e, 9.4e-5 H.
    gear_ratio : float
        i, 22.6.
    arm_inertia_kg_m2, carrier_inertia_kg_m2, planet_inertia_kg_m2 : float
        J_am (1.92e-4), J_pcr (5.6e-7), J_P (5.6e-7) kg m^2.
    generator_inertia_kg_m2, sun_inertia_kg_m2 : float
        J_g (5.74e-6) and J_s (2.4e-7, the notes' reading of "2.4E-7E-6") kg m^2.
    flywheel_inertia_kg_m2 : float
        J_FW, missing from Table 2; 6.8e-3 kg m^2 (see :mod:`regensus.studies.calibration`).
    planet_radius_m, equivalent_radius_m, rotor_radius_m : float
        r_P (9.25e-3 m), r (3.268e-2 m), r_g (0.01 m).
    loss_damping_n_s_per_m : float or "eq3"
        c_L, a damper in parallel with the shock: Table 2's 100 N s/m, or ``"eq3"`` for
        Eq. (3)'s value.
    efficiency_top_plate, efficiency_planetary, efficiency_generator : float
        eta_tp (0.92), eta_pg (0.80), eta_g (0.65), used only by Eq. (3)'s c_L.
    generator_constant_v_s_per_rad : float
        k_e = Bl r_g, 0.018 V s/rad.
    transmission : {"linear", "one-way-clutch", "motion-rectifier"}
        How the output side (flywheel, gears, generator) is coupled to the stroke: the
        paper's always-engaged ``"linear"`` model (default), engaged in compression only, or
        in both directions with the output turning one way (:data:`TRANSMISSIONS`).
    """

    SECTION = "harvester"
    _KEYWORDS = {"loss_damping_n_s_per_m": (EQ3_LOSS_DAMPING,)}
    _CHOICES = {"transmission": tuple(TRANSMISSIONS)}

    top_plate_mass_kg: float = 3.72
    planet_gear_mass_kg: float = 0.049
    coil_resistance_ohm: float = 10.0
    load_resistance_ohm: float = 10.0
    coil_inductance_h: float = 9.4e-5
    gear_ratio: float = 22.6
    arm_inertia_kg_m2: float = 1.92e-4
    carrier_inertia_kg_m2: float = 5.6e-7
    planet_inertia_kg_m2: float = 5.6e-7
    generator_inertia_kg_m2: float = 5.74e-6
    sun_inertia_kg_m2: float = 2.4e-7
    flywheel_inertia_kg_m2: float = 6.8e-3
    planet_radius_m: float = 9.25e-3
    equivalent_radius_m: float = 3.268e-2
    rotor_radius_m: float = 0.01
    loss_damping_n_s_per_m: float | str = 100.0
    efficiency_top_plate: float = 0.92
    efficiency_planetary: float = 0.80
    efficiency_generator: float = 0.65
    generator_constant_v_s_per_rad: float = 0.018
    transmission: str = "linear"

    def __post_init__(self) -> None:
        checks.one_of("harvester.transmission", self.transmission, TRANSMISSIONS, ParameterError)
        eq3 = self.loss_damping_n_s_per_m == EQ3_LOSS_DAMPING
        for dotted, limits in VALID_RANGES.items():
            section, _, key = dotted.partition(".")
            if section == "harvester" and not (eq3 and key == "loss_damping_n_s_per_m"):
                limits.check(dotted, getattr(self, key))
        # Derived values, once the primaries are known to be in range (no overflow): Eq. (3)'s
        # c_L only when it is the one used.
        derived = self.derived()
        for dotted, limits in DERIVED_RANGES.items():
            key = dotted.partition(".")[2]
            if key != "eq3_loss_damping_n_s_per_m" or eq3:
                limits.check(dotted, getattr(derived, key))

    @classmethod
    def preset(cls, name: str = "arm-teeth") -> "HarvesterParameters":
        """The paper's arm-teeth RSA (Table 2).

        Parameters
        ----------
        name : str, optional
            The preset; the only one, and the default, is ``"arm-teeth"``.

        Returns
        -------
        HarvesterParameters

        Raises
        ------
        ParameterError
            ``harvester preset = 'x': must be one of arm-teeth`` for another name.
        """
        checks.one_of("harvester preset", name, ("arm-teeth",), ParameterError)
        return cls()

    def derived(self) -> DerivedHarvester:
        """Derived values: Eq. (3)'s m_s and c_L, kappa, the circuit's pole."""
        r2 = self.equivalent_radius_m ** 2
        i = self.gear_ratio
        carrier_side = (self.flywheel_inertia_kg_m2 + self.arm_inertia_kg_m2
                        + self.carrier_inertia_kg_m2
                        + 4.0 * (self.planet_inertia_kg_m2
                                 + self.planet_gear_mass_kg * self.planet_radius_m ** 2))
        generator_side = (self.generator_inertia_kg_m2 + self.sun_inertia_kg_m2) * i ** 2
        equivalent_mass = self.top_plate_mass_kg + carrier_side / r2 + generator_side / r2
        total_resistance = self.coil_resistance_ohm + self.load_resistance_ohm
        efficiency = self.efficiency_top_plate * self.efficiency_planetary * self.efficiency_generator
        eq3_loss = (self.generator_constant_v_s_per_rad ** 2 * i ** 2
                    / (r2 * efficiency * total_resistance))
        loss = eq3_loss if self.loss_damping_n_s_per_m == EQ3_LOSS_DAMPING else float(self.loss_damping_n_s_per_m)
        kappa = self.generator_constant_v_s_per_rad * i / self.equivalent_radius_m
        return DerivedHarvester(
            equivalent_mass_kg=equivalent_mass,
            eq3_loss_damping_n_s_per_m=eq3_loss,
            loss_damping_n_s_per_m=loss,
            kappa_v_s_per_m=kappa,
            total_resistance_ohm=total_resistance,
            electrical_pole_1_per_s=total_resistance / self.coil_inductance_h,
            electrical_damping_n_s_per_m=kappa ** 2 / total_resistance,
        )


@dataclass(frozen=True)
class ParameterSet:
    """A vehicle and its harvester (one identical RSA at every corner).

    Parameters
    ----------
    vehicle : VehicleParameters, optional
        The vehicle; default the paper's baseline (Table 1).
    harvester : HarvesterParameters, optional
        The RSA at each corner; default the paper's arm-teeth RSA (Table 2).
    """

    vehicle: VehicleParameters = field(default_factory=VehicleParameters)
    harvester: HarvesterParameters = field(default_factory=HarvesterParameters)

    _SECTIONS = ("vehicle", "harvester")

    @classmethod
    def from_toml(cls, vehicle_file: str | Path | None = None,
                  harvester_file: str | Path | None = None) -> "ParameterSet":
        """Read parameters from TOML files.

        Each file may hold a ``[vehicle]`` and/or a ``[harvester]`` section; a vehicle file
        is expected to hold ``[vehicle]`` and a harvester file ``[harvester]``. Keys not
        given keep the preset's values. Both files are applied together, then checked (a
        rule across parameters, such as the COG inside the wheelbase, is judged on the
        final values).

        Parameters
        ----------
        vehicle_file, harvester_file : str or path-like, optional
            TOML files with a ``[vehicle]`` and a ``[harvester]`` section; default none.

        Returns
        -------
        ParameterSet

        Raises
        ------
        DataFileError
            If a file is missing or is not valid TOML, or has an unknown section.
        ParameterError
            On an unknown key (the nearest one is suggested) or an invalid value.
        """
        return load_parameters(vehicle_file, harvester_file)

    def updated(self, data: Mapping[str, Any], source: str = "") -> "ParameterSet":
        """Copy with values from a ``{"vehicle": {...}, "harvester": {...}}`` mapping.

        Parameters
        ----------
        data : mapping
            Section name to a mapping of keys to values, applied together then checked.
        source : str, optional
            What the values came from (``"vehicle file v.toml"``), put before the name in
            an error message (``vehicle file v.toml, vehicle.wheel_mass_kg = -1.0: ...``);
            default none.

        Returns
        -------
        ParameterSet
        """
        changes = ParameterChanges(_SECTION_CLASSES)
        changes.add_mapping(data, f"{source}, " if source else "")
        return self.with_changes(changes)

    def with_assignments(self, assignments: list[str] | tuple[str, ...]) -> "ParameterSet":
        """Apply ``section.key=value`` strings (the CLI's ``--set``) as a whole.

        All assignments are applied first, then checked together, so their order never
        changes the outcome: ``vehicle.wheelbase_m=5`` and ``vehicle.cog_to_front_axle_m=4``
        are accepted in either order. A parameter set twice is refused as ambiguous.

        Parameters
        ----------
        assignments : sequence of str
            For example ``["harvester.load_resistance_ohm=20"]``.

        Returns
        -------
        ParameterSet

        Raises
        ------
        ParameterError
            On a malformed assignment, an unknown name, a parameter set twice or an invalid
            value (the message starts ``--set``).
        """
        return self.with_changes(ParameterChanges(_SECTION_CLASSES), assignments)

    def with_changes(self, changes: ParameterChanges, assignments=()) -> "ParameterSet":
        """Copy with `changes` and then `assignments` applied at once, then checked.

        Parameters
        ----------
        changes : ParameterChanges
            Values already read (from files), each with where it came from.
        assignments : sequence of str, optional
            ``section.key=value`` strings over them; default none.

        Returns
        -------
        ParameterSet
        """
        for text in assignments:
            changes.add_assignment(*parse_assignment(text))
        sections = changes.apply({"vehicle": self.vehicle, "harvester": self.harvester})
        return ParameterSet(sections["vehicle"], sections["harvester"])

    def get(self, dotted: str) -> Any:
        """Value of ``section.key``.

        Parameters
        ----------
        dotted : str
            A dotted parameter name, e.g. ``"vehicle.body_mass_kg"``.

        Returns
        -------
        float or str or None
        """
        section, key = split_dotted(dotted)
        return getattr(getattr(self, section), key)

    def to_dict(self) -> dict[str, Any]:
        """Resolved parameters and derived values as plain data.

        Returns
        -------
        dict
            ``{"vehicle": ..., "harvester": ..., "derived": ...}``; the COG distances are
            resolved to numbers.
        """
        derived = dataclasses.asdict(self.harvester.derived())
        vehicle = self.vehicle.to_dict()
        vehicle["cog_to_front_axle_m"] = self.vehicle.front_distance_m
        vehicle["cog_to_left_track_m"] = self.vehicle.left_distance_m
        return {"vehicle": vehicle, "harvester": self.harvester.to_dict(), "derived": derived}


def split_dotted(dotted: str, name: str = "parameter") -> tuple[str, str]:
    """Split a dotted parameter name ``section.key`` into its parts, checking both.

    Parameters
    ----------
    dotted : str
        For example ``"harvester.flywheel_inertia_kg_m2"``.
    name : str, optional
        What the dotted name was given as, the ``NAME`` of an error message; default
        ``"parameter"``.

    Returns
    -------
    tuple of str
        ``(section, key)``.

    Raises
    ------
    ParameterError
        On an unknown section or key (the nearest valid key is suggested).
    """
    section, _, key = dotted.partition(".")
    if section not in ParameterSet._SECTIONS or not key:
        raise checks.invalid(name, dotted, "must be written section.key with section vehicle or "
                             "harvester, e.g. harvester.flywheel_inertia_kg_m2", ParameterError)
    known = (VehicleParameters if section == "vehicle" else HarvesterParameters).keys()
    if key not in known:
        raise unknown_parameter(section, key, known, label=name)
    return section, key


def parse_assignment(text: str) -> tuple[str, str, str]:
    """Split ``section.key=value`` into its parts, checking the name.

    Parameters
    ----------
    text : str
        The assignment, as given to ``--set``.

    Returns
    -------
    tuple of str
        ``(section, key, value)``, the value still as text.

    Raises
    ------
    ParameterError
        If there is no ``=``, the section is not ``vehicle``/``harvester`` or the key is
        unknown.
    """
    name, value = split_assignment(text)
    section, key = split_dotted(name, name="--set")
    return section, key, value


def load_parameters(vehicle_file: str | Path | None = None,
                    harvester_file: str | Path | None = None,
                    assignments: list[str] | tuple[str, ...] = ()) -> ParameterSet:
    """The presets changed by the TOML files and the ``section.key=value`` assignments.

    Every value is read first (a file's value, then an assignment's, replaces the preset's;
    an assignment replaces a file's), then all are checked together on the final values,
    so the order of the assignments never changes the outcome. A parameter assigned twice
    is refused as ambiguous.

    Parameters
    ----------
    vehicle_file, harvester_file : str or path-like, optional
        TOML files (see :meth:`ParameterSet.from_toml`); default none.
    assignments : sequence of str, optional
        ``section.key=value`` strings, over the files; default none.

    Returns
    -------
    ParameterSet

    Raises
    ------
    DataFileError
        If a file is missing, is not valid TOML, or has an unknown section.
    ParameterError
        On an unknown key, a parameter assigned twice or an invalid value; the message
        names where the value came from (``vehicle file v.toml, ...``, ``--set ...``).
    """
    changes = ParameterChanges(_SECTION_CLASSES)
    for path, expected in ((vehicle_file, "vehicle"), (harvester_file, "harvester")):
        if path is None:
            continue
        data = read_toml(path, expected)
        if expected not in data:
            found = ", ".join(f"[{name}]" for name in sorted(data)) or "nothing"
            raise invalid_file(f"{expected} file", path,
                               f"must hold a [{expected}] section (found {found})")
        changes.add_mapping(data, f"{file_label(expected, path)}, ")
    return ParameterSet().with_changes(changes, assignments)


#: The parameter class of each section.
_SECTION_CLASSES = {"vehicle": VehicleParameters, "harvester": HarvesterParameters}

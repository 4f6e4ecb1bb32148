"""Hypothesis strategies over the space of physically valid vehicles and harvesters.

Every positive parameter is drawn log-uniformly within a factor 5 either way of the paper's
value (Tables 1 and 2), every efficiency uniformly in [0.3, 1], and the centre of gravity
(COG) anywhere between 20 % and 80 % of the wheelbase and of the track. The loss damping is
a number in the same factor-5 band or Eq. (3)'s value. Shrinking moves a value towards the
paper's, so a failing example is reported as close to the baseline as hypothesis can get it.

Each band is clipped to the parameter's official valid range
(``regensus.parameters.ranges.VALID_RANGES``, issue 9 item 1) when the package has one;
:func:`values_in_official_ranges` draws anywhere in those (much wider) ranges.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import settings, strategies as st

from regensus.parameters import EQ3_LOSS_DAMPING, HarvesterParameters, ParameterSet, VehicleParameters

#: Largest factor a parameter is moved from the paper's value (either way).
SPREAD = 5.0

#: Efficiencies are drawn in [EFFICIENCY_MIN, 1].
EFFICIENCY_MIN = 0.3

_VEHICLE_SCALED = ("body_mass_kg", "wheel_mass_kg", "tyre_stiffness_n_per_m",
                   "tyre_damping_n_s_per_m", "suspension_stiffness_n_per_m",
                   "shock_damping_n_s_per_m", "wheelbase_m", "track_width_m",
                   "pitch_inertia_kg_m2", "roll_inertia_kg_m2")
_HARVESTER_SCALED = ("top_plate_mass_kg", "planet_gear_mass_kg", "coil_resistance_ohm",
                     "load_resistance_ohm", "coil_inductance_h", "gear_ratio",
                     "arm_inertia_kg_m2", "carrier_inertia_kg_m2", "planet_inertia_kg_m2",
                     "generator_inertia_kg_m2", "sun_inertia_kg_m2", "flywheel_inertia_kg_m2",
                     "planet_radius_m", "equivalent_radius_m", "rotor_radius_m",
                     "generator_constant_v_s_per_rad")
_EFFICIENCIES = ("efficiency_top_plate", "efficiency_planetary", "efficiency_generator")


def examples(fraction: float = 1.0) -> settings:
    """Settings running `fraction` of the loaded profile's max_examples (at least 3).

    Costly properties (a time-domain run per example) take a fraction, so the CI profile
    stays within its time budget and ``HYPOTHESIS_PROFILE=thorough`` still scales them up.
    """
    return settings(max_examples=max(3, round(settings.default.max_examples * fraction)))


def around(value: float, spread: float = SPREAD) -> st.SearchStrategy[float]:
    """Log-uniform in [value / spread, value * spread], shrinking towards `value`."""
    return st.floats(-math.log(spread), math.log(spread)).map(lambda e: value * math.exp(e))


def official_range(dotted: str) -> tuple[float, float]:
    """The valid range of a parameter from :mod:`regensus.parameters.ranges`, if there is one.

    (-inf, inf) when the package has no range table (the strategies then rely on their
    own band alone).
    """
    try:
        from regensus.parameters.ranges import VALID_RANGES
    except ImportError:
        return -math.inf, math.inf
    limits = VALID_RANGES.get(dotted)
    return (limits.low, limits.high) if limits is not None else (-math.inf, math.inf)


def around_within(dotted: str, value: float, spread: float = SPREAD) -> st.SearchStrategy[float]:
    """:func:`around` `value`, clipped to the parameter's official valid range."""
    low, high = official_range(dotted)
    return around(value, spread).map(lambda x: min(max(x, low), high))


def _scaled(cls, names) -> dict:
    defaults = cls()
    return {name: around_within(f"{cls.SECTION}.{name}", getattr(defaults, name)) for name in names}


@st.composite
def vehicles(draw, centred: bool = False) -> VehicleParameters:
    """A physically valid vehicle; ``centred=True`` keeps the COG on the centre line."""
    values = {name: draw(s) for name, s in _scaled(VehicleParameters, _VEHICLE_SCALED).items()}
    front = draw(st.one_of(st.none(), st.floats(0.2, 0.8)))
    if front is not None:
        values["cog_to_front_axle_m"] = front * values["wheelbase_m"]
    if not centred:
        left = draw(st.one_of(st.none(), st.floats(0.2, 0.8)))
        if left is not None:
            values["cog_to_left_track_m"] = left * values["track_width_m"]
    return VehicleParameters(**values)


@st.composite
def harvesters(draw) -> HarvesterParameters:
    """A physically valid arm-teeth RSA."""
    values = {name: draw(s) for name, s in _scaled(HarvesterParameters, _HARVESTER_SCALED).items()}
    for name in _EFFICIENCIES:
        values[name] = draw(st.floats(max(EFFICIENCY_MIN, official_range(f"harvester.{name}")[0]), 1.0))
    values["loss_damping_n_s_per_m"] = draw(st.one_of(
        around_within("harvester.loss_damping_n_s_per_m", HarvesterParameters().loss_damping_n_s_per_m),
        st.just(EQ3_LOSS_DAMPING)))
    return HarvesterParameters(**values)


@st.composite
def parameter_sets(draw, centred: bool = False) -> ParameterSet:
    """A vehicle and its harvester, both drawn (see :func:`vehicles`, :func:`harvesters`)."""
    return ParameterSet(draw(vehicles(centred=centred)), draw(harvesters()))


def slowest_decay_rate(model) -> float:
    """Smallest |Re(eigenvalue)| of the model's state matrix [1/s]."""
    return float(np.min(np.abs(np.linalg.eigvals(model.state_space.A).real)))


def official_ranges() -> dict:
    """The package's table of valid ranges by dotted name, or ``{}`` without one."""
    try:
        from regensus.parameters.ranges import VALID_RANGES
    except ImportError:
        return {}
    return dict(VALID_RANGES)


def _anywhere_in(low: float, high: float, with_zero: bool) -> st.SearchStrategy[float]:
    """Log-uniform over [low, high]; over [1e-6 high, high] when low <= 0, or also exactly 0."""
    if low > 0:
        return st.floats(math.log(low), math.log(high)).map(lambda e: min(max(math.exp(e), low), high))
    inside = st.floats(math.log(1e-6 * high), math.log(high)).map(lambda e: min(math.exp(e), high))
    return st.one_of(st.just(0.0), inside) if with_zero else inside


@st.composite
def values_in_official_ranges(draw, with_zero: bool = False) -> dict:
    """``{"vehicle": {...}, "harvester": {...}}`` with every value anywhere in its valid range.

    Combinations can still be refused (a derived value out of its range, or an
    ill-conditioned model): that is a valid outcome, so these are plain values, not
    parameter objects. A range starting at 0 (the dampings) is drawn log-uniformly over its
    top six decades, and also exactly 0 when `with_zero` (see the strict xfail test of
    tests/properties/test_model_properties.py: zero damping everywhere is in range today).
    """
    data: dict = {"vehicle": {}, "harvester": {}}
    for dotted, limits in sorted(official_ranges().items()):
        section, key = dotted.split(".", 1)
        if section in data:
            data[section][key] = draw(_anywhere_in(limits.low, limits.high, with_zero and not limits.low_open))
    return data

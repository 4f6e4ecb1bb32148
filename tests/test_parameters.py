"""Tests of regensus.parameters: Eq. (3) by hand, TOML round trip, overrides, unknown keys,
every validation rule, the COG positions of Fig. 11."""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import pytest

from regensus.errors import DataFileError, ParameterError
from regensus.parameters import (
    COG_POSITIONS,
    EQ3_LOSS_DAMPING,
    HarvesterParameters,
    ParameterSet,
    VehicleParameters,
    load_parameters,
    parse_assignment,
)

# --------------------------------------------------------------------------------------
# Baseline values and Eq. (3) by hand
# --------------------------------------------------------------------------------------


def test_baseline_tables():
    v = VehicleParameters.preset()
    assert (v.body_mass_kg, v.wheel_mass_kg, v.tyre_stiffness_n_per_m, v.tyre_damping_n_s_per_m,
            v.suspension_stiffness_n_per_m, v.shock_damping_n_s_per_m, v.wheelbase_m,
            v.track_width_m, v.pitch_inertia_kg_m2, v.roll_inertia_kg_m2) == \
        (1200.0, 40.0, 130000.0, 264.7, 26000.0, 520.0, 3.2, 1.4, 3000.0, 574.0)
    assert (v.front_distance_m, v.rear_distance_m, v.left_distance_m, v.right_distance_m) == \
        (1.6, 1.6, 0.7, 0.7)
    h = HarvesterParameters.preset()
    assert h.flywheel_inertia_kg_m2 == 6.8e-3
    assert h.sun_inertia_kg_m2 == 2.4e-7
    assert h.loss_damping_n_s_per_m == 100.0
    assert (h.coil_resistance_ohm, h.load_resistance_ohm, h.coil_inductance_h, h.gear_ratio) == \
        (10.0, 10.0, 9.4e-5, 22.6)
    with pytest.raises(ParameterError, match=r"vehicle preset = 'sport': must be one of baseline"):
        VehicleParameters.preset("sport")
    with pytest.raises(ParameterError, match=r"harvester preset = 'ball-screw': must be one of arm-teeth"):
        HarvesterParameters.preset("ball-screw")


def test_equivalent_mass_by_hand():
    r2 = 3.268e-2 ** 2
    carrier = 6.8e-3 + 1.92e-4 + 5.6e-7 + 4 * (5.6e-7 + 0.049 * 9.25e-3 ** 2)
    generator = (5.74e-6 + 2.4e-7) * 22.6 ** 2
    m_s = 3.72 + carrier / r2 + generator / r2
    assert m_s == pytest.approx(13.145, abs=5e-4)
    d = HarvesterParameters().derived()
    assert d.equivalent_mass_kg == pytest.approx(m_s, rel=1e-13)
    # Each group of Eq. (3): top plate 3.72 kg, carrier side ~6.57 kg, generator side ~2.86 kg.
    assert carrier / r2 == pytest.approx(6.5652, abs=1e-3)
    assert generator / r2 == pytest.approx(2.8599, abs=1e-3)


def test_kappa_and_eq3_loss_damping_by_hand():
    d = HarvesterParameters().derived()
    kappa = 0.018 * 22.6 / 3.268e-2
    assert d.kappa_v_s_per_m == pytest.approx(kappa, rel=1e-14)
    assert kappa == pytest.approx(12.448, abs=1e-3)
    c_l = 0.018 ** 2 * 22.6 ** 2 / (3.268e-2 ** 2 * 0.92 * 0.80 * 0.65 * 20.0)
    assert c_l == pytest.approx(16.19, abs=5e-3)
    assert d.eq3_loss_damping_n_s_per_m == pytest.approx(c_l, rel=1e-13)
    assert d.loss_damping_n_s_per_m == 100.0
    assert d.total_resistance_ohm == 20.0
    assert d.electrical_pole_1_per_s == pytest.approx(20.0 / 9.4e-5, rel=1e-14)
    assert d.electrical_damping_n_s_per_m == pytest.approx(kappa ** 2 / 20.0, rel=1e-13)


def test_eq3_loss_damping_option():
    h = HarvesterParameters().with_values(loss_damping_n_s_per_m="eq3")
    assert h.loss_damping_n_s_per_m == EQ3_LOSS_DAMPING
    d = h.derived()
    assert d.loss_damping_n_s_per_m == d.eq3_loss_damping_n_s_per_m == pytest.approx(16.1948, abs=1e-3)
    # Eq. (3)'s value follows the resistances and efficiencies.
    h2 = h.with_values(load_resistance_ohm=30.0, efficiency_generator=0.5)
    assert h2.derived().loss_damping_n_s_per_m == pytest.approx(
        16.194838674855767 * 20.0 / 40.0 * 0.65 / 0.5, rel=1e-12)
    # Also through --set and upper case.
    params = ParameterSet().with_assignments(["harvester.loss_damping_n_s_per_m=EQ3"])
    assert params.harvester.loss_damping_n_s_per_m == "eq3"
    with pytest.raises(ParameterError, match=r"must be a number or 'eq3'"):
        HarvesterParameters().with_values(loss_damping_n_s_per_m="eq4")


# --------------------------------------------------------------------------------------
# COG positions
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("position,lf,lb,ll,lr", [
    ("centre", 1.6, 1.6, 0.7, 0.7),
    ("a", 1.6, 1.6, 1.05, 0.35),
    ("b", 0.8, 2.4, 0.7, 0.7),
    ("c", 0.8, 2.4, 1.05, 0.35),
    (" C ", 0.8, 2.4, 1.05, 0.35),
])
def test_cog_positions(position, lf, lb, ll, lr):
    v = VehicleParameters().with_cog(position)
    got = (v.front_distance_m, v.rear_distance_m, v.left_distance_m, v.right_distance_m)
    assert got == pytest.approx((lf, lb, ll, lr), abs=1e-12)
    # The inertias about the COG stay as they are.
    assert (v.pitch_inertia_kg_m2, v.roll_inertia_kg_m2, v.body_mass_kg) == (3000.0, 574.0, 1200.0)


def test_cog_position_names():
    assert set(COG_POSITIONS) == {"centre", "a", "b", "c"}
    with pytest.raises(ParameterError, match=r"cog = 'd': must be one of centre, a, b, c"):
        VehicleParameters().with_cog("d")


def test_explicit_cog_distances():
    v = VehicleParameters().with_values(cog_to_front_axle_m=1.0, cog_to_left_track_m=0.5)
    assert (v.front_distance_m, v.rear_distance_m) == pytest.approx((1.0, 2.2))
    assert (v.left_distance_m, v.right_distance_m) == pytest.approx((0.5, 0.9))
    d = ParameterSet(v).to_dict()["vehicle"]
    assert (d["cog_to_front_axle_m"], d["cog_to_left_track_m"]) == (1.0, 0.5)
    d0 = ParameterSet().to_dict()["vehicle"]
    assert (d0["cog_to_front_axle_m"], d0["cog_to_left_track_m"]) == (1.6, 0.7)


# --------------------------------------------------------------------------------------
# Validation rules
# --------------------------------------------------------------------------------------

POSITIVE_VEHICLE = ["body_mass_kg", "wheel_mass_kg", "tyre_stiffness_n_per_m",
                    "suspension_stiffness_n_per_m", "wheelbase_m", "track_width_m",
                    "pitch_inertia_kg_m2", "roll_inertia_kg_m2"]
NON_NEGATIVE_VEHICLE = ["tyre_damping_n_s_per_m", "shock_damping_n_s_per_m"]
POSITIVE_HARVESTER = ["top_plate_mass_kg", "planet_gear_mass_kg", "coil_resistance_ohm",
                      "load_resistance_ohm", "coil_inductance_h", "gear_ratio",
                      "arm_inertia_kg_m2", "carrier_inertia_kg_m2", "planet_inertia_kg_m2",
                      "generator_inertia_kg_m2", "sun_inertia_kg_m2", "flywheel_inertia_kg_m2",
                      "planet_radius_m", "equivalent_radius_m", "rotor_radius_m",
                      "generator_constant_v_s_per_rad"]
EFFICIENCIES = ["efficiency_top_plate", "efficiency_planetary", "efficiency_generator"]
BAD_POSITIVE = [0.0, -1.0, math.nan, math.inf, -math.inf]


def test_every_key_has_a_rule():
    covered = set(POSITIVE_VEHICLE + NON_NEGATIVE_VEHICLE) | {"cog_to_front_axle_m", "cog_to_left_track_m",
                                                               "max_stroke_m"}
    assert covered == set(VehicleParameters.keys())
    covered = set(POSITIVE_HARVESTER + EFFICIENCIES) | {"loss_damping_n_s_per_m", "transmission"}
    assert covered == set(HarvesterParameters.keys())


@pytest.mark.parametrize("key", POSITIVE_VEHICLE)
@pytest.mark.parametrize("value", BAD_POSITIVE)
def test_vehicle_positive(key, value):
    with pytest.raises(ParameterError, match=rf"^vehicle\.{key} = .*: must lie in \[[^,]+, [^\]]+\]"):
        VehicleParameters().with_values(**{key: value})


@pytest.mark.parametrize("value", BAD_POSITIVE + [1.0000001, 1e300])
def test_max_stroke_refused_outside_its_range_in_one_line(value):
    # 0 is refused too: an allowed travel of nothing is exceeded all the time.
    with pytest.raises(ParameterError) as info:
        VehicleParameters().with_values(max_stroke_m=value)
    text = str(info.value)
    assert text.startswith("vehicle.max_stroke_m = ") and ": must lie in (0, 1] m (" in text
    assert "\n" not in text
    assert VehicleParameters().max_stroke_m == 0.1
    assert VehicleParameters().with_values(max_stroke_m=1.0).max_stroke_m == 1.0


@pytest.mark.parametrize("key", POSITIVE_HARVESTER)
@pytest.mark.parametrize("value", BAD_POSITIVE)
def test_harvester_positive(key, value):
    with pytest.raises(ParameterError, match=rf"^harvester\.{key} = .*: must lie in \[[^,]+, [^\]]+\]"):
        HarvesterParameters().with_values(**{key: value})


@pytest.mark.parametrize("key", NON_NEGATIVE_VEHICLE)
def test_vehicle_dampings_non_negative(key):
    assert getattr(VehicleParameters().with_values(**{key: 0.0}), key) == 0.0
    for value in (-1e-9, math.nan, math.inf):
        with pytest.raises(ParameterError, match=rf"^vehicle\.{key} = .*: must lie in \[0, "):
            VehicleParameters().with_values(**{key: value})


def test_loss_damping_non_negative():
    assert HarvesterParameters().with_values(loss_damping_n_s_per_m=0.0).derived().loss_damping_n_s_per_m == 0.0
    for value in (-1.0, math.nan, "inf", "-5"):
        with pytest.raises(ParameterError, match=r"harvester\.loss_damping_n_s_per_m"):
            HarvesterParameters().with_values(loss_damping_n_s_per_m=value)


@pytest.mark.parametrize("key", EFFICIENCIES)
def test_efficiencies(key):
    assert getattr(HarvesterParameters().with_values(**{key: 1.0}), key) == 1.0
    assert getattr(HarvesterParameters().with_values(**{key: 0.01}), key) == 0.01
    for value in (0.0, 1e-3, 7.7e-268, -0.1, 1.0000001, 92.0, math.nan, math.inf):
        with pytest.raises(ParameterError, match=rf"harvester\.{key} = .*\[0\.01, 1\]"):
            HarvesterParameters().with_values(**{key: value})


@pytest.mark.parametrize("key,limit", [("cog_to_front_axle_m", 3.2), ("cog_to_left_track_m", 1.4)])
def test_cog_inside_wheelbase_and_track(key, limit):
    assert getattr(VehicleParameters().with_values(**{key: limit * 0.999}), key) == limit * 0.999
    for value in (0.0, limit, -0.1, limit + 0.1, math.nan, math.inf):
        with pytest.raises(ParameterError, match=rf"vehicle\.{key} = .*strictly between"):
            VehicleParameters().with_values(**{key: value})
    # Shrinking the wheelbase/track under a fixed COG distance is caught too.
    other = "wheelbase_m" if key == "cog_to_front_axle_m" else "track_width_m"
    v = VehicleParameters().with_values(**{key: limit * 0.9})
    with pytest.raises(ParameterError, match="strictly between"):
        v.with_values(**{other: limit * 0.8})


@pytest.mark.parametrize("value", [True, "heavy", None, [1.0]])
def test_non_numbers_rejected(value):
    with pytest.raises(ParameterError, match=r"vehicle\.body_mass_kg = .*must be a number"):
        VehicleParameters().with_values(body_mass_kg=value)


def test_numeric_strings_accepted():
    v = VehicleParameters().with_values(body_mass_kg="1300", wheel_mass_kg=45)
    assert (v.body_mass_kg, v.wheel_mass_kg) == (1300.0, 45.0)
    assert isinstance(v.wheel_mass_kg, float)


# --------------------------------------------------------------------------------------
# Unknown keys and overrides
# --------------------------------------------------------------------------------------

def test_unknown_key_suggests_nearest():
    with pytest.raises(ParameterError) as info:
        HarvesterParameters().with_values(flywheel_inertia=1e-3)
    message = str(info.value)
    assert message == ("parameter = 'harvester.flywheel_inertia': must be a known harvester "
                       "parameter (did you mean 'harvester.flywheel_inertia_kg_m2'?)")
    with pytest.raises(ParameterError,
                       match=r"^--set = 'vehicle\.body_mass': .*did you mean 'vehicle\.body_mass_kg'"):
        ParameterSet().with_assignments(["vehicle.body_mass=1000"])
    # Nothing close: the valid keys are listed.
    with pytest.raises(ParameterError, match=r"'vehicle\.zzz': must be a known vehicle parameter: vehicle\.<one of body_mass_kg"):
        VehicleParameters().with_values(zzz=1)


def test_with_assignments():
    params = ParameterSet().with_assignments([
        "harvester.load_resistance_ohm=25.5",
        "vehicle.body_mass_kg = 1000",
        "vehicle.cog_to_front_axle_m=1.2",
    ])
    assert params.harvester.load_resistance_ohm == 25.5
    assert params.vehicle.body_mass_kg == 1000.0
    assert params.vehicle.rear_distance_m == pytest.approx(2.0)
    assert params.get("harvester.load_resistance_ohm") == 25.5
    assert params.harvester.derived().total_resistance_ohm == 35.5
    # The original is unchanged (frozen dataclasses).
    assert ParameterSet().harvester.load_resistance_ohm == 10.0


def test_a_parameter_assigned_twice_is_refused_as_ambiguous():
    for texts in (["harvester.load_resistance_ohm=20", "harvester.load_resistance_ohm=25.5"],
                  ["harvester.load_resistance_ohm=20", " harvester.load_resistance_ohm = 20"]):
        with pytest.raises(ParameterError) as info:
            ParameterSet().with_assignments(texts)
        assert str(info.value).startswith(
            "--set = 'harvester.load_resistance_ohm': must set a parameter once (given '20', "
            "then ")


# Pairs whose cross-parameter rule (the COG strictly between the axles or the tracks) or a
# derived range judges them together: only the final values count.
ORDER_CASES = [
    (["vehicle.wheelbase_m=5", "vehicle.cog_to_front_axle_m=4"], None),
    (["vehicle.track_width_m=2.5", "vehicle.cog_to_left_track_m=2", "vehicle.wheelbase_m=1"],
     None),
    (["vehicle.wheelbase_m=2", "vehicle.cog_to_front_axle_m=2.5"],
     r"^--set vehicle\.cog_to_front_axle_m = 2\.5: must lie in \(0, 2\) m"),
    (["vehicle.body_mass_kg=0", "vehicle.wheel_mass_kg=-1"],
     r"^--set vehicle\.body_mass_kg = 0\.0: must lie in"),
    (["harvester.gear_ratio=40", "harvester.flywheel_inertia_kg_m2=0.1",
      "harvester.load_resistance_ohm=1"], None),
]


@pytest.mark.parametrize("texts,error", ORDER_CASES)
def test_assignments_are_applied_as_a_whole_in_any_order(texts, error):
    """Every order of the same assignments gives the same parameters, or the same error."""
    outcomes = set()
    for order in itertools.permutations(texts):
        try:
            outcomes.add(ParameterSet().with_assignments(list(order)))
        except ParameterError as exc:
            outcomes.add(str(exc))
    assert len(outcomes) == 1, outcomes
    (outcome,) = outcomes
    if error is None:
        assert isinstance(outcome, ParameterSet)
    else:
        assert re.match(error, outcome), outcome


def test_files_and_assignments_are_checked_on_the_final_values(tmp_path):
    """A file's COG outside the preset's wheelbase is accepted when --set (or the same file)
    makes the wheelbase long enough; the error names where its value came from."""
    cog = write_toml(tmp_path / "cog.toml", "vehicle", {"cog_to_front_axle_m": 4.0})
    params = load_parameters(cog, None, ["vehicle.wheelbase_m=5"])
    assert (params.vehicle.wheelbase_m, params.vehicle.front_distance_m) == (5.0, 4.0)
    with pytest.raises(ParameterError, match=r"^vehicle file .*cog\.toml, vehicle\.cog_to_front_axle_m"
                                             r" = 4\.0: must lie in \(0, 3\.2\) m"):
        load_parameters(cog)
    # An assignment replaces the file's value, and is what the error names.
    with pytest.raises(ParameterError, match=r"^--set vehicle\.cog_to_front_axle_m = 6\.0: "):
        load_parameters(cog, None, ["vehicle.wheelbase_m=5", "vehicle.cog_to_front_axle_m=6"])


@pytest.mark.parametrize("text,match", [
    ("harvester.load_resistance_ohm", r"^--set = 'harvester\.load_resistance_ohm': must be written section\.key=value"),
    ("harvester.load_resistance_ohm=", r"^--set = 'harvester\.load_resistance_ohm=': must be written section\.key=value"),
    ("load_resistance_ohm=20", r"^--set = 'load_resistance_ohm': must be written .* section vehicle or harvester"),
    ("vehicel.body_mass_kg=1", r"^--set = 'vehicel\.body_mass_kg': .*section vehicle or harvester"),
    ("harvester.load_resistanse_ohm=20", r"^--set = 'harvester\.load_resistanse_ohm': .*did you mean 'harvester\.load_resistance_ohm'"),
    ("vehicle.body_mass_kg=0", r"^--set vehicle\.body_mass_kg = 0\.0: must lie in \[0\.1, 1e\+06\] kg \(.*\)$"),
    ("vehicle.body_mass_kg=abc", r"^--set vehicle\.body_mass_kg = 'abc': must be a number$"),
])
def test_bad_assignments(text, match):
    with pytest.raises(ParameterError, match=match):
        ParameterSet().with_assignments([text])


def test_parse_assignment():
    assert parse_assignment(" vehicle.wheel_mass_kg = 42 ") == ("vehicle", "wheel_mass_kg", "42")


def test_get_rejects_unknown():
    with pytest.raises(ParameterError, match="did you mean"):
        ParameterSet().get("vehicle.wheel_mass")


# --------------------------------------------------------------------------------------
# TOML files
# --------------------------------------------------------------------------------------

def _toml_value(value):
    if isinstance(value, str):
        return f'"{value}"'
    return repr(float(value))


def write_toml(path: Path, section: str, values: dict) -> Path:
    lines = [f"[{section}]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in values.items() if v is not None]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_toml_round_trip(tmp_path):
    original = ParameterSet(
        VehicleParameters().with_values(body_mass_kg=1234.5, tyre_damping_n_s_per_m=0.0,
                                        cog_to_front_axle_m=1.3, cog_to_left_track_m=0.6,
                                        roll_inertia_kg_m2=600.25),
        HarvesterParameters().with_values(flywheel_inertia_kg_m2=7.123456789e-3,
                                          coil_inductance_h=1.0e-4, loss_damping_n_s_per_m="eq3",
                                          efficiency_generator=1.0),
    )
    vehicle_file = write_toml(tmp_path / "vehicle.toml", "vehicle", original.vehicle.to_dict())
    harvester_file = write_toml(tmp_path / "harvester.toml", "harvester", original.harvester.to_dict())
    read = ParameterSet.from_toml(vehicle_file, harvester_file)
    assert read == original
    assert read.to_dict() == original.to_dict()
    assert load_parameters(str(vehicle_file), str(harvester_file)) == original
    # Only some keys: the rest keep the presets; --set assignments come after the files.
    partial = write_toml(tmp_path / "partial.toml", "vehicle", {"wheel_mass_kg": 45.0})
    params = load_parameters(partial, None, ["vehicle.wheel_mass_kg=50", "vehicle.body_mass_kg=1100"])
    assert params.vehicle.wheel_mass_kg == 50.0
    assert params.vehicle.body_mass_kg == 1100.0
    assert params.harvester == HarvesterParameters()
    assert load_parameters(partial).vehicle == VehicleParameters().with_values(wheel_mass_kg=45.0)


def test_toml_file_with_both_sections(tmp_path):
    path = tmp_path / "both.toml"
    path.write_text("[vehicle]\nbody_mass_kg = 1000.0\n[harvester]\ngear_ratio = 20\n")
    params = ParameterSet.from_toml(vehicle_file=path)
    assert params.vehicle.body_mass_kg == 1000.0
    assert params.harvester.gear_ratio == 20.0


def test_toml_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle\nbody_mass_kg = 1\n")
    with pytest.raises(DataFileError, match=r"^vehicle file = '.*bad\.toml': must be valid TOML \("):
        ParameterSet.from_toml(bad)
    with pytest.raises(DataFileError, match=r"^vehicle file = '.*missing\.toml': must exist$"):
        ParameterSet.from_toml(tmp_path / "missing.toml")
    with pytest.raises(DataFileError, match=r"^vehicle file = '.*': must be a TOML file \(it is a directory\)$"):
        ParameterSet.from_toml(tmp_path)
    wrong_section = write_toml(tmp_path / "h.toml", "harvester", {"gear_ratio": 20.0})
    with pytest.raises(DataFileError, match=r"^vehicle file = '.*h\.toml': must hold a \[vehicle\] section \(found \[harvester\]\)$"):
        ParameterSet.from_toml(wrong_section)
    typo = write_toml(tmp_path / "typo.toml", "vehicel", {"body_mass_kg": 1.0})
    typo.write_text(typo.read_text() + "[vehicle]\n")
    with pytest.raises(DataFileError, match=r"^vehicle file .*typo\.toml, section = 'vehicel': must be a known section \(did you mean 'vehicle'\?\)$"):
        ParameterSet.from_toml(typo)
    unknown_key = write_toml(tmp_path / "k.toml", "vehicle", {"wheel_mass": 40.0})
    with pytest.raises(ParameterError, match=r"^vehicle file .*k\.toml, parameter = 'vehicle\.wheel_mass': .*did you mean 'vehicle\.wheel_mass_kg'"):
        ParameterSet.from_toml(unknown_key)
    negative = write_toml(tmp_path / "n.toml", "vehicle", {"wheel_mass_kg": -40.0})
    with pytest.raises(ParameterError, match=r"^vehicle file .*n\.toml, vehicle\.wheel_mass_kg = -40\.0: must lie in \[0\.1, 10000\] kg \(.*\)$"):
        ParameterSet.from_toml(negative)
    not_table = tmp_path / "nt.toml"
    not_table.write_text("vehicle = 3\n")
    with pytest.raises(DataFileError, match=r"^vehicle file .*nt\.toml, vehicle = 3: must be a table"):
        ParameterSet.from_toml(not_table)


def test_cog_distances_read_as_the_decimals_meant():
    """Fig. 11's distances and a rear/right distance left by a given COG are the decimals
    meant (2.4, not 2.4000000000000004; 1.05, not 1.0499999999999998)."""
    want = {"centre": (1.6, 1.6, 0.7, 0.7), "a": (1.6, 1.6, 1.05, 0.35),
            "b": (0.8, 2.4, 0.7, 0.7), "c": (0.8, 2.4, 1.05, 0.35)}
    for position, distances in want.items():
        v = VehicleParameters().with_cog(position)
        got = (v.front_distance_m, v.rear_distance_m, v.left_distance_m, v.right_distance_m)
        assert [repr(x) for x in got] == [repr(x) for x in distances], position
    v = VehicleParameters().with_values(wheelbase_m=0.3, cog_to_front_axle_m=0.1,
                                        track_width_m=0.7, cog_to_left_track_m=0.4)
    assert (repr(v.rear_distance_m), repr(v.right_distance_m)) == ("0.2", "0.3")

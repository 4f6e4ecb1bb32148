"""The conditioning check at assembly: a model double precision cannot solve is refused
with one line naming the parameters behind it; every model of the valid space passes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from regensus.errors import ParameterError
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.conditioning import (
    MAX_FREQUENCY_SPREAD,
    MAX_MASS_CONDITION,
    check_conditioning,
)
from regensus.parameters import ParameterSet


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_the_paper_model_is_well_conditioned(name):
    model = build_model(name)
    masses = np.linalg.eigvalsh(model.mass_matrix)
    assert masses[-1] / masses[0] < MAX_MASS_CONDITION * 1e-5  # far from the limit
    check_conditioning(model)


def test_an_extreme_mass_ratio_is_refused_naming_the_masses():
    # Bypasses the parameter ranges (the model's own share of the body), as a combination
    # of in-range values would in a larger model.
    model = dataclasses.replace(build_model("quarter"), body_mass_kg=1e14)
    with pytest.raises(ParameterError) as caught:
        check_conditioning(model)
    text = str(caught.value)
    assert "\n" not in text
    assert text.startswith("(vehicle.body_mass_kg, derived.equivalent_mass_kg) = (")
    assert "mass matrix of condition number <= 1e+10" in text


def test_a_non_finite_mass_is_refused():
    model = dataclasses.replace(build_model("half"), pitch_inertia_kg_m2=np.inf)
    with pytest.raises(ParameterError, match=r"must give the half model a finite mass matrix$"):
        check_conditioning(model)


def test_in_range_values_that_spread_the_frequencies_too_far_are_refused_at_assembly():
    # Each value is inside its range; together a 1e7 kg m^2 roll inertia on a 0.1 m track
    # and a light, long pitch put the modes 1e7 apart.
    params = ParameterSet().updated({"vehicle": {
        "wheelbase_m": 30.0, "track_width_m": 0.1, "suspension_stiffness_n_per_m": 1e8,
        "tyre_stiffness_n_per_m": 100.0, "roll_inertia_kg_m2": 1e7, "pitch_inertia_kg_m2": 1e-3}})
    build_model("quarter", params)  # the quarter model has no roll: fine
    with pytest.raises(ParameterError) as caught:
        build_model("full", params)
    text = str(caught.value)
    assert "\n" not in text
    assert text.startswith("(vehicle.roll_inertia_kg_m2, vehicle.track_width_m, ")
    assert f"within a factor {MAX_FREQUENCY_SPREAD:.0e} of each other" in text
    assert "roll, to" in text



def test_a_model_with_no_damping_anywhere_is_refused_naming_the_dampings():
    # Each value in range: no tyre, shock or loss damping and a generator constant so small
    # that the circuit's damping (kappa^2 / (R + R_e) ~ 1e-10 N s/m) is numerically none.
    params = ParameterSet().updated({
        "vehicle": {"tyre_damping_n_s_per_m": 0.0, "shock_damping_n_s_per_m": 0.0},
        "harvester": {"loss_damping_n_s_per_m": 0.0, "generator_constant_v_s_per_rad": 1e-5}})
    with pytest.raises(ParameterError) as caught:
        build_model("quarter", params)
    text = str(caught.value)
    assert "\n" not in text
    assert text.startswith("(vehicle.tyre_damping_n_s_per_m, vehicle.shock_damping_n_s_per_m, "
                           "harvester.loss_damping_n_s_per_m, derived.electrical_damping_n_s_per_m)"
                           " = (0.0, 0.0, 0.0, ")
    assert "must damp every mode of the quarter model" in text
    # A little tyre damping is enough: every mode then decays.
    build_model("quarter", params.updated({"vehicle": {"tyre_damping_n_s_per_m": 1.0}}))

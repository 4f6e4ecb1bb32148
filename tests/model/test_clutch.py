"""Tests of the clutch model, :mod:`regensus.model.clutch`, and ``harvester.transmission``.

* the split recombines into Eq. (3): input side plus output side on the stroke is m_s, and
  the output's k_e i over r is kappa; the all-engaged mode is the linear state space;
* every mode conserves energy: the rate of the stored energy is the road's power less every
  dissipation and the harvested power, at any state and input (the clutch does no work);
* the guards are the clutch torque and the speed differences they stand for;
* an engagement conserves generalized momentum and loses energy only when speeds differ;
* the transmission parameter: default, choices, one-line refusal.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from regensus.errors import ParameterError
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.clutch import ENGAGED, FREE, REVERSE, STOPPED, ClutchModel, ClutchSplit
from regensus.parameters import TRANSMISSIONS, HarvesterParameters, ParameterSet

RNG = np.random.default_rng(12)


@pytest.mark.parametrize("changes", [{}, {"gear_ratio": 5.0, "flywheel_inertia_kg_m2": 0.02,
                                          "equivalent_radius_m": 0.05, "planet_gear_mass_kg": 0.3}])
def test_the_split_recombines_into_eq3(changes):
    harvester = HarvesterParameters().with_values(**changes)
    split = ClutchSplit.from_harvester(harvester)
    derived = harvester.derived()
    assert split.input_mass_kg + split.output_mass_kg == pytest.approx(derived.equivalent_mass_kg,
                                                                       rel=1e-14)
    assert split.torque_constant_n_m_per_a / split.radius_m == pytest.approx(
        derived.kappa_v_s_per_m, rel=1e-14)
    assert split.input_mass_kg == pytest.approx(
        harvester.top_plate_mass_kg + harvester.arm_inertia_kg_m2 / harvester.equivalent_radius_m ** 2)


@pytest.mark.parametrize("name", MODEL_NAMES)
@pytest.mark.parametrize("transmission", list(TRANSMISSIONS))
def test_all_engaged_is_the_linear_state_space(name, transmission):
    model = build_model(name)
    mode = ClutchModel(model, transmission).mode((ENGAGED,) * model.n_corners)
    ss = model.state_space
    np.testing.assert_allclose(mode.A, ss.A, rtol=1e-12, atol=1e-12 * np.abs(ss.A).max())
    np.testing.assert_allclose(mode.B, ss.B, rtol=1e-12, atol=1e-12 * np.abs(ss.B).max())


def _modes(clutch):
    return itertools.product(clutch.states, repeat=clutch.model.n_corners)


@pytest.mark.parametrize("name, transmission", [("quarter", "one-way-clutch"),
                                                ("half", "motion-rectifier"),
                                                ("full", "one-way-clutch")])
def test_every_mode_conserves_energy(name, transmission):
    """d/dt (stored energy) = road power - dissipations - harvested, in every mode."""
    model = build_model(name)
    clutch = ClutchModel(model, transmission)
    forms = clutch.full_forms
    nc = model.n_corners
    for key in _modes(clutch):
        mode = clutch.mode(key)
        z = RNG.normal(size=mode.n_states) * 0.1
        u, d = RNG.normal(size=2 * nc) * 0.01, RNG.normal(size=2 * nc) * 0.1
        X = mode.lift @ z
        W = np.concatenate([X, u, d])
        W_rate = np.concatenate([mode.lift @ (mode.A @ z + mode.B @ u), d, np.zeros(2 * nc)])
        # d/dt of the road displacement is d, of the road rate the second half of d
        stored_rate = 2 * W @ forms["stored_energy"] @ W_rate
        power = W @ forms["road_work"] @ W
        losses = sum(W @ forms[k] @ W for k in forms if k not in ("road_work", "stored_energy"))
        scale = abs(power) + abs(losses) + abs(stored_rate)
        assert stored_rate == pytest.approx(power - losses, abs=1e-12 * scale), key


def test_guards_are_the_clutch_torque_and_the_speed_differences():
    model = build_model("half")
    clutch = ClutchModel(model, "motion-rectifier")
    sp = clutch.split
    n, nc = model.n_dofs, model.n_corners
    key = (REVERSE, FREE)
    mode = clutch.mode(key)
    z = RNG.normal(size=mode.n_states)
    u = RNG.normal(size=2 * nc)
    X, X_rate = mode.lift @ z, mode.lift @ (mode.A @ z + mode.B @ u)
    S = model.stroke_matrix
    by_kind = {(g.corner, g.kind, g.target): float(g.row @ np.concatenate([z, u]))
               for g in mode.guards}
    omega, omega_rate = X[clutch.omega_index], X_rate[clutch.omega_index]
    torque = sp.output_inertia_kg_m2 * omega_rate[0] + sp.torque_constant_n_m_per_a * X[2 * n]
    assert by_kind[(0, "release", FREE)] == pytest.approx(-torque, rel=1e-12)
    assert omega[0] == pytest.approx(-S[0] @ X[n:2 * n] / sp.radius_m, rel=1e-14)
    assert by_kind[(0, "turn", ENGAGED)] == pytest.approx(-omega[0], rel=1e-14)
    drive = S[1] @ X[n:2 * n] / sp.radius_m
    assert by_kind[(1, "engage", ENGAGED)] == pytest.approx(drive - omega[1], rel=1e-12)
    assert by_kind[(1, "engage", REVERSE)] == pytest.approx(-drive - omega[1], rel=1e-12)
    # free: the generator alone decelerates the output, J_out omega' = -k_e i I
    assert omega_rate[1] == pytest.approx(-sp.torque_constant_n_m_per_a * X[2 * n + 1]
                                          / sp.output_inertia_kg_m2, rel=1e-12)


def test_engagement_conserves_momentum_and_loses_energy_only_at_unequal_speeds():
    model = build_model("quarter")
    clutch = ClutchModel(model, "one-way-clutch")
    sp = clutch.split
    n = model.n_dofs
    X = np.zeros(clutch.n_full)
    X[n:2 * n] = [0.1, 0.5]  # body, wheel rates: s' = 0.4 m/s
    X[clutch.omega_index[0]] = 0.3 / sp.radius_m  # the output slower than the stroke drives
    after = clutch.engage(X, (FREE,), (ENGAGED,))
    S = model.stroke_matrix[0]
    M_in = clutch.mass_matrix([0.0])
    before_p = M_in @ X[n:2 * n] + sp.output_inertia_kg_m2 / sp.radius_m * X[clutch.omega_index[0]] * S
    np.testing.assert_allclose(clutch.mass_matrix([1.0]) @ after[n:2 * n], before_p, rtol=1e-13)
    assert after[clutch.omega_index[0]] == pytest.approx(S @ after[n:2 * n] / sp.radius_m)
    stored = clutch.full_forms["stored_energy"]
    def energy(Y):
        W = np.concatenate([Y, np.zeros(4)])
        return W @ stored @ W
    assert energy(after) < energy(X)
    X[clutch.omega_index[0]] = 0.4 / sp.radius_m  # matched: nothing changes
    np.testing.assert_allclose(clutch.engage(X, (FREE,), (ENGAGED,)), X, rtol=1e-13, atol=1e-15)


def test_consistent_key_engages_a_clutch_whose_stroke_overtakes_its_output():
    model = build_model("quarter")
    clutch = ClutchModel(model, "one-way-clutch")
    n = model.n_dofs
    X = np.zeros(clutch.n_full)
    zero = np.zeros(2)
    X[n:2 * n] = [0.0, 0.2]  # compression at 0.2 m/s, the output at rest, but the dampers
    assert clutch.consistent_key(X, zero, zero, (FREE,)) == (FREE,)  # brake it: T < 0
    X[:n] = [0.0, -0.05]  # the wheel 5 cm below the road and the spring: accelerating
    assert clutch.consistent_key(X, zero, zero, (FREE,)) == (ENGAGED,)
    X[n:2 * n] = [0.0, -0.2]  # extension: the one-way clutch stays free
    assert clutch.consistent_key(X, zero, zero, (FREE,)) == (FREE,)
    assert STOPPED in clutch.states and REVERSE not in clutch.states


def test_transmission_parameter():
    assert ParameterSet().harvester.transmission == "linear"
    chosen = ParameterSet().with_assignments(["harvester.transmission=Motion-Rectifier"])
    assert chosen.harvester.transmission == "motion-rectifier"
    assert ClutchModel(build_model("quarter", chosen)).transmission == "motion-rectifier"
    with pytest.raises(ParameterError) as info:
        ParameterSet().with_assignments(["harvester.transmission=clutch"])
    assert str(info.value) == ("--set harvester.transmission = 'clutch': must be one of linear, "
                               "one-way-clutch, motion-rectifier (case-insensitive)")
    with pytest.raises(ParameterError, match="must be one of linear"):
        HarvesterParameters(transmission="x")
    with pytest.raises(ParameterError, match="must be one of linear"):
        ParameterSet().updated({"harvester": {"transmission": 3}})

"""Tests of regensus.model.energy: the energy forms are the model's physics.

* the stored energy against its parts written out per corner (body inertias, wheels,
  inerters, springs, tyres, inductances), not from the model's matrices;
* the instantaneous power balance along the model's own equations of motion:
  d/dt(stored) = road power - dissipation - harvested, for any state, input and input
  rate (it holds exactly because the forms and the state space come from the same
  Lagrangian; a sign or factor error in either breaks it);
* each dissipation and the harvested power against its formula in stroke rates, wheel
  rates and currents, and the period mean of a harmonic w against sampling;
* the layout of w agrees with the model's state slices.
"""

from __future__ import annotations

import numpy as np
import pytest

from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.model.energy import (
    DISSIPATION_TERMS,
    ExtendedLayout,
    dissipation_terms,
    energy_forms,
    harvested_power_terms,
    kinetic_energy_form,
    magnetic_energy_form,
    potential_energy_form,
    road_power_term,
    stored_energy_form,
)


@pytest.fixture(scope="module", params=MODEL_NAMES)
def model(request):
    return build_model(request.param)


def random_w(model, rng):
    """A random extended vector [q; q'; I; y; y'; dy/dt; dy'/dt] of realistic scale."""
    at = ExtendedLayout(model)
    w = np.zeros(at.size)
    w[at.q] = 1e-2 * rng.standard_normal(at.q.size)
    w[at.q_rate] = 1e-1 * rng.standard_normal(at.q_rate.size)
    w[at.current] = 1e-1 * rng.standard_normal(at.current.size)
    w[at.road] = 1e-2 * rng.standard_normal(at.road.size)
    w[at.road_rate] = 1e-1 * rng.standard_normal(at.road.size)
    w[at.road_slope] = 1e-1 * rng.standard_normal(at.road.size)
    w[at.road_rate_slope] = rng.standard_normal(at.road.size)
    return w


def strokes_and_wheels(model, w):
    """Stroke, stroke rate, wheel displacement and wheel rate of each corner, from the geometry."""
    at = ExtendedLayout(model)
    q, qd = w[at.q], w[at.q_rate]
    nb = len(model.body_dofs)
    out = []
    for i, corner in enumerate(model.corners):
        arms = {"heave": 1.0, "pitch": corner.x_m, "roll": corner.y_m}
        body = sum(arms[d] * q[j] for j, d in enumerate(model.body_dofs))
        body_rate = sum(arms[d] * qd[j] for j, d in enumerate(model.body_dofs))
        out.append((q[nb + i] - body, qd[nb + i] - body_rate, q[nb + i], qd[nb + i]))
    return out


def test_layout_matches_the_state_slices(model):
    at = ExtendedLayout(model)
    n = model.n_states
    assert list(at.q) == list(range(n))[model.displacement_slice]
    assert list(at.q_rate) == list(range(n))[model.velocity_slice]
    assert list(at.current) == list(range(n))[model.current_slice]
    everything = np.concatenate([at.q, at.q_rate, at.current, at.road, at.road_rate,
                                 at.road_slope, at.road_rate_slope])
    assert sorted(everything) == list(range(at.size))


def test_stored_energy_equals_its_parts(model):
    rng = np.random.default_rng(1)
    p, h = model.vehicle, model.harvester
    inertia = {"heave": model.body_mass_kg, "pitch": model.pitch_inertia_kg_m2,
               "roll": model.roll_inertia_kg_m2}
    at = ExtendedLayout(model)
    for _ in range(5):
        w = random_w(model, rng)
        qd, current, road = w[at.q_rate], w[at.current], w[at.road]
        kinetic = sum(0.5 * inertia[d] * qd[j] ** 2 for j, d in enumerate(model.body_dofs))
        potential = magnetic = 0.0
        for i, (stroke, stroke_rate, wheel, wheel_rate) in enumerate(strokes_and_wheels(model, w)):
            kinetic += 0.5 * p.wheel_mass_kg * wheel_rate ** 2
            kinetic += 0.5 * model.equivalent_mass_kg * stroke_rate ** 2  # inerter
            potential += 0.5 * p.suspension_stiffness_n_per_m * stroke ** 2
            potential += 0.5 * p.tyre_stiffness_n_per_m * (wheel - road[i]) ** 2
            magnetic += 0.5 * h.coil_inductance_h * current[i] ** 2
        assert w @ kinetic_energy_form(model) @ w == pytest.approx(kinetic, rel=1e-12)
        assert w @ potential_energy_form(model) @ w == pytest.approx(potential, rel=1e-12)
        assert w @ magnetic_energy_form(model) @ w == pytest.approx(magnetic, rel=1e-12)
        assert w @ stored_energy_form(model) @ w == pytest.approx(kinetic + potential + magnetic,
                                                                   rel=1e-12)


def test_powers_equal_their_formulas(model):
    rng = np.random.default_rng(2)
    p, h = model.vehicle, model.harvester
    at = ExtendedLayout(model)
    terms = dissipation_terms(model)
    assert tuple(terms) == DISSIPATION_TERMS
    harvested = harvested_power_terms(model)
    assert tuple(harvested) == model.corner_names
    for _ in range(5):
        w = random_w(model, rng)
        parts = strokes_and_wheels(model, w)
        current, road, road_rate, slope = (w[at.current], w[at.road], w[at.road_rate],
                                           w[at.road_slope])
        expected = {
            "tyre_damping": sum(p.tyre_damping_n_s_per_m * (road_rate[i] - wr) ** 2
                                for i, (_, _, _, wr) in enumerate(parts)),
            "shock_damping": sum(p.shock_damping_n_s_per_m * sr ** 2 for _, sr, _, _ in parts),
            "loss_damping": sum(model.loss_damping_n_s_per_m * sr ** 2 for _, sr, _, _ in parts),
            "coil_resistance": h.coil_resistance_ohm * float(current @ current),
        }
        for name, value in expected.items():
            assert w @ terms[name].form() @ w == pytest.approx(value, rel=1e-12), name
        for i, c in enumerate(model.corner_names):
            assert w @ harvested[c].form() @ w == pytest.approx(
                h.load_resistance_ohm * current[i] ** 2, rel=1e-12)
        road_power = sum(p.tyre_stiffness_n_per_m * (road[i] - wheel) * slope[i]
                         + p.tyre_damping_n_s_per_m * (road_rate[i] - wr) * road_rate[i]
                         for i, (_, _, wheel, wr) in enumerate(parts))
        assert w @ road_power_term(model).form() @ w == pytest.approx(road_power, rel=1e-12)


def test_power_balance_along_the_equations_of_motion(model):
    """d/dt (w^T Q_stored w) = road power - dissipation - harvested, pointwise.

    With x' = A x + B u from the model's state space and any input u = [y, y'] and slope
    dy/dt (the rate input need not equal the slope), the stored energy changes at
    2 w^T Q_stored w' with w' = [x'; du/dt; anything]."""
    rng = np.random.default_rng(3)
    ss = model.state_space
    at = ExtendedLayout(model)
    n, nc = model.n_states, model.n_corners
    stored = stored_energy_form(model)
    forms = energy_forms(model)
    for _ in range(10):
        w = random_w(model, rng)
        x, u = w[:n], w[n:n + 2 * nc]
        w_dot = np.zeros(at.size)
        w_dot[:n] = ss.A @ x + ss.B @ u
        w_dot[at.road] = w[at.road_slope]
        w_dot[at.road_rate] = w[at.road_rate_slope]
        w_dot[at.road_slope] = rng.standard_normal(nc)  # enters no energy
        w_dot[at.road_rate_slope] = rng.standard_normal(nc)
        rate_of_stored = 2.0 * w @ stored @ w_dot
        road = w @ forms["road_work"] @ w
        losses = sum(w @ forms[name] @ w for name in DISSIPATION_TERMS)
        harvest = sum(w @ forms[f"harvested_{c}"] @ w for c in model.corner_names)
        scale = abs(road) + losses + harvest + abs(rate_of_stored)
        assert abs(road - losses - harvest - rate_of_stored) <= 1e-11 * scale
        assert losses > 0 and harvest > 0


def test_forms_are_symmetric_and_energies_and_losses_never_negative(model):
    forms = energy_forms(model)
    for name, Q in forms.items():
        # Symmetric to rounding (S^T k_s S is computed as a product); the solver symmetrizes.
        assert np.max(np.abs(Q - Q.T)) <= 1e-15 * np.max(np.abs(Q)), name
        if name != "road_work":  # the road can take energy out as well as put it in
            eig = np.linalg.eigvalsh(Q)
            assert eig.min() >= -1e-12 * max(eig.max(), 1e-300), name


def test_harmonic_mean_is_the_period_mean(model):
    """PowerTerm.harmonic_mean agrees with w^T Q w sampled over one period of Re(W e^{iwt})."""
    rng = np.random.default_rng(4)
    size = ExtendedLayout(model).size
    W = rng.standard_normal((3, size)) + 1j * rng.standard_normal((3, size))
    phase = np.exp(2j * np.pi * np.arange(16) / 16)  # a quadratic trig polynomial: exact mean
    terms = list(dissipation_terms(model).values()) + [road_power_term(model)]
    for term in terms:
        Q = term.form()
        w_t = np.real(W[:, None, :] * phase[None, :, None])  # (3, 16, size)
        sampled = np.einsum("ktp,pq,ktq->kt", w_t, Q, w_t).mean(axis=1)
        np.testing.assert_allclose(term.harmonic_mean(W), sampled, rtol=1e-12, err_msg=term.name)

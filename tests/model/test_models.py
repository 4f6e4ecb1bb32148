"""Tests of regensus.model.assembly (and regensus.model.modal) against an independent reference.

The reference is derived here with sympy from the paper's energies T, W, V (Eqs. 5, 7 and
the corrected Eq. 9), written in the paper's own coordinates and sign conventions and then
mapped to the code's coordinates (the paper's pitch alpha/theta lowers the front, so
alpha = -theta_code; its roll beta lowers the right side, so beta = phi_code). Lagrange's
equations (Eq. 2) with the RSA force kappa*I opposing the stroke, plus the circuit
L dI/dt + (R + R_e) I = kappa * stroke_rate, give the first-order system, which is compared
entry by entry with the model's M, C, K, input matrices, coupling and state space.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from regensus.errors import InputError, ParameterError
from regensus.solvers.frequency import frequency_grid, power_transmissibility
from regensus.model.modal import modal_analysis
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.parameters import HarvesterParameters, ParameterSet, VehicleParameters

# --------------------------------------------------------------------------------------
# Independent numbers (not taken from HarvesterParameters.derived())
# --------------------------------------------------------------------------------------


def eq3_equivalent_mass(h: HarvesterParameters) -> float:
    """m_s of Eq. (3), typed in from the paper."""
    r = h.equivalent_radius_m
    return (h.top_plate_mass_kg
            + (h.flywheel_inertia_kg_m2 + h.arm_inertia_kg_m2 + h.carrier_inertia_kg_m2
               + 4 * (h.planet_inertia_kg_m2 + h.planet_gear_mass_kg * h.planet_radius_m ** 2))
            / r ** 2
            + (h.generator_inertia_kg_m2 + h.sun_inertia_kg_m2) / r ** 2 * h.gear_ratio ** 2)


def eq3_loss_damping(h: HarvesterParameters) -> float:
    r = h.equivalent_radius_m
    eta = h.efficiency_top_plate * h.efficiency_planetary * h.efficiency_generator
    return (h.generator_constant_v_s_per_rad ** 2 * h.gear_ratio ** 2
            / (r ** 2 * eta * (h.coil_resistance_ohm + h.load_resistance_ohm)))


def kappa_of(h: HarvesterParameters) -> float:
    return h.generator_constant_v_s_per_rad * h.gear_ratio / h.equivalent_radius_m


# --------------------------------------------------------------------------------------
# Sympy derivation from the energies
# --------------------------------------------------------------------------------------

t = sp.Symbol("t")
P = dict(
    m_b=sp.Symbol("m_b", positive=True),        # body mass carried by this model
    J_p=sp.Symbol("J_p", positive=True),        # pitch inertia carried by this model
    J_r=sp.Symbol("J_r", positive=True),        # roll inertia
    m_w=sp.Symbol("m_w", positive=True),
    m_s=sp.Symbol("m_s", positive=True),
    k_t=sp.Symbol("k_t", positive=True),
    c_t=sp.Symbol("c_t", nonnegative=True),
    k_s=sp.Symbol("k_s", positive=True),
    c_s=sp.Symbol("c_s", nonnegative=True),
    c_L=sp.Symbol("c_L", nonnegative=True),
    kappa=sp.Symbol("kappa", positive=True),
    L=sp.Symbol("L_e", positive=True),
    R=sp.Symbol("R", positive=True),
    R_e=sp.Symbol("R_e", positive=True),
    l_f=sp.Symbol("l_f", positive=True),
    l_b=sp.Symbol("l_b", positive=True),
    l_l=sp.Symbol("l_l", positive=True),
    l_r=sp.Symbol("l_r", positive=True),
)
half_ = sp.Rational(1, 2)


def _f(name):
    return sp.Function(name)(t)


@functools.lru_cache(maxsize=None)
def symbolic_system(model_name: str):
    """Euler-Lagrange + circuit equations, linearized into Jacobians (symbolic).

    Returns (Jd, Jx, Ju, n, nc): equations E = Jd [q'', I'] + Jx [q, q', I] + Ju [y, y'] = 0,
    with the code's ordering of q, corners and inputs.
    """
    p = P
    if model_name == "quarter":
        # Paper (Eq. 5): x1 wheel, x2 body. Code: q = [z, w] = [x2, x1].
        z, w = _f("z"), _f("w")
        q = [z, w]
        y = [_f("y")]
        x1, x2 = w, z
        d = lambda e: e.diff(t)  # noqa: E731
        s = [x1 - x2]
        T = half_ * p["m_s"] * d(x1 - x2) ** 2 + half_ * p["m_w"] * d(x1) ** 2 + half_ * p["m_b"] * d(x2) ** 2
        W = (half_ * p["c_t"] * (d(x1) - d(y[0])) ** 2 + half_ * p["c_s"] * d(x1 - x2) ** 2
             + half_ * p["c_L"] * d(x1 - x2) ** 2)
        V = half_ * p["k_t"] * (x1 - y[0]) ** 2 + half_ * p["k_s"] * (x1 - x2) ** 2
    elif model_name == "half":
        # Paper (Eq. 7): x body, theta_p pitch (lowers the front), x_f, x_r wheels.
        z, th, wf, wr = _f("z"), _f("theta"), _f("w_F"), _f("w_R")
        q = [z, th, wf, wr]
        y = [_f("y_F"), _f("y_R")]
        x, theta_p, xf, xr = z, -th, wf, wr
        d = lambda e: e.diff(t)  # noqa: E731
        sf = xf - x + p["l_f"] * theta_p
        sr = xr - x - p["l_b"] * theta_p
        s = [sf, sr]
        T = (half_ * p["m_s"] * d(sf) ** 2 + half_ * p["m_s"] * d(sr) ** 2 + half_ * p["m_b"] * d(x) ** 2
             + half_ * p["m_w"] * d(xf) ** 2 + half_ * p["m_w"] * d(xr) ** 2 + half_ * p["J_p"] * d(theta_p) ** 2)
        W = (half_ * p["c_t"] * (d(y[0]) - d(xf)) ** 2 + half_ * p["c_t"] * (d(y[1]) - d(xr)) ** 2
             + half_ * p["c_s"] * d(sf) ** 2 + half_ * p["c_s"] * d(sr) ** 2
             + half_ * p["c_L"] * (d(sf) ** 2 + d(sr) ** 2))
        V = (half_ * p["k_t"] * (y[0] - xf) ** 2 + half_ * p["k_t"] * (y[1] - xr) ** 2
             + half_ * p["k_s"] * sf ** 2 + half_ * p["k_s"] * sr ** 2)
    elif model_name == "full":
        # Paper (Eq. 9, typos corrected): y_b heave, alpha pitch (lowers the front), beta
        # roll (lowers the right side), y_s** wheels. Code corners FL, FR, RL, RR.
        z, th, ph = _f("z"), _f("theta"), _f("phi")
        wfl, wfr, wrl, wrr = _f("w_FL"), _f("w_FR"), _f("w_RL"), _f("w_RR")
        q = [z, th, ph, wfl, wfr, wrl, wrr]
        y = [_f("y_FL"), _f("y_FR"), _f("y_RL"), _f("y_RR")]
        yb, alpha, beta = z, -th, ph
        d = lambda e: e.diff(t)  # noqa: E731
        lf, lb, ll, lr = p["l_f"], p["l_b"], p["l_l"], p["l_r"]
        sfr = wfr - yb + lf * alpha + lr * beta
        sfl = wfl - yb + lf * alpha - ll * beta
        srr = wrr - yb - lb * alpha + lr * beta
        srl = wrl - yb - lb * alpha - ll * beta
        s = [sfl, sfr, srl, srr]
        wheels = [wfl, wfr, wrl, wrr]
        T = (half_ * p["m_b"] * d(yb) ** 2 + sum(half_ * p["m_w"] * d(wh) ** 2 for wh in wheels)
             + sum(half_ * p["m_s"] * d(si) ** 2 for si in s)
             + half_ * p["J_p"] * d(alpha) ** 2 + half_ * p["J_r"] * d(beta) ** 2)
        W = (sum(half_ * (p["c_s"] + p["c_L"]) * d(si) ** 2 for si in s)
             + sum(half_ * p["c_t"] * (d(wh) - d(yi)) ** 2 for wh, yi in zip(wheels, y)))
        V = (sum(half_ * p["k_s"] * si ** 2 for si in s)
             + sum(half_ * p["k_t"] * (wh - yi) ** 2 for wh, yi in zip(wheels, y)))
    else:  # pragma: no cover
        raise ValueError(model_name)

    nc = len(s)
    n = len(q)
    currents = [_f(f"I_{k}") for k in range(nc)]
    equations = []
    for qj in q:
        qdj = qj.diff(t)
        # RSA force kappa*I opposing the stroke: virtual work -kappa I_k ds_k.
        generalized_rsa = -sum(p["kappa"] * Ik * sp.diff(sk, qj) for Ik, sk in zip(currents, s))
        el = (sp.diff(sp.diff(T, qdj), t) - sp.diff(T, qj) + sp.diff(W, qdj) + sp.diff(V, qj)
              - generalized_rsa)
        equations.append(sp.expand(el))
    for Ik, sk in zip(currents, s):
        equations.append(sp.expand(p["L"] * Ik.diff(t) + (p["R"] + p["R_e"]) * Ik - p["kappa"] * sk.diff(t)))

    # Replace the functions of time by plain symbols.
    qs = sp.symbols(f"q0:{n}")
    qds = sp.symbols(f"qd0:{n}")
    qdds = sp.symbols(f"qdd0:{n}")
    Is = sp.symbols(f"i0:{nc}")
    Ids = sp.symbols(f"id0:{nc}")
    ys = sp.symbols(f"y0:{nc}")
    yds = sp.symbols(f"yd0:{nc}")
    rule = {}
    for qj, a, b, c in zip(q, qs, qds, qdds):
        rule[qj.diff(t, 2)] = c
        rule[qj.diff(t)] = b
        rule[qj] = a
    for Ik, a, b in zip(currents, Is, Ids):
        rule[Ik.diff(t)] = b
        rule[Ik] = a
    for yk, a, b in zip(y, ys, yds):
        rule[yk.diff(t)] = b
        rule[yk] = a
    eqs = sp.Matrix([e.xreplace(rule) for e in equations])
    assert not any(e.has(t) for e in eqs), "a function of time was left over"
    dvars = list(qdds) + list(Ids)
    xvars = list(qs) + list(qds) + list(Is)
    uvars = list(ys) + list(yds)
    Jd, Jx, Ju = eqs.jacobian(dvars), eqs.jacobian(xvars), eqs.jacobian(uvars)
    # The equations must be linear: the Jacobians times the variables rebuild them exactly.
    rebuilt = Jd * sp.Matrix(dvars) + Jx * sp.Matrix(xvars) + Ju * sp.Matrix(uvars)
    assert sp.simplify(eqs - rebuilt) == sp.zeros(n + nc, 1)
    for J in (Jd, Jx, Ju):
        assert all(not e.free_symbols & set(dvars + xvars + uvars) for e in J)
    # Stroke matrix from the stroke expressions (paper's, mapped).
    S = sp.Matrix([[sp.diff(sk.xreplace(rule), a) for a in qs] for sk in s])
    return Jd, Jx, Ju, S, n, nc


def numeric_values(model_name: str, params: ParameterSet) -> dict:
    v, h = params.vehicle, params.harvester
    share = {"quarter": 0.25, "half": 0.5, "full": 1.0}[model_name]
    loss = eq3_loss_damping(h) if h.loss_damping_n_s_per_m == "eq3" else float(h.loss_damping_n_s_per_m)
    lf = v.wheelbase_m / 2 if v.cog_to_front_axle_m is None else v.cog_to_front_axle_m
    ll = v.track_width_m / 2 if v.cog_to_left_track_m is None else v.cog_to_left_track_m
    values = {
        "m_b": v.body_mass_kg * share,
        "J_p": v.pitch_inertia_kg_m2 * share,  # half: half the pitch inertia; full: all
        "J_r": v.roll_inertia_kg_m2,
        "m_w": v.wheel_mass_kg,
        "m_s": eq3_equivalent_mass(h),
        "k_t": v.tyre_stiffness_n_per_m,
        "c_t": v.tyre_damping_n_s_per_m,
        "k_s": v.suspension_stiffness_n_per_m,
        "c_s": v.shock_damping_n_s_per_m,
        "c_L": loss,
        "kappa": kappa_of(h),
        "L": h.coil_inductance_h,
        "R": h.coil_resistance_ohm,
        "R_e": h.load_resistance_ohm,
        "l_f": lf,
        "l_b": v.wheelbase_m - lf,
        "l_l": ll,
        "l_r": v.track_width_m - ll,
    }
    return {P[k]: val for k, val in values.items()}


def reference(model_name: str, params: ParameterSet) -> dict:
    """Numeric reference matrices for the model with these parameters."""
    Jd, Jx, Ju, S, n, nc = symbolic_system(model_name)
    subs = numeric_values(model_name, params)
    to_np = lambda m: np.array(m.xreplace(subs).evalf(), dtype=float)  # noqa: E731
    Jd, Jx, Ju, S = to_np(Jd), to_np(Jx), to_np(Ju), to_np(S)
    ref = {
        "M": Jd[:n, :n],
        "C": Jx[:n, n:2 * n],
        "K": Jx[:n, :n],
        "K_in": -Ju[:n, :nc],
        "C_in": -Ju[:n, nc:],
        "coupling": Jx[:n, 2 * n:],          # generalized force per current (+kappa S^T)
        "emf": -Jx[n:, n:2 * n],             # EMF per generalized velocity (kappa S)
        "L": Jd[n:, n:],
        "R_total": Jx[n:, 2 * n:],
        "S": S,
    }
    # First-order form x' = A x + B u with x = [q, q', I], u = [y, y'].
    G = np.linalg.solve(Jd, np.hstack([Jx, Ju]))
    A = np.zeros((2 * n + nc, 2 * n + nc))
    A[:n, n:2 * n] = np.eye(n)
    A[n:, :] = -G[:, :2 * n + nc]
    B = np.zeros((2 * n + nc, 2 * nc))
    B[n:, :] = -G[:, 2 * n + nc:]
    ref["A"], ref["B"] = A, B
    # Sanity of the derivation itself (no model code involved).
    assert np.allclose(Jd[:n, n:], 0) and np.allclose(Jd[n:, :n], 0)
    assert np.allclose(Jx[n:, :n], 0)
    return ref


def assert_matrix_close(actual, expected, rtol=1e-12, name=""):
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, name
    scale = max(np.abs(expected).max(), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale, err_msg=name)


# Parameter sets: the baseline, the paper's COG positions, custom COGs, and a set where every
# value differs from every other (so that a swapped parameter cannot hide).
ODD = ParameterSet(
    VehicleParameters(body_mass_kg=1111.0, wheel_mass_kg=37.0, tyre_stiffness_n_per_m=123_456.0,
                      tyre_damping_n_s_per_m=250.0, suspension_stiffness_n_per_m=23_456.0,
                      shock_damping_n_s_per_m=480.0, wheelbase_m=3.1, track_width_m=1.5,
                      pitch_inertia_kg_m2=2777.0, roll_inertia_kg_m2=555.0,
                      cog_to_front_axle_m=1.2, cog_to_left_track_m=0.6),
    HarvesterParameters(coil_resistance_ohm=7.0, load_resistance_ohm=13.0,
                        coil_inductance_h=1.1e-4, gear_ratio=19.0, flywheel_inertia_kg_m2=5e-3,
                        loss_damping_n_s_per_m=77.0, generator_constant_v_s_per_rad=0.021),
)
BASE = ParameterSet()
PARAMETER_CASES = {
    "baseline": BASE,
    "cog_a": ParameterSet(BASE.vehicle.with_cog("a"), BASE.harvester),
    "cog_b": ParameterSet(BASE.vehicle.with_cog("b"), BASE.harvester),
    "cog_c": ParameterSet(BASE.vehicle.with_cog("c"), BASE.harvester),
    "cog_custom": ParameterSet(BASE.vehicle.with_values(cog_to_front_axle_m=1.1, cog_to_left_track_m=0.45),
                               BASE.harvester),
    "eq3_loss": ParameterSet(BASE.vehicle, BASE.harvester.with_values(loss_damping_n_s_per_m="eq3")),
    "odd": ODD,
}
CASES = [(m, c) for m in MODEL_NAMES for c in PARAMETER_CASES
         if not (m == "quarter" and c.startswith("cog"))]


@pytest.mark.parametrize("model_name,case", CASES)
def test_matrices_match_lagrange_reference(model_name, case):
    params = PARAMETER_CASES[case]
    model = build_model(model_name, params)
    ref = reference(model_name, params)
    assert_matrix_close(model.mass_matrix, ref["M"], name="M")
    assert_matrix_close(model.damping_matrix, ref["C"], name="C")
    assert_matrix_close(model.stiffness_matrix, ref["K"], name="K")
    assert_matrix_close(model.input_stiffness_matrix, ref["K_in"], name="K_in")
    assert_matrix_close(model.input_damping_matrix, ref["C_in"], name="C_in")
    assert_matrix_close(model.stroke_matrix, ref["S"], name="S")
    kappa = model.kappa_v_s_per_m
    assert_matrix_close(kappa * model.stroke_matrix.T, ref["coupling"], name="coupling")
    assert_matrix_close(kappa * model.stroke_matrix, ref["emf"], name="emf")
    assert_matrix_close(model.harvester.coil_inductance_h * np.eye(model.n_corners), ref["L"])
    assert_matrix_close(model.total_resistance_ohm * np.eye(model.n_corners), ref["R_total"])


@pytest.mark.parametrize("model_name,case", CASES)
def test_state_space_matches_lagrange_reference(model_name, case):
    params = PARAMETER_CASES[case]
    model = build_model(model_name, params)
    ref = reference(model_name, params)
    ss = model.state_space
    assert_matrix_close(ss.A, ref["A"], rtol=1e-10, name="A")
    assert_matrix_close(ss.B, ref["B"], rtol=1e-10, name="B")
    n, nc = model.n_dofs, model.n_corners
    nb = len(model.body_dofs)
    assert ss.A.shape == (2 * n + nc,) * 2 and ss.B.shape == (2 * n + nc, 2 * nc)
    # Outputs: stroke, stroke rate, current, voltage, tyre force, body accelerations.
    Sr = ref["S"]
    Z = np.zeros((nc, n))
    E = np.hstack([np.zeros((nc, nb)), np.eye(nc)])
    h, v = params.harvester, params.vehicle
    expected_C = np.vstack([
        np.hstack([Sr, Z, np.zeros((nc, nc))]),
        np.hstack([Z, Sr, np.zeros((nc, nc))]),
        np.hstack([Z, Z, np.eye(nc)]),
        np.hstack([Z, Z, h.load_resistance_ohm * np.eye(nc)]),
        np.hstack([-v.tyre_stiffness_n_per_m * E, -v.tyre_damping_n_s_per_m * E, np.zeros((nc, nc))]),
        ref["A"][n:n + nb, :],
    ])
    expected_D = np.vstack([
        np.zeros((4 * nc, 2 * nc)),
        np.hstack([v.tyre_stiffness_n_per_m * np.eye(nc), v.tyre_damping_n_s_per_m * np.eye(nc)]),
        ref["B"][n:n + nb, :],
    ])
    assert_matrix_close(ss.C, expected_C, rtol=1e-10, name="C")
    assert_matrix_close(ss.D, expected_D, rtol=1e-10, name="D")
    assert len(ss.state_names) == 2 * n + nc
    assert len(ss.input_names) == 2 * nc
    assert len(ss.output_names) == 5 * nc + nb
    assert ss.output_names[ss.output_index(f"current_{model.corner_names[0]}_a")] == \
        f"current_{model.corner_names[0]}_a"
    with pytest.raises(InputError, match=r"^output = 'nonsense': must be one of stroke_"):
        ss.output_index("nonsense")


def test_reference_derivation_uses_paper_sign_conventions():
    """The mapping alpha = -theta, beta = phi reproduces the code's corner convention:
    body displacement above corner (x, y) is z + x theta + y phi."""
    *_, S, n, nc = symbolic_system("full")
    p = P
    expected = sp.Matrix([
        [-1, -p["l_f"], -p["l_l"], 1, 0, 0, 0],
        [-1, -p["l_f"], p["l_r"], 0, 1, 0, 0],
        [-1, p["l_b"], -p["l_l"], 0, 0, 1, 0],
        [-1, p["l_b"], p["l_r"], 0, 0, 0, 1],
    ])
    assert sp.simplify(S - expected) == sp.zeros(4, 7)
    model = build_model("full", PARAMETER_CASES["cog_custom"])
    # FL at (l_f, l_l), FR at (l_f, -l_r), RL at (-l_b, l_l), RR at (-l_b, -l_r).
    xs = [c.x_m for c in model.corners]
    ys = [c.y_m for c in model.corners]
    assert xs == pytest.approx([1.1, 1.1, -2.1, -2.1])
    assert ys == pytest.approx([0.45, -0.95, 0.45, -0.95])


def test_quarter_matrices_by_hand():
    """Quarter model, q = [z, w]: the matrices written out by hand at the baseline."""
    model = build_model("quarter")
    ms = 13.145169412904183
    assert model.equivalent_mass_kg == pytest.approx(ms, rel=1e-12)
    np.testing.assert_allclose(model.mass_matrix, [[300 + ms, -ms], [-ms, 40 + ms]], rtol=1e-14)
    np.testing.assert_allclose(model.damping_matrix, [[620, -620], [-620, 620 + 264.7]], rtol=1e-14)
    np.testing.assert_allclose(model.stiffness_matrix, [[26000, -26000], [-26000, 156000]], rtol=1e-14)
    np.testing.assert_allclose(model.input_stiffness_matrix, [[0], [130000]])
    np.testing.assert_allclose(model.input_damping_matrix, [[0], [264.7]])


# --------------------------------------------------------------------------------------
# Structure: symmetry and definiteness, sizes, names
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("model_name,case", CASES)
def test_matrices_symmetric_and_definite(model_name, case):
    model = build_model(model_name, PARAMETER_CASES[case])
    M, C, K = model.mass_matrix, model.damping_matrix, model.stiffness_matrix
    for X in (M, C, K):
        # Symmetric up to rounding of the matrix products (BLAS may fuse multiply-adds).
        np.testing.assert_allclose(X, X.T, rtol=0, atol=1e-14 * np.abs(X).max())
    assert np.linalg.eigvalsh(M).min() > 0
    assert np.linalg.eigvalsh(K).min() > 0
    assert np.linalg.eigvalsh(C).min() > -1e-9 * np.abs(C).max()  # semi-definite
    np.linalg.cholesky(M)
    np.linalg.cholesky(K)


@pytest.mark.parametrize("model_name,dofs,names,share", [
    ("quarter", ("heave",), ("Q",), (300.0, 0.0, 0.0)),
    ("half", ("heave", "pitch"), ("F", "R"), (600.0, 1500.0, 0.0)),
    ("full", ("heave", "pitch", "roll"), ("FL", "FR", "RL", "RR"), (1200.0, 3000.0, 574.0)),
])
def test_model_layout(model_name, dofs, names, share):
    model = build_model(model_name)
    assert model.body_dofs == dofs
    assert model.corner_names == names
    assert model.n_dofs == len(dofs) + len(names)
    assert model.n_states == 2 * model.n_dofs + len(names)
    assert (model.body_mass_kg, model.pitch_inertia_kg_m2, model.roll_inertia_kg_m2) == share
    for i, name in enumerate(names):
        assert model.corner_index(name.lower()) == i
    with pytest.raises(InputError, match=rf"^wheel = 'XX': must be one of {', '.join(names)} \(the wheels of the {model_name} model"):
        model.corner_index("XX")


def test_rear_wheels_behind_front_axle():
    model = build_model("full", PARAMETER_CASES["cog_b"])
    behind = {c.name: c.behind_front_axle_m for c in model.corners}
    assert behind == {"FL": 0.0, "FR": 0.0, "RL": 3.2, "RR": 3.2}
    tracks = {c.name: c.track for c in model.corners}
    assert tracks == {"FL": 0, "FR": 1, "RL": 0, "RR": 1}
    half = build_model("half", PARAMETER_CASES["cog_b"])
    assert [c.x_m for c in half.corners] == pytest.approx([0.8, -2.4])


def test_half_model_ignores_lateral_cog():
    a = build_model("half", PARAMETER_CASES["cog_a"])
    centre = build_model("half")
    np.testing.assert_array_equal(a.state_space.A, centre.state_space.A)


def test_build_model_rejects_unknown_name():
    with pytest.raises(ParameterError, match=r"^model = 'quater': must be one of quarter, half, full \(case-insensitive\)$"):
        build_model("quater")
    assert build_model(" Half ").name == "half"


def test_to_scipy_state_space():
    model = build_model("half")
    sys = model.state_space.to_scipy()
    np.testing.assert_array_equal(sys.A, model.state_space.A)


def test_harvested_power_w():
    model = build_model("quarter")
    assert model.harvested_power_w(np.array([2.0, -1.0])) == pytest.approx([40.0, 10.0])


# --------------------------------------------------------------------------------------
# Modal analysis
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("model_name,case", [("quarter", "baseline"), ("half", "baseline"),
                                             ("half", "cog_b"), ("full", "baseline"),
                                             ("full", "cog_c"), ("full", "odd")])
def test_modal_matches_eigenvalues_of_state_matrix(model_name, case):
    model = build_model(model_name, PARAMETER_CASES[case])
    analysis = modal_analysis(model)
    lam = scipy.linalg.eigvals(model.state_space.A)
    upper = lam[lam.imag >= 0]
    n_complex = int(np.sum(upper.imag > 0))
    oscillatory = analysis.oscillatory_modes
    assert len(oscillatory) == n_complex == model.n_dofs
    real = [m for m in analysis.modes if not m.oscillatory]
    assert len(real) == model.n_corners
    assert len(analysis.modes) == len(upper)
    expected_osc = sorted((abs(x) / (2 * np.pi), abs(x.imag) / (2 * np.pi), -x.real / abs(x))
                          for x in upper if x.imag > 0)
    got_osc = [(m.natural_frequency_hz, m.damped_frequency_hz, m.damping_ratio) for m in oscillatory]
    np.testing.assert_allclose(got_osc, expected_osc, rtol=1e-8)
    expected_real = sorted(abs(x) / (2 * np.pi) for x in upper if x.imag == 0)
    np.testing.assert_allclose(sorted(m.natural_frequency_hz for m in real), expected_real, rtol=1e-8)
    for m in real:
        assert m.damping_ratio == pytest.approx(1.0)
        assert m.damped_frequency_hz == 0.0
    # Undamped frequencies: generalized eigenproblem K v = w^2 M v.
    w2 = scipy.linalg.eigvals(model.stiffness_matrix, model.mass_matrix).real
    np.testing.assert_allclose(analysis.undamped_frequencies_hz, np.sort(np.sqrt(w2)) / (2 * np.pi),
                               rtol=1e-10)


@pytest.mark.parametrize("model_name", MODEL_NAMES)
def test_electrical_pole(model_name):
    model = build_model(model_name)
    pole = (10.0 + 10.0) / 9.4e-5
    real = [m for m in modal_analysis(model).modes if not m.oscillatory]
    assert len(real) == model.n_corners
    for m in real:
        assert 2 * np.pi * m.natural_frequency_hz == pytest.approx(pole, rel=1e-2)
        assert m.dominant_dof == "current"
    assert model.parameters.harvester.derived().electrical_pole_1_per_s == pytest.approx(pole, rel=1e-12)


def test_quarter_modes_agree_with_power_peaks():
    model = build_model("quarter")
    analysis = modal_analysis(model)
    body, wheel = analysis.oscillatory_modes
    assert body.dominant_dof == "heave"
    assert wheel.dominant_dof == "wheel_Q"
    result = power_transmissibility(model, frequency_grid(0, 25, 1001))
    main, second = result.peaks[:2]
    assert main.frequency_hz == pytest.approx(wheel.damped_frequency_hz, rel=0.02)
    assert main.frequency_hz == pytest.approx(wheel.natural_frequency_hz, rel=0.01)
    assert second.frequency_hz == pytest.approx(body.damped_frequency_hz, rel=0.03)
    # The undamped 2-DOF frequencies from the characteristic polynomial (by hand):
    # det(K - w^2 M) = D w^4 - B w^2 + k_s k_t with D = m_b m_w + m_s (m_b + m_w),
    # B = k_s (m_b + m_w) + k_t (m_b + m_s).
    mb, mw, ms, ks, kt = 300.0, 40.0, eq3_equivalent_mass(BASE.harvester), 26000.0, 130000.0
    D = mb * mw + ms * (mb + mw)
    Bc = ks * (mb + mw) + kt * (mb + ms)
    w2 = np.sort(np.roots([D, -Bc, ks * kt]).real)
    np.testing.assert_allclose(analysis.undamped_frequencies_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-12)


def test_full_modes_contain_the_half_modes():
    """The half's eigenvalues (symmetric motions) are among the full's (COG on the centre
    line), for the centre and a longitudinally shifted COG."""
    for case in ("baseline", "cog_b"):
        params = PARAMETER_CASES[case]
        half = scipy.linalg.eigvals(build_model("half", params).state_space.A)
        full = scipy.linalg.eigvals(build_model("full", params).state_space.A)
        used = set()
        for lam in half:
            distance = np.abs(full - lam) / abs(lam)
            distance[list(used)] = np.inf
            k = int(np.argmin(distance))
            assert distance[k] < 1e-9, (case, lam)
            used.add(k)
        hf = modal_analysis(build_model("half", params)).undamped_frequencies_hz
        ff = modal_analysis(build_model("full", params)).undamped_frequencies_hz
        for f in hf:
            assert np.min(np.abs(ff - f)) < 1e-9 * f

"""Tests of regensus.solvers.lti: exact FOH simulation, streaming and exact quadratic integrals."""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.signal

from regensus.errors import InputError
from regensus.solvers.lti import (
    DiscreteFOH,
    LTIResult,
    LTISimulator,
    output_quadratic_form,
    simulate_lti,
)

# --------------------------------------------------------------------------- fixtures

# Wheel (m1) on a tyre to the road, body (m2) on a light spring/damper, and an RL coil
# in the strut coupled by ke: poles at about -2e5 1/s, 10 Hz (zeta 0.005), 1.35 Hz
# (zeta 0.003). Inputs: road displacement zr (m) and a force F on the body (N).
PAR = dict(m1=40.0, m2=300.0, kt=1.3e5, ks=2.6e4, cs=20.0, L=1e-4, R=20.0, ke=10.0)
X1, X2, V1, V2, I, ZR, F, DZR, DF = range(9)  # positions in w = [x; u; d]


def chain_system():
    p = PAR
    A = np.zeros((5, 5))
    A[0, 2] = A[1, 3] = 1.0
    A[2] = [-(p["kt"] + p["ks"]) / p["m1"], p["ks"] / p["m1"], -p["cs"] / p["m1"],
            p["cs"] / p["m1"], p["ke"] / p["m1"]]
    A[3] = [p["ks"] / p["m2"], -p["ks"] / p["m2"], p["cs"] / p["m2"], -p["cs"] / p["m2"],
            -p["ke"] / p["m2"]]
    A[4] = [0.0, 0.0, -p["ke"] / p["L"], p["ke"] / p["L"], -p["R"] / p["L"]]
    B = np.zeros((5, 2))
    B[2, 0] = p["kt"] / p["m1"]
    B[3, 1] = 1.0 / p["m2"]
    # Outputs: the states, the tyre force kt (zr - x1) (feedthrough) and the body accel.
    C = np.vstack([np.eye(5), -p["kt"] * np.eye(5)[0], A[3]])
    D = np.zeros((7, 2))
    D[5, 0] = p["kt"]
    D[6] = B[3]
    return A, B, C, D


def smooth_input(n, step_s, seed=3, cutoff_hz=20.0):
    rng = np.random.default_rng(seed)
    sos = scipy.signal.butter(2, cutoff_hz, fs=1.0 / step_s, output="sos")
    raw = scipy.signal.sosfilt(sos, rng.standard_normal((n, 2)), axis=0)
    return raw * np.array([0.01, 200.0])


X0 = np.array([1e-3, -2e-3, 1e-2, 0.0, 0.1])


def sym(size, *entries):
    """Symmetric matrix with Q[a, b] + Q[b, a] = value for each (a, b, value)."""
    Q = np.zeros((size, size))
    for a, b, value in entries:
        Q[a, b] += value / 2.0
        Q[b, a] += value / 2.0
    return Q


def energy_forms():
    """Input power, dissipation and stored energy of the chain as forms on w."""
    p = PAR
    # Road power kt (zr - x1) * zr' (zr' is the FOH slope) plus force power F v2.
    q_in = sym(9, (ZR, DZR, p["kt"]), (X1, DZR, -p["kt"]), (F, V2, 1.0))
    q_diss = sym(9, (V1, V1, p["cs"]), (V2, V2, p["cs"]), (V1, V2, -2 * p["cs"]), (I, I, p["R"]))
    q_e = sym(9, (V1, V1, p["m1"] / 2), (V2, V2, p["m2"] / 2), (I, I, p["L"] / 2),
              (X1, X1, p["kt"] / 2), (ZR, ZR, p["kt"] / 2), (X1, ZR, -p["kt"]),
              (X1, X1, p["ks"] / 2), (X2, X2, p["ks"] / 2), (X1, X2, -p["ks"]))
    return {"input": q_in, "dissipation": q_diss, "stored": q_e}


def rel_per_channel(ours, ref):
    scale = np.max(np.abs(ref), axis=0)
    return np.max(np.abs(ours - ref), axis=0) / scale


@pytest.fixture(scope="module")
def chain():
    A, B, C, D = chain_system()
    h = 1e-3
    u = smooth_input(3000, h)
    t = np.arange(u.shape[0]) * h
    _, y_ref, x_ref = scipy.signal.lsim((A, B, C, D), u, t, X0=X0, interp=True)
    return dict(A=A, B=B, C=C, D=D, h=h, u=u, y_ref=y_ref, x_ref=x_ref)


# ------------------------------------------------------------------ discretisation


def test_stiff_test_system_is_stiff_and_lightly_damped():
    A = chain_system()[0]
    eig = np.linalg.eigvals(A)
    assert eig.real.min() < -1.9e5
    zeta = -eig.real / np.abs(eig)
    assert np.sort(zeta[eig.imag > 0]).max() < 0.01


def test_discretisation_matches_lsim_matrices_and_step_map(chain):
    disc = DiscreteFOH.from_continuous(chain["A"], chain["B"], chain["h"])
    n, m = disc.n_states, disc.n_inputs
    assert disc.n_augmented == n + 2 * m
    assert np.allclose(disc.phi, scipy.linalg.expm(chain["A"] * chain["h"]), rtol=1e-12, atol=1e-14)
    assert np.allclose(disc.gamma_d, disc.gamma1 * chain["h"])
    assert np.allclose(disc.gamma_u, disc.gamma0 + disc.gamma1)
    # One exact step from x0 under the FOH input.
    u0, u1 = chain["u"][0], chain["u"][1]
    x1 = disc.phi @ X0 + disc.gamma0 @ u0 + disc.gamma1 @ u1
    assert np.allclose(x1, chain["x_ref"][1], rtol=1e-12, atol=1e-15)


def test_auto_picks_modal_for_a_well_conditioned_system(chain):
    sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    assert sim.method == "modal"
    modal = sim.discrete.modal
    assert modal.n_real == 1 and modal.n_complex == 2
    assert modal.condition < 1e3 and modal.residual < 1e-10
    assert np.allclose(np.sort(modal.eigenvalues.real), np.sort(np.linalg.eigvals(chain["A"]).real[
        np.linalg.eigvals(chain["A"]).imag >= 0]))


# ----------------------------------------------------------- agreement with lsim


@pytest.mark.parametrize("method", ["auto", "modal", "blocked"])
def test_outputs_match_lsim(chain, method):
    res = simulate_lti(chain["A"], chain["B"], chain["C"], chain["D"], chain["u"], chain["h"], X0,
                       method=method, keep_states=True)
    assert isinstance(res, LTIResult)
    assert res.outputs.shape == chain["y_ref"].shape
    assert rel_per_channel(res.outputs, chain["y_ref"]).max() < 1e-8
    assert rel_per_channel(res.states, chain["x_ref"]).max() < 1e-8
    assert np.allclose(res.final_state, res.states[-1], rtol=1e-13, atol=1e-18)
    assert res.n_samples == 3000 and res.duration_s == pytest.approx(2.999)


def test_modal_and_blocked_paths_agree(chain):
    args = (chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    forms = energy_forms()
    modal = LTISimulator(*args, method="modal").simulate(chain["u"], X0, quadratic_forms=forms)
    blocked = LTISimulator(*args, method="blocked").simulate(chain["u"], X0, quadratic_forms=forms)
    assert rel_per_channel(modal.outputs, blocked.outputs).max() < 1e-10
    for name in forms:
        assert modal.integrals[name] == pytest.approx(blocked.integrals[name], rel=1e-10)


def test_defective_system_falls_back_to_blocked_and_matches_lsim():
    # Double integrator: a Jordan block, no eigenvector basis.
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    C = np.eye(2)
    h = 0.01
    u = np.sin(np.arange(400) * h * 3.0)
    sim = LTISimulator(A, B, C, None, h)
    assert sim.method == "blocked"
    assert sim.discrete.reason
    res = sim.simulate(u)
    _, y_ref, _ = scipy.signal.lsim((A, B, C, np.zeros((2, 1))), u, np.arange(400) * h, interp=True)
    assert rel_per_channel(res.outputs, y_ref).max() < 1e-10


def test_ill_conditioned_basis_is_rejected_by_auto():
    # Two nearly parallel eigenvectors: condition ~ 1e9.
    A = np.array([[-1.0, 1.0], [0.0, -1.0 - 1e-9]])
    disc = DiscreteFOH.from_continuous(A, np.eye(2), 0.1)
    assert disc.method == "blocked"
    assert "condition" in disc.reason
    forced = DiscreteFOH.from_continuous(A, np.eye(2), 0.1, method="modal")
    assert forced.method == "modal"


# -------------------------------------------------------------------- streaming


def _run(chain, u, **kw):
    sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    return sim.simulate(u, X0, quadratic_forms=energy_forms(), keep_states=True, **kw)


def test_chunked_equals_unchunked(chain):
    u = chain["u"]
    whole = _run(chain, u, chunk_size=10**6)
    rng = np.random.default_rng(0)
    cuts = np.sort(rng.choice(np.arange(1, u.shape[0]), size=40, replace=False))
    pieces = np.split(u, cuts)  # uneven pieces, some of length 1
    variants = [
        _run(chain, u, chunk_size=7),
        _run(chain, u, chunk_size=1),
        _run(chain, iter(pieces), chunk_size=256),
        _run(chain, (p for p in pieces), chunk_size=10**6),
        _run(chain, lambda a, b: u[a:b], n_samples=u.shape[0], chunk_size=333),
    ]
    for res in variants:
        assert rel_per_channel(res.outputs, whole.outputs).max() < 1e-12
        assert rel_per_channel(res.states, whole.states).max() < 1e-12
        for name in whole.integrals:
            assert res.integrals[name] == pytest.approx(whole.integrals[name], rel=1e-12)
        assert np.allclose(res.final_state, whole.final_state, rtol=1e-12, atol=1e-18)


def test_totals_only_keeps_no_series_and_same_integrals(chain):
    full = _run(chain, chain["u"])
    sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    gen = (chain["u"][i:i + 100] for i in range(0, 3000, 100))
    totals = sim.simulate(gen, X0, quadratic_forms=energy_forms(), keep_outputs=False,
                          chunk_size=64)
    assert totals.outputs is None and totals.states is None
    gen = (chain["u"][i:i + 100] for i in range(0, 3000, 100))
    known = sim.simulate(gen, X0, n_samples=3000, keep_states=True, chunk_size=64)
    assert np.allclose(known.outputs, full.outputs, rtol=1e-12, atol=0)
    assert known.times_s[-1] == pytest.approx(2.999)
    assert totals.n_samples == 3000
    for name in full.integrals:
        assert totals.integrals[name] == pytest.approx(full.integrals[name], rel=1e-12)
    assert np.allclose(totals.final_state, full.final_state, rtol=1e-12, atol=1e-18)


def test_simulator_is_reusable(chain):
    sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    first = sim.simulate(chain["u"], X0, quadratic_forms=energy_forms())
    second = sim.simulate(chain["u"], X0, quadratic_forms=energy_forms())
    assert np.array_equal(first.outputs, second.outputs)
    assert dict(first.integrals) == dict(second.integrals)


# ------------------------------------------------------------- quadratic integrals


def test_energy_balance_of_a_passive_system(chain):
    for method in ("modal", "blocked"):
        sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"],
                           method=method)
        res = sim.simulate(chain["u"], X0, quadratic_forms=energy_forms(), windows=[(500, 1700)],
                           keep_outputs=False)
        w_in, w_diss = res.integrals["input"], res.integrals["dissipation"]
        stored = res.final_values["stored"] - res.initial_values["stored"]
        assert w_diss > 0 and abs(stored) > 0.1 * abs(w_in)
        assert abs(w_in - w_diss - stored) < 1e-9 * abs(w_in)
        win = res.windows[0]
        stored_win = win.stop_values["stored"] - win.start_values["stored"]
        assert abs(win.integrals["input"] - win.integrals["dissipation"] - stored_win) \
            < 1e-9 * abs(win.integrals["input"])


def test_quadratic_integrals_against_fine_grid_simpson(chain):
    A, B, C, D = chain["A"], chain["B"], chain["C"], chain["D"]
    h, n_coarse, refine = 2e-3, 401, 16
    u = smooth_input(n_coarse, h, seed=5)
    # Start the current on its quasi-static value: a 5 us transient is beyond Simpson
    # on a 125 us grid (the exact integrals handle it, see the ramp test).
    x0 = X0.copy()
    x0[I] = PAR["ke"] * (x0[V2] - x0[V1]) / PAR["R"]
    forms = energy_forms()
    forms["current_sq"] = sym(9, (I, I, 1.0))
    forms["tyre_force_sq"] = output_quadratic_form(C[5:6], D[5:6])
    coarse = LTISimulator(A, B, C, D, h).simulate(u, x0, quadratic_forms=forms, keep_outputs=False)
    # The same continuous solution sampled 16x finer: FOH input = linear interpolation.
    t_c = np.arange(n_coarse) * h
    t_f = np.arange((n_coarse - 1) * refine + 1) * (h / refine)
    u_f = np.column_stack([np.interp(t_f, t_c, u[:, j]) for j in range(2)])
    fine = LTISimulator(A, B, C, D, h / refine).simulate(u_f, x0, keep_states=True,
                                                         keep_outputs=False)
    # w on each coarse step (17 fine points, both ends included, the step's own slope:
    # the slope jumps at coarse samples, so integrate step by step).
    idx = np.arange(n_coarse - 1)[:, None] * refine + np.arange(refine + 1)[None, :]
    slope = np.broadcast_to((np.diff(u, axis=0) / h)[:, None, :], idx.shape + (2,))
    w = np.concatenate([fine.states[idx], u_f[idx], slope], axis=2)
    for name, Q in forms.items():
        integrand = np.einsum("kpi,ij,kpj->kp", w, Q, w)
        quad = scipy.integrate.simpson(integrand, dx=h / refine, axis=1).sum()
        assert coarse.integrals[name] == pytest.approx(quad, rel=1e-8), name


def test_first_order_ramp_closed_form():
    b, duration, x0 = 2.0, 1.0, 0.7
    h = 1e-3
    t = np.arange(1001) * h
    for a in (3.0, 2e5):  # slow and stiff (the initial transient lasts 5 us << h)
        res = simulate_lti([[-a]], [[b]], [[1.0]], None, t, h, [x0],
                           quadratic_forms={"x2": np.diag([1.0, 0.0, 0.0]),
                                            "xu": sym(3, (0, 1, 1.0))})
        c = 1.0 / a
        decay, decay2 = np.exp(-a * duration), np.exp(-2.0 * a * duration)
        # x(t) = r(t) + x0 e^{-a t}, r(t) = b/a (t - c + c e^{-a t}) for u = t.
        r2 = (b / a) ** 2 * (((duration - c) ** 3 + c ** 3) / 3.0
                             - 2.0 * c * c * duration * decay + c ** 3 * (1.0 - decay2) / 2.0)
        cross = 2.0 * x0 * (b / a) * (-duration * c * decay + c * c * (1.0 - decay2) / 2.0)
        x2 = r2 + cross + x0 ** 2 * c * (1.0 - decay2) / 2.0
        ru = (b / a) * (duration ** 3 / 3.0 - c * duration ** 2 / 2.0
                        + c * c * (c - (duration + c) * decay))
        xu = ru + x0 * c * (c - (duration + c) * decay)
        assert res.integrals["x2"] == pytest.approx(x2, rel=1e-11)
        assert res.integrals["xu"] == pytest.approx(xu, rel=1e-11)
        assert res.means["x2"] == pytest.approx(x2 / duration, rel=1e-11)


def test_steady_state_sine_mean_square_over_whole_periods():
    a, b, amp, freq_hz = 40.0, 3.0, 1.5, 5.0
    h = 1e-4
    omega = 2 * np.pi * freq_hz
    t = np.arange(int(round(1.0 / h)) + 1) * h  # 5 periods
    H = b / (1j * omega + a)
    x0 = [float(np.imag(H * amp))]  # start on the steady state
    sim = LTISimulator([[-a]], [[b]], [[1.0]], None, h)
    period = int(round(1.0 / (freq_hz * h)))
    res = sim.simulate(amp * np.sin(omega * t), x0,
                       quadratic_forms={"x2": np.diag([1.0, 0.0, 0.0])},
                       integrate_from_index=period, windows=[(0, 2 * period), (2 * period, None)])
    expected = abs(H) ** 2 * amp ** 2 / 2.0
    # Tolerance: the FOH input differs from the sine by O((omega h)^2).
    assert res.means["x2"] == pytest.approx(expected, rel=1e-5)
    for win in res.windows:
        assert win.means["x2"] == pytest.approx(expected, rel=1e-5)
    assert res.interval.start_index == period and res.interval.stop_index == t.size - 1


def test_windows_partition_and_after_the_fact_integrals(chain):
    sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    forms = energy_forms()
    res = sim.simulate(chain["u"], X0, quadratic_forms=forms,
                       windows=[(0, 1000), (1000, 2500), (2500, None), (400, 2900)],
                       chunk_size=512)
    total = res.integrals["dissipation"]
    parts = sum(w.integrals["dissipation"] for w in res.windows[:3])
    assert parts == pytest.approx(total, rel=1e-13)
    # Any form after the fact, from the stored moment sum.
    assert res.interval.integral(forms["input"]) == pytest.approx(res.integrals["input"], rel=1e-14)
    second = res.interval.second_moment()
    assert float(np.sum(second * forms["stored"])) == pytest.approx(
        res.interval.integral(forms["stored"]), rel=1e-10)
    w = res.windows[3]
    assert (w.start_index, w.stop_index) == (400, 2900)
    assert w.duration_s == pytest.approx(2.5)
    # Window bound values agree with the state series of an unchunked run.
    states = sim.simulate(chain["u"], X0, keep_states=True).states
    assert np.allclose(w.start_vector[:5], states[400], rtol=1e-12, atol=1e-18)
    assert np.allclose(w.stop_vector[:5], states[2900], rtol=1e-12, atol=1e-18)
    assert np.allclose(w.start_vector[5:7], chain["u"][400])
    assert np.allclose(w.start_vector[7:], (chain["u"][401] - chain["u"][400]) / chain["h"])
    assert np.allclose(w.stop_vector[7:], (chain["u"][2900] - chain["u"][2899]) / chain["h"])


def test_initial_and_final_quadratic_values(chain):
    forms = energy_forms()
    res = _run(chain, chain["u"])
    assert res.initial_values["stored"] == pytest.approx(res.evaluate_initial(forms["stored"]))
    assert res.evaluate_final(forms["stored"]) == pytest.approx(res.final_values["stored"])
    assert np.allclose(res.initial_vector[:5], X0)
    assert np.allclose(res.final_vector[:5], res.final_state)


def test_output_quadratic_form(chain):
    C, D = chain["C"], chain["D"]
    Q = output_quadratic_form(C, D, np.diag([0, 0, 0, 0, 0, 1.0, 0]))
    w = np.arange(9.0)
    y = C @ w[:5] + D @ w[5:7]
    assert w @ Q @ w == pytest.approx(y[5] ** 2)


# ---------------------------------------------------------------- input errors


def _one_line(excinfo):
    """The message, checked to be one line in the style ``NAME = VALUE: RULE``."""
    message = str(excinfo.value)
    assert message and "\n" not in message
    assert re.match(r"^\S.* = .+?: must ", message), message
    return message


@pytest.mark.parametrize(
    "mutate, fragment",
    [
        (lambda k: k.update(u=np.where(np.arange(3000)[:, None] == 17, np.nan, k["u"])),
         "u[17, 0] = nan: must be a finite number"),
        (lambda k: k.update(u=k["u"][:, :1]), "shape (3000, 1)>: must have shape (N, 2) to match the 2 columns of B"),
        (lambda k: k.update(u=k["u"][:, 0]), "shape (3000,)>: must have shape (N, 2)"),
        (lambda k: k.update(u=k["u"][:1]), "number of input samples = 1: must be at least 2"),
        (lambda k: k.update(u=np.zeros((0, 2))), "number of input samples = 0: must be at least 2"),
        (lambda k: k.update(u="road"), "u = 'road': must be an array"),
        (lambda k: k.update(step_s=0.0), "step_s = 0.0: must be a finite number > 0 s"),
        (lambda k: k.update(step_s=-1e-3), "step_s = -0.001"),
        (lambda k: k.update(step_s=float("nan")), "step_s = nan"),
        (lambda k: k.update(step_s=float("inf")), "step_s = inf"),
        (lambda k: k.update(step_s="1ms"), "step_s = '1ms': must be a number"),
        (lambda k: k.update(x0=np.zeros(4)), "x0 = <ndarray of shape (4,)>: must have 5 entries"),
        (lambda k: k.update(x0=[0, 0, 0, 0, np.inf]), "x0[4] = inf: must be a finite number"),
        (lambda k: k.update(B=k["B"][:4]), "B = <ndarray of shape (4, 2)>: must have 5 rows"),
        (lambda k: k.update(C=k["C"][:, :4]), "C = <ndarray of shape (7, 4)>: must have 5 columns"),
        (lambda k: k.update(D=k["D"][:, :1]), "D = <ndarray of shape (7, 1)>: must have 2 columns"),
        (lambda k: k.update(A=k["A"][:4]), "A = <ndarray of shape (4, 5)>: must be square"),
        (lambda k: k.update(A=np.where(np.eye(5) > 0, np.nan, k["A"])), "A[0, 0] = nan: must be a finite"),
    ],
)
def test_input_errors(chain, mutate, fragment):
    kw = dict(A=chain["A"], B=chain["B"], C=chain["C"], D=chain["D"], u=chain["u"][:3000],
              step_s=chain["h"], x0=X0)
    mutate(kw)
    with pytest.raises(InputError) as excinfo:
        simulate_lti(kw["A"], kw["B"], kw["C"], kw["D"], kw["u"], kw["step_s"], kw["x0"])
    assert fragment in _one_line(excinfo)


def test_stream_and_option_errors(chain):
    sim = LTISimulator(chain["A"], chain["B"], chain["C"], chain["D"], chain["h"])
    u = chain["u"]
    bad_piece = u[100:200].copy()
    bad_piece[5, 1] = np.inf
    cases = [
        (lambda: sim.simulate(iter([u[:100], bad_piece])), "u[105, 1] = inf: must be a finite number"),
        (lambda: sim.simulate(iter([u[:100], u[100:200, :1]])),
         "input chunk at sample 100 = <ndarray of shape (100, 1)>: must have shape (samples, 2)"),
        (lambda: sim.simulate(iter([u[:1]])), "number of input samples = 1: must be at least 2"),
        (lambda: sim.simulate(iter([])), "number of input samples = 0"),
        (lambda: sim.simulate(lambda a, b: u[a:b]), "n_samples = None: must be given with a callable"),
        (lambda: sim.simulate(lambda a, b: u[a:b + 1], n_samples=3000, chunk_size=100),
         "u(0, 100) = <ndarray of shape (101, 2)>: must have stop - start = 100 rows"),
        (lambda: sim.simulate(u, n_samples=10), "n_samples = 10: must equal the 3000 rows of u"),
        (lambda: sim.simulate(iter([u]), n_samples=2000), "n_samples = 2000: must equal the number "
                                                          "of samples the input stream gives (it gives more)"),
        (lambda: sim.simulate(iter([u]), n_samples=4000), "n_samples = 4000: must equal the number "
                                                          "of samples the input stream gives (3000)"),
        (lambda: sim.simulate(u, integrate_from_index=2999, quadratic_forms={}),
         "integrate_from_index = 2999: must be < N - 1 = 2999"),
        (lambda: sim.simulate(u, windows=[(10, 3000)]), "window = (10, 3000): must satisfy start < stop"),
        (lambda: sim.simulate(iter([u]), windows=[(10, 3000)]), "(inside the run)"),
        (lambda: sim.simulate(u, windows=[(10, 10)]), "window = (10, 10): must have stop > start"),
        (lambda: sim.simulate(u, windows=[(-1, 10)]), "window start = -1: must be an integer >= 0"),
        (lambda: sim.simulate(u, quadratic_forms={"q": np.eye(8)}),
         "quadratic form 'q' = <ndarray of shape (8, 8)>: must have 9 rows"),
        (lambda: sim.simulate(u, quadratic_forms={"q": np.triu(np.ones((9, 9)))}), "must be symmetric"),
        (lambda: sim.simulate(u, quadratic_forms=[np.eye(9)]), "must be a mapping"),
        (lambda: sim.simulate(u, chunk_size=0), "chunk_size = 0: must be an integer >= 1"),
        (lambda: LTISimulator(chain["A"], chain["B"], chain["C"], None, 1e-3, method="rk4"),
         "method = 'rk4': must be one of auto, modal, blocked"),
        (lambda: DiscreteFOH.from_continuous([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], 0.1,
                                             method="modal"), "method = 'modal': must be 'auto' or 'blocked'"),
        (lambda: DiscreteFOH.from_continuous([[1e4]], [[1.0]], 1.0), "step_s = 1.0: must be small enough"),
        (lambda: DiscreteFOH.from_continuous([[-1.0]], [[1.0]], 0.1, condition_limit=0.5),
         "condition_limit = 0.5: must be a number >= 1"),
        (lambda: output_quadratic_form(chain["C"], None), "D = None: must be a (p, m) matrix"),
    ]
    for call, fragment in cases:
        with pytest.raises(InputError) as excinfo:
            call()
        assert fragment in _one_line(excinfo), fragment


def test_reachable_basis_of_two_identical_subsystems_driven_alike():
    from regensus.solvers.lti import reachable_basis

    # Two identical damped oscillators with a stiff first-order lag each, one shared input.
    one = np.array([[0.0, 1.0, 0.0], [-400.0, -2.0, 1.0], [0.0, 0.0, -2e5]])
    A = scipy.linalg.block_diag(one, one)
    b = np.array([[0.0], [0.0], [2e5]])
    B = np.vstack([b, b])
    U = reachable_basis(A, B)
    assert U.shape == (6, 3)
    # Invariant and holding B; the symmetric direction [v, v] is reached, [v, -v] is not.
    assert np.allclose(A @ U, U @ (U.T @ A @ U), atol=1e-9 * np.linalg.norm(A))
    assert np.allclose(U @ (U.T @ B), B)
    antisymmetric = np.concatenate([np.eye(3), -np.eye(3)])
    assert np.allclose(U.T @ antisymmetric, 0.0, atol=1e-10)
    # Driving the two subsystems separately reaches everything: no reduction.
    assert reachable_basis(A, np.hstack([np.vstack([b, 0 * b]), np.vstack([0 * b, b])])) is None


def _step_response(A, B, t):
    """x(t) from rest under a unit step of every input: the integral of expm(A s) B (exact)."""
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    return scipy.linalg.expm(big * t)[:n, n:]


@pytest.mark.parametrize("spread", [1e-8, 1e-5])
def test_reachable_basis_keeps_what_close_but_distinct_poles_reach(spread):
    """The old reduction kept 3 of these 5 states and was off by about `spread`."""
    from regensus.solvers.lti import reachable_basis

    # Three coil-like poles near -2e5 1/s, `spread` apart (relative), one shared input, and
    # a slow oscillator driven by the same input. The poles are distinct, so the input
    # reaches a direction through their spread (x_k differ by ~spread); a cluster reduced to
    # its coupling's rank (1 direction) was off by ~spread. Step responses compared (matrix
    # exponentials of norm up to 1e5 round to ~1e-11: the bound is 1e-10).
    poles = -2e5 * (1 + spread * np.array([0.0, 1.0, 2.5]))
    A = scipy.linalg.block_diag(np.diag(poles), np.array([[0.0, 1.0], [-400.0, -2.0]]))
    B = np.array([[2e5], [2e5], [2e5], [0.0], [1.0]])
    U = reachable_basis(A, B)
    if U is None:
        return  # every direction counted as reached: the full system is simulated, exactly
    assert U.shape[1] > 3  # not the coupling's rank: one pole direction + the oscillator
    for t in (1e-6, 1e-5, 1e-3, 0.5):
        full = _step_response(A, B, t)
        reduced = U @ _step_response(U.T @ A @ U, U.T @ B, t)
        assert np.abs(reduced - full).max() <= 1e-10 * np.abs(full).max(), t


def test_reachable_basis_checks_the_system_like_the_simulator():
    from regensus.solvers.lti import reachable_basis

    with pytest.raises(InputError, match=r"^A = <ndarray of shape \(2, 3\)>: must be square"):
        reachable_basis(np.zeros((2, 3)), np.ones((2, 1)))
    with pytest.raises(InputError, match=r"^B = .*: must have at least one column"):
        reachable_basis(-np.eye(2), np.zeros((2, 0)))

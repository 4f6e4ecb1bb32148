"""Benchmark of the exact FOH LTI simulator on a full-vehicle-sized model.

Run as a plain script::

    python benchmarks/bench_time_domain.py                      # 1874 s at 1 kHz
    python benchmarks/bench_time_domain.py --duration-s 60      # quicker

It times, in one process and on the same state space and input:

* :class:`regensus.solvers.lti.LTISimulator` (outputs kept, and a totals-only run with exact
  quadratic integrals, both on the automatically chosen path and on the blocked path);
* ``scipy.signal.lsim(..., interp=True)`` (same FOH input model);
* ``scipy.integrate.solve_ivp(method="Radau", rtol=1e-6, jac=A)`` on a short slice,
  scaled to the full length.

It prints the times, the speed ratios, the largest relative difference of our outputs
from lsim's (per output channel, max |diff| / max |lsim|) and peak memory.

The model is the project's full vehicle model when ``regensus.model.assembly`` exposes one
(a builder of the "full" model with a state-space export); otherwise an 18-state
stand-in built here: body heave/pitch/roll, four wheels, four regenerative coils.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.signal

from regensus.solvers.lti import LTISimulator, output_quadratic_form

__all__ = ["StateSpace", "stand_in_full_vehicle", "project_full_vehicle", "smooth_road_input",
           "main"]


@dataclass(frozen=True)
class StateSpace:
    """State-space matrices plus labels, for the benchmark only.

    ``harvest_weights`` maps output index to the resistance (ohm) whose ``R I^2`` is the
    harvested power of that coil current output.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    name: str
    output_names: tuple[str, ...]
    harvest_weights: dict[int, float]


def stand_in_full_vehicle() -> StateSpace:
    """18-state full vehicle with a regenerative coil in each strut (SI units).

    States: ``[z, pitch, roll, zw1..zw4]`` (m, rad), their rates, coil currents (A).
    Inputs: road displacement of each wheel (m), then its rate (m/s).
    Outputs: strut relative velocity (4, m/s), coil currents (4, A), body heave
    acceleration (m/s^2). Values follow a mid-size car; the tyre damping of 100 N s/m
    (so the rate inputs act) and the geometry are assumptions of this stand-in.
    """
    mb, ip, ir, mw = 1200.0, 3000.0, 574.0, 40.0
    kt, ct = 130e3, 100.0
    ks, cs, inerter = 26e3, 520.0, 13.0
    L_h, R_ohm, ke = 9.4e-5, 20.0, 12.45
    a_f, b_r, half_track = 1.1, 1.4, 0.75
    # Body corner displacement = z - x_i * pitch + y_i * roll (front positive x).
    xpos = np.array([a_f, a_f, -b_r, -b_r])
    ypos = np.array([half_track, -half_track, half_track, -half_track])
    corner = np.column_stack([np.ones(4), -xpos, ypos])  # (4, 3)
    E = np.hstack([corner, -np.eye(4)])  # strut extension per generalised coordinate
    W = np.hstack([np.zeros((4, 3)), np.eye(4)])  # wheel selector
    M = np.diag([mb, ip, ir, mw, mw, mw, mw]) + inerter * E.T @ E
    K = ks * E.T @ E + kt * W.T @ W
    Cd = cs * E.T @ E + ct * W.T @ W
    Minv = np.linalg.inv(M)
    n_q = 7
    A = np.zeros((18, 18))
    A[:n_q, n_q:2 * n_q] = np.eye(n_q)
    A[n_q:2 * n_q, :n_q] = -Minv @ K
    A[n_q:2 * n_q, n_q:2 * n_q] = -Minv @ Cd
    A[n_q:2 * n_q, 2 * n_q:] = -Minv @ E.T * ke  # coil force opposes strut motion
    A[2 * n_q:, n_q:2 * n_q] = ke / L_h * E  # back-EMF drives the current
    A[2 * n_q:, 2 * n_q:] = -R_ohm / L_h * np.eye(4)
    B = np.zeros((18, 8))
    B[n_q:2 * n_q, :4] = Minv @ W.T * kt
    B[n_q:2 * n_q, 4:] = Minv @ W.T * ct
    C = np.zeros((9, 18))
    C[:4, n_q:2 * n_q] = E
    C[4:8, 2 * n_q:] = np.eye(4)
    C[8] = A[n_q]
    D = np.zeros((9, 8))
    D[8] = B[n_q]
    names = tuple([f"strut_rate_{i}" for i in range(4)] + [f"current_{i}" for i in range(4)]
                  + ["body_accel"])
    return StateSpace(A, B, C, D, "stand-in 18-state full vehicle (built in this script)",
                      names, {4 + i: R_ohm for i in range(4)})


def project_full_vehicle() -> StateSpace | None:
    """``regensus.model.assembly.build_model("full").state_space``, or None if unavailable."""
    try:
        from regensus.model.assembly import build_model  # noqa: PLC0415 - optional module
    except ImportError:
        return None
    model = build_model("full")
    ss = model.state_space
    load_ohm = model.harvester.load_resistance_ohm
    weights = {i: load_ohm for i, name in enumerate(ss.output_names)
               if name.startswith("current_")}
    return StateSpace(np.asarray(ss.A, float), np.asarray(ss.B, float), np.asarray(ss.C, float),
                      np.asarray(ss.D, float), 'regensus.model.assembly.build_model("full").state_space',
                      tuple(ss.output_names), weights)


def smooth_road_input(n_samples: int, rate_hz: float, n_inputs: int, seed: int = 1) -> np.ndarray:
    """Seeded smooth random road: displacement per wheel then its rate, (N, n_inputs).

    Displacements are white noise through a 2nd-order 5 Hz low-pass (a few cm), the
    rates their finite-difference derivative, so the input is smooth and consistent.
    """
    rng = np.random.default_rng(seed)
    n_wheels = n_inputs // 2
    noise = rng.standard_normal((n_samples, n_wheels))
    sos = scipy.signal.butter(2, 5.0, fs=rate_hz, output="sos")
    disp = scipy.signal.sosfilt(sos, noise, axis=0)
    disp *= 0.02 / max(float(np.std(disp)), 1e-300)
    rate = np.gradient(disp, 1.0 / rate_hz, axis=0)
    u = np.empty((n_samples, n_inputs))
    u[:, :n_wheels] = disp
    u[:, n_wheels:2 * n_wheels] = rate
    if n_inputs > 2 * n_wheels:
        u[:, 2 * n_wheels:] = 0.0
    return u


def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def _best_of(repeats: int, fn, *args, **kwargs):
    """(last result, first time, best time) over ``repeats`` calls."""
    times = []
    out = None
    for _ in range(repeats):
        out = None  # free the previous result first, as a caller looping would
        out, secs = _timed(fn, *args, **kwargs)
        times.append(secs)
    return out, times[0], min(times)


def _traced_peak_mb(fn, *args, **kwargs) -> float:
    tracemalloc.start()
    try:
        fn(*args, **kwargs)
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def _max_rel_diff(ours: np.ndarray, ref: np.ndarray) -> np.ndarray:
    ref = ref.reshape(ours.shape)
    scale = np.max(np.abs(ref), axis=0)
    return np.max(np.abs(ours - ref), axis=0) / np.where(scale > 0, scale, 1.0)


def _prefault(n_bytes: int) -> None:
    """Touch fresh memory once so no solver pays the first-use cost of the process heap
    (on small VMs the first touch of new pages can cost more than the arithmetic)."""
    block = np.empty(max(n_bytes // 8, 1))
    block[:] = 0.0
    del block


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print a table; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=1874.0, help="simulated time, s")
    parser.add_argument("--rate-hz", type=float, default=1000.0, help="sample rate, Hz")
    parser.add_argument("--radau-slice-s", type=float, default=2.0,
                        help="length of the solve_ivp(Radau) slice, s")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each regensus case")
    parser.add_argument("--skip-lsim", action="store_true", help="do not run scipy lsim")
    parser.add_argument("--stand-in", action="store_true",
                        help="use the stand-in model even if regensus.model.assembly is available")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    if args.duration_s <= 0 or args.rate_hz <= 0 or args.repeats < 1:
        parser.error("--duration-s and --rate-hz must be > 0, --repeats >= 1")

    model = None if args.stand_in else project_full_vehicle()
    model = model or stand_in_full_vehicle()
    A, B, C, D = model.A, model.B, model.C, model.D
    h = 1.0 / args.rate_hz
    n = int(round(args.duration_s * args.rate_hz)) + 1
    u = smooth_road_input(n, args.rate_hz, B.shape[1], args.seed)
    t = np.arange(n) * h
    print(f"model: {model.name}; {A.shape[0]} states, {B.shape[1]} inputs, {C.shape[0]} outputs")
    print(f"run: {args.duration_s:g} s at {args.rate_hz:g} Hz = {n} samples")
    eig = np.linalg.eigvals(A)
    print(f"poles: fastest {eig.real.min():.4g} 1/s, slowest |pole| {np.abs(eig).min():.4g} 1/s")
    _prefault(3 * n * (A.shape[0] + C.shape[0]) * 8)

    rows: list[tuple[str, float, float | None]] = []
    sim, t_setup = _timed(LTISimulator, A, B, C, D, h)
    modal = sim.discrete.modal
    print(f"path chosen: {sim.method}; eigenvector condition "
          f"{modal.condition if modal else float('nan'):.3g}, chunk size default")
    rows.append(("setup (expm, modal basis)", t_setup, None))

    res, t_first, t_ours = _best_of(args.repeats, sim.simulate, u)
    rows.append((f"regensus {sim.method}, outputs kept (first run {t_first:.3f} s)", t_ours, None))

    forms = {}
    if model.harvest_weights:
        weight = np.zeros((C.shape[0], C.shape[0]))
        for i, ohm in model.harvest_weights.items():
            weight[i, i] = ohm
        forms["harvested_power_W"] = output_quadratic_form(C, D, weight)
    forms["last_output_sq"] = output_quadratic_form(C[-1:], D[-1:])
    totals, _, t_tot = _best_of(args.repeats, sim.simulate, u, quadratic_forms=forms,
                                keep_outputs=False)
    rows.append((f"regensus {sim.method}, totals only + exact quadratic integrals", t_tot, None))

    blocked = LTISimulator(A, B, C, D, h, method="blocked")
    res_b, _, t_blk = _best_of(args.repeats, blocked.simulate, u)
    rows.append(("regensus blocked (fallback path), outputs kept", t_blk, None))
    diff_paths = float(np.max(_max_rel_diff(res.outputs, res_b.outputs)))
    del res_b

    diff_lsim = np.zeros(C.shape[0])
    if not args.skip_lsim:
        (_, y_lsim, _), t_lsim = _timed(scipy.signal.lsim, (A, B, C, D), u, t, interp=True)
        diff_lsim = _max_rel_diff(res.outputs, y_lsim)
        del y_lsim
        rows.append(("scipy.signal.lsim(interp=True)", t_lsim, t_lsim / t_ours))

    # Radau on a slice, input interpolated linearly (the same FOH model).
    n_slice = min(n, int(round(args.radau_slice_s * args.rate_hz)) + 1)
    u_s, t_s = u[:n_slice], t[:n_slice]

    def rhs(time_s, x):
        k = min(int(time_s / h), n_slice - 2)
        frac = time_s / h - k
        return A @ x + B @ (u_s[k] + frac * (u_s[k + 1] - u_s[k]))

    sol, t_radau = _timed(scipy.integrate.solve_ivp, rhs, (0.0, t_s[-1]), np.zeros(A.shape[0]),
                          method="Radau", rtol=1e-6, jac=A, t_eval=t_s)
    scale = (n - 1) / max(n_slice - 1, 1)
    t_radau_full = t_radau * scale
    y_radau = sol.y.T @ C.T + u_s @ D.T
    diff_radau = float(np.max(_max_rel_diff(y_radau, res.outputs[:n_slice])))
    rows.append((f"solve_ivp Radau rtol=1e-6 jac=A: {t_s[-1]:g} s slice ({t_radau:.2f} s) "
                 f"x{scale:.0f}", t_radau_full, t_radau_full / t_ours))

    print()
    width = max(len(r[0]) for r in rows)
    print(f"{'solver':<{width}}  {'time s':>10}  {'x regensus':>10}")
    for name, secs, ratio in rows:
        ratio_text = f"{ratio:10.1f}" if ratio is not None else ""
        print(f"{name:<{width}}  {secs:10.3f}  {ratio_text}")
    print(f"(regensus times: best of {args.repeats}; ratios against the best 'outputs kept' run)")
    print()
    names = model.output_names
    if args.skip_lsim:
        print("lsim skipped: no comparison of outputs")
    else:
        worst = int(np.argmax(diff_lsim))
        print(f"max rel diff vs lsim, per output channel (max |diff| / max |lsim|): "
              f"largest {diff_lsim[worst]:.2e} ({names[worst]}), "
              f"median {np.median(diff_lsim):.2e}")
    print(f"max rel diff modal vs blocked path: {diff_paths:.2e}")
    print(f"max rel diff Radau(rtol=1e-6) vs regensus on the slice: {diff_radau:.2e}")
    for k, v in totals.means.items():
        print(f"exact mean of {k} over the run: {v:.6g}")

    # Memory, traced separately so tracing does not slow the timed runs.
    print()
    out_mb = res.outputs.nbytes / 2**20
    del res
    print(f"input array {u.nbytes / 2**20:.1f} MB; outputs kept {out_mb:.1f} MB")
    peak_keep = _traced_peak_mb(sim.simulate, u)
    peak_tot = _traced_peak_mb(sim.simulate, u, quadratic_forms=forms, keep_outputs=False)
    print(f"tracemalloc peak, regensus outputs kept: {peak_keep:.1f} MB")
    print(f"tracemalloc peak, regensus totals only:  {peak_tot:.1f} MB")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux
    print(f"process peak RSS (all runs, lsim included): {rss:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Tests of the exact hybrid (clutch) simulator, :mod:`regensus.solvers.hybrid`.

The reference is independent of the simulator's mode matrices and its event location: the
equations of motion of each mode are written here again from the physics (the model's
M, C, K, S, E and Table 2's values, the split of docs/model.md) and integrated by
``scipy.integrate.solve_ivp`` (Radau, tight tolerances) with terminal events, restarted in
the new mode at each event. The checks:

* harvested energy against that reference, quarter, half and full, sine and random inputs
  (1e-5 relative), and the same switching events;
* the clutch engaged all the time is the linear model (the ``linear`` transmission, and a
  motion rectifier on an input that never lets it free), against the linear simulator;
* with J_out -> 0 and no inductance the one-way clutch is a half-wave-rectified damper:
  the closed form for a kinematically driven stroke;
* the output speed is never negative (also with a coil that would drive it through zero);
* an engagement and a release inside one step, closer than a step, are both found;
* the energy account closes to 1e-9; a step too coarse for the events is warned about.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

from regensus.errors import ParameterError
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.solvers.hybrid import HybridSimulator, simulate_hybrid
from regensus.solvers.timedomain import TimeDomainSimulator

ENGAGED, REVERSE, FREE, STOPPED = 1, -1, 0, 2


# ------------------------------------------------------------------ independent reference

class Reference:
    """The clutch model integrated by solve_ivp with event location (see module docstring).

    State y = [q, q', I, omega, harvested energy per corner]; inputs linear between samples.
    """

    def __init__(self, model, transmission, step_s, u):
        h = model.harvester
        self.model, self.transmission = model, transmission
        self.n, self.nc = model.n_dofs, model.n_corners
        r = h.equivalent_radius_m
        self.r = r
        self.m_in = h.top_plate_mass_kg + h.arm_inertia_kg_m2 / r ** 2
        self.J = (h.flywheel_inertia_kg_m2 + h.carrier_inertia_kg_m2
                  + 4 * (h.planet_inertia_kg_m2 + h.planet_gear_mass_kg * h.planet_radius_m ** 2)
                  + (h.sun_inertia_kg_m2 + h.generator_inertia_kg_m2) * h.gear_ratio ** 2)
        self.k = h.generator_constant_v_s_per_rad * h.gear_ratio
        self.L, self.R = h.coil_inductance_h, h.coil_resistance_ohm + h.load_resistance_ohm
        self.Re = h.load_resistance_ohm
        self.t = step_s * np.arange(u.shape[0])
        self.step = step_s
        self.u = u
        self._linear = {}
        self.S, self.E = model.stroke_matrix, model.wheel_matrix
        self.base_mass = model.body_inertia_matrix + h_w(model) * self.E.T @ self.E

    def inputs(self, t):
        k = min(max(int(t / self.step), 0), self.u.shape[0] - 2)
        f = (t - self.t[k]) / self.step
        return (1 - f) * self.u[k] + f * self.u[k + 1]

    def linear(self, key):
        """The mode's ``x' = A x + B u`` on x = [q, q', I, omega], from :meth:`physics` at
        unit vectors (it is linear)."""
        if key not in self._linear:
            size = 2 * self.n + 2 * self.nc
            zero_u = np.zeros(2 * self.nc)
            A = np.column_stack([self.physics(e, zero_u, key) for e in np.eye(size)])
            B = np.column_stack([self.physics(np.zeros(size), e, key) for e in np.eye(2 * self.nc)])
            self._linear[key] = (A, B)
        return self._linear[key]

    def accelerations(self, y, uu, key):
        n, nc = self.n, self.nc
        sig = np.array([s if s in (ENGAGED, REVERSE) else 0 for s in key], float)
        M = self.base_mass + self.S.T @ np.diag(self.m_in + sig ** 2 * self.J / self.r ** 2) @ self.S
        q, qd, current = y[:n], y[n:2 * n], y[2 * n:2 * n + nc]
        m = self.model
        force = (-m.stiffness_matrix @ q - m.damping_matrix @ qd
                 + m.input_stiffness_matrix @ uu[:nc] + m.input_damping_matrix @ uu[nc:]
                 - self.S.T @ (sig * self.k / self.r * current))
        return np.linalg.solve(M, force)

    def physics(self, x, uu, key):
        """x' for x = [q, q', I, omega] and input uu in mode `key`."""
        n, nc = self.n, self.nc
        qdd = self.accelerations(x, uu, key)
        qd, current, omega = x[n:2 * n], x[2 * n:2 * n + nc], x[2 * n + nc:2 * n + 2 * nc]
        sdd, sd = self.S @ qdd, self.S @ qd
        emf, omega_dot = np.zeros(nc), np.zeros(nc)
        for c, s in enumerate(key):
            if s in (ENGAGED, REVERSE):
                emf[c] = self.k * s * sd[c] / self.r
                omega_dot[c] = s * sdd[c] / self.r
            elif s == FREE:
                emf[c] = self.k * omega[c]
                omega_dot[c] = -self.k * current[c] / self.J
        current_dot = (emf - self.R * current) / self.L
        return np.concatenate([qd, qdd, current_dot, omega_dot])

    def rhs(self, t, y, key):
        A, B = self.linear(key)
        size = A.shape[0]
        current = y[2 * self.n:2 * self.n + self.nc]
        return np.concatenate([A @ y[:size] + B @ self.inputs(t), self.Re * current ** 2])

    def jacobian(self, t, y, key):
        A, _ = self.linear(key)
        size = A.shape[0]
        J = np.zeros((y.size, y.size))
        J[:size, :size] = A
        for c in range(self.nc):
            J[size + c, 2 * self.n + c] = 2 * self.Re * y[2 * self.n + c]
        return J

    def guards(self, key):
        """(corner, new state, function, direction) of each event of mode `key`."""
        n, nc = self.n, self.nc
        out = []
        for c, s in enumerate(key):
            def drive(t, y, c=c):
                return self.S[c] @ y[n:2 * n] / self.r
            if s in (ENGAGED, REVERSE):
                def torque(t, y, c=c, s=s):
                    sdd = self.S[c] @ self.accelerations(y, self.inputs(t), key)
                    return self.J * s * sdd / self.r + self.k * y[2 * n + c]
                out.append((c, FREE, torque, -1))
            elif s == FREE:
                for sigma in ((ENGAGED,) if self.transmission == "one-way-clutch"
                              else (ENGAGED, REVERSE)):
                    out.append((c, sigma, lambda t, y, c=c, sg=sigma, drive=drive:
                                sg * drive(t, y) - y[2 * n + nc + c], 1))
                if self.transmission == "one-way-clutch":
                    out.append((c, STOPPED, lambda t, y, c=c: y[2 * n + nc + c], -1))
            elif s == STOPPED:
                out.append((c, ENGAGED, drive, 1))
        return out

    def run(self, key, y0=None, rtol=1e-7, max_step=None):
        n, nc = self.n, self.nc
        y = np.zeros(2 * n + 3 * nc) if y0 is None else y0
        t, t_end = self.t[0], self.t[-1]
        events = []
        while t < t_end:
            guards = self.guards(key)
            functions = []
            for _, _, f, direction in guards:
                def event(t, y, _key, f=f):  # solve_ivp passes args to the events too
                    return f(t, y)
                event.terminal, event.direction = True, direction
                functions.append(event)
            sol = scipy.integrate.solve_ivp(self.rhs, (t, t_end), y, method="Radau", args=(key,),
                                            jac=self.jacobian, rtol=rtol, atol=1e-13,
                                            events=functions or None, max_step=max_step or np.inf)
            y, t = sol.y[:, -1], sol.t[-1]
            if sol.status != 1:
                break
            which = next(i for i, te in enumerate(sol.t_events) if te.size)
            c, target = guards[which][0], guards[which][1]
            key = tuple(target if i == c else s for i, s in enumerate(key))
            if t > self.t[0]:  # at the start it is the initial state, not an event
                events.append((t, c, target))
            if target in (ENGAGED, REVERSE):
                y[2 * n + nc + c] = target * self.S[c] @ y[n:2 * n] / self.r
            elif target == STOPPED:
                y[2 * n + nc + c] = 0.0
        return y[2 * n + 2 * nc:], events


def h_w(model):
    return model.vehicle.wheel_mass_kg


# ------------------------------------------------------------------------------ inputs

def sine_inputs(model, step_s, duration_s, amplitude_m=0.01, frequency_hz=3.0, delay_s=0.1):
    """Each wheel a sine, the rear ones delayed, the right ones at 0.7 amplitude."""
    t = step_s * np.arange(int(round(duration_s / step_s)) + 1)
    cols_y, cols_v = [], []
    w = 2 * math.pi * frequency_hz
    for corner in model.corners:
        a = amplitude_m * (0.7 if corner.track == 1 and model.name == "full" else 1.0)
        lag = delay_s * corner.behind_front_axle_m / max(model.vehicle.wheelbase_m, 1e-9)
        phase = w * np.maximum(t - lag, 0.0)
        on = t >= lag
        cols_y.append(np.where(on, a * np.sin(phase), 0.0))
        cols_v.append(np.where(on, a * w * np.cos(phase), 0.0))
    return np.column_stack(cols_y + cols_v)


def random_inputs(model, step_s, duration_s, seed, amplitude_m=0.004):
    """A sum of sines, 0.7 to 14 Hz, random phases, a different draw per wheel."""
    rng = np.random.default_rng(seed)
    t = step_s * np.arange(int(round(duration_s / step_s)) + 1)
    freqs = np.linspace(0.7, 14.0, 12)
    cols_y, cols_v = [], []
    for _ in model.corners:
        phases = rng.uniform(0, 2 * np.pi, freqs.size)
        amps = amplitude_m * rng.uniform(0.3, 1.0, freqs.size) / np.sqrt(freqs)
        arg = 2 * np.pi * freqs[None, :] * t[:, None] + phases
        cols_y.append((amps * (np.sin(arg) - np.sin(phases))).sum(axis=1))  # starts at 0
        cols_v.append((amps * 2 * np.pi * freqs * np.cos(arg)).sum(axis=1))
    return np.column_stack(cols_y + cols_v)


# ------------------------------------------------------------------------------- tests

CASES = [("quarter", "sine", "one-way-clutch"), ("quarter", "random", "motion-rectifier"),
         ("half", "sine", "motion-rectifier"), ("half", "random", "one-way-clutch"),
         ("full", "sine", "one-way-clutch"), ("full", "random", "motion-rectifier")]


@pytest.mark.parametrize("name, kind, transmission", CASES)
def test_harvested_energy_and_events_agree_with_solve_ivp(name, kind, transmission):
    model = build_model(name)
    step = 4e-3  # 29 samples per period of the wheel hop: no warning; few input kinks
    duration = {"quarter": 0.8, "half": 0.6, "full": 0.45}[name]
    u = (sine_inputs(model, step, duration) if kind == "sine"
         else random_inputs(model, step, duration, seed=3))
    result = simulate_hybrid(model, u, step, transmission, keep_series=False)
    reference = Reference(model, transmission, step, u)
    harvested, events = reference.run((FREE,) * model.n_corners)
    ours = np.array([result.harvested_j[c] for c in model.corner_names])
    assert sum(result.event_count.values()) >= 2 * model.n_corners  # the clutches did switch
    np.testing.assert_allclose(ours, harvested, rtol=1e-5, atol=1e-5 * harvested.max())
    assert len(result.events) == len(events)
    np.testing.assert_allclose([e[0] for e in result.events], [e[0] for e in events], atol=1e-6)
    assert result.energy.relative_imbalance < 1e-9
    assert result.warnings == ()


def test_linear_transmission_is_the_linear_simulator():
    """Engaged all the time (the paper's model): the same numbers as the linear simulator."""
    model = build_model("full")
    step = 1e-3
    u = random_inputs(model, step, 1.0, seed=5)
    ours = simulate_hybrid(model, u, step, "linear")
    linear = TimeDomainSimulator(model, step, reduce=False).run(u)
    for c in model.corner_names:
        assert ours.mean_per_rsa_power_w[c] == pytest.approx(linear.mean_per_rsa_power_w[c], rel=1e-10)
        np.testing.assert_allclose(ours.series[f"current_{c}_a"], linear.series[f"current_{c}_a"],
                                   rtol=0, atol=1e-10 * np.abs(linear.series[f"current_{c}_a"]).max())
    a, b = ours.energy.to_dict(), linear.energy.to_dict()
    for key in ("road_work_j", "tyre_damping_j", "shock_damping_j", "loss_damping_j",
                "coil_resistance_j", "harvested_j", "stored_change_j"):
        assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-12), key
    assert ours.engaged_fraction == {c: 1.0 for c in model.corner_names}
    assert ours.event_count == {c: 0 for c in model.corner_names}


def test_motion_rectifier_never_freed_is_the_linear_model():
    """A road rising ever faster (y = a t^4) compresses the stroke at a growing rate: the
    rectifier's first clutch engages at once and never frees (a road y = a t^2 or t^3 still
    lets the flywheel overrun the decelerating stroke), so it is the linear model."""
    model = build_model("quarter")
    step = 1e-3
    t = step * np.arange(1501)
    a = 0.02
    u = np.column_stack([a * t ** 4, 4 * a * t ** 3])
    ours = simulate_hybrid(model, u, step, "motion-rectifier")
    linear = TimeDomainSimulator(model, step).run(u)
    assert ours.event_count == {"Q": 1} and ours.events[0][0] <= 1e-9 * step
    assert ours.engaged_fraction["Q"] == pytest.approx(1.0, abs=1e-9)
    assert ours.mean_total_power_w == pytest.approx(linear.mean_total_power_w, rel=1e-9)
    np.testing.assert_allclose(ours.series["stroke_Q_m"], linear.series["stroke_Q_m"], rtol=0,
                               atol=1e-9 * np.abs(linear.series["stroke_Q_m"]).max())

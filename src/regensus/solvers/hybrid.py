"""Exact simulation of the clutch (hybrid, piecewise-linear) harvester model.

Between switching events each mode of :class:`regensus.model.clutch.ClutchModel` is linear,
and it is advanced by its exact first-order-hold step map (:class:`regensus.solvers.lti.
DiscreteFOH`, as the linear simulator does). Inside each step the guards (clutch torque,
driven speed minus output speed, output speed) are checked at the step's end and, when a
guard's rate changes sign inside the step, at its extremum, so an engagement and a release
inside one step are both found. An event is bracketed to ``event_tolerance_s`` on the exact
solution inside the step (its modal form, evaluated at any instant), the step is restarted
there in the new mode, and the rest of the step is simulated exactly. The steps between
events are advanced together (the modal recursion of :mod:`regensus.solvers.lti.propagate`),
their guards checked all at once; a step that may hold an event is taken alone.

The energy account holds the exact integrals of the model's quadratic forms over every step
and part step (the second moment of ``[z; u; d]``, Van Loan), per run::

    road work = tyre damping + shock damping + loss damping + coil resistance
                + harvested + clutch impacts + change of stored energy

with the stored energy of the input sides, the output sides (``1/2 J_out omega^2``), springs,
tyres and coils. A clutch engages when the speeds match, so its impact loss is rounding-small.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from threadpoolctl import ThreadpoolController

from regensus import checks
from regensus.excitation.wheel_inputs import (WheelInputs, drive_sample_count,
                                             drive_sampler_function)
from regensus.model.assembly import SuspensionModel
from regensus.model.clutch import CORNER_STATE_NAMES, REVERSE, ClutchModel
from regensus.solvers.hybrid_steps import ModeStep, first_due, part_step_moment
from regensus.solvers.timedomain import EnergyAccount

__all__ = ["HybridEnergyAccount", "HybridResult", "HybridSimulator", "simulate_hybrid",
           "MIN_SAMPLES_PER_MODE_PERIOD"]

#: Samples per period of the fastest oscillating mode below which the step is too coarse
#: for the events (a guard may then turn more than once inside one step, unseen).
MIN_SAMPLES_PER_MODE_PERIOD = 20
# Events of one corner inside one step beyond which the step is said to be too coarse.
_EVENTS_PER_STEP = 2
# Largest number of events inside one step (all corners) before the run is refused.
_MAX_EVENTS_PER_STEP = 64
_DISSIPATIONS = ("tyre_damping", "shock_damping", "loss_damping", "coil_resistance")


@dataclass(frozen=True)
class HybridEnergyAccount(EnergyAccount):
    """Energy account of a hybrid run [J]: :class:`~regensus.solvers.timedomain.EnergyAccount`
    plus the clutches' impact losses.

    Attributes
    ----------
    road_work_j : float
        Work the road does on the tyres.
    tyre_damping_j, shock_damping_j, loss_damping_j, coil_resistance_j : float
        Energy dissipated in the tyre dampers, shock dampers, loss dampers and coils.
    harvested_j : float
        Energy harvested in the loads of all RSAs.
    stored_initial_j, stored_final_j : float
        Stored energy (input and output sides, springs, tyres, inductances) at the first
        and last sample.
    clutch_impact_j : float
        Kinetic energy lost when clutches engage (speeds matched to the event tolerance, so
        rounding-small); counted in :attr:`dissipated_j`.
    """

    clutch_impact_j: float = 0.0

    @property
    def dissipated_j(self) -> float:
        """The four dissipation terms plus the clutch impacts [J]."""
        return super().dissipated_j + self.clutch_impact_j

    def to_dict(self) -> dict:
        """The account as a JSON-ready dict (with ``clutch_impact_j``)."""
        return {**super().to_dict(), "clutch_impact_j": self.clutch_impact_j}


@dataclass(frozen=True)
class HybridResult:
    """What a hybrid simulation returns.

    Attributes
    ----------
    model_name, transmission : str
        The model and transmission simulated.
    corner_names : tuple of str
        Its corners, in order.
    step_s : float
        Sample step [s].
    time_s : ndarray or None
        Sample times (None when series were not kept).
    series : dict of str to ndarray
        Per corner ``stroke_<c>_m``, ``stroke_rate_<c>_m_per_s``, ``current_<c>_a``,
        ``output_speed_<c>_rad_per_s``, ``harvested_power_<c>_w`` and ``state_<c>`` (the
        corner's state at each sample, +1 engaged, -1 reverse, 0 free, 2 stopped);
        ``total_harvested_power_w``. Empty when not kept.
    harvested_j : dict of str to float
        Exact harvested energy R_e int I^2 dt of each RSA over the averaging interval [J].
    mean_per_rsa_power_w : dict of str to float
        Its mean over the averaging interval [W].
    mean_total_power_w : float
        Their sum [W].
    engaged_fraction : dict of str to float
        Fraction of the averaging interval each corner's output side was driven.
    event_count : dict of str to int
        Switching events of each corner over the run.
    events : tuple of (float, str, str, str)
        Each event's time [s], corner and states before and after (the first 10 000).
    averaging_start_s, averaging_stop_s : float
        The averaging interval [s].
    energy : HybridEnergyAccount
        Over the whole run.
    final_state : ndarray
        The full vector ``[q; q'; I; omega]`` at the last sample.
    final_mode : tuple of int
        The corner states at the last sample.
    warnings : tuple of str
        A step too coarse for the events, with the numbers.
    """

    model_name: str
    transmission: str
    corner_names: tuple
    step_s: float
    time_s: np.ndarray | None
    series: dict
    harvested_j: dict
    mean_per_rsa_power_w: dict
    mean_total_power_w: float
    engaged_fraction: dict
    event_count: dict
    events: tuple
    averaging_start_s: float
    averaging_stop_s: float
    energy: HybridEnergyAccount
    final_state: np.ndarray
    final_mode: tuple
    warnings: tuple = ()


@functools.cache
def _blas_controller() -> ThreadpoolController:
    return ThreadpoolController()  # finding the BLAS libraries once per process


class _Totals:
    """Exact integrals of the energy forms over the run and over the averaging window."""

    def __init__(self, names) -> None:
        self.whole = dict.fromkeys(names, 0.0)
        self.window = dict.fromkeys(names, 0.0)

    def add(self, forms: dict, moment: np.ndarray, window: bool, both: bool = True) -> None:
        for name, Q in forms.items():
            value = float(np.sum(Q * moment))
            if both:
                self.whole[name] += value
            if window:
                self.window[name] += value


class HybridSimulator:
    """Exact simulator of a model with clutch-coupled RSAs at one time step.

    Parameters
    ----------
    model : SuspensionModel
        The linear model whose RSAs are split (:class:`regensus.model.clutch.ClutchModel`).
    step_s : float
        Sample step of the inputs [s].
    transmission : str, optional
        ``"linear"``, ``"one-way-clutch"`` or ``"motion-rectifier"``; default the model's
        ``harvester.transmission``.
    event_tolerance_s : float, optional
        Width of the interval each switching event is bracketed in [s]; default 1e-9 steps.
    max_chunk : int, optional
        Most steps advanced at once between events (vectorized); 1 advances step by step,
        with the same numbers to rounding. Default 256.

    Attributes
    ----------
    warnings : tuple of str
        A step too coarse for the events: the fastest oscillating mode (all engaged, all
        free) has fewer than :data:`MIN_SAMPLES_PER_MODE_PERIOD` samples per period.
    """

    def __init__(self, model: SuspensionModel, step_s: float, transmission: str | None = None,
                 event_tolerance_s: float | None = None, max_chunk: int = 256) -> None:
        self.max_chunk = int(checks.in_interval("max_chunk", max_chunk, 1, 1 << 20, unit=""))
        self.model = model
        self.clutch = ClutchModel(model, transmission)
        self.transmission = self.clutch.transmission
        self.step_s = checks.positive("step_s", step_s)
        tol = 1e-9 * self.step_s if event_tolerance_s is None else event_tolerance_s
        self.event_tolerance_s = checks.in_interval("event_tolerance_s", tol, 0.0, self.step_s,
                                                    closed="right", unit="s")
        self._modes: dict[tuple, ModeStep] = {}
        self.warnings = self._coarse_step_warning()

    def _mode(self, key: tuple) -> ModeStep:
        found = self._modes.get(key)
        if found is None:
            found = self._modes[key] = ModeStep(self.clutch, key, self.step_s)
        return found

    def _coarse_step_warning(self) -> tuple:
        nc = self.model.n_corners
        keys = {(state,) * nc for state in self.clutch.states if state != REVERSE}
        fastest = max(self._mode(key).fastest_hz for key in keys)
        per_period = math.inf if fastest == 0 else 1.0 / (fastest * self.step_s)
        if per_period >= MIN_SAMPLES_PER_MODE_PERIOD:
            return ()
        return (f"step_s = {self.step_s:g} s: too coarse to resolve the clutch events of the "
                f"{self.model.name} model: its fastest mode ({fastest:.4g} Hz) gets "
                f"{per_period:.3g} samples per period, and at least {MIN_SAMPLES_PER_MODE_PERIOD} "
                f"are needed (a step of at most {1 / (MIN_SAMPLES_PER_MODE_PERIOD * fastest):.3g} s)",)

    def initial_state(self, x0, u0) -> np.ndarray:
        """The full vector ``[q; q'; I; omega]`` a run starts from.

        Parameters
        ----------
        x0 : None, "equilibrium" or array_like
            At rest (None), the static equilibrium on the road heights `u0`, the linear
            model's state ``[q; q'; I]`` (output speeds 0, or ``s' / r`` when engaged) or a
            full vector.
        u0 : ndarray, shape (2 n_corners,)
            The first input sample.

        Returns
        -------
        ndarray, shape (n_full,)
        """
        m, n_full = self.model, self.clutch.n_full
        X = np.zeros(n_full)
        if isinstance(x0, str):
            checks.one_of("x0", x0, ("equilibrium",))
            ss = m.state_space
            u = np.r_[u0[:m.n_corners], np.zeros(m.n_corners)]
            X[:m.n_states] = -np.linalg.solve(ss.A, ss.B @ u)
        elif x0 is not None:
            x = np.asarray(x0, dtype=float)
            if x.shape not in ((m.n_states,), (n_full,)) or not np.all(np.isfinite(x)):
                raise checks.invalid("x0", x, f"must be {m.n_states} finite values [q; q'; I] or "
                                     f"{n_full} [q; q'; I; omega]")
            X[:x.size] = x
            if x.size == n_full and np.any(x[self.clutch.omega_index] < 0) \
                    and self.transmission != "linear":
                raise checks.invalid("x0 output speeds", x[self.clutch.omega_index],
                                     "must be >= 0 (the output turns one way)")
        return X

    def run(self, inputs, x0=None, averaging_start_s: float = 0.0,
            keep_series: bool = True) -> HybridResult:
        """Simulate the model under sampled wheel inputs (first-order hold between samples).

        Parameters
        ----------
        inputs : WheelInputs or array_like (N, 2 n_corners)
            Wheel inputs sampled at this simulator's step, or the stacked ``[y, y']``.
        x0 : None, "equilibrium" or array_like, optional
            Initial state (see :meth:`initial_state`); default at rest.
        averaging_start_s : float, optional
            Harvested energy, mean powers and engaged fractions from this time (snapped to
            a sample) to the end; the energy account covers the whole run. Default 0 s.
        keep_series : bool, optional
            Keep the time series (default True).

        Returns
        -------
        HybridResult
        """
        u, t0 = self._inputs(inputs)
        n_samples = u.shape[0]
        start = int(round(checks.real("averaging_start_s", averaging_start_s) / self.step_s))
        if not 0 <= start < n_samples - 1:
            raise checks.invalid("averaging_start_s", averaging_start_s,
                                 f"must lie in [0, {(n_samples - 2) * self.step_s:g}] s, before the "
                                 "last step")
        for ms in self._modes.values():
            ms.moment[:] = 0.0
            ms.window_moment[:] = 0.0
            ms.steps = ms.window_steps = 0
        run = _Run(self, u, start, keep_series)
        # Small matrices, many products: a threaded BLAS only adds its hand-over (under load
        # a 10 x 10 expm took 15 ms instead of 40 us).
        with _blas_controller().limit(limits=1):
            run.go(self.initial_state(x0, u[0]))
            return run.result(t0)

    def run_drive(self, road, speed, duration_s: float, x0=None, start_m: float | None = None,
                  averaging_start_s: float = 0.0, keep_series: bool = False) -> HybridResult:
        """Drive along `road` at `speed` for `duration_s` (the linear simulator's
        :meth:`~regensus.solvers.timedomain.TimeDomainSimulator.run_drive`, same inputs).

        The wheel inputs of the whole drive are made first (16 bytes per wheel and sample:
        120 MB for FTP-75 at 1 kHz on the full model).

        Parameters
        ----------
        road : Road
            The road, long enough for the drive.
        speed : float or SpeedProfile
            Constant speed [m/s] or a speed trace.
        duration_s : float
            Drive length [s]; samples at ``k * step_s`` up to it.
        x0, averaging_start_s
            As in :meth:`run`.
        start_m : float, optional
            Road position of the front axle at t = 0 (default: rear axle at the road origin).
        keep_series : bool, optional
            Keep the time series; default False.

        Returns
        -------
        HybridResult
        """
        n_samples = drive_sample_count(duration_s, self.step_s)
        source = drive_sampler_function(self.model, road, speed, self.step_s, n_samples, start_m)
        return self.run(source(0, n_samples), x0=x0, averaging_start_s=averaging_start_s,
                        keep_series=keep_series)

    def _inputs(self, inputs) -> tuple[np.ndarray, float]:
        nc = self.model.n_corners
        if isinstance(inputs, WheelInputs):
            if abs(inputs.step_s - self.step_s) > 1e-9 * self.step_s:
                raise checks.invalid("inputs.step_s", inputs.step_s,
                                     f"must equal the simulator's step {self.step_s:g} s")
            return np.asarray(inputs.stacked, dtype=float), float(inputs.time_s[0])
        u = np.asarray(inputs, dtype=float)
        if u.ndim != 2 or u.shape[1] != 2 * nc or u.shape[0] < 2 or not np.all(np.isfinite(u)):
            raise checks.invalid("inputs", u, f"must be finite, of shape (N >= 2, {2 * nc}) for the "
                                 f"{self.model.name} model: samples of [road, road rate]")
        return u, 0.0


class _Run:
    """The state of one run: the loop over steps, events and the totals."""

    def __init__(self, sim: HybridSimulator, u: np.ndarray, start: int, keep_series: bool) -> None:
        self.sim, self.u, self.start = sim, u, start
        self.clutch = sim.clutch
        self.stored_form = self.clutch.full_forms["stored_energy"]
        self.totals = _Totals([k for k in self.clutch.full_forms if k != "stored_energy"])
        nc = sim.model.n_corners
        self.part_engaged_s = np.zeros(nc)  # driven time inside part steps (window)
        self.impact_j = 0.0
        self.event_count = np.zeros(nc, dtype=int)
        self.events: list = []
        self.crowded_steps = 0
        self.smallest_gap_s = math.inf
        n = u.shape[0]
        self.states = np.zeros((n, self.clutch.n_full)) if keep_series else None
        self.keys = np.zeros((n, nc), dtype=np.int8) if keep_series else None

    def stored(self, X, u, d) -> float:
        w = np.concatenate((X, u, d))
        return float(w @ self.stored_form @ w)

    def go(self, X: np.ndarray) -> None:
        u, h = self.u, self.sim.step_s
        d0 = (u[1] - u[0]) / h
        key = self.clutch.consistent_key(X, u[0], d0, self.clutch.initial_key)
        X = self.clutch.engage(X, self.clutch.initial_key, key) if key != self.clutch.initial_key else X
        self.stored_initial = self.stored(X, u[0], d0)
        self._record(0, X, key)
        k, n, run = 0, u.shape[0], 16
        while k < n - 1:
            ms = self.sim._mode(key)
            length = min(self.sim.max_chunk, n - 1 - k, max(16, 2 * run))
            if length >= 2:  # the steps before the next possible event, all at once
                Z, run = ms.advance(ms.mode.select @ X, u[k:k + length + 1])
                if run:
                    self._accept(ms, k, Z[:, :run + 1])
                    X = ms.mode.lift @ Z[:, run]
                    k += run
                if run == length:
                    continue
            X, key = self._step(k, X, key)
            self._record(k + 1, X, key)
            k += 1
        self.final_X, self.final_key = X, key
        self.stored_final = self.stored(X, u[-1], (u[-1] - u[-2]) / h)

    def _accept(self, ms: ModeStep, k: int, Z: np.ndarray) -> None:
        """Take the steps from sample `k` through the states `Z` (no event inside them)."""
        count = Z.shape[1] - 1
        h = self.sim.step_s
        u = self.u[k:k + count + 1]
        W = np.vstack([Z[:, :count], u[:-1].T, (np.diff(u, axis=0) / h).T])
        ms.moment += W @ W.T
        ms.steps += count
        inside = max(0, min(count, k + count - self.start))  # the steps in the window
        if inside:
            Wi = W[:, count - inside:]
            ms.window_moment += Wi @ Wi.T
            ms.window_steps += inside
        if self.states is not None:
            self.states[k + 1:k + count + 1] = (ms.mode.lift @ Z[:, 1:]).T
            self.keys[k + 1:k + count + 1] = ms.key

    def _record(self, k: int, X, key) -> None:
        if self.states is not None:
            self.states[k] = X
            self.keys[k] = key

    def _step(self, k: int, X: np.ndarray, key: tuple):
        """Advance one sample step from `X` in mode `key`, through every event inside it."""
        h, tol = self.sim.step_s, self.sim.event_tolerance_s
        u0, u1 = self.u[k], self.u[k + 1]
        d = (u1 - u0) / h
        window = k >= self.start
        tau, last_event, per_corner = 0.0, {}, np.zeros(len(key), dtype=int)
        ignore: set = set()  # guards due at the start of a part step whose switch did not hold
        while tau < h:
            ms = self.sim._mode(key)
            z = ms.mode.select @ X
            ua = u0 + tau * d
            rem = h - tau
            if tau == 0.0:
                z1 = ms.disc.phi @ z + ms.disc.gamma0 @ u0 + ms.disc.gamma1 @ u1
            else:
                z1 = ms.state_at(z, ua, d, rem)
            hit = first_due(ms, z, ua, z1, u1, d, rem, tol, ignore)
            if hit is None:
                w = np.concatenate((z, ua, d))
                if tau == 0.0:
                    ms.moment += np.outer(w, w)
                    ms.steps += 1
                    if window:
                        ms.window_moment += np.outer(w, w)
                        ms.window_steps += 1
                else:
                    self._part(ms, w, rem, window)
                return ms.mode.lift @ z1, key
            j, b = hit
            if b > 0.0:
                z_b = ms.state_at(z, ua, d, b)
                self._part(ms, np.concatenate((z, ua, d)), b, window)
                tau = min(tau + b, h)
                ignore = set()
            else:
                z_b = z
            before = key
            X, key = self._switch(ms, j, ms.mode.lift @ z_b, key, u0 + tau * d, d, k * h + tau)
            if key == before:
                ignore.add(j)
                continue
            for c in np.flatnonzero(np.array(key) != np.array(ms.key)):
                per_corner[c] += 1
                if c in last_event:
                    self.smallest_gap_s = min(self.smallest_gap_s, tau - last_event[c])
                last_event[c] = tau
            if per_corner.sum() > _MAX_EVENTS_PER_STEP:
                raise checks.invalid("inputs", f"step {k}", f"must not switch the clutches more than "
                                     f"{_MAX_EVENTS_PER_STEP} times in one step (the motion chatters "
                                     "between engaged and free)")
        if per_corner.max() > _EVENTS_PER_STEP:
            self.crowded_steps += 1
        return X, key

    def _switch(self, ms: ModeStep, j: int, X_b, key: tuple, u_b, d, time_s: float):
        """The mode and state after guard `j` of `ms` came due at `X_b`."""
        guard = ms.mode.guards[j]
        forced = list(key)
        forced[guard.corner] = guard.target
        new_key = self.clutch.consistent_key(X_b, u_b, d, forced)
        X_new = self.clutch.engage(X_b, key, new_key)
        self.impact_j += self.stored(X_b, u_b, d) - self.stored(X_new, u_b, d)
        for c, (a, b) in enumerate(zip(key, new_key)):
            if a != b:
                self.event_count[c] += 1
                if len(self.events) < 10_000:
                    self.events.append((time_s, self.sim.model.corner_names[c],
                                        CORNER_STATE_NAMES[a], CORNER_STATE_NAMES[b]))
        return X_new, new_key

    def _part(self, ms: ModeStep, w: np.ndarray, length: float, window: bool) -> None:
        """Add the exact integrals over a part step of `length` from ``w = [z; u; d]``."""
        self.totals.add(ms.forms, part_step_moment(ms.F, w, length), window)
        if window:
            self.part_engaged_s += length * ms.mode.engaged()

    def result(self, t0: float) -> HybridResult:
        sim, h = self.sim, self.sim.step_s
        names = sim.model.corner_names
        engaged_s = self.part_engaged_s.copy()
        for ms in sim._modes.values():
            if ms.steps:
                self.totals.add(ms.forms, ms.disc.second_moment(ms.moment), False)
            if ms.window_steps:
                self.totals.add(ms.forms, ms.disc.second_moment(ms.window_moment), True, both=False)
                engaged_s += ms.window_steps * h * ms.mode.engaged()
        n = self.u.shape[0]
        duration = (n - 1 - self.start) * h
        whole, window = self.totals.whole, self.totals.window
        harvested = {c: max(window[f"harvested_{c}"], 0.0) for c in names}
        account = HybridEnergyAccount(
            road_work_j=whole["road_work"], **{f"{k}_j": whole[k] for k in _DISSIPATIONS},
            harvested_j=sum(whole[f"harvested_{c}"] for c in names),
            stored_initial_j=self.stored_initial, stored_final_j=self.stored_final,
            clutch_impact_j=self.impact_j)
        means = {c: e / duration for c, e in harvested.items()}
        return HybridResult(
            model_name=sim.model.name, transmission=sim.transmission, corner_names=names,
            step_s=h, time_s=None if self.states is None else t0 + h * np.arange(n),
            series=self._series(), harvested_j=harvested, mean_per_rsa_power_w=means,
            mean_total_power_w=sum(means.values()),
            engaged_fraction={c: float(engaged_s[i] / duration) for i, c in enumerate(names)},
            event_count={c: int(self.event_count[i]) for i, c in enumerate(names)},
            events=tuple(self.events), averaging_start_s=t0 + self.start * h,
            averaging_stop_s=t0 + (n - 1) * h, energy=account, final_state=self.final_X,
            final_mode=tuple(self.final_key), warnings=sim.warnings + self._crowded_warning())

    def _crowded_warning(self) -> tuple:
        if not self.crowded_steps:
            return ()
        gap = self.smallest_gap_s
        return (f"step_s = {self.sim.step_s:g} s: too coarse to resolve the clutch events: "
                f"{self.crowded_steps} steps held more than {_EVENTS_PER_STEP} events of one corner "
                f"(the closest two {gap:.3g} s apart); a step of at most {gap:.3g} s resolves them",)

    def _series(self) -> dict:
        if self.states is None:
            return {}
        m, X = self.sim.model, self.states
        n = m.n_dofs
        S = m.stroke_matrix
        load = m.harvester.load_resistance_ohm
        out = {}
        for i, c in enumerate(m.corner_names):
            current = X[:, 2 * n + i]
            out[f"stroke_{c}_m"] = X[:, :n] @ S[i]
            out[f"stroke_rate_{c}_m_per_s"] = X[:, n:2 * n] @ S[i]
            out[f"current_{c}_a"] = current
            out[f"output_speed_{c}_rad_per_s"] = X[:, self.clutch.omega_index[i]]
            out[f"harvested_power_{c}_w"] = load * current ** 2
            out[f"state_{c}"] = self.keys[:, i].copy()
        out["total_harvested_power_w"] = sum(out[f"harvested_power_{c}_w"] for c in m.corner_names)
        return out


def simulate_hybrid(model: SuspensionModel, inputs, step_s: float | None = None,
                    transmission: str | None = None, x0=None, averaging_start_s: float = 0.0,
                    keep_series: bool = True, event_tolerance_s: float | None = None) -> HybridResult:
    """Simulate `model` with clutch-coupled RSAs (one call of :class:`HybridSimulator`).

    Parameters
    ----------
    model : SuspensionModel
        The model (its ``harvester.transmission`` unless `transmission` is given).
    inputs : WheelInputs or array_like (N, 2 n_corners)
        Wheel inputs, or the stacked ``[y, y']`` samples (then `step_s` is needed).
    step_s : float, optional
        Sample step [s]; default the step of `inputs` (a :class:`WheelInputs`).
    transmission : str, optional
        ``"linear"``, ``"one-way-clutch"`` or ``"motion-rectifier"``; default the model's.
    x0, averaging_start_s, keep_series
        As in :meth:`HybridSimulator.run` (defaults at rest, 0 s, True).
    event_tolerance_s : float, optional
        As in :class:`HybridSimulator` (default 1e-9 steps).

    Returns
    -------
    HybridResult
    """
    if step_s is None:
        if not isinstance(inputs, WheelInputs):
            raise checks.invalid("step_s", step_s, "must be given with inputs that are an array")
        step_s = inputs.step_s
    sim = HybridSimulator(model, step_s, transmission, event_tolerance_s)
    return sim.run(inputs, x0=x0, averaging_start_s=averaging_start_s, keep_series=keep_series)

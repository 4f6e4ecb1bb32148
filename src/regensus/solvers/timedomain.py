"""Time-domain simulation of a suspension model, with an exact energy account.

The model's state space is discretized exactly with first-order-hold inputs
(:mod:`regensus.solvers.lti`), so the electrical pole near -2e5 1/s needs no micro-steps. Every
energy and mean power is an exact integral of a quadratic form of ``w = [x; u; d]``
(state, input, input slope of the step): the account closes to rounding.

Energy account over a run, for the inputs as the model sees them (road displacement y,
piecewise linear, with slope d_y; road rate y' fed to the tyre damper)::

    road work  = int sum_i [k_t (y_i - w_i) d_y,i + c_t (y'_i - w'_i) y'_i] dt
               = tyre damping + shock damping + loss damping + coil resistance
                 + harvested (load resistance) + change of stored energy

with stored energy 1/2 q'^T M q' + 1/2 k_s |S q|^2 + 1/2 k_t |E q - y|^2 + 1/2 L_e |I|^2
(masses, inerters, springs, tyres, inductances).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from regensus.errors import InputError
from regensus.solvers.lti import DEFAULT_CHUNK_SIZE, LTISimulator, reachable_basis
from regensus.model.assembly import SuspensionModel
from regensus.excitation.wheel_inputs import WheelInputs

__all__ = ["EnergyAccount", "TimeDomainResult", "TimeDomainSimulator", "simulate"]

_DISSIPATION_TERMS = ("tyre_damping", "shock_damping", "loss_damping", "coil_resistance")


@dataclass(frozen=True)
class EnergyAccount:
    """Energy account of a run [J].

    ``road_work_j = dissipated_j + harvested_j + stored_change_j`` up to rounding; the
    relative imbalance is reported.
    """

    road_work_j: float
    tyre_damping_j: float
    shock_damping_j: float
    loss_damping_j: float
    coil_resistance_j: float
    harvested_j: float
    stored_initial_j: float
    stored_final_j: float

    @property
    def dissipated_j(self) -> float:
        return self.tyre_damping_j + self.shock_damping_j + self.loss_damping_j + self.coil_resistance_j

    @property
    def stored_change_j(self) -> float:
        return self.stored_final_j - self.stored_initial_j

    @property
    def imbalance_j(self) -> float:
        return self.road_work_j - (self.dissipated_j + self.harvested_j + self.stored_change_j)

    @property
    def relative_imbalance(self) -> float:
        """|imbalance| over the largest term of the account."""
        scale = max(abs(self.road_work_j), self.dissipated_j + self.harvested_j,
                    abs(self.stored_initial_j), abs(self.stored_final_j), np.finfo(float).tiny)
        return abs(self.imbalance_j) / scale

    def to_dict(self) -> dict:
        return {
            "road_work_j": self.road_work_j,
            "tyre_damping_j": self.tyre_damping_j,
            "shock_damping_j": self.shock_damping_j,
            "loss_damping_j": self.loss_damping_j,
            "coil_resistance_j": self.coil_resistance_j,
            "harvested_j": self.harvested_j,
            "stored_change_j": self.stored_change_j,
            "relative_imbalance": self.relative_imbalance,
        }


@dataclass(frozen=True)
class TimeDomainResult:
    """What a simulation returns.

    Attributes
    ----------
    model_name : str
    corner_names : tuple of str
    step_s : float
    time_s : ndarray or None
        Sample times (None in totals-only mode).
    series : dict of str to ndarray
        Time series by output name (empty in totals-only mode): ``stroke_<c>_m``,
        ``stroke_rate_<c>_m_per_s``, ``current_<c>_a``, ``voltage_<c>_v``,
        ``tyre_force_<c>_n``, ``harvested_power_<c>_w``, ``total_harvested_power_w``,
        body accelerations (``heave_acceleration_m_per_s2``, ...).
    mean_power_per_rsa_w : dict of str to float
        Exact time mean of R_e I^2 over the averaging interval [W].
    mean_total_power_w : float
    averaging_start_s, averaging_stop_s : float
    energy : EnergyAccount
        Over the whole run.
    final_state : ndarray
    window_harvested_j : tuple of float
        Harvested energy of all RSAs in each requested window [J].
    """

    model_name: str
    corner_names: tuple
    step_s: float
    time_s: np.ndarray | None
    series: dict
    mean_power_per_rsa_w: dict
    mean_total_power_w: float
    averaging_start_s: float
    averaging_stop_s: float
    energy: EnergyAccount
    final_state: np.ndarray
    window_harvested_j: tuple = ()


class TimeDomainSimulator:
    """Exact simulator of one model at one time step, reusable across runs.

    Parameters
    ----------
    model : SuspensionModel
    step_s : float
        Sample step of the inputs [s].
    method : {"auto", "modal", "blocked"}
        Propagation method of :class:`regensus.solvers.lti.LTISimulator`.
    """

    def __init__(self, model: SuspensionModel, step_s: float, method: str = "auto",
                 reduce: bool = True) -> None:
        self.model = model
        ss = model.state_space
        self.state_space = ss
        self._method = method
        self._reduce = reduce
        self._lti = LTISimulator(ss.A, ss.B, ss.C, ss.D, step_s, method=method)
        self._forms = self._quadratic_forms()
        self._reduced: dict = {}

    def static_equilibrium(self, u0) -> np.ndarray:
        """State at rest under constant road heights: x = -A^-1 B u0 (with zero rates).

        Starting a run here (``x0="equilibrium"``) means the vehicle stands on the road it
        starts on, instead of being dropped onto it at t = 0.
        """
        u0 = np.asarray(u0, dtype=float).copy()
        nc = self.model.n_corners
        if u0.shape != (2 * nc,):
            raise InputError(f"u0 of shape {u0.shape}: needs {2 * nc} values [road, road rate]")
        u0[nc:] = 0.0
        ss = self.state_space
        return -np.linalg.solve(ss.A, ss.B @ u0)

    def _identical_wheels(self, u: np.ndarray) -> tuple:
        """Groups of corners whose inputs (displacement and rate) are identical."""
        nc = self.model.n_corners
        groups: list[list[int]] = []
        for i in range(nc):
            for group in groups:
                j = group[0]
                if np.array_equal(u[:, i], u[:, j]) and np.array_equal(u[:, nc + i], u[:, nc + j]):
                    group.append(i)
                    break
            else:
                groups.append([i])
        return tuple(tuple(g) for g in groups)

    def _reduced_system(self, groups: tuple):
        """Simulator of the states reachable when the grouped wheels share their inputs.

        With identical inputs under some wheels (e.g. left = right on a one-track road) the
        inputs are merged (u = P u_g) and only the subspace ``x = U x_r`` they can reach
        from rest is simulated (:func:`regensus.solvers.lti.reachable_basis`); every quadratic form
        is mapped onto ``[x_r; u_g; d_g]``. None when nothing is gained.
        """
        if groups in self._reduced:
            return self._reduced[groups]
        nc, ns = self.model.n_corners, self.model.n_states
        ng = len(groups)
        P = np.zeros((nc, ng))
        for g, members in enumerate(groups):
            P[list(members), g] = 1.0
        Pu = np.kron(np.eye(2), P)
        ss = self.state_space
        B, D = ss.B @ Pu, ss.D @ Pu
        U = reachable_basis(ss.A, B)
        if U is None:
            self._reduced[groups] = None
            return None
        lti = LTISimulator(U.T @ ss.A @ U, U.T @ B, ss.C @ U, D, self.step_s, method=self._method)
        r = U.shape[1]
        M = np.zeros((ns + 4 * nc, r + 4 * ng))
        M[:ns, :r] = U
        M[ns:ns + 2 * nc, r:r + 2 * ng] = Pu
        M[ns + 2 * nc:, r + 2 * ng:] = Pu
        forms = {name: M.T @ Q @ M for name, Q in self._forms.items()}
        self._reduced[groups] = (lti, forms, U, np.concatenate([np.asarray(g) for g in groups]), ng)
        return self._reduced[groups]

    @property
    def step_s(self) -> float:
        return self._lti.step_s

    def _quadratic_forms(self):
        m = self.model
        n, nc, ns = m.n_dofs, m.n_corners, m.n_states
        size = ns + 4 * nc
        q, qd = np.arange(n), n + np.arange(n)
        cur = 2 * n + np.arange(nc)
        uy, urate = ns + np.arange(nc), ns + nc + np.arange(nc)
        dy = ns + 2 * nc + np.arange(nc)
        S, E = m.stroke_matrix, m.wheel_matrix

        def vec(indices, values):
            v = np.zeros(size)
            np.add.at(v, indices, values)
            return v

        def outer(a, b=None):
            b = a if b is None else b
            return 0.5 * (np.outer(a, b) + np.outer(b, a))

        forms = {}
        Re, R = m.harvester.load_resistance_ohm, m.harvester.coil_resistance_ohm
        for i, c in enumerate(m.corner_names):
            forms[f"harvested_{c}"] = Re * outer(vec([cur[i]], [1.0]))
        zeros = np.zeros((size, size))
        tyre, shock, loss, coil, road = (zeros.copy() for _ in range(5))
        for i in range(nc):
            stroke_rate = vec(qd, S[i])
            shock += m.shock_damping[i] * outer(stroke_rate)
            loss += m.loss_damping[i] * outer(stroke_rate)
            coil += R * outer(vec([cur[i]], [1.0]))
            rel_rate = vec(np.r_[urate[i], qd], np.r_[1.0, -E[i]])   # y' - w'
            tyre += m.tyre_damping[i] * outer(rel_rate)
            deflection = vec(np.r_[uy[i], q], np.r_[1.0, -E[i]])     # y - w
            road += m.tyre_stiffness[i] * outer(deflection, vec([dy[i]], [1.0]))
            road += m.tyre_damping[i] * outer(rel_rate, vec([urate[i]], [1.0]))
        forms.update(tyre_damping=tyre, shock_damping=shock, loss_damping=loss,
                     coil_resistance=coil, road_work=road)
        stored = np.zeros((size, size))
        stored[np.ix_(qd, qd)] += 0.5 * m.mass_matrix
        stored[np.ix_(q, q)] += 0.5 * S.T @ (m.suspension_stiffness[:, None] * S)
        for i in range(nc):
            stored += 0.5 * m.tyre_stiffness[i] * outer(vec(np.r_[uy[i], q], np.r_[1.0, -E[i]]))
        stored[np.ix_(cur, cur)] += 0.5 * m.harvester.coil_inductance_h * np.eye(nc)
        forms["stored_energy"] = stored
        return forms

    def run(self, inputs, x0=None, averaging_start_s: float = 0.0, keep_series: bool = True,
            chunk_size: int | None = None, harvest_windows_s=()) -> TimeDomainResult:
        """Simulate the model under sampled wheel inputs.

        Parameters
        ----------
        inputs : WheelInputs or array_like (N, 2 n_corners)
            Wheel inputs from :func:`regensus.excitation.wheel_inputs.wheel_inputs`, or the stacked
            model input ``[y, y']`` sampled at this simulator's step.
        x0 : array_like or "equilibrium", optional
            Initial state (default at rest, all zero); ``"equilibrium"`` is the static
            equilibrium on the first input sample's road heights.
        averaging_start_s : float
            Mean powers are taken from this time (snapped to a sample) to the end, e.g.
            after a transient; the energy account always covers the whole run.
        keep_series : bool
            Keep time series (default). False keeps only running totals (mean powers and
            the energy account): memory does not grow with the run length.
        harvest_windows_s : sequence of (start_s, stop_s)
            Extra intervals (times from the first sample, snapped to samples) whose exact
            harvested energy (all RSAs) is reported in ``window_harvested_j``.
        """
        if isinstance(inputs, WheelInputs):
            if abs(inputs.step_s - self.step_s) > 1e-9 * self.step_s:
                raise InputError(f"wheel inputs sampled every {inputs.step_s:g} s, but the "
                                 f"simulator steps {self.step_s:g} s")
            if inputs.corner_names != self.model.corner_names:
                raise InputError(f"wheel inputs for wheels {inputs.corner_names}, the "
                                 f"{self.model.name} model has {self.model.corner_names}")
            u = inputs.stacked
            t0 = float(inputs.time_s[0])
            known_groups = inputs.identical_groups
        else:
            u = np.asarray(inputs, dtype=float)
            t0 = 0.0
            known_groups = None
        if u.ndim != 2 or u.shape[1] != 2 * self.model.n_corners:
            raise InputError(f"inputs of shape {u.shape}: the {self.model.name} model needs "
                             f"(N, {2 * self.model.n_corners}) samples of [road, road rate]")
        if known_groups is None and self._reduce and self.model.n_corners > 1:
            known_groups = self._identical_wheels(u)
        return self._simulate(u, u.shape[0], t0, known_groups, x0, averaging_start_s, keep_series,
                              chunk_size, harvest_windows_s)

    def run_drive(self, road, speed, duration_s: float, x0=None, start_m: float | None = None,
                  averaging_start_s: float = 0.0, keep_series: bool = False,
                  chunk_size: int | None = None, harvest_windows_s=()) -> TimeDomainResult:
        """Drive along `road` at `speed` for `duration_s`, generating wheel inputs as it goes.

        The wheel inputs are made chunk by chunk through the same road-to-wheel path as
        :func:`regensus.excitation.wheel_inputs.wheel_inputs` (same numbers), so with
        ``keep_series=False`` (the default here) memory does not grow with the length of
        the drive: an hour at 1 kHz needs no more than a minute.

        Parameters
        ----------
        road : Road
        speed : float or SpeedProfile
        duration_s : float
            Drive length [s]; samples at ``k * step_s`` up to it.
        x0, averaging_start_s, keep_series, chunk_size, harvest_windows_s
            As in :meth:`run`.
        start_m : float, optional
            Road position of the front axle at t = 0 (default: rear axle at the road origin).
        """
        from regensus.excitation.wheel_inputs import drive_sampler_function, identical_wheel_groups

        if not np.isfinite(duration_s) or duration_s <= self.step_s:
            raise InputError(f"duration = {duration_s!r} s: must be finite and longer than one "
                             f"step ({self.step_s:g} s)")
        n_samples = int(np.floor(duration_s / self.step_s + 1e-9)) + 1
        source = drive_sampler_function(self.model, road, speed, self.step_s, n_samples, start_m)
        groups = identical_wheel_groups(self.model, getattr(road, "n_tracks", 1)) if self._reduce else None
        return self._simulate(source, n_samples, 0.0, groups, x0, averaging_start_s, keep_series,
                              chunk_size or DEFAULT_CHUNK_SIZE, harvest_windows_s)

    def _simulate(self, u, n_samples, t0, known_groups, x0, averaging_start_s, keep_series,
                  chunk_size, harvest_windows_s) -> TimeDomainResult:
        """Shared core of :meth:`run` (array input) and :meth:`run_drive` (callable input)."""
        streamed = callable(u)

        def first_sample():
            return u(0, 1)[0] if streamed else u[0]

        duration = (n_samples - 1) * self.step_s
        if not np.isfinite(averaging_start_s) or not 0 <= averaging_start_s < duration:
            raise InputError(f"averaging_start_s = {float(averaging_start_s)!r}: must lie in "
                             f"[0, {duration:g}) s, inside the run")
        start_index = int(round(averaging_start_s / self.step_s))
        start_index = min(start_index, n_samples - 2)
        kwargs = {} if chunk_size is None else {"chunk_size": chunk_size}
        extra = []
        for start_s, stop_s in harvest_windows_s:
            a = int(round(start_s / self.step_s))
            b = int(round(stop_s / self.step_s))
            if not 0 <= a < b <= n_samples - 1:
                raise InputError(f"harvest window ({start_s!r}, {stop_s!r}) s: must lie inside "
                                 f"the run [0, {duration:g}] s and have positive length")
            extra.append((a, b))
        if isinstance(x0, str):
            if x0 != "equilibrium":
                raise InputError(f"x0 = {x0!r}: must be a state vector, None (at rest) or "
                                 f"'equilibrium'")
            x0 = self.static_equilibrium(first_sample())
        solver, forms, u_solver, lift = self._lti, self._forms, u, None
        if self._reduce and self.model.n_corners > 1 and known_groups is not None:
            groups = known_groups
            if len(groups) < self.model.n_corners:
                reduced = self._reduced_system(groups)
                if reduced is not None:
                    U = reduced[2]
                    x0_reduced = None
                    if x0 is not None:
                        x0 = np.asarray(x0, dtype=float)
                        x0_reduced = U.T @ x0
                        if np.linalg.norm(x0 - U @ x0_reduced) > 1e-9 * max(np.linalg.norm(x0), 1e-300):
                            reduced = None  # the initial state leaves the reachable subspace
                if reduced is not None:
                    solver, forms, lift, _, _ = reduced
                    x0 = x0_reduced
                    first = [g[0] for g in groups]
                    columns = first + [self.model.n_corners + i for i in first]
                    u_solver = ((lambda a, b: u(a, b)[:, columns]) if streamed
                                else u[:, columns])
        if streamed:
            kwargs["n_samples"] = n_samples
        result = solver.simulate(u_solver, x0, quadratic_forms=forms,
                                 integrate_from_index=start_index, windows=[(0, None)] + extra,
                                 keep_outputs=keep_series, **kwargs)
        whole = result.windows[0]
        energy = EnergyAccount(
            road_work_j=whole.integrals["road_work"],
            tyre_damping_j=whole.integrals["tyre_damping"],
            shock_damping_j=whole.integrals["shock_damping"],
            loss_damping_j=whole.integrals["loss_damping"],
            coil_resistance_j=whole.integrals["coil_resistance"],
            harvested_j=sum(whole.integrals[f"harvested_{c}"] for c in self.model.corner_names),
            stored_initial_j=whole.start_values["stored_energy"],
            stored_final_j=whole.stop_values["stored_energy"],
        )
        means = result.interval.means
        per_rsa = {c: float(means[f"harvested_{c}"]) for c in self.model.corner_names}
        series = {}
        time_s = None
        if keep_series:
            time_s = t0 + self.step_s * np.arange(n_samples)
            outputs = result.outputs
            for k, name in enumerate(self.state_space.output_names):
                series[name] = outputs[:, k]
            Re = self.model.harvester.load_resistance_ohm
            total = np.zeros(n_samples)
            for c in self.model.corner_names:
                power = Re * series[f"current_{c}_a"] ** 2
                series[f"harvested_power_{c}_w"] = power
                total += power
            series["total_harvested_power_w"] = total
        return TimeDomainResult(
            model_name=self.model.name,
            corner_names=self.model.corner_names,
            step_s=self.step_s,
            time_s=time_s,
            series=series,
            mean_power_per_rsa_w=per_rsa,
            mean_total_power_w=float(sum(per_rsa.values())),
            averaging_start_s=t0 + result.interval.start_s,
            averaging_stop_s=t0 + result.interval.stop_s,
            energy=energy,
            final_state=result.final_state if lift is None else lift @ result.final_state,
            window_harvested_j=tuple(
                sum(w.integrals[f"harvested_{c}"] for c in self.model.corner_names)
                for w in result.windows[1:]),
        )


def simulate(model: SuspensionModel, inputs: WheelInputs, x0=None, averaging_start_s: float = 0.0,
             keep_series: bool = True) -> TimeDomainResult:
    """Simulate `model` under `inputs` (see :meth:`TimeDomainSimulator.run`)."""
    return TimeDomainSimulator(model, inputs.step_s).run(inputs, x0, averaging_start_s, keep_series)

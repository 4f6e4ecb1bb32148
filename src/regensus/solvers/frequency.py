"""Steady-state harmonic response and power output transmissibility.

A harmonic road displacement y_j(t) = Re(Y_j e^{i w t}) under each wheel j gives the
steady state Q e^{i w t}, I e^{i w t} with

    Z(w) Q = (K_in + i w C_in) Y,   Z(w) = K - w^2 M + i w C + i w kappa^2 / (i w L_e + R + R_e) S^T S,
    I = i w kappa S Q / (i w L_e + R + R_e),

(the coil current eliminated exactly), and the mean harvested power of an RSA over a period
is R_e |I|^2 / 2. The power output transmissibility of the paper (Figs 7, 8, 12, 13) is
that mean power divided by the squared excitation amplitude [W/m^2].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import find_peaks

from regensus import checks
from regensus.model.assembly import SuspensionModel
from regensus.model.energy import ExtendedLayout, dissipation_terms, harvested_power_terms, road_power_term
from regensus.solvers.resonance import resonance_samples

__all__ = [
    "HarmonicResponse",
    "PowerBalance",
    "Peak",
    "PowerTransmissibility",
    "frequency_grid",
    "frequency_axis",
    "default_excited_wheel",
    "harmonic_response",
    "current_transfer",
    "power_transmissibility",
    "locate_peaks",
    "main_power_peak",
]

#: Largest frequency grid accepted. Each point of the three models' responses holds about
#: 1.8 kB (measured: 100,000 points of `freq --model all` add 180 MB), so this keeps a run
#: near 2 GB and a minute, inside the 4 GiB memory limit of :mod:`regensus.limits`.
MAX_FREQUENCY_POINTS = 1_000_000

#: Highest frequency accepted [Hz]. The models are rigid bodies on springs with a coil whose
#: pole lies near 34 kHz for the paper's harvester; far above that the response is zero to
#: rounding, and beyond about 1e150 Hz its squares overflow. A generous bound keeps every
#: frequency a user may try for a curve's tail, and no overflow.
MAX_FREQUENCY_HZ = 1e12

_DEFAULT_WHEEL = {"quarter": "Q", "half": "F", "full": "FR"}


def default_excited_wheel(model: SuspensionModel) -> str:
    """The wheel the paper excites: Q (quarter), F (half), FR (full).

    Parameters
    ----------
    model : SuspensionModel
        The model (another model name gives its first corner).

    Returns
    -------
    str
        A corner name of `model`.
    """
    return _DEFAULT_WHEEL.get(model.name, model.corner_names[0])


def frequency_grid(fmin_hz: float = 0.0, fmax_hz: float = 25.0, points: int = 2501) -> np.ndarray:
    """A linear frequency grid [Hz], checked.

    Parameters
    ----------
    fmin_hz : float
        Lowest frequency [Hz], finite and >= 0; default 0.
    fmax_hz : float
        Highest frequency [Hz], > `fmin_hz` and at most :data:`MAX_FREQUENCY_HZ` (1e12 Hz);
        default 25.
    points : int
        Number of frequencies, 2 to :data:`MAX_FREQUENCY_POINTS`; default 2501.

    Returns
    -------
    ndarray, shape (points,)

    Raises
    ------
    InputError
        If a bound or `points` breaks its rule.
    """
    fmin = checks.in_interval("fmin", fmin_hz, 0.0, MAX_FREQUENCY_HZ, unit="Hz")
    fmax = checks.in_interval("fmax", fmax_hz, 0.0, MAX_FREQUENCY_HZ, unit="Hz",
                              why="far above the coil's pole the response is zero to rounding")
    if fmin >= fmax:
        raise checks.invalid("fmax", fmax, f"must be > fmin = {fmin:g} Hz")
    n = checks.integer("points", points, minimum=2, maximum=MAX_FREQUENCY_POINTS)
    return np.linspace(fmin, fmax, n)


def frequency_axis(frequency_hz=None) -> np.ndarray:
    """The frequencies a response is computed on: the given ones checked, or the default grid.

    Parameters
    ----------
    frequency_hz : array_like, optional
        Frequencies [Hz], a non-empty 1-D array of finite values >= 0 (a scalar is one
        frequency); default :func:`frequency_grid` (0 to 25 Hz, 2501 points).

    Returns
    -------
    ndarray, shape (nf,)

    Raises
    ------
    InputError
        If a frequency breaks the rule.
    """
    return frequency_grid() if frequency_hz is None else _check_frequencies(frequency_hz)


def _check_frequencies(frequency_hz) -> np.ndarray:
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise checks.invalid("frequency_hz", frequency_hz,
                             "must be a non-empty 1-D array of finite frequencies >= 0 Hz")
    return f


def _dynamic_stiffness(model: SuspensionModel, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Z(w) for every w (nf, n, n) and the circuit admittance factor kappa/(i w L + R_t)."""
    kappa = model.kappa_v_s_per_m
    circuit = kappa / (1j * omega * model.harvester.coil_inductance_h + model.total_resistance_ohm)
    S = model.stroke_matrix
    StS = S.T @ S
    w = omega[:, None, None]
    Z = (model.stiffness_matrix[None] - w ** 2 * model.mass_matrix[None]
         + 1j * w * model.damping_matrix[None]
         + 1j * w * (kappa * circuit)[:, None, None] * StS[None])
    return Z, circuit


def _wheel_inputs(model: SuspensionModel, nf: int, wheel_amplitudes_m) -> np.ndarray:
    """Complex road amplitudes per wheel, shape (nf, n_corners)."""
    nc = model.n_corners
    if isinstance(wheel_amplitudes_m, dict):
        Y = np.zeros(nc, dtype=complex)
        for name, value in wheel_amplitudes_m.items():
            Y[model.corner_index(name)] = complex(value)
    elif isinstance(wheel_amplitudes_m, str):
        Y = np.zeros(nc, dtype=complex)
        Y[model.corner_index(wheel_amplitudes_m)] = 1.0
    else:
        Y = np.asarray(wheel_amplitudes_m, dtype=complex)
    if Y.shape == (nc,):
        Y = np.broadcast_to(Y, (nf, nc))
    if Y.shape != (nf, nc):
        raise checks.invalid("wheel_amplitudes_m", Y,
                             f"must have shape ({nc},) or ({nf}, {nc}) for the {model.name} model: "
                             f"one complex amplitude per wheel ({', '.join(model.corner_names)})")
    if not np.all(np.isfinite(Y)):
        k, j = (int(i) for i in np.argwhere(~np.isfinite(Y))[0])
        raise checks.invalid(f"amplitude of wheel {model.corner_names[j]}", complex(Y[k, j]),
                             "must be a finite complex number [m]")
    return Y


@dataclass(frozen=True)
class PowerBalance:
    """Mean powers over a period for each frequency [W] (arrays of shape (nf,)).

    ``road_input_w`` equals the sum of the other terms up to rounding: what the road puts in
    through the tyres is dissipated in the tyre dampers, shock dampers, loss dampers and
    coils, or harvested in the loads.

    Attributes
    ----------
    road_input_w : ndarray
        Power the road puts in through the tyres.
    tyre_damping_w, shock_damping_w, loss_damping_w, coil_resistance_w : ndarray
        Power dissipated in the tyre dampers, shock dampers, loss dampers and coils.
    harvested_w : ndarray
        Power harvested in the loads of all RSAs.
    """

    road_input_w: np.ndarray
    tyre_damping_w: np.ndarray
    shock_damping_w: np.ndarray
    loss_damping_w: np.ndarray
    coil_resistance_w: np.ndarray
    harvested_w: np.ndarray

    @property
    def dissipated_w(self) -> np.ndarray:
        """Sum of the four dissipation terms [W]."""
        return self.tyre_damping_w + self.shock_damping_w + self.loss_damping_w + self.coil_resistance_w

    @property
    def relative_imbalance(self) -> np.ndarray:
        """|input - (dissipated + harvested)| / input (0 where there is no input)."""
        out = self.dissipated_w + self.harvested_w
        scale = np.maximum(np.abs(self.road_input_w), np.finfo(float).tiny)
        return np.abs(self.road_input_w - out) / scale


@dataclass(frozen=True)
class HarmonicResponse:
    """Complex steady-state amplitudes of a model under harmonic wheel inputs.

    Attributes
    ----------
    model : SuspensionModel
        The model.
    frequency_hz : ndarray, shape (nf,)
        Excitation frequencies [Hz].
    road_m : ndarray, complex, shape (nf, n_corners)
        Road displacement amplitude under each wheel.
    displacement : ndarray, complex, shape (nf, n_dofs)
        Q: amplitudes of the generalized coordinates [m, rad].
    current_a : ndarray, complex, shape (nf, n_corners)
        Coil current amplitudes [A].
    """

    model: SuspensionModel
    frequency_hz: np.ndarray
    road_m: np.ndarray
    displacement: np.ndarray
    current_a: np.ndarray

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies [rad/s]."""
        return 2 * np.pi * self.frequency_hz

    @property
    def stroke_m(self) -> np.ndarray:
        """Complex stroke amplitude of each RSA [m], shape (nf, n_corners)."""
        return self.displacement @ self.model.stroke_matrix.T

    @property
    def stroke_rate_m_per_s(self) -> np.ndarray:
        """Complex stroke rate amplitude of each RSA [m/s], shape (nf, n_corners)."""
        return 1j * self.omega[:, None] * self.stroke_m

    @property
    def mean_harvested_power_w(self) -> np.ndarray:
        """Mean harvested power of each RSA, R_e |I|^2 / 2 [W], shape (nf, n_corners)."""
        return 0.5 * self.model.harvester.load_resistance_ohm * np.abs(self.current_a) ** 2

    def extended_amplitudes(self) -> np.ndarray:
        """Complex amplitudes of the extended vector ``w = [q; q'; I; y; y'; y'_t; y''_t]``.

        The layout of :class:`regensus.model.energy.ExtendedLayout`, with the rate input
        ``y' = i w y`` and the time derivatives ``i w`` times the inputs.

        Returns
        -------
        ndarray, complex, shape (nf, n_states + 4 n_corners)
        """
        at = ExtendedLayout(self.model)
        jw = 1j * self.omega[:, None]
        W = np.zeros((self.frequency_hz.size, at.size), dtype=complex)
        W[:, at.q] = self.displacement
        W[:, at.q_rate] = jw * self.displacement
        W[:, at.current] = self.current_a
        W[:, at.road] = self.road_m
        W[:, at.road_rate] = jw * self.road_m
        W[:, at.road_slope] = jw * self.road_m
        W[:, at.road_rate_slope] = jw * jw * self.road_m
        return W

    def power_balance(self) -> PowerBalance:
        """Mean power account over one period (see :class:`PowerBalance`).

        Each term is the model's own power (:mod:`regensus.model.energy`), the same
        definition the time-domain energy account integrates, averaged over a period.

        Returns
        -------
        PowerBalance
        """
        W = self.extended_amplitudes()
        dissipation = dissipation_terms(self.model)
        harvested = harvested_power_terms(self.model).values()
        return PowerBalance(
            road_input_w=road_power_term(self.model).harmonic_mean(W),
            tyre_damping_w=dissipation["tyre_damping"].harmonic_mean(W),
            shock_damping_w=dissipation["shock_damping"].harmonic_mean(W),
            loss_damping_w=dissipation["loss_damping"].harmonic_mean(W),
            coil_resistance_w=dissipation["coil_resistance"].harmonic_mean(W),
            harvested_w=sum(term.harmonic_mean(W) for term in harvested),
        )


def harmonic_response(model: SuspensionModel, frequency_hz, wheel_amplitudes_m) -> HarmonicResponse:
    """Steady-state response to harmonic road inputs.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    frequency_hz : array_like
        Excitation frequencies [Hz], >= 0.
    wheel_amplitudes_m : str, dict, or array_like
        A wheel name (unit amplitude under it, the other wheels on a flat road), a dict of
        wheel name to complex amplitude [m], or complex amplitudes per wheel, shape
        (n_corners,) or (nf, n_corners).

    Returns
    -------
    HarmonicResponse
    """
    f = _check_frequencies(frequency_hz)
    omega = 2 * np.pi * f
    Y = _wheel_inputs(model, f.size, wheel_amplitudes_m)
    Z, circuit = _dynamic_stiffness(model, omega)
    forcing = (Y @ model.input_stiffness_matrix.T
               + 1j * omega[:, None] * (Y @ model.input_damping_matrix.T))
    Q = np.linalg.solve(Z, forcing[..., None])[..., 0]
    current = (1j * omega * circuit)[:, None] * (Q @ model.stroke_matrix.T)
    return HarmonicResponse(model, f, np.array(Y), Q, current)


def current_transfer(model: SuspensionModel, frequency_hz) -> np.ndarray:
    """Coil current per unit road displacement, H[f, rsa, wheel] [A/m] (complex).

    The road rate input of the tyre damper is i w times the displacement.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    frequency_hz : array_like
        Frequencies [Hz], >= 0.

    Returns
    -------
    ndarray, complex, shape (nf, n_corners, n_corners)
    """
    f = _check_frequencies(frequency_hz)
    omega = 2 * np.pi * f
    Z, circuit = _dynamic_stiffness(model, omega)
    forcing = (model.input_stiffness_matrix[None]
               + 1j * omega[:, None, None] * model.input_damping_matrix[None])
    Q = np.linalg.solve(Z, forcing)
    return (1j * omega * circuit)[:, None, None] * (model.stroke_matrix[None] @ Q)


@dataclass(frozen=True)
class Peak:
    """A local maximum of the total power transmissibility.

    Attributes
    ----------
    frequency_hz : float
        Where it is [Hz].
    total_w_per_m2 : float
        Its height [W/m^2].
    """

    frequency_hz: float
    total_w_per_m2: float


@dataclass(frozen=True)
class PowerTransmissibility:
    """Mean harvested power over the squared excitation amplitude [W/m^2].

    Attributes
    ----------
    model_name : str
    frequency_hz : ndarray
    per_rsa_w_per_m2 : dict of str to ndarray
        Per RSA, by corner name.
    total_w_per_m2 : ndarray
        Sum over the RSAs.
    peaks : tuple of Peak
        Local maxima of the total inside the grid's range, located precisely, highest first
        (found on the grid and around every resonance of the model, so a coarse grid does not
        miss or misplace them).
    excitation : str
        What was excited (a wheel name, or ``"custom"``).
    """

    model_name: str
    frequency_hz: np.ndarray
    per_rsa_w_per_m2: dict
    total_w_per_m2: np.ndarray
    peaks: tuple
    excitation: str

    @property
    def main_peak(self) -> Peak:
        """The highest peak; an :class:`~regensus.errors.InputError` when there is none."""
        if not self.peaks:
            grid = f"{self.frequency_hz[0]:g} to {self.frequency_hz[-1]:g} Hz"
            raise checks.invalid("frequency grid", grid, "must contain a power peak (widen fmin/fmax)")
        return self.peaks[0]


def _total_per_unit(model: SuspensionModel, Y_unit: np.ndarray, reference: float):
    def total(f_hz: float) -> float:
        response = harmonic_response(model, [f_hz], Y_unit)
        return float(response.mean_harvested_power_w.sum()) / reference
    return total


def locate_peaks(frequency_hz: np.ndarray, values: np.ndarray, evaluate=None,
                 min_height: float | None = None) -> tuple[Peak, ...]:
    """Local maxima of a sampled curve, highest first.

    With `evaluate` (a function of frequency), each grid maximum is refined by a bounded
    scalar search between its neighbours; without it, by a parabola through three points.

    Parameters
    ----------
    frequency_hz : array_like, shape (nf,)
        Increasing frequencies [Hz].
    values : array_like, shape (nf,)
        The curve at those frequencies.
    evaluate : callable, optional
        ``evaluate(f_hz) -> float``, the curve anywhere; default None (parabola).
    min_height : float, optional
        Only the sampled maxima at least this high are located; default None (all).

    Returns
    -------
    tuple of Peak
    """
    f = np.asarray(frequency_hz, dtype=float)
    v = np.asarray(values, dtype=float)
    indices, _ = find_peaks(v)
    if min_height is not None:
        indices = indices[v[indices] >= min_height]
    objective = (lambda x: -evaluate(x)) if evaluate is not None else None
    peaks = []
    for k in indices:
        lo, hi = f[k - 1], f[k + 1]
        if objective is not None:
            found = minimize_scalar(objective, bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-6 * max(1.0, hi)})
            fk, vk = float(found.x), -float(found.fun)
            if vk < v[k]:
                fk, vk = float(f[k]), float(v[k])
        else:
            y0, y1, y2 = v[k - 1], v[k], v[k + 1]
            denom = y0 - 2 * y1 + y2
            shift = 0.5 * (y0 - y2) / denom if denom != 0 else 0.0
            fk = float(f[k] + shift * (f[k + 1] - f[k]))
            vk = float(y1 - 0.25 * (y0 - y2) * shift)
        peaks.append(Peak(fk, vk))
    return tuple(sorted(peaks, key=lambda p: -p.total_w_per_m2))


def _resolved_samples(model: SuspensionModel, Y: np.ndarray, reference: float, f: np.ndarray,
                      total: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The grid and its total merged with samples resolving every resonance in its range."""
    extra = resonance_samples(model, float(f.min()), float(f.max()))
    extra = extra[~np.isin(extra, f)]
    if not extra.size:
        return f, total
    extra_total = harmonic_response(model, extra, Y).mean_harvested_power_w.sum(axis=1) / reference
    order = np.argsort(np.concatenate([f, extra]), kind="stable")
    return np.concatenate([f, extra])[order], np.concatenate([total, extra_total])[order]


def _peaks_resolved(model: SuspensionModel, Y: np.ndarray, reference: float, f: np.ndarray,
                    total: np.ndarray) -> tuple[Peak, ...]:
    """Peaks of the total on the grid merged with samples resolving every resonance."""
    f, total = _resolved_samples(model, Y, reference, f, total)
    return locate_peaks(f, total, _total_per_unit(model, Y, reference))


def main_power_peak(model: SuspensionModel, fmin_hz: float = 0.0, fmax_hz: float = 25.0,
                    points: int = 201, wheel: str | None = None) -> Peak:
    """The highest peak of the total power transmissibility in a band, located precisely.

    The same peak as ``power_transmissibility(...).main_peak`` on any grid of the band,
    found with less work: the band is sampled on a grid and around every resonance, and only
    the sampled maxima within 5 % of the highest are refined.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    fmin_hz, fmax_hz : float, optional
        The band [Hz]; default 0 to 25.
    points : int, optional
        Points of the linear grid added to the resonance samples; default 201.
    wheel : str, optional
        The excited wheel; default the paper's (:func:`default_excited_wheel`).

    Returns
    -------
    Peak

    Raises
    ------
    InputError
        If the band holds no peak, or a bound or `points` breaks its rule.
    """
    f = frequency_grid(fmin_hz, fmax_hz, points)
    name = wheel if wheel is not None else default_excited_wheel(model)
    Y = _wheel_inputs(model, 1, name)[0]
    total = harmonic_response(model, f, Y).mean_harvested_power_w.sum(axis=1)
    samples, values = _resolved_samples(model, Y, 1.0, f, total)
    indices, _ = find_peaks(values)
    if not indices.size:
        raise checks.invalid("frequency band", f"{fmin_hz:g} to {fmax_hz:g} Hz",
                             "must contain a power peak (widen it)")
    highest = float(values[indices].max())
    peaks = locate_peaks(samples, values, _total_per_unit(model, Y, 1.0), min_height=0.95 * highest)
    return peaks[0]


def power_transmissibility(model: SuspensionModel, frequency_hz=None, wheel: str | None = None,
                           wheel_amplitudes_m=None, refine_peaks: bool = True) -> PowerTransmissibility:
    """Power output transmissibility of each RSA and in total (Figs 7, 8, 12, 13).

    Parameters
    ----------
    model : SuspensionModel
    frequency_hz : array_like, optional
        Default :func:`frequency_grid` (0 to 25 Hz, 2501 points).
    wheel : str, optional
        The excited wheel, the others on a flat road; default the paper's choice
        (:func:`default_excited_wheel`).
    wheel_amplitudes_m : dict or array_like, optional
        Instead of `wheel`: any complex amplitudes per wheel; powers are divided by the
        largest squared amplitude.
    refine_peaks : bool
        Locate peaks between grid points by a bounded search, on the grid and around every
        resonance of the model inside the grid's range (default True: the peaks are right
        whatever the grid). False: a parabola through the grid's own maxima.

    Returns
    -------
    PowerTransmissibility
        On the grid `frequency_hz`; see :func:`regensus.solvers.resonance.grid_resolution`
        for whether that grid resolves the curve.
    """
    f = frequency_axis(frequency_hz)
    if wheel_amplitudes_m is None:
        name = wheel if wheel is not None else default_excited_wheel(model)
        Y = _wheel_inputs(model, 1, name)[0]
        excitation = model.corners[model.corner_index(name)].name
    else:
        if wheel is not None:
            raise checks.invalid("wheel", wheel, "must be None when wheel_amplitudes_m is given "
                                                 "(give one of them)")
        Y = _wheel_inputs(model, 1, wheel_amplitudes_m)[0]
        excitation = "custom"
    reference = float(np.max(np.abs(Y)) ** 2)
    if reference == 0:
        raise checks.invalid("wheel_amplitudes_m", wheel_amplitudes_m, "must not all be zero")
    response = harmonic_response(model, f, Y)
    per_rsa = response.mean_harvested_power_w / reference
    total = per_rsa.sum(axis=1)
    if refine_peaks:
        peaks = _peaks_resolved(model, Y, reference, f, total)
    else:
        peaks = locate_peaks(f, total)
    return PowerTransmissibility(
        model_name=model.name,
        frequency_hz=f,
        per_rsa_w_per_m2={c: per_rsa[:, i] for i, c in enumerate(model.corner_names)},
        total_w_per_m2=total,
        peaks=peaks,
        excitation=excitation,
    )

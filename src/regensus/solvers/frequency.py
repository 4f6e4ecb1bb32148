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

from regensus.errors import InputError
from regensus.model.assembly import SuspensionModel

__all__ = [
    "HarmonicResponse",
    "PowerBalance",
    "Peak",
    "PowerTransmissibility",
    "frequency_grid",
    "default_excited_wheel",
    "harmonic_response",
    "current_transfer",
    "power_transmissibility",
    "locate_peaks",
]

#: Largest frequency grid accepted (memory grows with it).
MAX_FREQUENCY_POINTS = 10_000_000

_DEFAULT_WHEEL = {"quarter": "Q", "half": "F", "full": "FR"}


def default_excited_wheel(model: SuspensionModel) -> str:
    """The wheel the paper excites: Q (quarter), F (half), FR (full)."""
    return _DEFAULT_WHEEL.get(model.name, model.corner_names[0])


def frequency_grid(fmin_hz: float = 0.0, fmax_hz: float = 25.0, points: int = 2501) -> np.ndarray:
    """A linear frequency grid [Hz], checked.

    Raises
    ------
    InputError
        If the bounds are not finite, ``fmin_hz < 0``, ``fmin_hz >= fmax_hz`` or
        ``points < 2``.
    """
    if not (np.isfinite(fmin_hz) and np.isfinite(fmax_hz)):
        raise InputError(f"fmin = {fmin_hz!r}, fmax = {fmax_hz!r}: frequencies must be finite")
    if fmin_hz < 0:
        raise InputError(f"fmin = {fmin_hz!r} Hz: must be >= 0")
    if fmin_hz >= fmax_hz:
        raise InputError(f"fmin = {fmin_hz!r} Hz, fmax = {fmax_hz!r} Hz: fmin must be below fmax")
    if int(points) != points or points < 2:
        raise InputError(f"points = {points!r}: must be an integer >= 2")
    if points > MAX_FREQUENCY_POINTS:
        raise InputError(f"points = {points!r}: at most {MAX_FREQUENCY_POINTS} frequencies")
    return np.linspace(float(fmin_hz), float(fmax_hz), int(points))


def _check_frequencies(frequency_hz) -> np.ndarray:
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequency_hz: must be a non-empty 1-D array of finite values >= 0")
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
        raise InputError(f"wheel inputs of shape {Y.shape}: the {model.name} model needs "
                         f"{nc} complex amplitudes per frequency ({', '.join(model.corner_names)})")
    if not np.all(np.isfinite(Y)):
        raise InputError("wheel inputs: amplitudes must be finite")
    return Y


@dataclass(frozen=True)
class PowerBalance:
    """Mean powers over a period for each frequency [W] (arrays of shape (nf,)).

    ``road_input_w`` equals the sum of the other terms up to rounding: what the road puts in
    through the tyres is dissipated in the tyre dampers, shock dampers, loss dampers and
    coils, or harvested in the loads.
    """

    road_input_w: np.ndarray
    tyre_damping_w: np.ndarray
    shock_damping_w: np.ndarray
    loss_damping_w: np.ndarray
    coil_resistance_w: np.ndarray
    harvested_w: np.ndarray

    @property
    def dissipated_w(self) -> np.ndarray:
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
    frequency_hz : ndarray, shape (nf,)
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
        return 2 * np.pi * self.frequency_hz

    @property
    def stroke_m(self) -> np.ndarray:
        return self.displacement @ self.model.stroke_matrix.T

    @property
    def stroke_rate_m_per_s(self) -> np.ndarray:
        return 1j * self.omega[:, None] * self.stroke_m

    @property
    def mean_harvested_power_w(self) -> np.ndarray:
        """Mean harvested power of each RSA, R_e |I|^2 / 2 [W], shape (nf, n_corners)."""
        return 0.5 * self.model.harvester.load_resistance_ohm * np.abs(self.current_a) ** 2

    def power_balance(self) -> PowerBalance:
        """Mean power account over one period (see :class:`PowerBalance`)."""
        m = self.model
        jw = 1j * self.omega[:, None]
        wheel = self.displacement @ m.wheel_matrix.T
        deflection = self.road_m - wheel
        tyre_force = m.tyre_stiffness * deflection + m.tyre_damping * jw * deflection
        road_rate = jw * self.road_m
        stroke_rate2 = np.abs(self.stroke_rate_m_per_s) ** 2
        current2 = np.abs(self.current_a) ** 2
        return PowerBalance(
            road_input_w=0.5 * np.real(tyre_force * np.conj(road_rate)).sum(axis=1),
            tyre_damping_w=0.5 * (m.tyre_damping * np.abs(jw * deflection) ** 2).sum(axis=1),
            shock_damping_w=0.5 * (m.shock_damping * stroke_rate2).sum(axis=1),
            loss_damping_w=0.5 * (m.loss_damping * stroke_rate2).sum(axis=1),
            coil_resistance_w=0.5 * m.harvester.coil_resistance_ohm * current2.sum(axis=1),
            harvested_w=0.5 * m.harvester.load_resistance_ohm * current2.sum(axis=1),
        )


def harmonic_response(model: SuspensionModel, frequency_hz, wheel_amplitudes_m) -> HarmonicResponse:
    """Steady-state response to harmonic road inputs.

    Parameters
    ----------
    model : SuspensionModel
    frequency_hz : array_like
        Excitation frequencies [Hz], >= 0.
    wheel_amplitudes_m : str, dict, or array_like
        A wheel name (unit amplitude under it, the other wheels on a flat road), a dict of
        wheel name to complex amplitude [m], or complex amplitudes per wheel, shape
        (n_corners,) or (nf, n_corners).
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
    """A local maximum of the total power transmissibility."""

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
        Local maxima of the total, located precisely, highest first.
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
        if not self.peaks:
            raise InputError("no power peak inside the frequency grid; widen fmin/fmax")
        return self.peaks[0]


def _total_per_unit(model: SuspensionModel, Y_unit: np.ndarray, reference: float):
    def total(f_hz: float) -> float:
        response = harmonic_response(model, [f_hz], Y_unit)
        return float(response.mean_harvested_power_w.sum()) / reference
    return total


def locate_peaks(frequency_hz: np.ndarray, values: np.ndarray, evaluate=None) -> tuple[Peak, ...]:
    """Local maxima of a sampled curve, highest first.

    With `evaluate` (a function of frequency), each grid maximum is refined by a bounded
    scalar search between its neighbours; without it, by a parabola through three points.
    """
    f = np.asarray(frequency_hz, dtype=float)
    v = np.asarray(values, dtype=float)
    indices, _ = find_peaks(v)
    peaks = []
    for k in indices:
        lo, hi = f[k - 1], f[k + 1]
        if evaluate is not None:
            found = minimize_scalar(lambda x: -evaluate(x), bounds=(lo, hi), method="bounded",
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
        Locate peaks between grid points by a bounded search (default True).
    """
    f = frequency_grid() if frequency_hz is None else _check_frequencies(frequency_hz)
    if wheel_amplitudes_m is None:
        name = wheel if wheel is not None else default_excited_wheel(model)
        Y = _wheel_inputs(model, 1, name)[0]
        excitation = model.corners[model.corner_index(name)].name
    else:
        if wheel is not None:
            raise InputError("give either wheel or wheel_amplitudes_m, not both")
        Y = _wheel_inputs(model, 1, wheel_amplitudes_m)[0]
        excitation = "custom"
    reference = float(np.max(np.abs(Y)) ** 2)
    if reference == 0:
        raise InputError("wheel inputs: all amplitudes are zero")
    response = harmonic_response(model, f, Y)
    per_rsa = response.mean_harvested_power_w / reference
    total = per_rsa.sum(axis=1)
    evaluate = _total_per_unit(model, Y, reference) if refine_peaks else None
    peaks = locate_peaks(f, total, evaluate)
    return PowerTransmissibility(
        model_name=model.name,
        frequency_hz=f,
        per_rsa_w_per_m2={c: per_rsa[:, i] for i, c in enumerate(model.corner_names)},
        total_w_per_m2=total,
        peaks=peaks,
        excitation=excitation,
    )

"""Sine-road speed study (Figs 9 and 10): total averaged harvested power against speed.

The road is z(s) = A sin(2 pi s / wavelength), the same under the left and right wheels;
a rear wheel sees the front wheel's input delayed by wheelbase / speed (through the
road-to-wheel path, :mod:`regensus.excitation.wheel_inputs`).

Two methods give the same quantity:

* ``time``: simulate from rest with the exact FOH simulator, then average the harvested
  power exactly over whole road periods once the transient has died out. The transient is
  taken as over when the slowest mode's envelope exp(-sigma t) has fallen below
  ``transient_tolerance`` (default 1e-6), sigma the smallest decay rate -Re(lambda) of
  the model's poles. The step is at most 1 ms and at least ``samples_per_period`` samples
  per road period.
* ``frequency``: the steady-state harmonic response at f = speed / wavelength.

Each model's own total is reported; ``vehicle_scale`` (4 quarter, 2 half, 1 full) is the
factor Fig. 10 applies to compare with the full vehicle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from regensus.errors import InputError
from regensus.solvers.frequency import harmonic_response
from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE, build_model
from regensus.parameters import ParameterSet
from regensus.excitation.sine_road import SineRoad
from regensus.limits import check_sample_count
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.excitation.wheel_inputs import harmonic_wheel_inputs, wheel_inputs

__all__ = ["SineModelResult", "SineStudy", "sine_speed_study", "PAPER_SPEEDS_M_PER_S"]

#: How many of each model make a vehicle (the factor the paper's figures apply).
PAPER_SPEEDS_M_PER_S = (1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0)


@dataclass(frozen=True)
class SineModelResult:
    """One model's results over the speeds.

    Attributes
    ----------
    total_power_w : ndarray
        The model's own total averaged harvested power at each speed [W].
    per_rsa_power_w : dict of str to ndarray
    vehicle_scale : int
    energy_relative_imbalance : ndarray or None
        Time method only: the energy account's relative imbalance per speed.
    """

    model_name: str
    total_power_w: np.ndarray
    per_rsa_power_w: dict
    vehicle_scale: int
    energy_relative_imbalance: np.ndarray | None


@dataclass(frozen=True)
class SineStudy:
    """The sine-road study over all requested models."""

    speeds_m_per_s: np.ndarray
    amplitude_m: float
    wavelength_m: float
    method: str
    results: dict
    transient_s: dict
    averaging_s: np.ndarray | None

    def __getitem__(self, name: str) -> SineModelResult:
        return self.results[name]


def _check(speeds, amplitude_m, wavelength_m, method):
    try:
        v = np.atleast_1d(np.asarray(speeds, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"speeds = {speeds!r}: must be numbers [m/s]") from None
    if v.ndim != 1 or v.size == 0:
        raise InputError("speeds: give at least one speed [m/s]")
    bad = [float(x) for x in v if not math.isfinite(x) or x < 0]
    if bad:
        raise InputError(f"speeds: {bad[0]!r} m/s is invalid; speeds must be finite and >= 0")
    if not math.isfinite(amplitude_m) or amplitude_m <= 0:
        raise InputError(f"amplitude = {amplitude_m!r} m: must be finite and > 0")
    if not math.isfinite(wavelength_m) or wavelength_m <= 0:
        raise InputError(f"wavelength = {wavelength_m!r} m: must be finite and > 0")
    if method not in ("time", "frequency"):
        raise InputError(f"method = {method!r}: must be 'time' or 'frequency'")
    return v


def slowest_decay_rate_1_per_s(model) -> float:
    """Smallest -Re(lambda) over the model's poles [1/s]."""
    return float(np.min(-np.linalg.eigvals(model.state_space.A).real))


def sine_speed_study(models=MODEL_NAMES, speeds_m_per_s=PAPER_SPEEDS_M_PER_S, amplitude_m: float = 0.03,
                     wavelength_m: float = 1.0, method: str = "time",
                     parameters: ParameterSet | None = None, samples_per_period: int = 200,
                     averaging_periods: int = 20, transient_tolerance: float = 1e-6,
                     progress=None) -> SineStudy:
    """Total averaged harvested power against speed on a sine road (Fig. 10).

    Parameters
    ----------
    models : sequence of str
    speeds_m_per_s : sequence of float
        Speeds, >= 0 (0 gives no power).
    amplitude_m, wavelength_m : float
        The sine road (paper: 0.03 m and 1 m).
    method : {"time", "frequency"}
    parameters : ParameterSet, optional
    samples_per_period : int
        Time method: samples per road period (the step is also at most 1 ms).
    averaging_periods : int
        Time method: average over at least this many whole periods and at least 2 s.
    transient_tolerance : float
        Time method: envelope of the slowest mode at which the transient is over.
    progress : callable, optional
        Called with a short message per simulated case.
    """
    v = _check(speeds_m_per_s, amplitude_m, wavelength_m, method)
    if not (isinstance(transient_tolerance, (int, float)) and 0 < transient_tolerance < 1):
        raise InputError(f"transient_tolerance = {transient_tolerance!r}: must lie strictly "
                         f"between 0 and 1 (e.g. 1e-6)")
    if not isinstance(samples_per_period, int) or samples_per_period < 8:
        raise InputError(f"samples_per_period = {samples_per_period!r}: must be an integer >= 8")
    if not isinstance(averaging_periods, int) or averaging_periods < 1:
        raise InputError(f"averaging_periods = {averaging_periods!r}: must be an integer >= 1")
    params = parameters if parameters is not None else ParameterSet()
    road = SineRoad(amplitude_m, wavelength_m)
    results, transients = {}, {}
    averaging = np.zeros(v.size) if method == "time" else None
    for name in models:
        model = build_model(name, params)
        per_rsa = np.zeros((v.size, model.n_corners))
        imbalance = np.zeros(v.size) if method == "time" else None
        sigma = slowest_decay_rate_1_per_s(model)
        settle = math.log(1.0 / transient_tolerance) / sigma
        transients[name] = settle
        simulators = {}
        for k, speed in enumerate(v):
            f = speed / wavelength_m
            if method == "frequency":
                if f > 0:
                    h = harmonic_wheel_inputs(model, road, speed)
                    per_rsa[k] = harmonic_response(model, [h.frequency_hz], h.amplitudes_m).mean_harvested_power_w[0]
                continue
            step = min(1e-3, 1.0 / (samples_per_period * f)) if f > 0 else 1e-3
            if f > 0:
                period = 1.0 / f
                periods = max(averaging_periods, math.ceil(2.0 / period))
                window = periods * period
            else:
                window = 2.0
            # Whole periods on the sample grid: choose the step so a period is an integer
            # number of steps.
            if f > 0:
                per_period = max(samples_per_period, math.ceil(period / step))
                step = period / per_period
            n_settle = math.ceil(settle / step)
            n_window = round(window / step)
            check_sample_count(n_settle + n_window + 1,
                               f"sine road at {speed:g} m/s, wavelength {wavelength_m:g} m")
            time_s = step * np.arange(n_settle + n_window + 1)
            if step not in simulators:
                simulators[step] = TimeDomainSimulator(model, step)
            inputs = wheel_inputs(model, road, speed, time_s)
            run = simulators[step].run(inputs, averaging_start_s=n_settle * step, keep_series=False)
            per_rsa[k] = [run.mean_power_per_rsa_w[c] for c in model.corner_names]
            imbalance[k] = run.energy.relative_imbalance
            averaging[k] = n_window * step
            if progress is not None:
                progress(f"{name} model at {speed:g} m/s: {run.mean_total_power_w:.6g} W")
        results[name] = SineModelResult(
            model_name=name,
            total_power_w=per_rsa.sum(axis=1),
            per_rsa_power_w={c: per_rsa[:, i] for i, c in enumerate(model.corner_names)},
            vehicle_scale=VEHICLE_SCALE[name],
            energy_relative_imbalance=imbalance,
        )
    return SineStudy(v, float(amplitude_m), float(wavelength_m), method, results, transients, averaging)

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

from regensus import checks
from regensus.solvers.frequency import harmonic_response
from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE, build_model
from regensus.parameters import ParameterSet
from regensus.excitation.sine_road import SineRoad
from regensus.limits import check_sample_count
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.excitation.wheel_inputs import harmonic_wheel_inputs, wheel_inputs
from regensus.studies.drive import transient_time_s

__all__ = ["SineModelResult", "SineStudy", "sine_speed_study", "PAPER_SPEEDS_M_PER_S"]

#: The speeds of the paper's Fig. 10 [m/s].
PAPER_SPEEDS_M_PER_S = (1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0)


@dataclass(frozen=True)
class SineModelResult:
    """One model's results over the speeds.

    Parameters
    ----------
    model_name : str
        The model.
    total_power_w : ndarray
        The model's own total averaged harvested power at each speed [W].
    per_rsa_power_w : dict of str to ndarray
        The same per shock absorber [W].
    vehicle_scale : int
        How many of this model make a vehicle (4 quarter, 2 half, 1 full).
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
    """The sine-road study over all requested models; ``study["full"]`` is one.

    Parameters
    ----------
    speeds_m_per_s : ndarray
        The speeds [m/s].
    amplitude_m, wavelength_m : float
        The sine road [m].
    method : str
        ``"time"`` or ``"frequency"``.
    results : dict of str to SineModelResult
        Per model name.
    transient_s : dict of str to float
        Per model, the start transient skipped before averaging [s].
    averaging_s : ndarray or None
        Time method: the averaging time at each speed [s].
    """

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
        raise checks.invalid("speeds_m_per_s", speeds, "must be numbers [m/s]") from None
    if v.ndim != 1 or v.size == 0:
        raise checks.invalid("speeds_m_per_s", speeds, "must hold at least one speed [m/s]")
    bad = [k for k, x in enumerate(v) if not math.isfinite(x) or x < 0]
    if bad:
        raise checks.invalid(f"speeds_m_per_s[{bad[0]}]", float(v[bad[0]]),
                             "must be a finite number >= 0 [m/s]")
    checks.positive("amplitude_m", amplitude_m, unit="m")
    checks.positive("wavelength_m", wavelength_m, unit="m")
    checks.one_of("method", method, ("time", "frequency"))
    return v


def sine_speed_study(models=MODEL_NAMES, speeds_m_per_s=PAPER_SPEEDS_M_PER_S, amplitude_m: float = 0.03,
                     wavelength_m: float = 1.0, method: str = "time",
                     parameters: ParameterSet | None = None, samples_per_period: int = 200,
                     averaging_periods: int = 20, transient_tolerance: float = 1e-6,
                     progress=None) -> SineStudy:
    """Total averaged harvested power against speed on a sine road (Fig. 10).

    Parameters
    ----------
    models : sequence of str
        Model names; default all three.
    speeds_m_per_s : sequence of float
        Speeds, >= 0 (0 gives no power).
    amplitude_m, wavelength_m : float
        The sine road (paper: 0.03 m and 1 m).
    method : {"time", "frequency"}
        Simulate in time (default) or take the steady-state harmonic response.
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's.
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
    checks.in_interval("transient_tolerance", transient_tolerance, 0.0, 1.0, closed="neither")
    checks.integer("samples_per_period", samples_per_period, minimum=8)
    checks.integer("averaging_periods", averaging_periods, minimum=1)
    params = parameters if parameters is not None else ParameterSet()
    road = SineRoad(amplitude_m, wavelength_m)
    results, transients = {}, {}
    averaging = np.zeros(v.size) if method == "time" else None
    for name in models:
        model = build_model(name, params)
        per_rsa = np.zeros((v.size, model.n_corners))
        imbalance = np.zeros(v.size) if method == "time" else None
        settle = transient_time_s(model, transient_tolerance)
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

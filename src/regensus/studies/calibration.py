"""Calibration: solve for one parameter that puts a model's main power peak at a target.

The flywheel inertia J_FW is missing from the paper's Table 2; the notes' default
6.8e-3 kg m^2 is what puts the quarter model's main power-transmissibility peak at the
8.6 Hz the paper reports, and :func:`calibrate_peak` recovers it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from regensus.errors import InputError
from regensus.solvers.frequency import frequency_grid, power_transmissibility
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet, split_dotted

__all__ = ["CalibrationResult", "main_peak_hz", "calibrate_peak"]


@dataclass(frozen=True)
class CalibrationResult:
    """Outcome of :func:`calibrate_peak`.

    Parameters
    ----------
    parameter : str
        ``section.key`` that was solved for.
    value : float
        The solved value (in the parameter's unit).
    initial_value : float
        The value before (in the parameter's unit).
    target_peak_hz, achieved_peak_hz : float
        The peak frequency asked for and the one reached [Hz].
    model_name : str
        The model calibrated.
    parameters : ParameterSet
        The parameters with the solved value.
    """

    parameter: str
    value: float
    initial_value: float
    target_peak_hz: float
    achieved_peak_hz: float
    model_name: str
    parameters: ParameterSet


def main_peak_hz(model_name: str, parameters: ParameterSet, fmax_hz: float = 25.0,
                 points: int = 501) -> float:
    """Frequency of the highest peak of the total power transmissibility [Hz].

    Parameters
    ----------
    model_name : str
        ``quarter``, ``half`` or ``full``.
    parameters : ParameterSet
        Vehicle and harvester.
    fmax_hz : float, optional
        Top of the frequency grid searched [Hz]; default 25.
    points : int, optional
        Points of the grid; default 501.

    Returns
    -------
    float
    """
    model = build_model(model_name, parameters)
    result = power_transmissibility(model, frequency_grid(0.0, fmax_hz, points))
    return result.main_peak.frequency_hz


def calibrate_peak(target_peak_hz: float, model_name: str = "quarter",
                   parameter: str = "harvester.flywheel_inertia_kg_m2",
                   parameters: ParameterSet | None = None, span: float = 100.0,
                   tolerance_hz: float = 1e-6) -> CalibrationResult:
    """Solve for `parameter` so that the main power peak of `model_name` is at the target.

    The root is bracketed in [value / span, value * span] around the current value, on a
    logarithmic scale, and found by Brent's method.

    Parameters
    ----------
    target_peak_hz : float
        Where the main peak should be [Hz], in (0, 25).
    model_name : str, optional
        The model; default ``"quarter"``.
    parameter : str, optional
        ``section.key`` of a positive numeric parameter; default the flywheel inertia.
    parameters : ParameterSet, optional
        The starting parameters; default the paper's.
    span : float, optional
        The bracket is the current value divided and multiplied by this; default 100.
    tolerance_hz : float, optional
        Largest accepted distance of the reached peak from the target [Hz] (at least
        1e-3 Hz); default 1e-6.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    InputError
        If the target is not a finite positive frequency below 25 Hz, or no value in the
        bracket reaches it.
    """
    if not math.isfinite(target_peak_hz) or not 0 < target_peak_hz < 25.0:
        raise InputError(f"target_peak_hz = {target_peak_hz!r}: must lie in (0, 25) Hz")
    params = parameters if parameters is not None else ParameterSet()
    section, key = split_dotted(parameter)
    initial = params.get(parameter)
    if not isinstance(initial, (int, float)) or initial <= 0:
        raise InputError(f"parameter {parameter} = {initial!r}: calibration needs a positive "
                         f"numeric parameter")
    fmax = 25.0

    def with_value(log_value: float) -> ParameterSet:
        return params.updated({section: {key: float(np.exp(log_value))}})

    def residual(log_value: float) -> float:
        return main_peak_hz(model_name, with_value(log_value), fmax) - target_peak_hz

    lo, hi = math.log(initial / span), math.log(initial * span)
    r_lo, r_hi = residual(lo), residual(hi)
    if r_lo * r_hi > 0:
        raise InputError(
            f"target_peak_hz = {target_peak_hz!r}: {parameter} in [{initial / span:.4g}, "
            f"{initial * span:.4g}] moves the {model_name} model's main peak only between "
            f"{r_lo + target_peak_hz:.4g} and {r_hi + target_peak_hz:.4g} Hz")
    log_value = brentq(residual, lo, hi, xtol=1e-12, rtol=1e-12)
    solved = with_value(log_value)
    achieved = main_peak_hz(model_name, solved, fmax)
    if abs(achieved - target_peak_hz) > max(tolerance_hz, 1e-3):
        raise InputError(
            f"target_peak_hz = {target_peak_hz!r}: the main peak jumps between modes near "
            f"{parameter} = {math.exp(log_value):.6g}; closest reached {achieved:.6g} Hz")
    return CalibrationResult(parameter, float(math.exp(log_value)), float(initial),
                             float(target_peak_hz), float(achieved), model_name, solved)

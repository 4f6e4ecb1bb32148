"""Calibration: solve for one parameter that puts a model's main power peak at a target.

The flywheel inertia J_FW is missing from the paper's Table 2; the notes' default
6.8e-3 kg m^2 is what puts the quarter model's main power-transmissibility peak at the
8.6 Hz the paper reports, and :func:`calibrate_peak` recovers it.

The main peak is not a monotonic, nor even a continuous, function of a parameter: as a
stiffness grows, the wheel-hop peak rises in frequency and can lose its place as the highest
peak to the body mode, so the main peak jumps between modes. The search therefore samples
the parameter's whole range, subdivides wherever the peak moves by more than
:data:`RESOLUTION_HZ` between neighbouring samples (down to :data:`JUMP_WIDTH` on the log
scale, where a remaining step is a jump between modes), and solves in every stretch that
crosses the target; a crossing at a jump is not a solution.

The range searched never leaves the parameter's documented valid range
(:mod:`regensus.parameters.ranges`): the bracket value / span to value x span is clipped
to it, so no value the rest of the package would refuse is tried or returned. A target the
clipped range does not reach is refused, and when the peak is nearest the target at an end
of the valid range the message says that reaching it would need a value outside the range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from regensus import checks
from regensus.errors import InputError, RegensusError
from regensus.solvers.frequency import main_power_peak
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet, split_dotted
from regensus.parameters.ranges import VALID_RANGES, ValidRange

__all__ = ["CalibrationResult", "PeakJump", "main_peak_hz", "calibrate_peak"]

#: Largest move of the main peak between neighbouring samples without subdividing [Hz].
RESOLUTION_HZ = 0.2
#: Width on the natural-log scale of the parameter below which a step is a jump.
JUMP_WIDTH = 1e-6
#: A parameter whose range moves the main peak by less than this does not move it [Hz].
NO_MOVE_HZ = 1e-3
#: Largest distance of the reached peak from the target that counts as solved [Hz].
ACCEPT_HZ = 1e-3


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
    solutions : tuple of float
        Every value in the searched range that puts the main peak at the target, ascending
        (`value` is the one nearest `initial_value` on the log scale); default ``()``.
    jumps : tuple of PeakJump
        Where the main peak jumps between modes in the searched range; default ``()``.
    """

    parameter: str
    value: float
    initial_value: float
    target_peak_hz: float
    achieved_peak_hz: float
    model_name: str
    parameters: ParameterSet
    solutions: tuple = ()
    jumps: tuple = ()

    @property
    def other_solutions(self) -> tuple:
        """The solutions other than `value`, ascending."""
        return tuple(v for v in self.solutions if v != self.value)


@dataclass(frozen=True)
class PeakJump:
    """A value of the parameter where the main peak jumps from one mode to another.

    Parameters
    ----------
    value : float
        Where (in the parameter's unit).
    below_hz, above_hz : float
        The main peak just below and just above that value [Hz].
    """

    value: float
    below_hz: float
    above_hz: float


def main_peak_hz(model_name: str, parameters: ParameterSet, fmax_hz: float = 25.0,
                 points: int = 201) -> float:
    """Frequency of the highest peak of the total power transmissibility [Hz].

    Located on a grid and around every resonance of the model
    (:func:`regensus.solvers.frequency.main_power_peak`), so `points` does not decide it.

    Parameters
    ----------
    model_name : str
        ``quarter``, ``half`` or ``full``.
    parameters : ParameterSet
        Vehicle and harvester.
    fmax_hz : float, optional
        Top of the frequency band searched [Hz]; default 25.
    points : int, optional
        Points of the grid added to the resonance samples; default 201.

    Returns
    -------
    float
    """
    model = build_model(model_name, parameters)
    return main_power_peak(model, 0.0, fmax_hz, points).frequency_hz


def _value_in_words(value, parameter: str, vehicle) -> str:
    """A parameter's value as a message says it: an unset COG distance (None) in words."""
    if value is not None:
        return checks.format_value(value)
    # Only the COG distances may be unset (VehicleParameters: None is the midpoint).
    if parameter.endswith("cog_to_left_track_m"):
        return f"not set: the COG distance defaults to half the track, {vehicle.left_distance_m:g} m"
    return (f"not set: the COG distance defaults to half the wheelbase, "
            f"{vehicle.front_distance_m:g} m")


def calibrate_peak(target_peak_hz: float, model_name: str = "quarter",
                   parameter: str = "harvester.flywheel_inertia_kg_m2",
                   parameters: ParameterSet | None = None, span: float = 100.0,
                   tolerance_hz: float = 1e-6, samples: int = 73) -> CalibrationResult:
    """Solve for `parameter` so that the main power peak of `model_name` is at the target.

    The range [value / span, value * span] around the current value is sampled on a
    logarithmic scale and refined where the main peak moves fast; every stretch where the
    peak crosses the target continuously is solved by Brent's method (a crossing at a jump
    of the main peak between modes is not a solution). Of all the solutions, the one nearest
    the current value (on the log scale) is returned; the others are in ``solutions``.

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
        The range searched is the current value divided and multiplied by this (> 1);
        default 100.
    tolerance_hz : float, optional
        Largest accepted distance of the reached peak from the target [Hz] (at least
        1e-3 Hz); default 1e-6.
    samples : int, optional
        Samples of the range before refinement (>= 3); default 73.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    InputError
        If the target is not a finite positive frequency below 25 Hz, the parameter does
        not move the main peak, or no value in the range puts the peak at the target.
    """
    target_peak_hz = checks.in_interval("target_peak_hz", target_peak_hz, 0.0, 25.0,
                                        closed="neither", unit="Hz")
    span = checks.finite("span", span)
    if span <= 1:
        raise checks.invalid("span", span, "must be a finite number > 1")
    samples = checks.integer("samples", samples, minimum=3, maximum=10_000)
    params = parameters if parameters is not None else ParameterSet()
    initial = params.get(parameter)
    if not isinstance(initial, (int, float)) or isinstance(initial, bool) or not initial > 0:
        raise checks.invalid("parameter", parameter,
                             f"must have a number > 0 as its value, the start of the log-scale "
                             f"search (it is {_value_in_words(initial, parameter, params.vehicle)}; give "
                             f"one with --set {parameter}=VALUE)")
    search = _PeakSearch(model_name, parameter, params, float(target_peak_hz),
                         max(tolerance_hz, ACCEPT_HZ))
    low, high = search.bracket(float(initial), span)
    search.explore(np.linspace(math.log(low), math.log(high), samples))
    if not search.solutions:
        raise search.failure()
    log_initial = math.log(initial)
    chosen = min(search.solutions, key=lambda x: (abs(x - log_initial), x))
    solved = search.with_value(chosen)
    return CalibrationResult(
        parameter, search.value_of(chosen), float(initial), float(target_peak_hz),
        float(search.peak(chosen)), model_name, solved,
        solutions=tuple(sorted(search.value_of(x) for x in search.solutions)),
        jumps=tuple(search.jumps))


class _PeakSearch:
    """The main peak as a function of the log of one parameter, explored for the target."""

    def __init__(self, model_name, parameter, params, target_hz, accept_hz):
        self.model_name, self.parameter, self.params = model_name, parameter, params
        self.section, self.key = split_dotted(parameter)
        self.target, self.accept = target_hz, accept_hz
        self.solutions: list[float] = []
        self.jumps: list[PeakJump] = []
        self.stretches: list[tuple[float, float]] = []  # (lowest, highest) peak per stretch
        self.peaks: list[float] = []
        self.valid: list[float] = []  # log values that gave a peak
        self.limits: ValidRange | None = VALID_RANGES.get(parameter)
        self.clipped = (False, False)  # (low end, high end) stopped by the valid range
        self.ends: tuple[float, float] | None = None  # the bracket searched
        self.refusal = ""  # why the last value refused was refused

    def bracket(self, initial: float, span: float) -> tuple[float, float]:
        """[initial / span, initial x span], clipped to the parameter's valid range."""
        low, high = initial / span, initial * span
        limits = self.limits
        if limits is not None:  # none for the COG distances (bounded by wheelbase and track)
            # A range starting at 0 (a damping) cannot end a log scale: keep value / span.
            floor = math.nextafter(limits.low, math.inf) if limits.low_open else limits.low
            self.clipped = (floor > 0 and low < floor, high > limits.high)
            low, high = (floor if self.clipped[0] else low), min(high, limits.high)
        self.ends = (low, high)
        return low, high

    def value_of(self, log_value: float) -> float:
        """The parameter's value at `log_value`; exp(log(end)) rounds, so the ends are exact."""
        value = float(np.exp(log_value))
        if self.ends is not None:
            low, high = self.ends
            if value <= low * (1 + 1e-12):
                return low
            if value >= high * (1 - 1e-12):
                return high
        return value

    def with_value(self, log_value: float) -> ParameterSet:
        return self.params.updated({self.section: {self.key: self.value_of(log_value)}})

    def peak(self, log_value: float) -> float:
        """The main peak [Hz], NaN where the value gives no valid model or no peak."""
        try:
            value = main_peak_hz(self.model_name, self.with_value(log_value))
        except RegensusError as error:  # an ill-conditioned model, or no peak below 25 Hz
            self.refusal = str(error)
            return math.nan
        self.peaks.append(value)
        self.valid.append(log_value)
        return value

    def explore(self, xs: np.ndarray) -> None:
        ps = [self.peak(float(x)) for x in xs]
        finite = [p for p in ps if math.isfinite(p)]
        if not finite:
            raise checks.invalid("parameter", self.parameter,
                                 f"must give a valid {self.model_name} model with a power peak "
                                 f"below 25 Hz somewhere from {math.exp(xs[0]):.4g} to "
                                 f"{math.exp(xs[-1]):.4g}{self.unit()} (no value there does)")
        if max(finite) - min(finite) < NO_MOVE_HZ:
            lo, hi = self.searched()
            raise checks.invalid(
                "parameter", self.parameter,
                f"must be a parameter that moves the peak; it does not move the "
                f"{self.model_name} model's main peak (it stays at {finite[0]:.4g} Hz for "
                f"every value from {lo:.4g} to {hi:.4g}{self.unit()})")
        low = high = None
        for a, b, pa, pb in zip(xs[:-1], xs[1:], ps[:-1], ps[1:]):
            if not (math.isfinite(pa) and math.isfinite(pb)):
                low, high = self._close_stretch(low, high)
                continue
            low, high = self._interval(float(a), float(b), pa, pb, low, high)
        self._close_stretch(low, high)

    def _close_stretch(self, low, high):
        if low is not None:
            self.stretches.append((low, high))
        return None, None

    def _interval(self, a, b, pa, pb, low, high):
        """Explore [a, b] (log values) depth first; returns the open stretch's peak range."""
        stack = [(a, b, pa, pb)]
        while stack:
            a, b, pa, pb = stack.pop()
            if abs(pb - pa) > RESOLUTION_HZ and b - a > JUMP_WIDTH:
                m = 0.5 * (a + b)
                pm = self.peak(m)
                if math.isfinite(pm):
                    stack.extend([(m, b, pm, pb), (a, m, pa, pm)])  # left half explored first
                continue
            low = pa if low is None else min(low, pa)
            high = pa if high is None else max(high, pa)
            if abs(pb - pa) > RESOLUTION_HZ:
                # A step that stays at any width: the main peak changes mode here.
                self.jumps.append(PeakJump(float(math.exp(a)), pa, pb))
                self.stretches.append((low, high))
                low = high = pb
                continue
            low, high = min(low, pb), max(high, pb)
            if (pa - self.target) * (pb - self.target) <= 0:
                self._solve(a, b, pa)
        return low, high

    def _solve(self, a: float, b: float, pa: float) -> None:
        if pa == self.target:
            x = a
        else:
            x = brentq(lambda v: self.peak(v) - self.target, a, b, xtol=1e-10, rtol=1e-10)
        if abs(self.peak(x) - self.target) > self.accept:
            # A crossing at a step the subdivision could not tell from a jump.
            self.jumps.append(PeakJump(float(math.exp(x)), self.peak(a), self.peak(b)))
        elif not self.solutions or abs(x - self.solutions[-1]) > 1e-7:
            self.solutions.append(x)

    def searched(self) -> tuple[float, float]:
        """The lowest and highest value that gave a peak (in the parameter's unit)."""
        return math.exp(min(self.valid)), math.exp(max(self.valid))

    def unit(self) -> str:
        """The parameter's unit after a space ("" when it has none)."""
        return f" {self.limits.unit}" if self.limits is not None and self.limits.unit else ""

    def beyond(self) -> str:
        """What lies past each end of the search where the peak still moves towards the target."""
        pairs = sorted(zip(self.valid, self.peaks))
        if len(pairs) < 2:
            return ""
        notes = []
        for (x_end, p_end), (_, p_next), at_high in ((pairs[0], pairs[1], False),
                                                     (pairs[-1], pairs[-2], True)):
            if (p_end - p_next) * (self.target - p_end) > 0:  # still moving towards it
                notes.append(self._past_end(math.exp(x_end), p_end, at_high))
        return "".join(notes)

    def _past_end(self, value: float, peak_hz: float, at_high: bool) -> str:
        """Why the search stops at `value`, where the peak (`peak_hz`) moves towards the target."""
        side = "above" if at_high else "below"
        where = f"; at {value:.4g}{self.unit()}"
        moving = f"the peak ({peak_hz:.4g} Hz) still moves towards the target"
        bracket_end = self.ends[1 if at_high else 0] if self.ends is not None else value
        if abs(math.log(value / bracket_end)) > 1e-9:
            return f"{where} {moving}, but values {side} give no valid model ({self.refusal})"
        limits = self.limits
        if limits is not None and self.clipped[1 if at_high else 0]:
            return (f"{where}, the end of the valid range ({limits.reason}), {moving}: a value "
                    f"{side} it might reach the target but is outside the parameter's valid range")
        return (f"{where}, the end of the search (the value {'x' if at_high else '/'} 100), "
                f"{moving}: to search beyond it, start from another value with "
                f"--set {self.parameter}=VALUE")

    def failure(self) -> InputError:
        """The error when no value reaches the target: what the range reaches instead."""
        lo, hi = self.searched()
        where = (f"must be a peak {self.parameter} can reach; in [{lo:.4g}, {hi:.4g}]"
                 f"{self.unit()} it moves the {self.model_name} model's main peak only between "
                 f"{min(self.peaks):.4g} and {max(self.peaks):.4g} Hz")
        if min(self.peaks) < self.target < max(self.peaks):
            reached = ", ".join(f"{a:.4g} to {b:.4g}" for a, b in self.stretches)
            where += f", and never at the target: it reaches {reached} Hz"
        if self.jumps and min(self.peaks) < self.target < max(self.peaks):
            jumps = "; ".join(f"from {j.below_hz:.4g} to {j.above_hz:.4g} Hz at {j.value:.4g}"
                              for j in self.jumps)
            where += f" and jumps between modes {jumps}"
        return checks.invalid("target_peak_hz", self.target, where + self.beyond())

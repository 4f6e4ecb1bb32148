"""Figures of merit beside the harvested power: comfort, road holding, working space, energy flow.

Computed exactly (no simulation) for every model, from the road's PSD at a constant speed
(:func:`expected_merit`, :func:`expected_merit_grid`) or from a harmonic response
(:func:`harmonic_merit`, :func:`sine_road_merit`). Each figure is a second moment of the
model's outputs (:mod:`regensus.model.outputs`) or powers (:mod:`regensus.model.energy`),
computed by :mod:`regensus.solvers.spectral_moments`: on a random road the integral of
``Re(W G W^H)`` over the band, with the wheel inputs' cross spectrum G of
:func:`regensus.solvers.stochastic.wheel_input_cross_spectrum` and Simpson's rule on the
same log-spaced grid as :func:`regensus.solvers.stochastic.expected_power` (so the
harvested power is its total to rounding), the ISO 2631-1 Wk weighting ``|Wk(f)|^2`` in the
integrand for the weighted values; on a harmonic response the mean over a period. The
variances scale exactly with the road's Gd(n0), so :func:`expected_merit_grid` integrates
once per speed for every road class.

Distributions: on a random road every output is Gaussian with zero mean, so the lift-off
probability is ``Phi(-F_static / sigma_F)`` and the stroke exceedance
``2 Phi(-s_max / sigma_s)``; for a harmonic response an output is ``a cos(w t + p)``
(``a = sqrt(2) RMS``), the fraction of the period with ``F < -F_static`` is
``arccos(F_static / a) / pi`` and with ``|s| > s_max`` is ``2 arccos(s_max / a) / pi``
(0 when the amplitude does not reach the level).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from threadpoolctl import ThreadpoolController

from regensus import checks
from regensus.errors import InputError
from regensus.excitation.iso8608 import ROAD_CLASSES, RoadSpectrum, road_class_letter
from regensus.excitation.speed import check_speed
from regensus.excitation.wheel_inputs import harmonic_wheel_inputs
from regensus.model.assembly import SuspensionModel
from regensus.model.outputs import check_body_point, merit_output_rows, static_corner_loads_n
from regensus.solvers.frequency import MAX_FREQUENCY_HZ, harmonic_response
from regensus.solvers.spectral_moments import (InputColumns, MomentPlan, Moments, column_moments,
                                               cross_spectrum_factors, input_columns, moment_plan,
                                               second_moments, simpson_weights)
from regensus.solvers.stochastic import WheelGeometry, spatial_grid
from regensus.solvers.weighting import comfort_band, weighting

__all__ = [
    "Comfort",
    "RoadHolding",
    "WorkingSpace",
    "EnergyFlow",
    "FiguresOfMerit",
    "FLAT_NAMES",
    "DEFAULT_MAX_STROKE_M",
    "expected_merit",
    "expected_merit_grid",
    "harmonic_merit",
    "sine_road_merit",
    "output_amplitudes",
]

#: Allowed stroke either side of static equilibrium by default [m].
DEFAULT_MAX_STROKE_M = 0.1

#: The keys of :meth:`FiguresOfMerit.flat`, in order.
FLAT_NAMES = (
    "harvested_power_w", "road_input_power_w", "dissipated_power_w", "harvest_efficiency",
    "body_acceleration_rms_m_per_s2", "weighted_acceleration_rms_m_per_s2",
    "pitch_acceleration_rms_rad_per_s2", "roll_acceleration_rms_rad_per_s2",
    "tyre_force_rms_max_n", "tyre_load_ratio_max", "lift_off_probability_max",
    "stroke_rms_max_m", "stroke_exceedance_max",
)

@dataclass(frozen=True)
class Comfort:
    """Ride comfort: vertical body acceleration, ISO 2631-1 Wk-weighted, and body rotations.

    Attributes
    ----------
    body_acceleration_rms_m_per_s2 : float
        RMS vertical acceleration of the body at the COG [m/s^2].
    weighted_acceleration_rms_m_per_s2 : float
        Its Wk-weighted RMS a_w [m/s^2].
    comfort_band : str
        ISO 2631-1 Annex C's band of that a_w (:func:`regensus.solvers.weighting.comfort_band`).
    pitch_acceleration_rms_rad_per_s2 : float or None
        RMS pitch angular acceleration [rad/s^2] (half, full; None for the quarter model).
    roll_acceleration_rms_rad_per_s2 : float or None
        RMS roll angular acceleration [rad/s^2] (full; None otherwise).
    seat_m : tuple of float or None
        The seat point ``(x, y)`` forward and left of the COG [m], when one was given.
    seat_weighted_acceleration_rms_m_per_s2 : float or None
        Wk-weighted RMS vertical acceleration at the seat [m/s^2].
    seat_comfort_band : str or None
        Annex C's band of that value.
    vibration_dose_value_m_per_s1_75, seat_vibration_dose_value_m_per_s1_75 : float or None
        Simulated runs only: ``(int a_w^4 dt)^(1/4)`` over the averaging window [m/s^1.75],
        at the COG and at the seat (None otherwise).
    crest_factor, seat_crest_factor : float or None
        Simulated runs only: ``max |a_w| / RMS(a_w)`` over the window [-] (0 for a_w = 0).
    """

    body_acceleration_rms_m_per_s2: float
    weighted_acceleration_rms_m_per_s2: float
    comfort_band: str
    pitch_acceleration_rms_rad_per_s2: float | None
    roll_acceleration_rms_rad_per_s2: float | None
    seat_m: tuple | None
    seat_weighted_acceleration_rms_m_per_s2: float | None
    seat_comfort_band: str | None
    vibration_dose_value_m_per_s1_75: float | None = None
    crest_factor: float | None = None
    seat_vibration_dose_value_m_per_s1_75: float | None = None
    seat_crest_factor: float | None = None


@dataclass(frozen=True)
class RoadHolding:
    """Road holding per corner (dicts keyed by corner name).

    Attributes
    ----------
    static_load_n : dict of str to float
        Static tyre load [N] (:func:`regensus.model.outputs.static_corner_loads_n`).
    tyre_force_rms_n : dict of str to float
        RMS dynamic tyre force [N].
    tyre_load_ratio : dict of str to float
        RMS dynamic tyre force over the static load [-].
    lift_off_probability : dict of str to float
        Fraction of time the tyre force is below zero (dynamic force < -static load) [-]:
        Gaussian on a random road, exact for a harmonic response.
    """

    static_load_n: dict
    tyre_force_rms_n: dict
    tyre_load_ratio: dict
    lift_off_probability: dict


@dataclass(frozen=True)
class WorkingSpace:
    """Suspension working space per corner (dicts keyed by corner name).

    Attributes
    ----------
    max_stroke_m : float
        Allowed stroke either side of static equilibrium [m].
    stroke_rms_m : dict of str to float
        RMS stroke [m] (positive in compression; RMS and exceedance do not depend on the sign).
    stroke_exceedance : dict of str to float
        Fraction of time ``|stroke| > max_stroke_m`` [-]: Gaussian on a random road, exact
        for a harmonic response.
    """

    max_stroke_m: float
    stroke_rms_m: dict
    stroke_exceedance: dict


@dataclass(frozen=True)
class EnergyFlow:
    """Mean powers [W]: what the road puts in, and where it goes.

    ``road_input_w`` equals :attr:`dissipated_w` to rounding (the stored energy does not
    grow in a steady state).

    Attributes
    ----------
    road_input_w : float
        Power the road puts in through the tyres.
    tyre_damping_w, shock_damping_w, loss_damping_w : float
        Dissipated in the tyre dampers c_t, the shock dampers c_s and the loss damping c_L.
    coil_w : float
        Dissipated in the coils' resistance R.
    harvested_w : float
        Harvested in the loads R_e, all RSAs.
    harvested_per_rsa_w : dict of str to float
        Harvested per RSA, by corner name.
    stored_change_w : float
        Change of the stored energy over the averaging window divided by its length [W]: 0
        in a steady state; a simulated run's ``road_input_w = dissipated_w + stored_change_w``.
    """

    road_input_w: float
    tyre_damping_w: float
    shock_damping_w: float
    loss_damping_w: float
    coil_w: float
    harvested_w: float
    harvested_per_rsa_w: dict
    stored_change_w: float = 0.0

    @property
    def dissipated_w(self) -> float:
        """All the power leaving the motion [W]: the four losses plus the harvested power."""
        return (self.tyre_damping_w + self.shock_damping_w + self.loss_damping_w + self.coil_w
                + self.harvested_w)

    @property
    def efficiency(self) -> float:
        """Harvested over :attr:`dissipated_w` [-]; 0 when nothing is dissipated."""
        total = self.dissipated_w
        return self.harvested_w / total if total > 0 else 0.0


@dataclass(frozen=True)
class FiguresOfMerit:
    """Every figure of merit of one model in one steady case.

    Attributes
    ----------
    model_name : str
        The model.
    kind : {"random", "harmonic", "simulated"}
        Expected values on a random road (Gaussian probabilities), the exact means over a
        period of a harmonic response, or the statistics of one simulated run's averaging
        window (counted fractions; :mod:`regensus.solvers.simulated_merit`).
    speed_m_per_s : float or None
        The constant speed [m/s] (None for a harmonic excitation given by frequency and for
        a simulated run, whose caller knows its drive).
    frequency_hz : float or None
        The excitation frequency of a harmonic response [Hz] (None otherwise).
    comfort : Comfort
    road_holding : RoadHolding
    working_space : WorkingSpace
    energy_flow : EnergyFlow
    """

    model_name: str
    kind: str
    speed_m_per_s: float | None
    frequency_hz: float | None
    comfort: Comfort
    road_holding: RoadHolding
    working_space: WorkingSpace
    energy_flow: EnergyFlow

    def flat(self) -> dict:
        """The headline figures under flat names (:data:`FLAT_NAMES`), worst corner for the
        per-corner ones.

        Returns
        -------
        dict of str to float or None
            Powers [W], efficiency [-], accelerations [m/s^2, rad/s^2], tyre force [N], ratios
            and probabilities [-], stroke [m]; pitch (roll) is None for a model without it.
        """
        comfort, holding, space, flow = (self.comfort, self.road_holding, self.working_space,
                                         self.energy_flow)
        return {
            "harvested_power_w": flow.harvested_w,
            "road_input_power_w": flow.road_input_w,
            "dissipated_power_w": flow.dissipated_w,
            "harvest_efficiency": flow.efficiency,
            "body_acceleration_rms_m_per_s2": comfort.body_acceleration_rms_m_per_s2,
            "weighted_acceleration_rms_m_per_s2": comfort.weighted_acceleration_rms_m_per_s2,
            "pitch_acceleration_rms_rad_per_s2": comfort.pitch_acceleration_rms_rad_per_s2,
            "roll_acceleration_rms_rad_per_s2": comfort.roll_acceleration_rms_rad_per_s2,
            "tyre_force_rms_max_n": max(holding.tyre_force_rms_n.values()),
            "tyre_load_ratio_max": max(holding.tyre_load_ratio.values()),
            "lift_off_probability_max": max(holding.lift_off_probability.values()),
            "stroke_rms_max_m": max(space.stroke_rms_m.values()),
            "stroke_exceedance_max": max(space.stroke_exceedance.values()),
        }


# --- what to compute for a model ---------------------------------------------------------


@dataclass(frozen=True)
class _Setup:
    """A model's moment plan and what turns its moments into figures, built once."""

    plan: MomentPlan
    static_load_n: dict
    seat_m: tuple | None
    max_stroke_m: float


_WEIGHTED = ("body_acceleration_m_per_s2", "seat_acceleration_m_per_s2")


def _setup(model: SuspensionModel, seat_m, max_stroke_m) -> _Setup:
    smax = checks.positive("max_stroke_m", max_stroke_m, unit="m")
    outputs = merit_output_rows(model, seat_m)
    seat = None if seat_m is None else check_body_point(model, seat_m)
    weighted = [name for name in _WEIGHTED if name in outputs.names]
    return _Setup(moment_plan(model, outputs, weighted), static_corner_loads_n(model), seat, smax)


# --- from moments to figures --------------------------------------------------------------


def _below_fraction(level: float, rms: float, kind: str) -> float:
    """Fraction of time a zero-mean output is below -level (level >= 0)."""
    if rms <= 0:
        return 0.0
    if kind == "random":
        return 0.5 * math.erfc(level / (rms * math.sqrt(2.0)))
    amplitude = math.sqrt(2.0) * rms
    return math.acos(level / amplitude) / math.pi if amplitude > level else 0.0


def _rms(value: float) -> float:
    return math.sqrt(max(float(value), 0.0))  # a mean square of 0 may round to -1e-30


def _figures(setup: _Setup, moments: Moments, scale: float, kind: str, speed, frequency,
             check_name: str, check_value) -> FiguresOfMerit:
    plan = setup.plan
    model = plan.model
    values = {n: _rms(moments.mean_square[i] * scale) for i, n in enumerate(plan.names)}
    weighted = [_rms(w * scale) for w in moments.weighted]
    # Each is the mean of a dissipation (or, for the road's input, of their sum in the steady
    # state): >= 0 exactly, so a negative value is rounding (-1.7e-24 W at a crawl).
    powers = {n: max(0.0, p * scale) for n, p in moments.powers.items()}
    numbers = list(values.values()) + weighted + list(powers.values())
    if not all(math.isfinite(v) for v in numbers):
        raise checks.invalid(check_name, check_value, "must keep the figures of merit finite "
                             "(they are not: the excitation is out of range)")
    comfort = Comfort(
        values["body_acceleration_m_per_s2"], weighted[0], comfort_band(weighted[0]),
        values.get("pitch_acceleration_rad_per_s2"), values.get("roll_acceleration_rad_per_s2"),
        setup.seat_m, weighted[1] if setup.seat_m is not None else None,
        comfort_band(weighted[1]) if setup.seat_m is not None else None)
    corners = model.corner_names
    force = {c: values[f"tyre_force_{c}_n"] for c in corners}
    static = setup.static_load_n
    holding = RoadHolding(dict(static), force, {c: force[c] / static[c] for c in corners},
                          {c: _below_fraction(static[c], force[c], kind) for c in corners})
    stroke = {c: values[f"stroke_{c}_m"] for c in corners}
    space = WorkingSpace(setup.max_stroke_m, stroke,
                         {c: 2.0 * _below_fraction(setup.max_stroke_m, stroke[c], kind)
                          for c in corners})
    harvested = {c: powers[f"harvested_{c}"] for c in corners}
    flow = EnergyFlow(powers["road_input"], powers["tyre_damping"], powers["shock_damping"],
                      powers["loss_damping"], powers["coil_resistance"],
                      float(sum(harvested.values())), harvested)
    return FiguresOfMerit(model.name, kind, speed, frequency, comfort, holding, space, flow)


# --- random roads ---------------------------------------------------------------------------


# Caches for design sweeps: the wheel inputs and the weighting on the grid depend on the road,
# the grid and the wheels' geometry only, not on the harvester, masses or springs. Keyed on
# every value they are computed from (frozen dataclasses, compared exactly); bounded; only
# read (input_columns makes its own read-only arrays).
@functools.lru_cache(maxsize=16)
def _unit_speed_inputs(geometry: WheelGeometry, spectrum: RoadSpectrum, points: int) -> tuple:
    """The grid n, its Simpson weights and the factors ``L`` of the wheel inputs' cross
    spectrum at 1 m/s on it.

    At speed v the temporal cross spectrum at f = v n is this one over v, and df = v dn:
    the integrand over n is the same at every speed, so it is factored once.
    """
    n = spatial_grid(spectrum, points)
    factors = cross_spectrum_factors(geometry.cross_spectrum(spectrum, 1.0, n))
    return n, simpson_weights(n), factors


@functools.lru_cache(maxsize=8)
def _speed_columns(geometry: WheelGeometry, spectrum: RoadSpectrum, points: int,
                   v: float) -> InputColumns:
    """The input columns at speed v: ``f = v n``, the inputs' factors, Simpson's weights
    and ``|Wk(f)|^2`` (about 1 MB each: a few speeds kept)."""
    n, n_weights, inputs = _unit_speed_inputs(geometry, spectrum, points)
    f = v * n
    with np.errstate(over="ignore", invalid="ignore"):  # out-of-range speeds: checked later
        return input_columns(f, inputs, n_weights, weighting("Wk").magnitude(f) ** 2)


@functools.cache
def _blas_controller() -> ThreadpoolController:
    # Finding the BLAS libraries costs about a millisecond: once per process (they are all
    # loaded by then: numpy's and scipy's, imported above).
    return ThreadpoolController()


def _check_road(n_tracks, points) -> int:
    if n_tracks not in (1, 2) or isinstance(n_tracks, bool):
        raise checks.invalid("n_tracks", n_tracks, "must be 1 or 2")
    return checks.integer("points", points, minimum=3)


def _zero_moments(plan: MomentPlan) -> Moments:
    return Moments(np.zeros(len(plan.names)), np.zeros(len(plan.weighted)),
                    {name: 0.0 for name in plan.terms})


def expected_merit(model: SuspensionModel, spectrum: RoadSpectrum, speed_m_per_s: float,
                   n_tracks: int = 1, track_width_m: float | None = None, seat_m=None,
                   max_stroke_m: float = DEFAULT_MAX_STROKE_M, points: int = 4001) -> FiguresOfMerit:
    """Expected figures of merit on a random road at a constant speed, from the PSD.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    spectrum : RoadSpectrum
        The road's displacement PSD and band.
    speed_m_per_s : float
        Constant speed [m/s], in [0, 150] (0: the car stands still, every figure is 0).
    n_tracks : {1, 2}
        1 (default): left and right tracks identical; 2: correlated by the isotropic
        coherency over `track_width_m` (as :func:`regensus.solvers.stochastic.expected_power`).
    track_width_m : float, optional
        Separation of the tracks [m]; default the vehicle's track width.
    seat_m : sequence of two float, optional
        A seat ``(x, y)`` on the body, metres forward and left of the COG, for its
        Wk-weighted acceleration; default none.
    max_stroke_m : float
        Allowed stroke either side of static equilibrium [m], > 0; default 0.1.
    points : int
        Integration points over the band (log-spaced, Simpson's rule); default 4001, as
        ``expected_power``.

    Returns
    -------
    FiguresOfMerit
        ``kind = "random"``.

    Raises
    ------
    InputError
        If an argument breaks its rule (one line).
    """
    v = check_speed("speed_m_per_s", speed_m_per_s)
    return expected_merit_grid(model, spectrum, [v], None, n_tracks, track_width_m, seat_m,
                               max_stroke_m, points)[None][0]


def expected_merit_grid(model: SuspensionModel, spectrum: RoadSpectrum, speeds_m_per_s,
                        road_classes=tuple(ROAD_CLASSES), n_tracks: int = 1,
                        track_width_m: float | None = None, seat_m=None,
                        max_stroke_m: float = DEFAULT_MAX_STROKE_M, points: int = 4001) -> dict:
    """Expected figures of merit at several speeds on several ISO 8608 road classes.

    Integrated once per speed on `spectrum`; each class follows exactly, every variance and
    mean power scaling with the class's Gd(n0) (an RMS with its square root).

    Parameters
    ----------
    model : SuspensionModel
        The model.
    spectrum : RoadSpectrum
        The band and waviness of the road (its Gd(n0) is replaced by each class's; the
        spectrum must then be referenced at n0 = 0.1 cycle/m).
    speeds_m_per_s : array_like
        Constant speeds [m/s], each in [0, 150].
    road_classes : sequence of str or None
        ISO 8608 class letters (case-insensitive); default all, A to H. None: `spectrum`
        itself, keyed None.
    n_tracks, track_width_m, seat_m, max_stroke_m, points
        As in :func:`expected_merit`.

    Returns
    -------
    dict
        Class letter (or None) to a tuple of :class:`FiguresOfMerit`, one per speed.
    """
    points = _check_road(n_tracks, points)
    speeds = [check_speed(f"speeds_m_per_s[{k}]", v) for k, v in
              enumerate(np.atleast_1d(np.asarray(speeds_m_per_s, dtype=object)))]
    if road_classes is None:
        factors = {None: 1.0}
    else:
        letters = dict.fromkeys(road_class_letter(c, error=InputError) for c in road_classes)
        factors = {c: spectrum.scaled_to(c).gd_n0_m3 / spectrum.gd_n0_m3 for c in letters}
    setup = _setup(model, seat_m, max_stroke_m)
    geometry = WheelGeometry.of(model, n_tracks, track_width_m)
    out = {c: [] for c in factors}
    # One BLAS thread: the products here are small, and a threaded BLAS on them is several
    # times slower on a busy machine.
    with _blas_controller().limit(limits=1), np.errstate(over="ignore", invalid="ignore"):
        for v in speeds:  # out-of-range speeds: checked in _figures
            moments = (_zero_moments(setup.plan) if v == 0 else
                       column_moments(setup.plan, _speed_columns(geometry, spectrum, points, v)))
            for c, factor in factors.items():
                out[c].append(_figures(setup, moments, factor, "random", v, None,
                                       "speed_m_per_s", v))
    return {c: tuple(figures) for c, figures in out.items()}


# --- harmonic responses ---------------------------------------------------------------------


def harmonic_merit(model: SuspensionModel, frequency_hz: float, wheel_amplitudes_m, seat_m=None,
                   max_stroke_m: float = DEFAULT_MAX_STROKE_M) -> FiguresOfMerit:
    """Figures of merit of the steady harmonic response at one frequency, exactly.

    Means over a period; the lift-off and exceedance fractions are the exact fractions of
    the period (see the module docstring).

    Parameters
    ----------
    model : SuspensionModel
        The model.
    frequency_hz : float
        Excitation frequency [Hz], > 0 (a steady sine) and at most 1e12.
    wheel_amplitudes_m : str, dict, or array_like
        As :func:`regensus.solvers.frequency.harmonic_response`: a wheel name (1 m under
        it), a dict of wheel name to complex amplitude [m], or one complex amplitude per wheel.
    seat_m : sequence of two float, optional
        A seat ``(x, y)`` on the body [m], as in :func:`expected_merit`; default none.
    max_stroke_m : float
        Allowed stroke either side of static equilibrium [m], > 0; default 0.1.

    Returns
    -------
    FiguresOfMerit
        ``kind = "harmonic"``, ``speed_m_per_s = None``.
    """
    return _harmonic(model, frequency_hz, wheel_amplitudes_m, seat_m, max_stroke_m, None)


def _harmonic(model, frequency_hz, wheel_amplitudes_m, seat_m, max_stroke_m, speed) -> FiguresOfMerit:
    f = checks.in_interval("frequency_hz", frequency_hz, 0.0, MAX_FREQUENCY_HZ, closed="right",
                           unit="Hz", why="a steady sine")
    setup = _setup(model, seat_m, max_stroke_m)
    # harmonic_response checks the amplitudes (names, shape, finite) in one line.
    Y = harmonic_response(model, [f], wheel_amplitudes_m).road_m[0]
    inputs = Y[None, :, None] / math.sqrt(2.0)  # <w w^T> = Re(W W^H) / 2
    wk = weighting("Wk").magnitude([f]) ** 2
    with np.errstate(over="ignore", invalid="ignore"):
        moments = second_moments(setup.plan, np.array([f]), inputs, np.ones(1), wk)
    return _figures(setup, moments, 1.0, "harmonic", speed, f, "frequency_hz", f)


def sine_road_merit(model: SuspensionModel, road, speed_m_per_s: float, seat_m=None,
                    max_stroke_m: float = DEFAULT_MAX_STROKE_M) -> FiguresOfMerit:
    """Figures of merit on a sine road at a constant speed, from the harmonic response.

    The wheels see the road at their own delays behind the front axle
    (:func:`regensus.excitation.wheel_inputs.harmonic_wheel_inputs`), at ``f = v / wavelength``.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    road : SineRoad
        The sine road (:class:`regensus.excitation.sine_road.SineRoad`).
    speed_m_per_s : float
        Constant speed [m/s], in (0, 150].
    seat_m : sequence of two float, optional
        A seat ``(x, y)`` on the body [m]; default none.
    max_stroke_m : float
        Allowed stroke either side of static equilibrium [m], > 0; default 0.1.

    Returns
    -------
    FiguresOfMerit
        ``kind = "harmonic"``, with the speed and the frequency.
    """
    v = check_speed("speed_m_per_s", speed_m_per_s)
    if v == 0:
        raise checks.invalid("speed_m_per_s", v, "must be > 0 m/s for a steady response to a "
                             "sine road (standing still, the car sees no sine)")
    inputs = harmonic_wheel_inputs(model, road, v)
    return _harmonic(model, inputs.frequency_hz, inputs.amplitudes_m, seat_m, max_stroke_m, v)


def output_amplitudes(model: SuspensionModel, frequency_hz, wheel_amplitudes_m,
                      seat_m=None) -> dict:
    """Complex amplitude of every output of the figures of merit under harmonic inputs.

    The outputs of :func:`regensus.model.outputs.merit_output_rows` (vertical body
    acceleration at the COG and at the seat, pitch and roll acceleration, tyre force and
    stroke per corner); with a unit amplitude under one wheel, their transmissibility.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    frequency_hz : array_like
        Frequencies [Hz], >= 0.
    wheel_amplitudes_m : str, dict, or array_like
        As :func:`regensus.solvers.frequency.harmonic_response`.
    seat_m : sequence of two float, optional
        A seat ``(x, y)`` on the body [m]; default none.

    Returns
    -------
    dict of str to ndarray
        Output name to complex amplitudes, shape (nf,) (units in the names).
    """
    outputs = merit_output_rows(model, seat_m)
    W = harmonic_response(model, frequency_hz, wheel_amplitudes_m).extended_amplitudes()
    values = W @ outputs.extended(model).T
    return {name: values[:, i] for i, name in enumerate(outputs.names)}

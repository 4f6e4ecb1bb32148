"""Driving cycles over ISO 8608 roads with Monte Carlo confidence (Figs 14 to 17).

For each road realization (one seeded road long enough for the longest cycle), every model
is driven over every cycle by the exact time-domain simulator, and the cycle-averaged total
harvested power is recorded, over the whole cycle (stops included) and over the moving
time only. The same realizations drive all models and all cycles (a paired comparison).

What is computed once and reused (the model is linear):

* a road class only scales the PSD, so a realization of class X is sqrt(Gd_X / Gd_ref)
  times the reference realization with the same seed, and every power scales by
  Gd_X / Gd_ref: the simulation runs once per realization at the reference class and every
  class follows exactly;
* each cycle's wheel positions are fixed, so their interpolation weights are computed
  once (:class:`regensus.excitation.wheel_inputs.DriveSampler`);
* each model's exact discretization is computed once
  (:class:`regensus.solvers.timedomain.TimeDomainSimulator`).

The expected value needs no simulation: the quasi-stationary estimate is the time average
over the cycle of the constant-speed expected power (:mod:`regensus.solvers.stochastic`) at the
instantaneous speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid

from regensus.excitation.cycles import DrivingCycle, load_cycle
from regensus.errors import InputError
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.studies.montecarlo import check_confidence, check_realizations, confidence_interval, run_realizations
from regensus.parameters import ParameterSet
from regensus.excitation.iso8608 import ROAD_CLASSES, RoadSpectrum, class_power_factor
from regensus.excitation.profiles import generate_road
from regensus.solvers.stochastic import expected_total_power_vs_speed
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.excitation.wheel_inputs import DriveSampler
from regensus.model.assembly import VEHICLE_SCALE

__all__ = ["DEFAULT_CYCLE_STEP_S", "CycleCase", "CycleStudy", "run_cycle_study", "quasi_stationary_power_w",
           "PAPER_CYCLES", "PAPER_CLASSES"]

PAPER_CYCLES = ("NEDC", "HWFET", "FTP-75")

#: Default simulation step of cycle runs [s] (800 Hz). The first-order-hold input makes the
#: mean power converge as h^2: on FTP-75 and NEDC it is 0.06 % below the h -> 0 limit at
#: 1.25 ms and 0.04 % at 1 ms (docs/performance.md), far inside the Monte Carlo interval,
#: and every wheel still gets >= 8 samples per period of the road content up to 120 km/h.
DEFAULT_CYCLE_STEP_S = 1.25e-3
PAPER_CLASSES = ("A", "C", "E")


@dataclass(frozen=True)
class CycleCase:
    """One (road class, cycle, model) case.

    Powers are the model's own totals [W]; multiply by ``vehicle_scale`` to compare with
    the full vehicle.
    """

    road_class: str
    cycle_name: str
    model_name: str
    vehicle_scale: int
    confidence: float
    realizations_w: np.ndarray
    realizations_moving_w: np.ndarray
    mean_total_power_w: float
    ci_low_w: float
    ci_high_w: float
    mean_moving_power_w: float
    ci_moving_low_w: float
    ci_moving_high_w: float
    expected_total_power_w: float
    expected_moving_power_w: float

    def to_dict(self) -> dict:
        return {
            "road_class": self.road_class,
            "cycle": self.cycle_name,
            "vehicle_scale": self.vehicle_scale,
            "confidence": self.confidence,
            "realizations": int(self.realizations_w.size),
            "mean_total_power_w": self.mean_total_power_w,
            "ci_low_w": self.ci_low_w,
            "ci_high_w": self.ci_high_w,
            "realizations_w": self.realizations_w,
            "mean_moving_power_w": self.mean_moving_power_w,
            "ci_moving_low_w": self.ci_moving_low_w,
            "ci_moving_high_w": self.ci_moving_high_w,
            "realizations_moving_w": self.realizations_moving_w,
            "expected_total_power_w": self.expected_total_power_w,
            "expected_moving_power_w": self.expected_moving_power_w,
        }


@dataclass(frozen=True)
class CycleStudy:
    """All cases of a cycle study, keyed by (road class, cycle name, model name)."""

    cases: dict
    road_classes: tuple
    cycle_names: tuple
    model_names: tuple
    realizations: int
    seed: int
    confidence: float
    step_s: float
    n_tracks: int
    cycles: dict

    def __getitem__(self, key) -> CycleCase:
        return self.cases[key]


def _stop_windows(cycle: DrivingCycle) -> list[tuple[float, float]]:
    """Intervals where the piecewise-linear speed is zero throughout [s]."""
    zero = cycle.speed_m_per_s == 0
    windows = []
    k = 0
    t = cycle.time_s
    while k < zero.size - 1:
        if zero[k] and zero[k + 1]:
            j = k + 1
            while j + 1 < zero.size and zero[j + 1]:
                j += 1
            windows.append((float(t[k] - t[0]), float(t[j] - t[0])))
            k = j
        else:
            k += 1
    return windows


def quasi_stationary_power_w(cycle: DrivingCycle, speeds_m_per_s, powers_w,
                             sample_s: float = 0.1) -> tuple[float, float]:
    """Time average of P(v(t)) over the cycle, and over its moving time [W].

    P is given on a speed grid and interpolated linearly; P(0) should be 0.
    """
    n = int(np.ceil(cycle.duration_s / sample_s)) + 1
    t = cycle.time_s[0] + np.linspace(0.0, cycle.duration_s, n)
    p = np.interp(cycle.speed_at(t), speeds_m_per_s, powers_w)
    energy = float(trapezoid(p, t))
    return energy / cycle.duration_s, energy / cycle.moving_time_s


def _class_letter(letter: str) -> str:
    key = str(letter).strip().upper()
    if key not in ROAD_CLASSES:
        raise InputError(f"road class {letter!r}: unknown; valid classes: {', '.join(ROAD_CLASSES)}")
    return key


def run_cycle_study(models=MODEL_NAMES, cycles=PAPER_CYCLES, road_classes=PAPER_CLASSES,
                    realizations: int = 100, seed: int = 1, confidence: float = 0.99,
                    parameters: ParameterSet | None = None, step_s: float = DEFAULT_CYCLE_STEP_S,
                    spacing_m: float = 0.05, n_tracks: int = 1, band: dict | None = None,
                    workers: int | None = None, progress=None) -> CycleStudy:
    """Drive every model over every cycle on N road realizations of each class.

    Parameters
    ----------
    models : sequence of str
    cycles : sequence of str or DrivingCycle
        Built-in names (NEDC, HWFET, UDDS, FTP-75), CSV paths or cycles.
    road_classes : sequence of str
        ISO 8608 classes A..H.
    realizations : int
        N >= 2 road realizations.
    seed : int
        Fixes every realization (independent of `workers`).
    confidence : float
        Level of the Student-t interval of the mean, in (0, 1).
    parameters : ParameterSet, optional
    step_s : float
        Simulation step [s] (default :data:`DEFAULT_CYCLE_STEP_S`, 1.25 ms).
    spacing_m : float
        Road grid spacing [m].
    n_tracks : {1, 2}
        1: left track = right track (the paper); 2: isotropic coherence over the track
        width.
    band : dict, optional
        ``n_min_cycles_per_m`` / ``n_max_cycles_per_m`` / ``waviness`` of the road PSD.
    workers : int, optional
        Processes (default: one per core).
    progress : callable, optional
        ``progress(done, total)`` after each realization.
    """
    n = check_realizations(realizations)
    c = check_confidence(confidence)
    if n_tracks not in (1, 2):
        raise InputError(f"n_tracks = {n_tracks!r}: must be 1 or 2")
    if not np.isfinite(step_s) or step_s <= 0:
        raise InputError(f"step = {step_s!r} s: must be finite and > 0")
    params = parameters if parameters is not None else ParameterSet()
    classes = tuple(_class_letter(k) for k in road_classes)
    if not classes:
        raise InputError("road classes: give at least one")
    cycle_objs = {}
    for item in cycles:
        cyc = load_cycle(item)
        if cyc.moving_time_s <= 0:
            raise InputError(f"cycle {cyc.name!r}: the vehicle never moves (all speeds 0); a "
                             f"cycle needs some driving")
        if cyc.duration_s < 2 * step_s:
            raise InputError(f"cycle {cyc.name!r}: lasts {cyc.duration_s:g} s, shorter than two "
                             f"simulation steps of {step_s:g} s")
        cycle_objs[cyc.name] = cyc
    if not cycle_objs:
        raise InputError("cycles: give at least one")
    band = dict(band or {})
    reference = RoadSpectrum.from_class(classes[0], **band)
    model_objs = [build_model(name, params) for name in models]
    if not model_objs:
        raise InputError("models: give at least one")
    wheelbase = params.vehicle.wheelbase_m
    longest = max(cyc.distance_m for cyc in cycle_objs.values())
    # The road starts a wheelbase behind the front axle, so every wheel is on it at t = 0.
    length = longest + wheelbase + 1.0
    if not np.isfinite(spacing_m) or not 0 < spacing_m <= 0.5 / reference.n_max_cycles_per_m:
        raise InputError(f"road spacing = {spacing_m!r} m: must be > 0 and <= "
                         f"{0.5 / reference.n_max_cycles_per_m:.4g} m (half the shortest "
                         f"wavelength of the band)")
    n_points = int(np.ceil(length / spacing_m)) + 1
    samplers, stop_windows = {}, {}
    for name, cyc in cycle_objs.items():
        steps = int(np.floor(cyc.duration_s / step_s + 1e-9))
        time_s = step_s * np.arange(steps + 1)
        shifted = cyc if cyc.time_s[0] == 0 else DrivingCycle(cyc.name, cyc.time_s - cyc.time_s[0],
                                                               cyc.speed_m_per_s, cyc.source)
        samplers[name] = DriveSampler(time_s, shifted, spacing_m, n_points, start_m=wheelbase)
        stop_windows[name] = _stop_windows(shifted)
    # The step check of the wheel-input path, once per cycle and model.
    from regensus.excitation.wheel_inputs import check_step_resolves

    for name, cyc in cycle_objs.items():
        for model in model_objs:
            check_step_resolves(model, step_s, cyc.max_speed_m_per_s * reference.n_max_cycles_per_m)
    simulators = [TimeDomainSimulator(model, step_s) for model in model_objs]
    cycle_names = tuple(cycle_objs)

    def one_realization(seq):
        rng = np.random.default_rng(seq)
        road = generate_road(reference, (n_points - 1) * spacing_m, spacing_m, rng=rng,
                             n_tracks=n_tracks, track_width_m=params.vehicle.track_width_m)
        out = np.zeros((len(cycle_names), len(model_objs), 2))
        for i, name in enumerate(cycle_names):
            evaluated = {}  # each wheel position once per road and cycle, shared by the models
            for j, (model, sim) in enumerate(zip(model_objs, simulators)):
                inputs = samplers[name].inputs(model, road, evaluated, reuse_buffers=True)
                # Standing on the road at t = 0, not dropped onto it.
                run = sim.run(inputs, x0="equilibrium", keep_series=False,
                              harvest_windows_s=stop_windows[name])
                out[i, j, 0] = run.energy.harvested_j
                out[i, j, 1] = sum(run.window_harvested_j)
        return out

    done_callback = (lambda k: progress(k, n)) if progress is not None else None
    if progress is not None:
        progress(0, n)
    rows = np.array(run_realizations(one_realization, seed, n, workers, done_callback))

    cases = {}
    for j, model in enumerate(model_objs):
        speeds = np.linspace(0.0, max(cyc.max_speed_m_per_s for cyc in cycle_objs.values()), 81)
        expected_ref = expected_total_power_vs_speed(model, reference, speeds, n_tracks)
        for i, name in enumerate(cycle_names):
            cyc = cycle_objs[name]
            sim_duration = samplers[name].time_s[-1]
            moving = cyc.moving_time_s
            expected_all, expected_moving = quasi_stationary_power_w(cyc, speeds, expected_ref)
            for letter in classes:
                factor = class_power_factor(letter, reference=classes[0])
                total = factor * rows[:, i, j, 0] / sim_duration
                moving_power = factor * (rows[:, i, j, 0] - rows[:, i, j, 1]) / moving
                ci = confidence_interval(total, c)
                ci_moving = confidence_interval(moving_power, c)
                cases[(letter, name, model.name)] = CycleCase(
                    road_class=letter, cycle_name=name, model_name=model.name,
                    vehicle_scale=VEHICLE_SCALE[model.name], confidence=c,
                    realizations_w=total, realizations_moving_w=moving_power,
                    mean_total_power_w=ci.mean, ci_low_w=ci.low, ci_high_w=ci.high,
                    mean_moving_power_w=ci_moving.mean, ci_moving_low_w=ci_moving.low,
                    ci_moving_high_w=ci_moving.high,
                    expected_total_power_w=factor * expected_all,
                    expected_moving_power_w=factor * expected_moving,
                )
    return CycleStudy(cases, classes, cycle_names, tuple(m.name for m in model_objs), n, seed, c,
                      float(step_s), n_tracks, cycle_objs)

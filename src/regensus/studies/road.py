"""Constant speed on an ISO 8608 road: expected power, and a Monte Carlo check of it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from regensus.errors import InputError
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.studies.montecarlo import check_confidence, check_realizations, confidence_interval, run_realizations
from regensus.parameters import ParameterSet
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.excitation.profiles import generate_road
from regensus.solvers.stochastic import expected_power
from regensus.limits import check_sample_count
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.excitation.wheel_inputs import DriveSampler, check_step_resolves
from regensus.model.assembly import VEHICLE_SCALE
from regensus.studies.sine import slowest_decay_rate_1_per_s

__all__ = ["RoadModelResult", "RoadStudy", "constant_speed_road_study"]


@dataclass(frozen=True)
class RoadModelResult:
    """One model at constant speed on a random road (the model's own totals) [W]."""

    model_name: str
    vehicle_scale: int
    expected_total_power_w: float
    expected_power_per_rsa_w: dict
    realizations_w: np.ndarray | None = None
    mean_total_power_w: float | None = None
    ci_low_w: float | None = None
    ci_high_w: float | None = None


@dataclass(frozen=True)
class RoadStudy:
    road_class: str
    speed_m_per_s: float
    n_tracks: int
    results: dict
    realizations: int
    seed: int | None
    duration_s: float | None
    transient_s: float | None
    confidence: float | None

    def __getitem__(self, name: str) -> RoadModelResult:
        return self.results[name]


def constant_speed_road_study(models=MODEL_NAMES, road_class: str = "C", speed_m_per_s: float = 20.0,
                              realizations: int = 0, seed: int = 1, duration_s: float = 60.0,
                              confidence: float = 0.99, n_tracks: int = 1,
                              parameters: ParameterSet | None = None, step_s: float | None = None,
                              spacing_m: float = 0.05, band: dict | None = None,
                              transient_tolerance: float = 1e-6, workers: int | None = None,
                              progress=None) -> RoadStudy:
    """Expected harvested power at a constant speed and, with realizations, a Monte Carlo
    estimate from the time-domain simulator with its Student-t confidence interval.

    Each realization drives the models from rest over a fresh road; the mean is taken over
    `duration_s` after the transient (the slowest mode's envelope below
    `transient_tolerance`).
    """
    params = parameters if parameters is not None else ParameterSet()
    spectrum = RoadSpectrum.from_class(road_class, **dict(band or {}))
    c = check_confidence(confidence)
    v = float(speed_m_per_s)
    if not math.isfinite(v) or v < 0:
        raise InputError(f"speed = {speed_m_per_s!r} m/s: must be finite and >= 0")
    model_objs = [build_model(name, params) for name in models]
    expected = {m.name: expected_power(m, spectrum, v, n_tracks) for m in model_objs}
    results = {name: RoadModelResult(name, VEHICLE_SCALE[name], e.total_w, e.per_rsa_w)
               for name, e in expected.items()}
    if realizations == 0:
        return RoadStudy(spectrum_letter(road_class), v, n_tracks, results, 0, None, None, None, None)
    n = check_realizations(realizations)
    if not math.isfinite(duration_s) or duration_s <= 0:
        raise InputError(f"duration = {duration_s!r} s: must be finite and > 0")
    if v == 0:
        raise InputError("speed = 0 m/s: a stopped vehicle harvests nothing; Monte Carlo needs a speed > 0")
    if step_s is None:
        # 1 ms, or finer so the road content v * n_max gets >= 10 samples per period.
        step_s = min(1e-3, 1.0 / (10.0 * v * spectrum.n_max_cycles_per_m))
    if not math.isfinite(step_s) or step_s <= 0:
        raise InputError(f"step = {step_s!r} s: must be finite and > 0")
    settle = max(math.log(1 / transient_tolerance) / slowest_decay_rate_1_per_s(m) for m in model_objs)
    n_settle = math.ceil(settle / step_s)
    n_total = check_sample_count(n_settle + math.ceil(duration_s / step_s) + 1,
                                 f"duration = {duration_s:g} s at a {step_s:g} s step")
    time_s = step_s * np.arange(n_total)
    wheelbase = params.vehicle.wheelbase_m
    length = v * time_s[-1] + wheelbase + 1.0
    n_points = int(math.ceil(length / spacing_m)) + 1
    for m in model_objs:
        check_step_resolves(m, step_s, v * spectrum.n_max_cycles_per_m)
    sampler = DriveSampler(time_s, v, spacing_m, n_points, start_m=wheelbase)
    simulators = [TimeDomainSimulator(m, step_s) for m in model_objs]

    def one_realization(seq):
        road = generate_road(spectrum, (n_points - 1) * spacing_m, spacing_m,
                             rng=np.random.default_rng(seq), n_tracks=n_tracks,
                             track_width_m=params.vehicle.track_width_m)
        evaluated = {}
        return np.array([sim.run(sampler.inputs(m, road, evaluated, reuse_buffers=True), x0="equilibrium",
                                 averaging_start_s=n_settle * step_s,
                                 keep_series=False).mean_total_power_w
                         for m, sim in zip(model_objs, simulators)])

    done = (lambda k: progress(k, n)) if progress is not None else None
    if progress is not None:
        progress(0, n)
    rows = np.array(run_realizations(one_realization, seed, n, workers, done))
    for j, m in enumerate(model_objs):
        ci = confidence_interval(rows[:, j], c)
        base = results[m.name]
        results[m.name] = RoadModelResult(m.name, base.vehicle_scale, base.expected_total_power_w,
                                          base.expected_power_per_rsa_w, rows[:, j], ci.mean,
                                          ci.low, ci.high)
    return RoadStudy(spectrum_letter(road_class), v, n_tracks, results, n, seed,
                     float((n_total - 1 - n_settle) * step_s), settle, c)


def spectrum_letter(letter: str) -> str:
    return str(letter).strip().upper()

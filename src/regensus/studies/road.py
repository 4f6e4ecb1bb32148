"""Constant speed on an ISO 8608 road: expected power, and a Monte Carlo check of it."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from regensus import checks
from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE
from regensus.parameters import ParameterSet
from regensus.solvers.stochastic import expected_power
from regensus.studies.drive import DriveSetup, build_models
from regensus.studies.montecarlo import confidence_interval
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

__all__ = ["RoadModelResult", "RoadStudy", "road_study"]


@dataclass(frozen=True)
class RoadModelResult:
    """One model at constant speed on a random road (the model's own totals) [W].

    Parameters
    ----------
    model_name : str
        The model.
    vehicle_scale : int
        How many of this model make a vehicle (4 quarter, 2 half, 1 full).
    expected_total_power_w : float
        Expected total harvested power, from the road PSD [W].
    expected_power_per_rsa_w : dict of str to float
        The same per shock absorber [W].
    realizations_w : numpy.ndarray, optional
        Monte Carlo: the time-mean total power of each road realization [W].
    mean_total_power_w : float, optional
        Monte Carlo: the mean over the realizations [W].
    ci_low_w, ci_high_w : float, optional
        Monte Carlo: the Student-t confidence interval of that mean [W].
    """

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
    """The constant-speed road study of every requested model; ``study["full"]`` is one.

    Parameters
    ----------
    road_class : str
        ISO 8608 class letter.
    speed_m_per_s : float
        The constant speed [m/s].
    n_tracks : int
        Tracks of the road (1 or 2).
    results : dict of str to RoadModelResult
        Per model name.
    realizations : int
        Monte Carlo road realizations, 0 for the expected value only.
    seed : int or None
        Seed of the realizations (None without Monte Carlo).
    duration_s : float or None
        Averaging time of each realization after the transient [s].
    transient_s : float or None
        Start transient skipped before the averaging [s].
    confidence : float or None
        Level of the confidence intervals.
    road : RoadSpec
        The road as specified.
    drive : DriveSpec
        The drive as specified.
    monte_carlo : MonteCarloSpec or None
        The Monte Carlo run as specified (None for the expected value only).
    """

    road_class: str
    speed_m_per_s: float
    n_tracks: int
    results: dict
    realizations: int
    seed: int | None
    duration_s: float | None
    transient_s: float | None
    confidence: float | None
    road: RoadSpec
    drive: DriveSpec
    monte_carlo: MonteCarloSpec | None

    def __getitem__(self, name: str) -> RoadModelResult:
        return self.results[name]


def road_study(road: RoadSpec = RoadSpec(), drive: DriveSpec = DriveSpec(speed_m_per_s=20.0),
               monte_carlo: MonteCarloSpec | None = None, models: Sequence[str] = MODEL_NAMES,
               parameters: ParameterSet | None = None,
               progress: Callable[[int, int], None] | None = None) -> RoadStudy:
    """Expected harvested power at a constant speed and, with a Monte Carlo spec, an estimate
    from the time-domain simulator with its Student-t confidence interval.

    Each realization drives the models from static equilibrium over a fresh road; the mean is
    taken over ``drive.duration_s`` after the start transient (the slowest mode's envelope
    below ``drive.transient_tolerance``). The drive set-up is
    :class:`~regensus.studies.drive.DriveSetup`'s.

    Parameters
    ----------
    road : RoadSpec, optional
        The random road; default class C, one track.
    drive : DriveSpec, optional
        A constant speed (default 20 m/s for 60 s; the step defaults to 1 ms or finer,
        :func:`~regensus.studies.drive.default_step_s`).
    monte_carlo : MonteCarloSpec, optional
        Realizations, seed, confidence and workers; default None, the expected value only.
    models : sequence of str, optional
        Model names; default all three.
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's.
    progress : callable, optional
        ``progress(done, total)`` before the first realization and after each.

    Returns
    -------
    RoadStudy
    """
    if not isinstance(road, RoadSpec):
        raise checks.invalid("road", road, "must be a RoadSpec")
    if not isinstance(drive, DriveSpec) or drive.is_cycle:
        raise checks.invalid("drive", drive, "must be a DriveSpec of a constant speed "
                             "(cycle_study drives a cycle)")
    if monte_carlo is not None and not isinstance(monte_carlo, MonteCarloSpec):
        raise checks.invalid("monte_carlo", monte_carlo, "must be a MonteCarloSpec or None")
    params = parameters if parameters is not None else ParameterSet()
    spectrum = road.spectrum()
    v = drive.speed_m_per_s
    model_objs = build_models(models, params)
    results = {}
    for model in model_objs:
        expected = expected_power(model, spectrum, v, road.tracks)
        results[model.name] = RoadModelResult(model.name, VEHICLE_SCALE[model.name],
                                              expected.total_w, expected.per_rsa_w)
    if monte_carlo is None:
        return RoadStudy(road.road_class, v, road.tracks, results, 0, None, None, None, None,
                         road, drive, None)
    setup = DriveSetup(road, [drive], model_objs, params)
    rows = setup.monte_carlo(_mean_total_power_w, monte_carlo, progress)[:, 0, :, 0]
    for j, model in enumerate(model_objs):
        ci = confidence_interval(rows[:, j], monte_carlo.confidence)
        base = results[model.name]
        results[model.name] = RoadModelResult(
            model.name, base.vehicle_scale, base.expected_total_power_w,
            base.expected_power_per_rsa_w, rows[:, j], ci.mean, ci.low, ci.high)
    (prepared,) = setup.drives
    return RoadStudy(road.road_class, v, road.tracks, results, monte_carlo.realizations,
                     monte_carlo.seed, prepared.averaging_s, prepared.transient_s,
                     monte_carlo.confidence, road, drive, monte_carlo)


def _mean_total_power_w(run) -> tuple[float]:
    return (run.mean_total_power_w,)

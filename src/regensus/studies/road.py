"""Constant speed on an ISO 8608 road: expected power, and a Monte Carlo check of it."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import dataclasses

import numpy as np

from regensus import checks
from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE
from regensus.parameters import ParameterSet
from regensus.solvers.stochastic import expected_power
from regensus.studies.drive import DriveSetup, build_models
from regensus.studies.montecarlo import confidence_interval, separation_warnings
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
    expected_per_rsa_power_w : dict of str to float
        The same per shock absorber (RSA name to power; they sum to the total) [W].
    realizations_w : numpy.ndarray, optional
        Monte Carlo: the time-mean total power of each road realization [W].
    mean_total_power_w : float, optional
        Monte Carlo: the mean over the realizations [W].
    mean_per_rsa_power_w : dict of str to float, optional
        Monte Carlo: the same per shock absorber (RSA name to power; they sum to the
        total) [W].
    ci_low_w, ci_high_w : float, optional
        Monte Carlo: the confidence interval of that mean, on the log scale so never below
        zero (:func:`~regensus.studies.montecarlo.confidence_interval`) [W].
    """

    model_name: str
    vehicle_scale: int
    expected_total_power_w: float
    expected_per_rsa_power_w: dict
    realizations_w: np.ndarray | None = None
    mean_total_power_w: float | None = None
    mean_per_rsa_power_w: dict | None = None
    ci_low_w: float | None = None
    ci_high_w: float | None = None


@dataclass(frozen=True)
class RoadStudy:
    """The constant-speed road study of every requested model; ``study["full"]`` is one.

    The road class, speed, tracks, realizations, seed and confidence are read from the
    specifications (properties of the same names).

    Parameters
    ----------
    results : dict of str to RoadModelResult
        Per model name.
    road : RoadSpec
        The road as specified.
    drive : DriveSpec
        The drive as specified.
    monte_carlo : MonteCarloSpec or None, optional
        The Monte Carlo run as specified; default None (the expected value only).
    duration_s : float or None, optional
        Monte Carlo: the averaging time of each realization after the transient, on the
        step's grid [s]; default None.
    transient_s : float or None, optional
        Monte Carlo: the start transient skipped before the averaging [s]; default None.
    warnings : tuple of str, optional
        Monte Carlo: one line per pair of models whose vehicle-scaled intervals overlap,
        with the realizations that would separate them
        (:func:`~regensus.studies.montecarlo.separation_warnings`); default none.
    """

    results: dict
    road: RoadSpec
    drive: DriveSpec
    monte_carlo: MonteCarloSpec | None = None
    duration_s: float | None = None
    transient_s: float | None = None
    warnings: tuple = ()

    @property
    def road_class(self) -> str:
        """ISO 8608 class letter of the road."""
        return self.road.road_class

    @property
    def speed_m_per_s(self) -> float:
        """The constant speed [m/s]."""
        return self.drive.speed_m_per_s

    @property
    def n_tracks(self) -> int:
        """Tracks of the road (1 or 2)."""
        return self.road.tracks

    @property
    def realizations(self) -> int:
        """Monte Carlo road realizations, 0 for the expected value only."""
        return 0 if self.monte_carlo is None else self.monte_carlo.realizations

    @property
    def seed(self) -> int | None:
        """Seed of the realizations (None without Monte Carlo)."""
        return None if self.monte_carlo is None else self.monte_carlo.seed

    @property
    def confidence(self) -> float | None:
        """Level of the confidence intervals (None without Monte Carlo)."""
        return None if self.monte_carlo is None else self.monte_carlo.confidence

    def __getitem__(self, name: str) -> RoadModelResult:
        return self.results[name]


def road_study(road: RoadSpec = RoadSpec(), drive: DriveSpec = DriveSpec(speed_m_per_s=20.0),
               monte_carlo: MonteCarloSpec | None = None,
               models: str | Sequence[str] = MODEL_NAMES,
               parameters: ParameterSet | None = None,
               progress: Callable[[int, int], None] | None = None) -> RoadStudy:
    """Expected harvested power at a constant speed and, with a Monte Carlo spec, an estimate
    from the time-domain simulator with its confidence interval (log scale, never below 0).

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
    models : str or sequence of str, optional
        Model names, or one name; default all three.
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
    model_objs = build_models(models, params)
    results = {}
    for model in model_objs:
        expected = expected_power(model, spectrum, drive.speed_m_per_s, road.tracks)
        results[model.name] = RoadModelResult(
            model_name=model.name, vehicle_scale=VEHICLE_SCALE[model.name],
            expected_total_power_w=expected.total_w, expected_per_rsa_power_w=expected.per_rsa_w)
    if monte_carlo is None:
        return RoadStudy(results=results, road=road, drive=drive)
    setup = DriveSetup(road, [drive], model_objs, params)
    rows = setup.monte_carlo(_mean_powers_w, monte_carlo, progress)[:, 0, :, :]
    intervals = {}
    for j, model in enumerate(model_objs):
        ci = intervals[model.name] = confidence_interval(rows[:, j, 0], monte_carlo.confidence)
        per_rsa = {c: float(np.mean(rows[:, j, 1 + k])) for k, c in enumerate(model.corner_names)}
        results[model.name] = dataclasses.replace(
            results[model.name], realizations_w=rows[:, j, 0], mean_total_power_w=ci.mean,
            mean_per_rsa_power_w=per_rsa, ci_low_w=ci.low, ci_high_w=ci.high)
    (prepared,) = setup.drives
    warnings = separation_warnings(intervals, {name: VEHICLE_SCALE[name] for name in intervals})
    return RoadStudy(results=results, road=road, drive=drive, monte_carlo=monte_carlo,
                     duration_s=prepared.averaging_s, transient_s=prepared.transient_s,
                     warnings=tuple(warnings))


#: Corners of the largest model: every model's measured row has this many per-RSA slots (a
#: realization's rows are one array), those beyond its corners zero.
_MAX_CORNERS = 4


def _mean_powers_w(run) -> tuple[float, ...]:
    """The run's mean total power, then each RSA's (padded with zeros to four) [W]."""
    per_rsa = [run.mean_per_rsa_power_w[c] for c in run.corner_names]
    return (run.mean_total_power_w, *per_rsa, *[0.0] * (_MAX_CORNERS - len(per_rsa)))

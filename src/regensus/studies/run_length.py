"""How long a Monte Carlo drive must last, and how far it must go, to be an average.

A time mean shorter than a few time constants of the slowest mode is one slow swing of the
body, and a drive covering less than a few of the road's shortest wavelengths sees one slow
piece of one road: both are refused with the shortest (or longest) drive that would do.
The start transient a constant-speed run skips is sized here too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from regensus import checks
from regensus.model.assembly import SuspensionModel
from regensus.studies.specs import RoadSpec
from regensus.studies.workload import three_digits

__all__ = [
    "MIN_ROAD_WAVELENGTHS",
    "MIN_TIME_CONSTANTS",
    "check_covers_road",
    "check_long_enough",
    "check_transient_tolerance",
    "slowest_decay_rate_1_per_s",
    "slowest_time_constant_s",
    "transient_time_s",
]


#: A drive, its averaging time and its skipped start transient last at least this many time
#: constants of the slowest mode (1 / its decay rate; 1.39 s for the paper's vehicle): a
#: shorter time mean is one slow swing, not an average, and its spread across
#: realizations says nothing about the power.
MIN_TIME_CONSTANTS = 3

#: A Monte Carlo drive's averaging window (a constant speed's, or a cycle's moving part)
#: covers at least this many of the road's shortest wavelengths 1 / n_max: a crawl that
#: covers less sees one slow piece of one road, so its mean is rounding, not an average
#: (1e-8 m/s gave 2.3e-19 W against an expected 2.4e-50 W, with a 99 % interval up to 1e9 W).
MIN_ROAD_WAVELENGTHS = 3


def check_covers_road(name: str, value, distance_m: float, road: RoadSpec,
                      fix: str) -> None:
    """Refuse a drive covering fewer than :data:`MIN_ROAD_WAVELENGTHS` of the road's
    shortest wavelengths.

    Parameters
    ----------
    name : str
        What is checked, for the message (``"speed_m_per_s"``, ``"cycle"``).
    value : object
        Its value as given, for the message.
    distance_m : float
        The road it covers while averaging [m].
    road : RoadSpec
        The road (its band's top ``n_max_cycles_per_m``).
    fix : str
        What would do, for the message ("or a duration_s >= 1.06e+04 s").

    Raises
    ------
    regensus.errors.InputError
        ``NAME = VALUE: must cover >= D m of road (...)``.
    """
    shortest = 1.0 / road.n_max_cycles_per_m
    needed = MIN_ROAD_WAVELENGTHS * shortest
    if distance_m < needed:
        raise checks.invalid(name, value, f"must cover >= {three_digits(needed, True):g} m of "
                             f"road while averaging ({MIN_ROAD_WAVELENGTHS} of its shortest "
                             f"wavelengths, {shortest:.3g} m; it covers {distance_m:.3g} m{fix})")


def slowest_decay_rate_1_per_s(model: SuspensionModel) -> float:
    """Smallest -Re(lambda) over the model's poles [1/s].

    Parameters
    ----------
    model : SuspensionModel
        The model.

    Returns
    -------
    float
    """
    return float(np.min(-np.linalg.eigvals(model.state_space.A).real))


def transient_time_s(model: SuspensionModel, tolerance: float) -> float:
    """Time after which the slowest mode's envelope ``exp(-sigma t)`` is below `tolerance` [s].

    Parameters
    ----------
    model : SuspensionModel
        The model.
    tolerance : float
        Envelope at which the start transient counts as over, in (0, 1).

    Returns
    -------
    float
        ``ln(1 / tolerance) / sigma``, sigma the slowest decay rate.
    """
    return math.log(1.0 / tolerance) / slowest_decay_rate_1_per_s(model)


def slowest_time_constant_s(models: Sequence[SuspensionModel]) -> tuple[float, str]:
    """The longest time constant ``1 / sigma`` over `models` [s], and the model it is of.

    Parameters
    ----------
    models : sequence of SuspensionModel
        At least one model.

    Returns
    -------
    tau_s : float
        The time constant [s].
    model_name : str
        The model with it.
    """
    taus = [(1.0 / slowest_decay_rate_1_per_s(m), m.name) for m in models]
    return max(taus, key=lambda item: item[0])


def check_long_enough(name: str, value, duration_s: float,
                      models: Sequence[SuspensionModel]) -> None:
    """Refuse a time shorter than :data:`MIN_TIME_CONSTANTS` slowest time constants.

    Parameters
    ----------
    name : str
        What is checked, for the message (``"duration_s"``, ``"cycle"``).
    value : object
        Its value as given, for the message.
    duration_s : float
        The time it lasts [s].
    models : sequence of SuspensionModel
        The models driven (the slowest one counts).

    Raises
    ------
    regensus.errors.InputError
        ``NAME = VALUE: must last >= T s (...)``, T the shortest that would do (rounded up).
    """
    tau, model_name = slowest_time_constant_s(models)
    shortest = MIN_TIME_CONSTANTS * tau
    if duration_s < shortest:
        lasts = "" if name == "duration_s" else f"; it lasts {duration_s:g} s"
        raise checks.invalid(name, value, f"must last >= {three_digits(shortest, True):g} s "
                             f"({MIN_TIME_CONSTANTS} time constants of the slowest mode, "
                             f"{tau:.3g} s in model {model_name}{lasts})")


def check_transient_tolerance(tolerance: float) -> float:
    """Refuse a start-transient tolerance that skips fewer than :data:`MIN_TIME_CONSTANTS`
    time constants (``ln(1 / tolerance)`` of them are skipped).

    Parameters
    ----------
    tolerance : float
        The envelope of the slowest mode at which the transient counts as over, in (0, 1).

    Returns
    -------
    float
        `tolerance`.

    Raises
    ------
    regensus.errors.InputError
        ``transient_tolerance = X: must be <= B (...)``, B the largest that would do.
    """
    tolerance = checks.in_interval("transient_tolerance", tolerance, 0.0, 1.0, closed="neither")
    largest = math.exp(-MIN_TIME_CONSTANTS)
    if tolerance > largest:
        raise checks.invalid("transient_tolerance", tolerance,
                             f"must be <= {three_digits(largest, False):g} (a skipped start "
                             f"transient of at least {MIN_TIME_CONSTANTS} time constants of "
                             f"the slowest mode)")
    return tolerance

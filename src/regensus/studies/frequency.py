"""Frequency-domain studies: Figs 7 and 8 (models compared) and Figs 12 and 13 (COG)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from regensus.solvers.frequency import PowerTransmissibility, frequency_axis, power_transmissibility
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.parameters import ParameterSet

__all__ = ["ModelComparison", "CogComparison", "compare_models", "compare_cog_positions",
           "COG_STUDY_POSITIONS"]

#: Positions of Fig. 11, with the geometric centre as the reference.
COG_STUDY_POSITIONS = ("centre", "a", "b", "c")


@dataclass(frozen=True)
class ModelComparison:
    """Power transmissibility of each model under the paper's single-wheel excitation.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        The frequency grid [Hz].
    results : dict of str to PowerTransmissibility
        Per model name; ``comparison["full"]`` is one.
    """

    frequency_hz: np.ndarray
    results: dict

    def __getitem__(self, name: str) -> PowerTransmissibility:
        return self.results[name]


@dataclass(frozen=True)
class CogComparison:
    """Full model, front right wheel excited, for each COG position.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        The frequency grid [Hz].
    results : dict of str to PowerTransmissibility
        Per COG position (``centre``, ``a``, ``b``, ``c``).
    distances_m : dict of str to dict
        Per position, the COG's distances to the front and rear axles and the left and right
        tracks [m].
    """

    frequency_hz: np.ndarray
    results: dict
    distances_m: dict


def compare_models(parameters: ParameterSet | None = None, frequency_hz=None,
                   models=MODEL_NAMES) -> ModelComparison:
    """Figs 7 and 8: each model with its paper wheel excited (Q, F, FR).

    Parameters
    ----------
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's.
    frequency_hz : array_like, optional
        Frequency grid [Hz]; default :func:`~regensus.solvers.frequency.frequency_grid`.
    models : sequence of str, optional
        Model names; default all three.

    Returns
    -------
    ModelComparison
    """
    params = parameters if parameters is not None else ParameterSet()
    f = frequency_axis(frequency_hz)
    results = {name: power_transmissibility(build_model(name, params), f) for name in models}
    return ModelComparison(f, results)


def compare_cog_positions(parameters: ParameterSet | None = None, frequency_hz=None,
                          positions=COG_STUDY_POSITIONS) -> CogComparison:
    """Figs 12 and 13: the full model with the COG at each position, FR excited.

    Parameters
    ----------
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's.
    frequency_hz : array_like, optional
        Frequency grid [Hz]; default :func:`~regensus.solvers.frequency.frequency_grid`.
    positions : sequence of str, optional
        COG positions (Fig. 11); default :data:`COG_STUDY_POSITIONS`.

    Returns
    -------
    CogComparison
    """
    params = parameters if parameters is not None else ParameterSet()
    f = frequency_axis(frequency_hz)
    results, distances = {}, {}
    for position in positions:
        vehicle = params.vehicle.with_cog(position)
        model = build_model("full", ParameterSet(vehicle, params.harvester))
        results[position] = power_transmissibility(model, f, wheel="FR")
        distances[position] = {
            "cog_to_front_axle_m": vehicle.front_distance_m,
            "cog_to_rear_axle_m": vehicle.rear_distance_m,
            "cog_to_left_track_m": vehicle.left_distance_m,
            "cog_to_right_track_m": vehicle.right_distance_m,
        }
    return CogComparison(f, results, distances)

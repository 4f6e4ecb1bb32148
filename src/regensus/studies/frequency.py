"""Frequency-domain studies: Figs 7 and 8 (models compared) and Figs 12 and 13 (COG)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from regensus.solvers.frequency import PowerTransmissibility, frequency_grid, power_transmissibility
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.parameters import ParameterSet

__all__ = ["ModelComparison", "CogComparison", "compare_models", "compare_cog_positions",
           "COG_STUDY_POSITIONS"]

#: Positions of Fig. 11, with the geometric centre as the reference.
COG_STUDY_POSITIONS = ("centre", "a", "b", "c")


@dataclass(frozen=True)
class ModelComparison:
    """Power transmissibility of each model under the paper's single-wheel excitation."""

    frequency_hz: np.ndarray
    results: dict  # model name -> PowerTransmissibility

    def __getitem__(self, name: str) -> PowerTransmissibility:
        return self.results[name]


@dataclass(frozen=True)
class CogComparison:
    """Full model, front right wheel excited, for each COG position."""

    frequency_hz: np.ndarray
    results: dict  # position -> PowerTransmissibility
    distances_m: dict  # position -> dict of l_f, l_b, l_l, l_r


def compare_models(parameters: ParameterSet | None = None, frequency_hz=None,
                   models=MODEL_NAMES) -> ModelComparison:
    """Figs 7 and 8: each model with its paper wheel excited (Q, F, FR)."""
    params = parameters if parameters is not None else ParameterSet()
    f = frequency_grid() if frequency_hz is None else np.asarray(frequency_hz, dtype=float)
    results = {name: power_transmissibility(build_model(name, params), f) for name in models}
    return ModelComparison(f, results)


def compare_cog_positions(parameters: ParameterSet | None = None, frequency_hz=None,
                          positions=COG_STUDY_POSITIONS) -> CogComparison:
    """Figs 12 and 13: the full model with the COG at each position, FR excited."""
    params = parameters if parameters is not None else ParameterSet()
    f = frequency_grid() if frequency_hz is None else np.asarray(frequency_hz, dtype=float)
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

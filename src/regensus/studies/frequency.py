"""Frequency-domain studies: Figs 7 and 8 (models compared) and Figs 12 and 13 (COG)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from regensus import checks
from regensus.solvers.frequency import (PowerTransmissibility, default_excited_wheel,
                                        frequency_axis, locate_peaks, power_transmissibility)
from regensus.solvers.merit import output_amplitudes
from regensus.solvers.resonance import resonance_samples
from regensus.solvers.weighting import weighting
from regensus.model.assembly import MODEL_NAMES, SuspensionModel, build_model
from regensus.parameters import ParameterSet

__all__ = ["ModelComparison", "CogComparison", "compare_models", "compare_cog_positions",
           "COG_STUDY_POSITIONS", "QUANTITIES", "QUANTITY_UNITS", "QUANTITY_COLUMN_UNITS",
           "QuantityPeak", "OutputTransmissibility", "output_transmissibility"]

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


# --- transmissibility of the figures of merit's outputs --------------------------------------

#: What ``regensus freq --quantity`` shows; ``power`` is :func:`power_transmissibility`.
QUANTITIES = ("power", "body_acceleration", "weighted_body_acceleration", "tyre_force", "stroke")

#: Unit of each quantity's transmissibility (per metre of road amplitude; power per m^2).
QUANTITY_UNITS = {"power": "W/m^2", "body_acceleration": "(m/s^2)/m",
                  "weighted_body_acceleration": "(m/s^2)/m", "tyre_force": "N/m",
                  "stroke": "m/m"}

#: The unit's spelling at the end of a CSV column (docs/cli.md, "Names"): ``FL_n_per_m``.
QUANTITY_COLUMN_UNITS = {"power": "w_per_m2", "body_acceleration": "m_per_s2_per_m",
                         "weighted_body_acceleration": "weighted_m_per_s2_per_m",
                         "tyre_force": "n_per_m", "stroke": "m_per_m"}

#: The output of :func:`regensus.model.outputs.merit_output_rows` behind each quantity
#: (``{c}``: each corner).
_OUTPUTS = {"body_acceleration": "body_acceleration_m_per_s2",
            "weighted_body_acceleration": "body_acceleration_m_per_s2",
            "tyre_force": "tyre_force_{c}_n", "stroke": "stroke_{c}_m"}

#: Frequencies solved at once: bounds the memory of a long grid (about 1 kB per point).
_CHUNK = 20_000


@dataclass(frozen=True)
class QuantityPeak:
    """A local maximum of one transmissibility curve.

    Attributes
    ----------
    frequency_hz : float
        Where it is [Hz].
    transmissibility : float
        Its height, in the quantity's unit (:data:`QUANTITY_UNITS`).
    """

    frequency_hz: float
    transmissibility: float


@dataclass(frozen=True)
class OutputTransmissibility:
    """Magnitude of one output per metre of road amplitude under one wheel, against frequency.

    Attributes
    ----------
    model_name : str
        The model.
    quantity : str
        One of :data:`QUANTITIES` other than ``power``.
    unit : str
        The unit of the curves (:data:`QUANTITY_UNITS`).
    excitation : str
        The excited wheel (1 m amplitude; the others on a flat road).
    frequency_hz : ndarray
        The grid [Hz].
    curves : dict of str to ndarray
        ``body`` for the body acceleration (weighted or not), else one curve per corner
        (RSA name), on the grid.
    peaks : dict of str to tuple of QuantityPeak
        Per curve, its local maxima inside the grid's range, highest first, located on the
        grid and around every resonance of the model (so whatever the grid).
    """

    model_name: str
    quantity: str
    unit: str
    excitation: str
    frequency_hz: np.ndarray
    curves: dict
    peaks: dict


def _magnitudes(model: SuspensionModel, quantity: str, f: np.ndarray, wheel: str) -> dict:
    """Each curve of `quantity` on `f`, solved in chunks."""
    template = _OUTPUTS[quantity]
    names = ({"body": template} if "{c}" not in template else
             {c: template.format(c=c) for c in model.corner_names})
    parts = {key: [] for key in names}
    for start in range(0, f.size, _CHUNK):
        chunk = f[start:start + _CHUNK]
        values = output_amplitudes(model, chunk, wheel)
        gain = (weighting("Wk").magnitude(chunk) if quantity == "weighted_body_acceleration"
                else 1.0)
        for key, name in names.items():
            parts[key].append(np.abs(values[name]) * gain)
    return {key: np.concatenate(p) for key, p in parts.items()}


def _curve_peaks(model, quantity, f, curves, wheel) -> dict:
    """Peaks of every curve, on the grid merged with samples resolving every resonance."""
    extra = resonance_samples(model, float(f.min()), float(f.max()))
    extra = extra[~np.isin(extra, f)]
    samples = np.concatenate([f, extra])
    order = np.argsort(samples, kind="stable")
    at_extra = _magnitudes(model, quantity, extra, wheel) if extra.size else None
    peaks = {}
    for key, values in curves.items():
        merged = values if at_extra is None else np.concatenate([values, at_extra[key]])[order]

        def evaluate(x, key=key):
            return float(_magnitudes(model, quantity, np.array([x]), wheel)[key][0])

        found = locate_peaks(samples[order], merged, evaluate)
        peaks[key] = tuple(QuantityPeak(p.frequency_hz, p.total_w_per_m2) for p in found)
    return peaks


def output_transmissibility(model: SuspensionModel, quantity: str, frequency_hz=None,
                            wheel: str | None = None) -> OutputTransmissibility:
    """Transmissibility of body acceleration (Wk-weighted or not), tyre force or stroke.

    The magnitude of the output's steady harmonic amplitude with 1 m of road amplitude
    under `wheel` and a flat road under the others
    (:func:`regensus.solvers.merit.output_amplitudes`): vertical body acceleration at the
    COG [(m/s^2)/m], the same times ISO 2631-1's ``|Wk(f)|``, dynamic tyre force per corner
    [N/m] and stroke per corner [m/m].

    Parameters
    ----------
    model : SuspensionModel
        The model.
    quantity : str
        One of :data:`QUANTITIES` except ``"power"`` (that is :func:`power_transmissibility`).
    frequency_hz : array_like, optional
        Frequencies [Hz]; default :func:`~regensus.solvers.frequency.frequency_grid`
        (0 to 25 Hz, 2501 points).
    wheel : str, optional
        The excited wheel; default the paper's (Q, F, FR).

    Returns
    -------
    OutputTransmissibility

    Raises
    ------
    InputError
        If `quantity`, `wheel` or a frequency breaks its rule (one line).
    """
    quantity = checks.one_of("quantity", quantity, tuple(_OUTPUTS))
    f = frequency_axis(frequency_hz)
    name = wheel if wheel is not None else default_excited_wheel(model)
    excitation = model.corners[model.corner_index(name)].name
    curves = _magnitudes(model, quantity, f, excitation)
    peaks = _curve_peaks(model, quantity, f, curves, excitation)
    return OutputTransmissibility(model.name, quantity, QUANTITY_UNITS[quantity], excitation, f,
                                  curves, peaks)

"""The figures of merit of the studies, grouped as the commands report them.

:func:`merit_groups` turns one :class:`~regensus.solvers.merit.FiguresOfMerit` into the four
groups ``comfort``, ``road_holding``, ``working_space`` and ``energy_flow_w`` (plain numbers,
per-corner dicts keyed by RSA name; a figure a model lacks, such as pitch on the quarter
model, is left out). The studies combine several of them:

* :func:`merit_estimate`: the Monte Carlo mean of each figure over simulated runs, with its
  confidence interval (:func:`~regensus.studies.montecarlo.confidence_interval`, log scale,
  never below zero). An RMS value is the square root of the mean of the runs' mean squares
  (the RMS over all the simulated time), its interval the square roots of that mean
  square's; a fraction (lift-off, exceedance, efficiency) is the mean of the runs' fractions,
  its interval clipped at 1;
* :func:`average_groups`: a weighted average of several cases, mean squares and powers
  averaged and RMS values taken after (the quasi-stationary value over a driving cycle);
* :func:`flat_figures`: the 13 flat names of :data:`~regensus.solvers.merit.FLAT_NAMES`
  from the groups, the worst corner (largest mean) for the per-corner ones.

The per-run numbers travel from the workers as one fixed-length vector of floats
(:func:`merit_vector`, in the order of :func:`merit_leaves`), padded to
:data:`MERIT_SLOTS`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from regensus.solvers.merit import (Comfort, EnergyFlow, FiguresOfMerit, RoadHolding,
                                    WorkingSpace)
from regensus.solvers.weighting import comfort_band
from regensus.studies.montecarlo import ConfidenceInterval, confidence_interval

__all__ = ["GROUPS", "MERIT_SLOTS", "MeritEstimate", "average_groups", "flat_figures",
           "merit_estimate", "merit_from_groups", "merit_groups", "merit_leaves", "merit_vector",
           "simulated_merit_request"]

#: The groups, in the order reported.
GROUPS = ("comfort", "road_holding", "working_space", "energy_flow_w")

#: Length of every model's merit vector: the full model with a seat needs 9 + 4 x 5 + 8 = 37
#: (room for a few more figures).
MERIT_SLOTS = 48

# Leaves that are constants of the case, not measured (kept from the first run).
_CONSTANT = {("road_holding", "static_load_n"), ("working_space", "max_stroke_m")}
# Leaves averaged as mean squares (their square root reported).
_RMS_KEYS = ("body_acceleration_rms_m_per_s2", "weighted_acceleration_rms_m_per_s2",
             "pitch_acceleration_rms_rad_per_s2", "roll_acceleration_rms_rad_per_s2",
             "seat_weighted_acceleration_rms_m_per_s2", "tyre_force_rms_n", "tyre_load_ratio",
             "stroke_rms_m")
# Fractions in [0, 1]: their interval is clipped at 1.
_FRACTION_KEYS = ("lift_off_probability", "stroke_exceedance", "efficiency")


def merit_groups(merit: FiguresOfMerit) -> dict:
    """The four groups of one model's figures of merit, as plain data.

    Parameters
    ----------
    merit : FiguresOfMerit
        The figures.

    Returns
    -------
    dict
        ``comfort`` {``body_acceleration_rms_m_per_s2``, ``weighted_acceleration_rms_m_per_s2``,
        ``comfort_band``, ``pitch_acceleration_rms_rad_per_s2`` (half, full),
        ``roll_acceleration_rms_rad_per_s2`` (full), ``seat_weighted_acceleration_rms_m_per_s2``
        and ``seat_comfort_band`` (with a seat), and for a simulated run
        ``vibration_dose_value_m_per_s1_75`` and ``crest_factor`` (and the seat's,
        ``seat_...``)}, ``road_holding`` {``static_load_n``,
        ``tyre_force_rms_n``, ``tyre_load_ratio``, ``lift_off_probability``: dicts of RSA
        name to value}, ``working_space`` {``max_stroke_m``, ``stroke_rms_m``,
        ``stroke_exceedance`` (dicts)}, ``energy_flow_w`` {``road_input``, ``tyre_damping``,
        ``shock_damping``, ``loss_damping``, ``coil``, ``harvested``, ``dissipated`` [W],
        ``efficiency`` [-]}.
    """
    c, h, s, e = merit.comfort, merit.road_holding, merit.working_space, merit.energy_flow
    comfort = {"body_acceleration_rms_m_per_s2": c.body_acceleration_rms_m_per_s2,
               "weighted_acceleration_rms_m_per_s2": c.weighted_acceleration_rms_m_per_s2,
               "comfort_band": c.comfort_band}
    optional = {"pitch_acceleration_rms_rad_per_s2": c.pitch_acceleration_rms_rad_per_s2,
                "roll_acceleration_rms_rad_per_s2": c.roll_acceleration_rms_rad_per_s2,
                "seat_weighted_acceleration_rms_m_per_s2": c.seat_weighted_acceleration_rms_m_per_s2,
                "seat_comfort_band": c.seat_comfort_band,
                "vibration_dose_value_m_per_s1_75": c.vibration_dose_value_m_per_s1_75,
                "crest_factor": c.crest_factor,
                "seat_vibration_dose_value_m_per_s1_75": c.seat_vibration_dose_value_m_per_s1_75,
                "seat_crest_factor": c.seat_crest_factor}
    comfort.update({k: v for k, v in optional.items() if v is not None})
    return {
        "comfort": comfort,
        "road_holding": {"static_load_n": dict(h.static_load_n),
                         "tyre_force_rms_n": dict(h.tyre_force_rms_n),
                         "tyre_load_ratio": dict(h.tyre_load_ratio),
                         "lift_off_probability": dict(h.lift_off_probability)},
        "working_space": {"max_stroke_m": s.max_stroke_m, "stroke_rms_m": dict(s.stroke_rms_m),
                          "stroke_exceedance": dict(s.stroke_exceedance)},
        "energy_flow_w": {"road_input": e.road_input_w, "tyre_damping": e.tyre_damping_w,
                          "shock_damping": e.shock_damping_w, "loss_damping": e.loss_damping_w,
                          "coil": e.coil_w, "harvested": e.harvested_w,
                          "dissipated": e.dissipated_w, "efficiency": e.efficiency},
    }


def merit_from_groups(groups: dict, template: FiguresOfMerit, kind: str) -> FiguresOfMerit:
    """The figures of merit holding `groups` (numbers), the inverse of :func:`merit_groups`.

    Parameters
    ----------
    groups : dict
        Groups of numbers (:func:`average_groups`).
    template : FiguresOfMerit
        Figures of the same model and seat (gives the model name, the seat and the
        per-RSA harvested split's corners).
    kind : str
        What the figures are, e.g. ``"quasi-stationary"``.

    Returns
    -------
    FiguresOfMerit
        ``speed_m_per_s`` and ``frequency_hz`` None; ``harvested_per_rsa_w`` empty.
    """
    c, h, s, e = (groups["comfort"], groups["road_holding"], groups["working_space"],
                  groups["energy_flow_w"])
    comfort = Comfort(c["body_acceleration_rms_m_per_s2"], c["weighted_acceleration_rms_m_per_s2"],
                      c["comfort_band"], c.get("pitch_acceleration_rms_rad_per_s2"),
                      c.get("roll_acceleration_rms_rad_per_s2"), template.comfort.seat_m,
                      c.get("seat_weighted_acceleration_rms_m_per_s2"), c.get("seat_comfort_band"))
    holding = RoadHolding(dict(h["static_load_n"]), dict(h["tyre_force_rms_n"]),
                          dict(h["tyre_load_ratio"]), dict(h["lift_off_probability"]))
    space = WorkingSpace(s["max_stroke_m"], dict(s["stroke_rms_m"]), dict(s["stroke_exceedance"]))
    flow = EnergyFlow(e["road_input"], e["tyre_damping"], e["shock_damping"], e["loss_damping"],
                      e["coil"], e["harvested"], {})
    return FiguresOfMerit(template.model_name, kind, None, None, comfort, holding, space, flow)


def merit_leaves(groups: dict) -> tuple:
    """The measured numbers of `groups` as ``(group, key, corner)`` paths (corner None for
    a scalar), in a fixed order: constants and comfort bands left out.

    Parameters
    ----------
    groups : dict
        As :func:`merit_groups` returns.

    Returns
    -------
    tuple of tuple
    """
    leaves = []
    for group in GROUPS:
        for key, value in groups[group].items():
            if (group, key) in _CONSTANT or isinstance(value, str):
                continue
            if isinstance(value, dict):
                leaves += [(group, key, corner) for corner in value]
            else:
                leaves.append((group, key, None))
    return tuple(leaves)


def _is_rms(key: str) -> bool:
    return key in _RMS_KEYS


def _get(groups: dict, leaf: tuple) -> float:
    group, key, corner = leaf
    value = groups[group][key]
    return float(value if corner is None else value[corner])


def merit_vector(merit: FiguresOfMerit) -> tuple:
    """One run's figures as :data:`MERIT_SLOTS` floats: each leaf of :func:`merit_leaves`
    (an RMS value as its mean square), then zeros.

    Parameters
    ----------
    merit : FiguresOfMerit
        One simulated run's figures.

    Returns
    -------
    tuple of float
    """
    groups = merit_groups(merit)
    values = [_get(groups, leaf) ** 2 if _is_rms(leaf[1]) else _get(groups, leaf)
              for leaf in merit_leaves(groups)]
    return (*values, *[0.0] * (MERIT_SLOTS - len(values)))


@dataclass(frozen=True)
class MeritEstimate:
    """Monte Carlo means of one model's figures of merit with their confidence intervals.

    Parameters
    ----------
    groups : dict
        As :func:`merit_groups`, each measured number replaced by its
        :class:`~regensus.studies.montecarlo.ConfidenceInterval` (``mean``, ``low``,
        ``high``); ``comfort_band`` (and ``seat_comfort_band``) are the bands of the mean
        weighted RMS, ``static_load_n`` and ``max_stroke_m`` the case's constants.
    confidence : float
        Level of the intervals.
    realizations : int
        Runs averaged.
    """

    groups: dict
    confidence: float
    realizations: int

    @property
    def flat(self) -> dict:
        """The flat figures (:func:`flat_figures`), each a ConfidenceInterval."""
        return flat_figures(self.groups)

    def value(self, group: str, key: str, corner: str | None = None) -> ConfidenceInterval:
        """One figure's estimate, e.g. ``value("road_holding", "tyre_force_rms_n", "FL")``.

        Parameters
        ----------
        group, key : str
            The group and the figure's key in it.
        corner : str, optional
            The RSA name of a per-corner figure.

        Returns
        -------
        ConfidenceInterval
        """
        value = self.groups[group][key]
        return value if corner is None else value[corner]


def _interval(samples: np.ndarray, key: str, confidence: float) -> ConfidenceInterval:
    ci = confidence_interval(np.maximum(samples, 0.0), confidence)  # -1e-30 rounding
    if _is_rms(key):
        return ConfidenceInterval(math.sqrt(ci.mean), math.sqrt(ci.low), math.sqrt(ci.high),
                                  ci.confidence, ci.n, ci.std)
    if key in _FRACTION_KEYS:
        return ConfidenceInterval(ci.mean, ci.low, min(ci.high, 1.0), ci.confidence, ci.n, ci.std)
    return ci


def _as_simulated(merit: FiguresOfMerit) -> FiguresOfMerit:
    """`merit` with the figures only a simulated run has (VDV, crest factor) filled in, so
    its groups have a simulated run's layout."""
    seat = 0.0 if merit.comfort.seat_m is not None else None
    comfort = dataclasses.replace(
        merit.comfort, vibration_dose_value_m_per_s1_75=0.0, crest_factor=0.0,
        seat_vibration_dose_value_m_per_s1_75=seat, seat_crest_factor=seat)
    return dataclasses.replace(merit, comfort=comfort)


def simulated_merit_request(step_s: float, averaging_start_s: float, seat_m, max_stroke_m: float):
    """The request of the runs' figures of merit, or None when the runs cannot give them.

    The Wk filter needs a step of at most 1.25 ms (8 samples per period of its 100 Hz band
    limit) and a window starting at 0 or after its start-up
    (:meth:`~regensus.solvers.simulated_merit.MeritAccumulator.settling_s`).

    Parameters
    ----------
    step_s : float
        The runs' step [s].
    averaging_start_s : float
        Where their averaging window starts [s].
    seat_m : tuple of float or None
        The seat.
    max_stroke_m : float
        The allowed stroke [m].

    Returns
    -------
    request : MeritRequest or None
    warning : str or None
        Why the simulated figures are left out, when they are.
    """
    from regensus.solvers.simulated_merit import MeritAccumulator, MeritRequest
    from regensus.solvers.weighting import MIN_SAMPLES_PER_BAND_LIMIT_PERIOD, weighting

    coarsest = 1.0 / (MIN_SAMPLES_PER_BAND_LIMIT_PERIOD * weighting("Wk").high_band_limit_hz)
    if step_s > coarsest * (1.0 + 1e-12):
        return None, (f"simulated figures of merit left out: step_s = {step_s:g} s is coarser "
                      f"than the {coarsest:g} s the ISO 2631-1 Wk filter needs (the power is "
                      f"simulated as before)")
    settling = MeritAccumulator.settling_s()
    if 0 < averaging_start_s < settling:
        return None, (f"simulated figures of merit left out: the averaging starts at "
                      f"{averaging_start_s:g} s, before the {settling:.3g} s the Wk filter "
                      f"needs to settle")
    return MeritRequest(seat_m, max_stroke_m), None


def merit_estimate(first: FiguresOfMerit, vectors: np.ndarray, confidence: float) -> MeritEstimate:
    """The Monte Carlo estimate from the runs' vectors (:func:`merit_vector`).

    Parameters
    ----------
    first : FiguresOfMerit
        Figures of this model with the runs' seat (the expected ones will do: they give the
        layout and the constants); its values are not used.
    vectors : numpy.ndarray, shape (runs, MERIT_SLOTS)
        Each run's vector.
    confidence : float
        Level of the intervals, in (0, 1).

    Returns
    -------
    MeritEstimate
    """
    template = merit_groups(_as_simulated(first))
    vectors = np.asarray(vectors, dtype=float)
    groups = {g: dict(template[g]) for g in GROUPS}
    for k, (group, key, corner) in enumerate(merit_leaves(template)):
        ci = _interval(vectors[:, k], key, confidence)
        if corner is None:
            groups[group][key] = ci
        else:
            groups[group][key] = {**groups[group][key], corner: ci}
    comfort = groups["comfort"]
    comfort["comfort_band"] = comfort_band(comfort["weighted_acceleration_rms_m_per_s2"].mean)
    if "seat_comfort_band" in comfort:
        comfort["seat_comfort_band"] = comfort_band(
            comfort["seat_weighted_acceleration_rms_m_per_s2"].mean)
    return MeritEstimate(groups, float(confidence), int(vectors.shape[0]))


def average_groups(cases, weights) -> dict:
    """The weighted average of several cases' groups, RMS values through their mean squares.

    Parameters
    ----------
    cases : sequence of dict
        Groups of one model (:func:`merit_groups`), same layout.
    weights : array_like
        Non-negative weights, one per case, summing to 1.

    Returns
    -------
    dict
        Groups of the same layout: powers, fractions and mean squares averaged (RMS values the
        square roots of the averaged mean squares), the efficiency the averaged harvested over
        the averaged dissipated power, the comfort bands of the averaged weighted RMS.
    """
    w = np.asarray(weights, dtype=float)
    template = cases[0]
    groups = {g: dict(template[g]) for g in GROUPS}
    for leaf in merit_leaves(template):
        group, key, corner = leaf
        values = np.array([_get(case, leaf) for case in cases])
        mean = float(w @ (values ** 2)) if _is_rms(key) else float(w @ values)
        mean = math.sqrt(max(mean, 0.0)) if _is_rms(key) else mean
        if corner is None:
            groups[group][key] = mean
        else:
            groups[group][key] = {**groups[group][key], corner: mean}
    # The efficiency of the average is the ratio of the averaged powers, not the average of
    # the ratios (stops, harvesting nothing, would count as zeros).
    flow = groups["energy_flow_w"]
    flow["efficiency"] = flow["harvested"] / flow["dissipated"] if flow["dissipated"] > 0 else 0.0
    comfort = groups["comfort"]
    comfort["comfort_band"] = comfort_band(comfort["weighted_acceleration_rms_m_per_s2"])
    if "seat_comfort_band" in comfort:
        comfort["seat_comfort_band"] = comfort_band(
            comfort["seat_weighted_acceleration_rms_m_per_s2"])
    return groups


def _mean_of(value) -> float:
    return value.mean if isinstance(value, ConfidenceInterval) else float(value)


def flat_figures(groups: dict) -> dict:
    """The flat figures of :data:`~regensus.solvers.merit.FLAT_NAMES` from the groups.

    Parameters
    ----------
    groups : dict
        Groups of numbers (:func:`merit_groups`, :func:`average_groups`) or of intervals
        (:attr:`MeritEstimate.groups`).

    Returns
    -------
    dict
        Flat name to the value (a number, or an interval); a per-corner figure is its worst
        corner's (largest mean); pitch and roll only when the model has them.
    """
    comfort, holding, space, flow = (groups["comfort"], groups["road_holding"],
                                     groups["working_space"], groups["energy_flow_w"])

    def worst(values: dict):
        return max(values.values(), key=_mean_of)

    flat = {"harvested_power_w": flow["harvested"], "road_input_power_w": flow["road_input"],
            "dissipated_power_w": flow["dissipated"], "harvest_efficiency": flow["efficiency"],
            "body_acceleration_rms_m_per_s2": comfort["body_acceleration_rms_m_per_s2"],
            "weighted_acceleration_rms_m_per_s2": comfort["weighted_acceleration_rms_m_per_s2"]}
    for key in ("pitch_acceleration_rms_rad_per_s2", "roll_acceleration_rms_rad_per_s2"):
        if key in comfort:
            flat[key] = comfort[key]
    flat.update(tyre_force_rms_max_n=worst(holding["tyre_force_rms_n"]),
                tyre_load_ratio_max=worst(holding["tyre_load_ratio"]),
                lift_off_probability_max=worst(holding["lift_off_probability"]),
                stroke_rms_max_m=worst(space["stroke_rms_m"]),
                stroke_exceedance_max=worst(space["stroke_exceedance"]))
    return flat

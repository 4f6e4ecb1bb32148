"""What the paper does not show: where the road's power goes, and how the ride feels, for
the baseline vehicle on the paper's roads.

The full model (the whole vehicle) with the given parameters, on one track of the default
ISO 8608 road (:class:`~regensus.studies.specs.RoadSpec`): at a constant speed on each
class, and for the paper's driving cycles on the paper's classes (Fig. 17). Every number is
an expected value from the road's PSD (:func:`regensus.solvers.merit.expected_merit_grid`);
a cycle's are the cycle study's quasi-stationary values
(:func:`regensus.studies.cycle.quasi_stationary_merit`: the time average over the cycle,
stops included, of the constant-speed values at the instantaneous speed, an RMS through its
mean square), on the cycle study's speed grid, so they are its numbers without its Monte
Carlo run. Each case says how it was computed in its ``basis``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from regensus import checks
from regensus.excitation.cycles import load_cycle
from regensus.model.assembly import MODEL_NAMES, build_model
from regensus.parameters import ParameterSet
from regensus.solvers.merit import expected_merit_grid
from regensus.studies.cycle import PAPER_CLASSES, PAPER_CYCLES, quasi_stationary_merit
from regensus.studies.merits import merit_groups
from regensus.studies.specs import RoadSpec

__all__ = ["EnergyFlowCase", "baseline_energy_flow", "STEADY_CLASSES", "STEADY_SPEED_M_PER_S"]

#: The constant-speed cases: classes A to E at 20 m/s.
STEADY_CLASSES = ("A", "B", "C", "D", "E")
STEADY_SPEED_M_PER_S = 20.0

#: The cycle study's grid for the quasi-stationary values: speeds from 0 to the cycles' top
#: speed, and integration points over the road band (its expected power's).
_CYCLE_SPEED_POINTS = 81
_CYCLE_BAND_POINTS = 2001


@dataclass(frozen=True)
class EnergyFlowCase:
    """One road (and speed or cycle) of the baseline, with all its figures of merit.

    Attributes
    ----------
    label : str
        ``"class C at 20 m/s"`` or ``"NEDC on class A"``.
    road_class : str
        ISO 8608 class letter.
    cycle_name : str or None
        The driving cycle, None for a constant speed.
    speed_m_per_s : float
        The constant speed [m/s]; for a cycle its mean speed, distance over duration.
    basis : str
        How the numbers were obtained.
    groups : dict
        The expected figures of merit in the groups of
        :func:`~regensus.studies.merits.merit_groups` (``energy_flow_w``, ``comfort`` ...).
    """

    label: str
    road_class: str
    cycle_name: str | None
    speed_m_per_s: float
    basis: str
    groups: dict


def baseline_energy_flow(parameters: ParameterSet | None = None, model_name: str = "full",
                         speed_m_per_s: float = STEADY_SPEED_M_PER_S,
                         road_classes=STEADY_CLASSES, cycles=PAPER_CYCLES,
                         cycle_classes=PAPER_CLASSES) -> tuple[EnergyFlowCase, ...]:
    """Expected energy flow and figures of merit on the paper's roads and cycles.

    Parameters
    ----------
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's baseline.
    model_name : str
        The model; default ``"full"`` (the whole vehicle).
    speed_m_per_s : float
        The constant speed of the class cases [m/s], in [0, 150]; default 20.
    road_classes : sequence of str
        Classes at that speed; default A to E.
    cycles : sequence of str
        Built-in driving cycles; default NEDC, HWFET, FTP-75 (Fig. 17).
    cycle_classes : sequence of str
        The classes each cycle is driven on; default A, C, E (Fig. 17).

    Returns
    -------
    tuple of EnergyFlowCase
        The class cases in order, then the cycles class by class (Fig. 17's order).

    Raises
    ------
    InputError
        If an argument breaks its rule (one line).
    """
    params = parameters if parameters is not None else ParameterSet()
    if not isinstance(params, ParameterSet):
        raise checks.invalid("parameters", parameters, "must be a ParameterSet")
    model = build_model(checks.one_of("model_name", model_name, MODEL_NAMES), params)
    spec = RoadSpec()
    options = dict(n_tracks=spec.tracks, max_stroke_m=params.vehicle.max_stroke_m)
    steady = expected_merit_grid(model, spec.spectrum(), [speed_m_per_s], tuple(road_classes),
                                 **options)
    cases = [EnergyFlowCase(f"class {letter} at {m[0].speed_m_per_s:g} m/s", letter, None,
                            m[0].speed_m_per_s,
                            f"expected values at a constant {m[0].speed_m_per_s:g} m/s",
                            merit_groups(m[0]))
             for letter, m in steady.items()]
    loaded = [load_cycle(name) for name in cycles]
    if not loaded:
        return tuple(cases)
    speeds = np.linspace(0.0, max(c.max_speed_m_per_s for c in loaded), _CYCLE_SPEED_POINTS)
    grid = expected_merit_grid(model, spec.spectrum(), speeds, tuple(cycle_classes),
                               points=_CYCLE_BAND_POINTS, **options)
    for letter, merits in grid.items():
        for cycle in loaded:
            cases.append(EnergyFlowCase(
                f"{cycle.name} on class {letter}", letter, cycle.name, cycle.mean_speed_m_per_s,
                "quasi-stationary: the time average over the cycle (stops included) of the "
                "expected values at the instantaneous speed",
                _as_groups(quasi_stationary_merit(cycle, speeds, merits))))
    return tuple(cases)


def _as_groups(merit) -> dict:
    """The groups of :func:`~regensus.studies.merits.merit_groups`, from figures of merit or
    from groups already (what :func:`~regensus.studies.cycle.quasi_stationary_merit` returns)."""
    return merit if isinstance(merit, dict) else merit_groups(merit)

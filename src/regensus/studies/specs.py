"""Study specifications: a road, a drive and a Monte Carlo run, as small frozen plain data.

The road and cycle studies (:func:`regensus.studies.road.road_study`,
:func:`regensus.studies.cycle.cycle_study`) take these objects instead of long argument
lists. They are checked when made (one-line errors naming the field), compare by value,
pickle, and round-trip through JSON-able dicts (:meth:`to_dict` / :meth:`from_dict`), so a
sweep can write them down and a distributed run can ship them::

    road = RoadSpec("C", tracks=2)
    drive = DriveSpec(cycle="NEDC")
    runs = MonteCarloSpec(realizations=20, seed=1)
    assert RoadSpec.from_dict(json.loads(json.dumps(road.to_dict()))) == road
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from regensus import checks
from regensus.limits import MAX_WORKERS
from regensus.errors import InputError
from regensus.excitation.cycle_data import canonical_cycle_name
from regensus.excitation.cycles import DrivingCycle, load_cycle
from regensus.excitation.iso8608 import RoadSpectrum, road_class_letter
from regensus.excitation.speed import check_speed
from regensus.studies.montecarlo import check_confidence, check_realizations, check_seed

__all__ = ["COHERENCE_MODELS", "DEFAULT_DURATION_S", "DriveSpec", "MonteCarloSpec", "RoadSpec"]

#: Left-right coherence models of a two-track road: ``"isotropic"`` is Dodds and Robson's
#: (1973) isotropic surface over the vehicle's track width
#: (:func:`regensus.excitation.iso8608.isotropic_coherency`).
COHERENCE_MODELS = ("isotropic",)

#: Averaging time of a constant-speed drive when none is given [s].
DEFAULT_DURATION_S = 60.0


def _from_mapping(cls, data: Any):
    """``cls(**data)``, refusing anything but a mapping of ``cls``'s field names."""
    if not isinstance(data, Mapping):
        raise checks.invalid(f"{cls.__name__} data", data, "must be a dict of field values")
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    for key in data:
        if key not in names:
            raise checks.invalid(f"{cls.__name__} field", key, f"must be one of {', '.join(names)}")
    return cls(**data)


def _set(spec, name: str, value: Any) -> None:
    object.__setattr__(spec, name, value)


class _FieldsDict:
    """``to_dict``/``from_dict`` of a spec whose fields are all plain JSON-able values."""

    def to_dict(self) -> dict:
        """The fields as a JSON-able dict (:meth:`from_dict` gives the spec back).

        Returns
        -------
        dict
        """
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping):
        """The spec from :meth:`to_dict`'s dict (missing fields take their defaults).

        Parameters
        ----------
        data : mapping
            Field name to value.

        Returns
        -------
        RoadSpec or MonteCarloSpec
            A spec of the class it is called on.
        """
        return _from_mapping(cls, data)


@dataclass(frozen=True)
class RoadSpec(_FieldsDict):
    """An ISO 8608 random road: class, spectrum band, waviness, tracks, coherence and grid.

    Parameters
    ----------
    road_class : str, optional
        ISO 8608 class A to H (case-insensitive, stored upper case); default ``"C"``.
    n_min_cycles_per_m, n_max_cycles_per_m : float, optional
        Band of the displacement PSD [cycle/m], 0 < n_min < n_max; default 0.011 and 2.83.
    waviness : float, optional
        Waviness w of the PSD [-], > 0; default 2.0 (ISO 8608).
    tracks : int, optional
        1: the left and right wheels see the same profile (the paper); 2: two partly
        coherent tracks a track width apart. Default 1.
    coherence : str, optional
        Left-right coherence of a two-track road, one of :data:`COHERENCE_MODELS`; default
        ``"isotropic"`` (over the vehicle's ``track_width_m``). Unused for one track.
    spacing_m : float, optional
        Grid spacing of the generated profiles [m], > 0 and at most 1 / (2 n_max); default
        0.05.

    Raises
    ------
    regensus.errors.InputError
        A field breaks its rule (the message names the field).
    """

    road_class: str = "C"
    n_min_cycles_per_m: float = 0.011
    n_max_cycles_per_m: float = 2.83
    waviness: float = 2.0
    tracks: int = 1
    coherence: str = "isotropic"
    spacing_m: float = 0.05

    def __post_init__(self) -> None:
        _set(self, "road_class", road_class_letter(self.road_class, "road_class", InputError))
        for name in ("n_min_cycles_per_m", "n_max_cycles_per_m", "waviness", "spacing_m"):
            _set(self, name, checks.positive(name, getattr(self, name)))
        if self.n_min_cycles_per_m >= self.n_max_cycles_per_m:
            raise checks.invalid("n_min_cycles_per_m", self.n_min_cycles_per_m,
                                 f"must be < n_max_cycles_per_m = {self.n_max_cycles_per_m!r}")
        _set(self, "tracks", checks.integer("tracks", self.tracks, 1, 2))
        _set(self, "coherence", checks.one_of("coherence", self.coherence, COHERENCE_MODELS))
        self._check_grid_resolves_band()

    def _check_grid_resolves_band(self) -> None:
        """The grid must sample the band's shortest wavelength twice: spacing <= 1 / (2 n_max).

        At the default spacing (all the CLI has) the band's upper end is named, with the
        range it may take; a spacing given in the API is named itself.
        """
        nyquist_m = 0.5 / self.n_max_cycles_per_m
        if self.spacing_m <= nyquist_m:
            return
        if self.spacing_m != RoadSpec.spacing_m:
            raise checks.invalid("spacing_m", self.spacing_m,
                                 f"must be <= {nyquist_m:.4g} m (half the shortest wavelength "
                                 f"of the band, n_max_cycles_per_m = {self.n_max_cycles_per_m!r})")
        highest = 0.5 / self.spacing_m
        raise checks.invalid("n_max_cycles_per_m", self.n_max_cycles_per_m,
                             f"must be > n_min_cycles_per_m = {self.n_min_cycles_per_m:g} and "
                             f"<= {highest:g} cycle/m (the road is generated on a grid of "
                             f"spacing_m = {self.spacing_m:g} m, which resolves wavelengths "
                             f"down to 2 x {self.spacing_m:g} m = {2 * self.spacing_m:g} m)")

    def spectrum(self) -> RoadSpectrum:
        """The road's displacement PSD (class value at n0 = 0.1 cycle/m, this band).

        Returns
        -------
        RoadSpectrum
        """
        return RoadSpectrum.from_class(self.road_class, waviness=self.waviness,
                                       n_min_cycles_per_m=self.n_min_cycles_per_m,
                                       n_max_cycles_per_m=self.n_max_cycles_per_m)

    def with_class(self, road_class: str) -> RoadSpec:
        """The same road with another class.

        Parameters
        ----------
        road_class : str
            ISO 8608 class A to H.

        Returns
        -------
        RoadSpec
        """
        return dataclasses.replace(self, road_class=road_class)

    def same_but_class(self, other: RoadSpec) -> bool:
        """Whether ``other`` differs from this road in its class at most.

        Parameters
        ----------
        other : RoadSpec
            Another road.

        Returns
        -------
        bool
            True when one set of realizations serves both (a class only scales the PSD).
        """
        return isinstance(other, RoadSpec) and other.with_class(self.road_class) == self


@dataclass(frozen=True)
class DriveSpec:
    """How the vehicle drives: a constant speed for a time, or a driving cycle; the step.

    Give either ``speed_m_per_s`` (with ``duration_s``) or ``cycle``.

    Parameters
    ----------
    speed_m_per_s : float, optional
        Constant speed [m/s], in [0, 150] (a Monte Carlo run needs > 0).
    duration_s : float, optional
        Constant speed: averaging time after the start transient [s], > 0; default
        :data:`DEFAULT_DURATION_S` (60 s). Must be None for a cycle (it sets its duration).
        A Monte Carlo run refuses one shorter than 3 time constants of the slowest mode
        (:data:`regensus.studies.run_length.MIN_TIME_CONSTANTS`; 4.17 s for the paper's vehicle),
        and a cycle that lasts less.
    cycle : str or DrivingCycle, optional
        A built-in cycle name (NEDC, HWFET, UDDS, FTP-75; stored in its canonical
        spelling and loaded when first driven), the path of a CSV cycle file (read once,
        when the spec is made, to check it; the samples read then travel with the spec), or
        a :class:`~regensus.excitation.cycles.DrivingCycle` (its samples travel with the
        spec).
    step_s : float, optional
        Simulation step [s], > 0. Default None: the study's default
        (:func:`regensus.studies.drive.default_step_s`).
    transient_tolerance : float, optional
        Constant speed: the averaging starts when the slowest mode's envelope has fallen
        below this, in (0, 1); default 1e-6. A Monte Carlo run refuses one above exp(-3)
        (a start transient of fewer than 3 time constants).

    Raises
    ------
    regensus.errors.InputError
        A field breaks its rule (the message names the field).
    regensus.errors.DataFileError
        ``cycle`` names a CSV file that cannot be read as a cycle.
    """

    speed_m_per_s: float | None = None
    duration_s: float | None = None
    cycle: str | DrivingCycle | None = None
    step_s: float | None = None
    transient_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        if self.speed_m_per_s is None and self.cycle is None:
            raise checks.invalid("cycle", None, "must be given when speed_m_per_s is not (a "
                                 "drive is a constant speed or a cycle)")
        if self.speed_m_per_s is not None and self.cycle is not None:
            raise checks.invalid("cycle", self.cycle, "must be None when speed_m_per_s is "
                                 "given (a drive is a constant speed or a cycle, not both)")
        if self.cycle is None:
            _set(self, "speed_m_per_s", check_speed("speed_m_per_s", self.speed_m_per_s))
            duration = DEFAULT_DURATION_S if self.duration_s is None else self.duration_s
            _set(self, "duration_s", checks.positive("duration_s", duration))
        else:
            if self.duration_s is not None:
                raise checks.invalid("duration_s", self.duration_s,
                                     "must be None for a cycle (the cycle sets the duration)")
            cycle, loaded = _checked_cycle(self.cycle)
            _set(self, "cycle", cycle)
            # Not a field: kept so the cycle is read once (compared, listed and serialized
            # by `cycle` alone).
            _set(self, "_loaded_cycle", loaded)
        if self.step_s is not None:
            _set(self, "step_s", checks.positive("step_s", self.step_s))
        _set(self, "transient_tolerance", checks.in_interval(
            "transient_tolerance", self.transient_tolerance, 0.0, 1.0, closed="neither"))

    @property
    def is_cycle(self) -> bool:
        """True for a driving cycle, False for a constant speed."""
        return self.cycle is not None

    def driving_cycle(self) -> DrivingCycle:
        """The cycle this drive follows (a built-in one is loaded on the first call).

        Returns
        -------
        DrivingCycle
        """
        if self.cycle is None:
            raise checks.invalid("cycle", None, "must be given: this drive is a constant speed")
        if self.__dict__.get("_loaded_cycle") is None:
            _set(self, "_loaded_cycle", load_cycle(self.cycle))
        return self.__dict__["_loaded_cycle"]

    def to_dict(self) -> dict:
        """The fields as a JSON-able dict; a DrivingCycle becomes its name, samples and source.

        Returns
        -------
        dict
        """
        cycle = self.cycle
        if isinstance(cycle, DrivingCycle):
            cycle = {"name": cycle.name, "time_s": cycle.time_s.tolist(),
                     "speed_m_per_s": cycle.speed_m_per_s.tolist(), "source": cycle.source}
        return {"speed_m_per_s": self.speed_m_per_s, "duration_s": self.duration_s,
                "cycle": cycle, "step_s": self.step_s,
                "transient_tolerance": self.transient_tolerance}

    @classmethod
    def from_dict(cls, data: Mapping) -> DriveSpec:
        """A drive from :meth:`to_dict`'s dict (missing fields take their defaults).

        Parameters
        ----------
        data : mapping
            Field name to value; ``cycle`` may be a dict with ``name``, ``time_s``,
            ``speed_m_per_s`` and ``source``.

        Returns
        -------
        DriveSpec
        """
        if isinstance(data, Mapping) and isinstance(data.get("cycle"), Mapping):
            data = {**data, "cycle": _from_mapping(DrivingCycle, data["cycle"])}
        return _from_mapping(cls, data)


def _checked_cycle(cycle: Any) -> tuple[str | DrivingCycle, DrivingCycle | None]:
    """A cycle that moves, as stored (canonical name, path as text, or the cycle), and the
    cycle itself when it had to be read to be checked (None for a built-in name: every
    built-in cycle moves, and loading it waits until it is driven)."""
    if isinstance(cycle, str) and canonical_cycle_name(cycle) is not None:
        return canonical_cycle_name(cycle), None
    loaded = load_cycle(cycle)
    if loaded.moving_time_s <= 0:
        raise checks.invalid("cycle", loaded.name, "must move some time (the vehicle never "
                             "moves, all its speeds are 0)")
    if isinstance(cycle, DrivingCycle):
        return cycle, cycle
    return os.fspath(cycle), loaded


@dataclass(frozen=True)
class MonteCarloSpec(_FieldsDict):
    """A Monte Carlo run over road realizations.

    Realization ``r`` draws its road from ``SeedSequence(seed).spawn(realizations)[r]``, so
    the numbers depend on ``seed`` and ``realizations``, never on ``workers``.

    Parameters
    ----------
    realizations : int, optional
        Number of road realizations, >= 2 (for a confidence interval); default 100.
    seed : int, optional
        Non-negative seed of every realization; default 1.
    confidence : float, optional
        Level of the confidence interval of the mean (log scale, never below zero:
        :func:`regensus.studies.montecarlo.confidence_interval`), in (0, 1); default 0.99.
    workers : int, optional
        Worker processes, >= 1; default None (one per core, at most 8).

    Raises
    ------
    regensus.errors.InputError
        A field breaks its rule (the message names the field).
    """

    realizations: int = 100
    seed: int = 1
    confidence: float = 0.99
    workers: int | None = None

    def __post_init__(self) -> None:
        _set(self, "realizations", check_realizations(self.realizations))
        _set(self, "seed", check_seed(self.seed))
        _set(self, "confidence", check_confidence(self.confidence))
        if self.workers is not None:
            # More processes than realizations or cores do no work; a limit keeps a typo
            # such as 10**30 from being taken in silence.
            _set(self, "workers", checks.integer("workers", self.workers, minimum=1,
                                                 maximum=MAX_WORKERS))


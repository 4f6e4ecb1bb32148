"""Figures of merit of a simulated run, accumulated while it streams by.

:meth:`regensus.solvers.timedomain.TimeDomainSimulator.run` with ``merit=MeritRequest(...)``
returns a :class:`regensus.solvers.merit.FiguresOfMerit` of ``kind = "simulated"`` over its
averaging window ``[t_a, t_b]`` (the samples ``a .. b``), the same groups and flat names as
the exact figures, so studies can put Monte Carlo means beside the expected values:

- RMS of every output of :func:`regensus.model.outputs.merit_output_rows` (body acceleration
  at the COG and at the seat, pitch and roll acceleration, tyre force and stroke per corner):
  exact integrals ``int out^2 dt`` of the piecewise-linear-input trajectory over the window,
  from the run's moment sums (as the energy account), no per-sample work;
- the energy flow: the energy account's exact mean powers over the window (road input, tyre,
  shock and loss damping, coil, harvested) and the mean rate of change of stored energy
  (``road_input = dissipated + stored_change`` to rounding);
- from the samples, streamed chunk by chunk (:class:`SignalStatistics`, memory not growing
  with the run): the ISO 2631-1 Wk-weighted acceleration a_w (the digital filter of
  :func:`regensus.solvers.weighting.discretize`, started at rest at the first sample, its
  state carried across chunks), its RMS, the vibration dose value
  ``VDV = (int a_w^4 dt)^(1/4)`` [m/s^1.75] and the crest factor ``max |a_w| / RMS(a_w)``,
  and the counted fractions of time with the tyre force below minus the static load
  (lift-off) and with ``|stroke| > max_stroke_m``. Sample statistics use the samples
  ``a .. b - 1``, one per step of the window (exact for whole periods of a sampled sine).

The weighting filter forgets its start after several of its slowest time constants, so a
window starting after a skipped transient must start at least
:data:`WEIGHTING_SETTLING_TIME_CONSTANTS` of them (3.9 s for Wk) into the run; a window from
the first sample (a run taken whole, e.g. a driving cycle from standstill) is accepted, the
filter then starting at rest together with the vehicle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from regensus import checks
from regensus.model.assembly import SuspensionModel
from regensus.model.outputs import check_body_point, merit_output_rows, static_corner_loads_n
from regensus.solvers.merit import (DEFAULT_MAX_STROKE_M, Comfort, EnergyFlow, FiguresOfMerit,
                                    RoadHolding, WorkingSpace)
from regensus.solvers.weighting import comfort_band, discretize, weighting

__all__ = [
    "WEIGHTING_SETTLING_TIME_CONSTANTS",
    "MeritRequest",
    "SignalStatistics",
    "MeritAccumulator",
]

#: The averaging window of a run with merits starts at 0 or at least this many of the Wk
#: filter's slowest time constants in (e^-7 < 1e-3 of its start-up left).
WEIGHTING_SETTLING_TIME_CONSTANTS = 7.0

_WEIGHTED = ("body_acceleration_m_per_s2", "seat_acceleration_m_per_s2")


@dataclass(frozen=True)
class MeritRequest:
    """What the figures of merit of a simulated run are taken with.

    Parameters
    ----------
    seat_m : sequence of two float, optional
        A seat ``(x, y)`` on the body, metres forward and left of the COG, for its
        Wk-weighted acceleration, VDV and crest factor; default none.
    max_stroke_m : float
        Allowed stroke either side of static equilibrium [m], > 0; default 0.1.
    """

    seat_m: tuple | None = None
    max_stroke_m: float = DEFAULT_MAX_STROKE_M

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_stroke_m",
                           checks.positive("max_stroke_m", self.max_stroke_m, unit="m"))
        if self.seat_m is not None:
            try:
                seat = tuple(float(v) for v in self.seat_m)
            except (TypeError, ValueError):
                seat = ()
            if len(seat) != 2:
                raise checks.invalid("seat_m", self.seat_m, "must be two numbers (x, y): metres "
                                     "forward and left of the COG")
            object.__setattr__(self, "seat_m", seat)


class SignalStatistics:
    """Streaming statistics of sampled signals over a window of samples.

    Fed in order, chunk by chunk, the samples of one or more channels; keeps, for the
    samples ``start .. stop - 1`` only, the sums of squares and fourth powers and the largest
    magnitude per channel. With ``sos`` the channels are filtered first (from the first
    sample fed, the filter state carried across chunks), e.g. the ISO 2631-1 Wk weighting.

    Parameters
    ----------
    n_channels : int
        Channels (columns of each chunk).
    step_s : float
        Sample step [s] (the time each sample stands for).
    start, stop : int
        The window: samples ``start`` (included) to ``stop`` (excluded), ``stop > start``.
    sos : ndarray, shape (n_sections, 6), optional
        Second-order sections of a digital filter (:func:`scipy.signal.sosfilt`); default none.
    """

    def __init__(self, n_channels: int, step_s: float, start: int, stop: int,
                 sos: np.ndarray | None = None) -> None:
        self.step_s = float(step_s)
        self.start, self.stop = int(start), int(stop)
        if not 0 <= self.start < self.stop:
            raise checks.invalid("window", (start, stop), "must hold at least one sample")
        self.sos = sos
        self.zi = None if sos is None else np.zeros((sos.shape[0], n_channels, 2))
        self.square = np.zeros(n_channels)
        self.fourth = np.zeros(n_channels)
        self.peak = np.zeros(n_channels)
        self.count = 0

    def feed(self, first: int, values: np.ndarray) -> np.ndarray:
        """Take the samples ``first .. first + L - 1`` of every channel.

        Parameters
        ----------
        first : int
            Index of the chunk's first sample in the run.
        values : ndarray, shape (n_channels, L)
            The samples, one row per channel.

        Returns
        -------
        ndarray, shape (n_channels, L)
            The (filtered) samples of the chunk.
        """
        if self.sos is not None:
            values, self.zi = signal.sosfilt(self.sos, values, axis=1, zi=self.zi)
        lo = min(max(self.start - first, 0), values.shape[1])
        hi = min(max(self.stop - first, 0), values.shape[1])
        if hi > lo:
            part = values[:, lo:hi]
            squared = part * part
            self.square += squared.sum(axis=1)
            self.fourth += (squared * squared).sum(axis=1)
            self.peak = np.maximum(self.peak, np.abs(part).max(axis=1))
            self.count += hi - lo
        return values

    @property
    def rms(self) -> np.ndarray:
        """RMS over the window's samples, per channel."""
        return np.sqrt(self.square / max(self.count, 1))

    @property
    def vdv(self) -> np.ndarray:
        """``(sum x^4 step_s)^(1/4)`` per channel: the vibration dose value of an acceleration."""
        return (self.fourth * self.step_s) ** 0.25

    @property
    def crest_factor(self) -> np.ndarray:
        """``max |x| / RMS`` per channel (0 for a channel that is 0 throughout)."""
        rms = self.rms
        return np.where(rms > 0, self.peak / np.where(rms > 0, rms, 1.0), 0.0)


class MeritAccumulator:
    """The streaming part of a run's figures of merit, and their assembly at its end.

    Parameters
    ----------
    model : SuspensionModel
        The model simulated.
    request : MeritRequest
        Seat and allowed stroke.
    step_s : float
        Sample step [s], within the limits of :func:`regensus.solvers.weighting.discretize`
        for Wk (at most 1.25 ms).
    start, stop : int
        The averaging window's first and last sample (the sample statistics take
        ``start .. stop - 1``).

    Attributes
    ----------
    names : tuple of str
        The outputs of :func:`regensus.model.outputs.merit_output_rows`.
    rows : ndarray, shape (n_outputs, n_states + 4 n_corners)
        Their rows on the extended vector ``w = [x; u; u']``.
    """

    def __init__(self, model: SuspensionModel, request: MeritRequest, step_s: float, start: int,
                 stop: int) -> None:
        self.model = model
        self.request = request
        self.seat = None if request.seat_m is None else check_body_point(model, request.seat_m)
        outputs = merit_output_rows(model, self.seat)
        self.names = outputs.names
        self.rows = outputs.extended(model)
        corners = model.corner_names
        self.static = static_corner_loads_n(model)
        self.weighted = [outputs.index(n) for n in _WEIGHTED if n in outputs.names]
        self.force = [outputs.index(f"tyre_force_{c}_n") for c in corners]
        self.stroke = [outputs.index(f"stroke_{c}_m") for c in corners]
        self.levels = np.array([self.static[c] for c in corners])
        self.weighting = SignalStatistics(len(self.weighted), step_s, start, stop,
                                          discretize("Wk", step_s))
        self.start, self.stop = int(start), int(stop)
        self.lift_off = np.zeros(len(corners), dtype=np.int64)
        self.exceeded = np.zeros(len(corners), dtype=np.int64)

    @staticmethod
    def settling_s() -> float:
        """Shortest skipped transient [s] a window may start after (0 is also accepted)."""
        return WEIGHTING_SETTLING_TIME_CONSTANTS * weighting("Wk").slowest_time_constant_s

    def observe(self, first: int, values: np.ndarray) -> None:
        """Take the outputs at samples ``first .. first + L - 1``.

        Parameters
        ----------
        first : int
            Index of the chunk's first sample in the run.
        values : ndarray, shape (n_outputs, L)
            The outputs, one row each in :attr:`names` order.
        """
        self.weighting.feed(first, values[self.weighted])
        lo = min(max(self.start - first, 0), values.shape[1])
        hi = min(max(self.stop - first, 0), values.shape[1])
        if hi > lo:
            part = values[:, lo:hi]
            self.lift_off += np.count_nonzero(part[self.force] < -self.levels[:, None], axis=1)
            self.exceeded += np.count_nonzero(np.abs(part[self.stroke])
                                              > self.request.max_stroke_m, axis=1)

    def figures(self, mean_squares, powers: dict, stored_change_w: float) -> FiguresOfMerit:
        """The figures of merit once the run is over.

        Parameters
        ----------
        mean_squares : sequence of float
            Exact mean square of each output over the window, in :attr:`names` order.
        powers : dict of str to float
            Mean powers over the window [W]: ``road_work``, ``tyre_damping``,
            ``shock_damping``, ``loss_damping``, ``coil_resistance``, ``harvested_<corner>``.
        stored_change_w : float
            Stored energy at the window's end minus at its start, over its length [W].

        Returns
        -------
        FiguresOfMerit
            ``kind = "simulated"``.
        """
        rms = {n: math.sqrt(max(float(v), 0.0)) for n, v in zip(self.names, mean_squares)}
        stats = self.weighting
        vdv, crest = stats.vdv, stats.crest_factor
        aw = [float(v) for v in stats.rms]
        seat = self.seat is not None
        comfort = Comfort(
            rms["body_acceleration_m_per_s2"], aw[0], comfort_band(aw[0]),
            rms.get("pitch_acceleration_rad_per_s2"), rms.get("roll_acceleration_rad_per_s2"),
            self.seat, aw[1] if seat else None, comfort_band(aw[1]) if seat else None,
            float(vdv[0]), float(crest[0]), float(vdv[1]) if seat else None,
            float(crest[1]) if seat else None)
        corners = self.model.corner_names
        count = max(stats.count, 1)
        force = {c: rms[f"tyre_force_{c}_n"] for c in corners}
        holding = RoadHolding(dict(self.static), force,
                              {c: force[c] / self.static[c] for c in corners},
                              {c: int(n) / count for c, n in zip(corners, self.lift_off)})
        space = WorkingSpace(self.request.max_stroke_m, {c: rms[f"stroke_{c}_m"] for c in corners},
                             {c: int(n) / count for c, n in zip(corners, self.exceeded)})
        harvested = {c: float(powers[f"harvested_{c}"]) for c in corners}
        flow = EnergyFlow(float(powers["road_work"]), float(powers["tyre_damping"]),
                          float(powers["shock_damping"]), float(powers["loss_damping"]),
                          float(powers["coil_resistance"]), float(sum(harvested.values())),
                          harvested, float(stored_change_w))
        return FiguresOfMerit(self.model.name, "simulated", None, None, comfort, holding, space,
                              flow)

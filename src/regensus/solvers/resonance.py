"""Where a model's frequency response has its structure: resonance bands from modal analysis.

A frequency grid chosen by a user may step over a resonance (``0 to 1e12 Hz in 11 points``)
or stop short of its top. The damped natural frequencies and damping ratios of the model
say where the response peaks and how narrow each peak is (half-power width about
2 zeta f_n), so :func:`resonance_samples` adds frequencies that resolve every resonance in a
range, whatever the grid, and :func:`grid_resolution` says whether a grid can represent
the curve it samples, and which spacing or number of points would.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from regensus.model.assembly import SuspensionModel
from regensus.model.modal import modal_analysis

__all__ = ["Resonance", "GridResolution", "resonances", "resonance_samples", "grid_resolution"]

#: A resonance band is sampled from f_n / BAND_FACTOR to f_n * BAND_FACTOR.
BAND_FACTOR = 3.0
#: Samples per half-power width inside a band (and at most MAX_BAND_SAMPLES per band).
SAMPLES_PER_WIDTH = 8
MAX_BAND_SAMPLES = 4000
#: A grid represents a resonance when its spacing is at most this share of the half-power width.
SPACING_PER_WIDTH = 0.25


@dataclass(frozen=True)
class Resonance:
    """One oscillatory mode seen as a resonance of the frequency response.

    Attributes
    ----------
    natural_frequency_hz : float
        |lambda| / (2 pi) [Hz].
    damped_frequency_hz : float
        |Im lambda| / (2 pi) [Hz].
    damping_ratio : float
        -Re lambda / |lambda|.
    dominant_dof : str
        The freedom that holds most of the mode's energy.
    """

    natural_frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    dominant_dof: str

    @property
    def half_power_width_hz(self) -> float:
        """Width of the resonance peak at half its height, about 2 zeta f_n [Hz]."""
        return 2.0 * self.damping_ratio * self.natural_frequency_hz


def resonances(model: SuspensionModel) -> tuple[Resonance, ...]:
    """The oscillatory modes of `model`, lowest first.

    Parameters
    ----------
    model : SuspensionModel
        The assembled model.

    Returns
    -------
    tuple of Resonance
    """
    return tuple(Resonance(m.natural_frequency_hz, m.damped_frequency_hz, m.damping_ratio,
                           m.dominant_dof)
                 for m in modal_analysis(model).oscillatory_modes)


def resonance_samples(model: SuspensionModel, fmin_hz: float, fmax_hz: float) -> np.ndarray:
    """Frequencies that resolve every resonance of `model` between two bounds [Hz].

    Around each mode, geometric samples from f_n / 3 to 3 f_n (clipped to the bounds), at
    least 8 per half-power width (at most 4000 per mode; the peak refinement does the rest).

    Parameters
    ----------
    model : SuspensionModel
        The assembled model.
    fmin_hz, fmax_hz : float
        The range [Hz], 0 <= fmin_hz <= fmax_hz.

    Returns
    -------
    ndarray
        Sorted, unique frequencies inside [fmin_hz, fmax_hz] (possibly empty).
    """
    parts = [np.empty(0)]
    for r in resonances(model):
        lo = max(fmin_hz, r.natural_frequency_hz / BAND_FACTOR)
        hi = min(fmax_hz, r.natural_frequency_hz * BAND_FACTOR)
        if not lo < hi:
            continue
        # Relative step: an eighth of the relative half-power width 2 zeta (at most 5 %).
        step = min(2.0 * max(r.damping_ratio, 1e-12) / SAMPLES_PER_WIDTH, 0.05)
        n = int(min(MAX_BAND_SAMPLES, math.ceil(math.log(hi / lo) / math.log1p(step)) + 1))
        parts.append(np.geomspace(lo, hi, max(n, 3)))
    return np.unique(np.concatenate(parts))


@dataclass(frozen=True)
class GridResolution:
    """A grid too coarse for a resonance it contains, and what would do.

    Attributes
    ----------
    resonance : Resonance
        The narrowest resonance inside the grid that the grid does not resolve.
    spacing_hz : float
        The grid's largest spacing near that resonance [Hz].
    needed_spacing_hz : float
        The largest spacing that resolves it, a quarter of its half-power width [Hz].
    needed_points : int
        Points of a linear grid over the same range with that spacing.
    """

    resonance: Resonance
    spacing_hz: float
    needed_spacing_hz: float
    needed_points: int

    def message(self, max_points: int | None = None) -> str:
        """One line for the user: what is not resolved and what grid would be.

        Parameters
        ----------
        max_points : int, optional
            The most points a grid may have; when more are needed the line says so and
            asks for a narrower range. Default None (no limit).

        Returns
        -------
        str
        """
        r = self.resonance
        text = (f"a frequency spacing of {self.spacing_hz:.4g} Hz cannot represent the "
                f"resonance at {r.damped_frequency_hz:.4g} Hz ({r.dominant_dof}, half-power "
                f"width {r.half_power_width_hz:.3g} Hz): the curve needs a spacing <= "
                f"{self.needed_spacing_hz:.3g} Hz")
        if max_points is not None and self.needed_points > max_points:
            widest = self.needed_spacing_hz * (max_points - 1)
            return text + (f", more than the {max_points} points allowed over this range: "
                           f"narrow it to at most {widest:.4g} Hz (the peaks reported are "
                           f"located exactly all the same)")
        return text + (f", i.e. {self.needed_points} points or more over this range (the "
                       f"peaks reported are located exactly all the same)")


def grid_resolution(model: SuspensionModel, frequency_hz) -> GridResolution | None:
    """Whether a frequency grid resolves every resonance of `model` inside it.

    A resonance whose damped frequency lies inside the grid is resolved when the grid's
    spacing around it is at most a quarter of its half-power width (2 zeta f_n).

    Parameters
    ----------
    model : SuspensionModel
        The assembled model.
    frequency_hz : array_like
        Increasing frequencies [Hz].

    Returns
    -------
    GridResolution or None
        The narrowest unresolved resonance, or None when the grid resolves them all.
    """
    f = np.asarray(frequency_hz, dtype=float)
    if f.size < 2:
        return None
    worst = None
    for r in resonances(model):
        if not f[0] <= r.damped_frequency_hz <= f[-1]:
            continue
        k = int(np.clip(np.searchsorted(f, r.damped_frequency_hz), 1, f.size - 1))
        spacing = float(np.max(np.diff(f[max(k - 2, 0):k + 2])))
        needed = SPACING_PER_WIDTH * r.half_power_width_hz
        if spacing > needed and (worst is None or needed < worst.needed_spacing_hz):
            points = int(math.ceil((f[-1] - f[0]) / needed)) + 1
            worst = GridResolution(r, spacing, needed, points)
    return worst

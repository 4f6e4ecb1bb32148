"""Expected harvested power on a random road at constant speed, without simulation.

At speed v a wheel d behind the front axle on track k sees y(t) = z_k(v t - d). With the
one-sided spatial PSD Gd(n) of the road, the inputs' one-sided temporal cross spectra are

    G_jl(f) = coh_jl(n) Gd(n) / v * exp(-i 2 pi n (d_j - d_l)),   n = f / v,

with coh = 1 for wheels on the same track and the isotropic coherency rho(n) between the
left and right tracks. With H(f) the coil current per unit road displacement
(:func:`regensus.solvers.frequency.current_transfer`), the mean harvested power of RSA i is

    E[P_i] = R_e integral_0^inf sum_jl H_ij(f) G_jl(f) conj(H_il(f)) df,

integrated here over the road's band in spatial frequency (df = v dn).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from regensus import checks
from regensus.solvers.frequency import current_transfer
from regensus.model.assembly import SuspensionModel
from regensus.excitation.iso8608 import RoadSpectrum, isotropic_coherency

__all__ = ["ExpectedPower", "WheelGeometry", "expected_power", "expected_total_power_vs_speed",
           "spatial_grid", "wheel_input_cross_spectrum"]


@dataclass(frozen=True)
class ExpectedPower:
    """Expected (mean) harvested power at one constant speed.

    Attributes
    ----------
    model_name : str
        The model.
    speed_m_per_s : float
        The speed [m/s].
    per_rsa_power_w : dict of str to float
        Mean harvested power of each RSA [W].
    total_power_w : float
        Their sum [W] (the model's own total, not scaled to a vehicle).
    """

    model_name: str
    speed_m_per_s: float
    per_rsa_power_w: dict
    total_power_w: float


def spatial_grid(spectrum: RoadSpectrum, points: int) -> np.ndarray:
    """The spatial frequencies the expected values are integrated on [cycle/m].

    Log spacing over the road's band resolves both the body modes (low n) and the wheel hop
    (high n).

    Parameters
    ----------
    spectrum : RoadSpectrum
        The road's band.
    points : int
        Number of points (odd for Simpson's rule on whole pairs of intervals).

    Returns
    -------
    ndarray, shape (points,)
    """
    return np.geomspace(spectrum.n_min_cycles_per_m, spectrum.n_max_cycles_per_m, points)


@dataclass(frozen=True)
class WheelGeometry:
    """All the wheel inputs' cross spectrum takes from a model: hashable, for caches.

    Two models with equal geometries (the harvester, masses or springs may differ) have the
    same wheel inputs on the same road.

    Attributes
    ----------
    delays_m : tuple of float
        Each corner's distance behind the front axle [m], in corner order.
    tracks : tuple of int
        Each corner's track (0 left, 1 right).
    n_tracks : {1, 2}
        1: left and right tracks identical; 2: coherent by the isotropic coherency.
    track_width_m : float or None
        Separation of the tracks [m] on two tracks; None on one (it plays no part).
    """

    delays_m: tuple
    tracks: tuple
    n_tracks: int
    track_width_m: float | None

    @classmethod
    def of(cls, model: SuspensionModel, n_tracks: int = 1,
           track_width_m: float | None = None) -> WheelGeometry:
        """The geometry of `model`'s wheels on `n_tracks` tracks.

        Parameters
        ----------
        model : SuspensionModel
            Gives the corners: their delays and tracks.
        n_tracks : {1, 2}
            As in :func:`wheel_input_cross_spectrum`; default 1.
        track_width_m : float, optional
            Separation of the tracks [m] (two tracks); default the vehicle's track width.

        Returns
        -------
        WheelGeometry
        """
        width = None
        if n_tracks != 1:
            width = model.vehicle.track_width_m if track_width_m is None else float(track_width_m)
        return cls(tuple(float(c.behind_front_axle_m) for c in model.corners),
                   tuple(int(c.track) for c in model.corners), n_tracks, width)

    def cross_spectrum(self, spectrum: RoadSpectrum, speed_m_per_s: float,
                       n_cycles_per_m: np.ndarray) -> np.ndarray:
        """The cross spectrum of :func:`wheel_input_cross_spectrum` for these wheels.

        Parameters
        ----------
        spectrum : RoadSpectrum
            The road's displacement PSD.
        speed_m_per_s : float
            Constant speed v [m/s], > 0 (not checked here).
        n_cycles_per_m : ndarray, shape (nf,)
            Spatial frequencies n [cycle/m].

        Returns
        -------
        ndarray, complex, shape (nf, n_corners, n_corners)
            ``G[f, j, l]`` [m^2/Hz], Hermitian in (j, l).
        """
        n = np.asarray(n_cycles_per_m, dtype=float)
        corners = len(self.delays_m)
        phase = np.exp(-2j * np.pi * n[:, None] * np.array(self.delays_m)[None, :])  # (nf, wheel)
        G = spectrum.psd(n) / speed_m_per_s  # temporal PSD per Hz at f = v n
        if self.n_tracks == 1:
            coupling = np.ones((n.size, corners, corners))
        else:
            rho = isotropic_coherency(n, self.track_width_m, spectrum.waviness)
            tracks = np.array(self.tracks)
            same = tracks[:, None] == tracks[None, :]
            coupling = np.where(same[None], 1.0, rho[:, None, None])
        return coupling * phase[:, :, None] * np.conj(phase[:, None, :]) * G[:, None, None]


def wheel_input_cross_spectrum(model: SuspensionModel, spectrum: RoadSpectrum, speed_m_per_s: float,
                               n_cycles_per_m: np.ndarray, n_tracks: int = 1,
                               track_width_m: float | None = None) -> np.ndarray:
    """One-sided temporal cross spectrum of the road displacements under the wheels.

    ``G_jl(f) = coh_jl(n) Gd(n) / v exp(-i 2 pi n (d_j - d_l))`` at ``f = v n`` (see the
    module docstring), per Hz: the wheels' delays behind the front axle and, on two
    tracks, the isotropic left-right coherency.

    Parameters
    ----------
    model : SuspensionModel
        Gives the corners: their delays and tracks.
    spectrum : RoadSpectrum
        The road's displacement PSD.
    speed_m_per_s : float
        Constant speed v [m/s], > 0 (not checked here).
    n_cycles_per_m : ndarray, shape (nf,)
        Spatial frequencies n [cycle/m].
    n_tracks : {1, 2}
        1 (default): left and right tracks identical; 2: coherent by the isotropic
        coherency over `track_width_m`.
    track_width_m : float, optional
        Separation of the tracks [m]; default the vehicle's track width.

    Returns
    -------
    ndarray, complex, shape (nf, n_corners, n_corners)
        ``G[f, j, l]`` [m^2/Hz], Hermitian in (j, l).
    """
    geometry = WheelGeometry.of(model, n_tracks, track_width_m)
    return geometry.cross_spectrum(spectrum, speed_m_per_s, n_cycles_per_m)


def expected_power(model: SuspensionModel, spectrum: RoadSpectrum, speed_m_per_s: float,
                   n_tracks: int = 1, track_width_m: float | None = None,
                   points: int = 4001) -> ExpectedPower:
    """Expected harvested power of each RSA at a constant speed.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    spectrum : RoadSpectrum
        The road's displacement PSD and band.
    speed_m_per_s : float
        Constant speed [m/s], >= 0 (0 gives no power).
    n_tracks : {1, 2}
        1 (default): left and right tracks identical (the paper); 2: correlated by the
        isotropic coherency over `track_width_m`.
    track_width_m : float, optional
        Separation of the tracks [m]; default the vehicle's track width.
    points : int
        Integration points over the band (log-spaced, Simpson's rule); default 4001.

    Returns
    -------
    ExpectedPower
    """
    v = checks.non_negative("speed_m_per_s", speed_m_per_s, unit="m/s")
    if n_tracks not in (1, 2):
        raise checks.invalid("n_tracks", n_tracks, "must be 1 or 2")
    names = model.corner_names
    if v == 0:
        return ExpectedPower(model.name, 0.0, {c: 0.0 for c in names}, 0.0)
    n = spatial_grid(spectrum, points)
    with np.errstate(over="ignore", invalid="ignore"):  # out-of-range speeds: checked below
        per_rsa = _expected_per_rsa(model, spectrum, v, n, n_tracks, track_width_m)
    if not np.all(np.isfinite(per_rsa)):
        raise checks.invalid("speed_m_per_s", v,
                             f"must keep the expected power over {spectrum.n_min_cycles_per_m:g} to "
                             f"{spectrum.n_max_cycles_per_m:g} cycle/m finite (it is not finite: "
                             f"speed or band out of range)")
    return ExpectedPower(model.name, v, {c: float(p) for c, p in zip(names, per_rsa)},
                         float(per_rsa.sum()))


def _expected_per_rsa(model, spectrum, v, n, n_tracks, track_width_m) -> np.ndarray:
    H = current_transfer(model, v * n)  # (nf, rsa, wheel) [A/m]
    cross = wheel_input_cross_spectrum(model, spectrum, v, n, n_tracks, track_width_m)
    integrand = np.real(np.einsum("fij,fjl,fil->fi", H, cross, np.conj(H)))
    mean_square_current = simpson(integrand * v, x=n, axis=0)
    return model.harvester.load_resistance_ohm * mean_square_current


def expected_total_power_vs_speed(model: SuspensionModel, spectrum: RoadSpectrum, speeds_m_per_s,
                                  n_tracks: int = 1, points: int = 2001) -> np.ndarray:
    """Expected total harvested power [W] at each of several constant speeds.

    Parameters
    ----------
    model : SuspensionModel
        The model.
    spectrum : RoadSpectrum
        The road's displacement PSD and band.
    speeds_m_per_s : array_like
        Constant speeds [m/s], >= 0.
    n_tracks : {1, 2}
        As in :func:`expected_power`; default 1.
    points : int
        Integration points over the band; default 2001.

    Returns
    -------
    ndarray, shape (n_speeds,)
    """
    return np.array([expected_power(model, spectrum, float(v), n_tracks, points=points).total_power_w
                     for v in np.atleast_1d(speeds_m_per_s)])

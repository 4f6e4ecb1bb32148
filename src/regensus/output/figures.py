"""The paper's figures: run the study behind each, write its PNG, SVG and CSV.

Every figure writes ``figNN.png``, ``figNN.svg`` and ``figNN.csv`` (the numbers behind it;
columns in ``docs/cli.md``) into the output directory, each written then renamed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from regensus.output import plots
from regensus.excitation.cycles import load_cycle
from regensus.errors import InputError
from regensus.output.files import save_figure, write_csv
from regensus.parameters import ParameterSet

__all__ = ["FIGURES", "FigureOutput", "make_figure", "StudyCache"]

#: Figure numbers this module makes, with what each shows.
FIGURES = {
    7: "total power transmissibility: full vs quarter, full vs half",
    8: "power transmissibility of each RSA of the full model (front right excited)",
    9: "the sine road profile",
    10: "total averaged harvested power vs speed on the sine road",
    11: "top view of the COG positions a, b, c",
    12: "power transmissibility of each RSA for the COG positions",
    13: "total power transmissibility for the COG positions",
    14: "ISO 8608 road classes A, C, E as time histories at 20 km/h",
    15: "speed traces of NEDC, HWFET, FTP-75",
    17: "cycle-averaged power with 99 % confidence: classes A, C, E x NEDC, HWFET, FTP-75",
}


@dataclass
class StudyCache:
    """Studies shared by several figures (Figs 7 and 8; 12 and 13), run once."""

    parameters: ParameterSet
    realizations: int = 100
    seed: int = 1
    confidence: float = 0.99
    workers: int | None = None
    progress: object = None
    sine_method: str = "time"
    sine_amplitude_m: float = 0.03
    sine_wavelength_m: float = 1.0
    _store: dict = field(default_factory=dict)

    def get(self, key, build):
        if key not in self._store:
            self._store[key] = build()
        return self._store[key]

    def models(self):
        from regensus.studies.frequency import compare_models

        return self.get("models", lambda: compare_models(self.parameters))

    def cog(self):
        from regensus.studies.frequency import compare_cog_positions

        return self.get("cog", lambda: compare_cog_positions(self.parameters))

    def sine(self):
        from regensus.studies.sine import sine_speed_study

        return self.get("sine", lambda: sine_speed_study(amplitude_m=self.sine_amplitude_m,
                                                         wavelength_m=self.sine_wavelength_m,
                                                         method=self.sine_method,
                                                         parameters=self.parameters))

    def cycles(self):
        from regensus.studies.cycle import run_cycle_study

        def build():
            return run_cycle_study(realizations=self.realizations, seed=self.seed,
                                   confidence=self.confidence, parameters=self.parameters,
                                   workers=self.workers, progress=self.progress)
        return self.get("cycles", build)


@dataclass(frozen=True)
class FigureOutput:
    number: int
    png: Path
    svg: Path
    csv: Path
    caption: str
    data: dict


def _save(fig, out: Path, stem: str) -> tuple[Path, Path]:
    png = save_figure(fig, out / f"{stem}.png")
    svg = save_figure(fig, out / f"{stem}.svg")
    plots.close(fig)
    return png, svg


def _transmissibility_columns(results, prefix_by_key) -> dict:
    first = next(iter(results.values()))
    columns = {"frequency_hz": first.frequency_hz}
    for key, r in results.items():
        prefix = prefix_by_key(key)
        for rsa, values in r.per_rsa_w_per_m2.items():
            columns[f"{prefix}_{rsa}_w_per_m2"] = values
        columns[f"{prefix}_total_w_per_m2"] = r.total_w_per_m2
    return columns


def make_figure(number: int, out: Path, cache: StudyCache) -> FigureOutput:
    """Run the study behind figure `number` (see :data:`FIGURES`) and write its files."""
    if number not in FIGURES:
        raise InputError(f"figure {number!r}: unknown; this tool makes figures "
                         f"{', '.join(str(k) for k in FIGURES)} (Fig. 16 is the paper's flow diagram)")
    stem = f"fig{number:02d}"
    params = cache.parameters
    if number == 7:
        comparison = cache.models()
        fig = plots.plot_fig7(comparison)
        columns = {"frequency_hz": comparison.frequency_hz}
        for name, r in comparison.results.items():
            columns[f"{name}_total_w_per_m2"] = r.total_w_per_m2
        data = {name: {"excited_wheel": r.excitation,
                       "peaks": [(p.frequency_hz, p.total_w_per_m2) for p in r.peaks]}
                for name, r in comparison.results.items()}
        caption = ("Fig. 7: total power output transmissibility (mean harvested power over the squared "
                   "road amplitude) with one wheel excited: (a) full vs quarter, (b) full vs half.")
    elif number == 8:
        full = cache.models()["full"]
        fig = plots.plot_fig8(full)
        columns = _transmissibility_columns({"full": full}, lambda k: k)
        data = {"peaks": [(p.frequency_hz, p.total_w_per_m2) for p in full.peaks]}
        caption = "Fig. 8: power transmissibility of each RSA of the full model, front right wheel excited."
    elif number == 9:
        from regensus.excitation.roads import SineRoad

        road = SineRoad(cache.sine_amplitude_m, cache.sine_wavelength_m)
        fig = plots.plot_fig9(road.amplitude_m, road.wavelength_m)
        s = np.linspace(0.0, 5.0, 501)
        columns = {"distance_m": s, "elevation_m": road.evaluate(s, 0)[0]}
        data = {"amplitude_m": road.amplitude_m, "wavelength_m": road.wavelength_m}
        caption = (f"Fig. 9: the sine road, amplitude {road.amplitude_m:g} m, wavelength "
                   f"{road.wavelength_m:g} m, the same under left and right wheels.")
    elif number == 10:
        study = cache.sine()
        fig = plots.plot_fig10(study)
        columns = {"speed_m_per_s": study.speeds_m_per_s}
        for name, r in study.results.items():
            columns[f"{name}_total_power_w"] = r.total_power_w
            columns[f"{name}_vehicle_scaled_power_w"] = r.vehicle_scale * r.total_power_w
        data = {name: {"total_power_w": r.total_power_w, "vehicle_scale": r.vehicle_scale}
                for name, r in study.results.items()}
        caption = ("Fig. 10: total averaged harvested power against speed on the sine road: full, "
                   "2 x half and 4 x quarter (exact time-domain simulation, averaged over whole road "
                   "periods after the transient).")
    elif number == 11:
        cog = cache.cog()
        fig = plots.plot_cog_positions(cog.distances_m, params.vehicle.wheelbase_m,
                                       params.vehicle.track_width_m)
        positions = list(cog.distances_m)
        columns = {"position": positions}
        for key in ("cog_to_front_axle_m", "cog_to_rear_axle_m", "cog_to_left_track_m",
                    "cog_to_right_track_m"):
            columns[key] = [cog.distances_m[p][key] for p in positions]
        data = cog.distances_m
        caption = ("Fig. 11: top view of the centre of gravity positions: a shifted right, b shifted "
                   "to the front, c both, each by half the distance from the geometric centre.")
    elif number in (12, 13):
        cog = cache.cog()
        fig = plots.plot_fig12(cog) if number == 12 else plots.plot_fig13(cog)
        columns = _transmissibility_columns(cog.results, lambda k: f"cog_{k}")
        data = {p: {"peaks": [(k.frequency_hz, k.total_w_per_m2) for k in r.peaks]}
                for p, r in cog.results.items()}
        caption = ("Fig. 12: power transmissibility of each RSA of the full model for the COG positions, "
                   "front right wheel excited." if number == 12 else
                   "Fig. 13: total power transmissibility of the full model for the COG positions, "
                   "front right wheel excited.")
    elif number == 14:
        from regensus.excitation.roads import RoadSpectrum, generate_road
        from regensus.excitation.wheel_inputs import wheel_inputs
        from regensus.model.assembly import build_model

        speed = 20.0 / 3.6
        time_s = np.arange(0.0, 10.0 + 1e-9, 1e-3)
        quarter = build_model("quarter", params)
        profiles = {}
        for letter in ("A", "C", "E"):
            road = generate_road(RoadSpectrum.from_class(letter), 80.0, 0.05, rng=cache.seed)
            profiles[letter] = wheel_inputs(quarter, road, speed, time_s).displacement_m[:, 0]
        fig = plots.plot_fig14(time_s, profiles, speed)
        columns = {"time_s": time_s, **{f"class_{k}_elevation_m": v for k, v in profiles.items()}}
        data = {k: {"rms_m": float(np.sqrt(np.mean(v ** 2)))} for k, v in profiles.items()}
        caption = ("Fig. 14: ISO 8608 road profiles of classes A, C and E (same seed, so the classes "
                   "differ only by scale) under a wheel at 20 km/h.")
    elif number == 15:
        cycles = [load_cycle(name) for name in ("NEDC", "HWFET", "FTP-75")]
        fig = plots.plot_fig15(cycles)
        columns = {"cycle": [], "time_s": [], "speed_m_per_s": []}
        for c in cycles:
            columns["cycle"] += [c.name] * c.time_s.size
            columns["time_s"] += list(c.time_s)
            columns["speed_m_per_s"] += list(c.speed_m_per_s)
        data = {c.name: {"duration_s": c.duration_s, "distance_m": c.distance_m,
                         "mean_speed_m_per_s": c.mean_speed_m_per_s,
                         "max_speed_m_per_s": c.max_speed_m_per_s} for c in cycles}
        caption = "Fig. 15: speed traces of the NEDC, HWFET and FTP-75 driving cycles."
    else:  # 17
        study = cache.cycles()
        fig = plots.plot_fig17(study)
        keys = ("road_class", "cycle", "model", "vehicle_scale", "mean_total_power_w", "ci_low_w",
                "ci_high_w", "scaled_mean_total_power_w", "scaled_ci_low_w", "scaled_ci_high_w",
                "mean_moving_power_w", "ci_moving_low_w", "ci_moving_high_w",
                "expected_total_power_w", "expected_moving_power_w", "realizations")
        columns = {k: [] for k in keys}
        for (letter, cycle, model), case in study.cases.items():
            s = case.vehicle_scale
            row = dict(road_class=letter, cycle=cycle, model=model, vehicle_scale=s,
                       mean_total_power_w=case.mean_total_power_w, ci_low_w=case.ci_low_w,
                       ci_high_w=case.ci_high_w, scaled_mean_total_power_w=s * case.mean_total_power_w,
                       scaled_ci_low_w=s * case.ci_low_w, scaled_ci_high_w=s * case.ci_high_w,
                       mean_moving_power_w=case.mean_moving_power_w,
                       ci_moving_low_w=case.ci_moving_low_w, ci_moving_high_w=case.ci_moving_high_w,
                       expected_total_power_w=case.expected_total_power_w,
                       expected_moving_power_w=case.expected_moving_power_w,
                       realizations=case.realizations_w.size)
            for k in keys:
                columns[k].append(row[k])
        data = {"realizations": study.realizations, "seed": study.seed, "confidence": study.confidence}
        caption = (f"Fig. 17: total averaged harvested power over each cycle (stops included), mean of "
                   f"{study.realizations} road realizations with its {100 * study.confidence:g} % "
                   f"confidence interval; quarter x 4 and half x 2 scaled to the vehicle.")
    png, svg = _save(fig, out, stem)
    csv = write_csv(out / f"{stem}.csv", columns, caption)
    return FigureOutput(number, png, svg, csv, caption, data)

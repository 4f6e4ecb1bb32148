"""CLI commands of the random-road studies: ``road``, ``cycle`` and ``figure``."""

from __future__ import annotations

import click

from regensus.errors import InputError

__all__ = ["register"]

MODEL_OPTION = click.Choice(("quarter", "half", "full", "all"))


def _models(name: str) -> tuple[str, ...]:
    return ("quarter", "half", "full") if name == "all" else (name,)


def _band(n_min, n_max) -> dict:
    band = {}
    if n_min is not None:
        band["n_min_cycles_per_m"] = n_min
    if n_max is not None:
        band["n_max_cycles_per_m"] = n_max
    return band


def _road_options(func):
    func = click.option("--n-max", type=float, default=None,
                        help="Upper band edge [cycle/m] (default 2.83).")(func)
    func = click.option("--n-min", type=float, default=None,
                        help="Lower band edge [cycle/m] (default 0.011).")(func)
    func = click.option("--tracks", type=click.IntRange(1, 2), default=1, show_default=True,
                        help="1: left = right track (the paper); 2: isotropic coherence over "
                             "the track width.")(func)
    func = click.option("--road-class", default="C", show_default=True,
                        help="ISO 8608 class A..H.")(func)
    return func


def register(cli) -> None:
    from regensus.cli import common_options
    from regensus.cli.progress import ProgressBar

    @cli.command()
    @click.option("--model", "model_name", type=MODEL_OPTION, default="all", show_default=True)
    @click.option("--speed", type=float, default=20.0, show_default=True,
                  help="Constant speed [m/s].")
    @_road_options
    @click.option("--realizations", type=int, default=0, show_default=True,
                  help="Monte Carlo road realizations (0: expected value only; else >= 2).")
    @click.option("--seed", type=int, default=1, show_default=True)
    @click.option("--duration", type=float, default=60.0, show_default=True,
                  help="Monte Carlo: averaging time after the transient [s].")
    @click.option("--confidence", type=float, default=0.99, show_default=True)
    @click.option("--step", "step_s", type=float, default=None,
                  help="Monte Carlo simulation step [s] (default 1e-3, finer when the road "
                       "content at this speed needs it).")
    @click.option("--quiet", is_flag=True, help="No progress bar.")
    @common_options
    def road(ctx, model_name, speed, road_class, tracks, n_min, n_max, realizations, seed, duration,
             confidence, step_s, quiet):
        """Expected harvested power at constant speed on an ISO 8608 road (and a Monte Carlo
        estimate with its confidence interval)."""
        from regensus.studies.road import constant_speed_road_study

        if realizations < 0 or realizations == 1:
            raise InputError(f"--realizations {realizations}: must be 0 (expected value only) or >= 2")
        bar = ProgressBar(realizations, "realizations", enabled=not (quiet or ctx.as_json))
        study = constant_speed_road_study(_models(model_name), road_class, speed, realizations, seed,
                                          duration, confidence, tracks, ctx.parameters,
                                          step_s=step_s, band=_band(n_min, n_max),
                                          progress=bar.update)
        bar.close()
        data = {"road_class": study.road_class, "speed_m_per_s": study.speed_m_per_s,
                "tracks": tracks}
        lines = [f"ISO 8608 class {study.road_class} at {speed:g} m/s ({tracks} track(s)); each "
                 f"model's own total"]
        for name, r in study.results.items():
            entry = {"expected_total_power_w": r.expected_total_power_w,
                     "expected_power_per_rsa_w": r.expected_power_per_rsa_w,
                     "vehicle_scale": r.vehicle_scale}
            line = f"  {name:8s} expected {r.expected_total_power_w:.6g} W"
            if r.realizations_w is not None:
                entry.update(mean_total_power_w=r.mean_total_power_w, ci_low_w=r.ci_low_w,
                             ci_high_w=r.ci_high_w, confidence=study.confidence,
                             realizations_w=r.realizations_w)
                line += (f"; Monte Carlo {r.mean_total_power_w:.6g} W, {100 * study.confidence:g} % CI "
                         f"[{r.ci_low_w:.6g}, {r.ci_high_w:.6g}] over {study.realizations} roads")
            line += f"  (x{r.vehicle_scale} = {r.vehicle_scale * r.expected_total_power_w:.6g} W per vehicle)"
            data[name] = entry
            lines.append(line)
        if study.realizations:
            data.update(realizations=study.realizations, seed=seed, duration_s=study.duration_s,
                        transient_s=study.transient_s)
        out = ctx.output_dir()
        if out is not None:
            from regensus.output import plots
            from regensus.output.files import save_figure, write_csv, write_json

            write_json(out / "road.json", data)
            names = list(study.results)
            r = [study.results[n] for n in names]
            columns = {"model": names, "vehicle_scale": [x.vehicle_scale for x in r],
                       "expected_total_power_w": [x.expected_total_power_w for x in r]}
            mc = study.realizations > 0
            if mc:
                columns.update(mean_total_power_w=[x.mean_total_power_w for x in r],
                               ci_low_w=[x.ci_low_w for x in r], ci_high_w=[x.ci_high_w for x in r])
            write_csv(out / "road.csv", columns, f"class {study.road_class} at {speed:g} m/s; "
                      f"each model's own total")
            fig = plots.plot_model_powers(
                names, [x.vehicle_scale for x in r], [x.expected_total_power_w for x in r],
                [x.mean_total_power_w for x in r] if mc else None,
                [x.ci_low_w for x in r] if mc else None, [x.ci_high_w for x in r] if mc else None,
                title=f"ISO 8608 class {study.road_class} at {speed:g} m/s")
            save_figure(fig, out / "road.png")
            plots.close(fig)
            lines.append(f"wrote road.json, road.csv and road.png to {out}")
        ctx.emit(data, "\n".join(lines))

    @cli.command()
    @click.option("--model", "model_name", type=MODEL_OPTION, default="all", show_default=True)
    @click.option("--cycle", "cycle_name", default="NEDC", show_default=True,
                  help="NEDC, HWFET, UDDS, FTP-75, or a CSV file (time_s and speed_m_per_s or "
                       "speed_km_per_h).")
    @_road_options
    @click.option("--realizations", type=int, default=20, show_default=True,
                  help="Road realizations (>= 2).")
    @click.option("--seed", type=int, default=1, show_default=True)
    @click.option("--confidence", type=float, default=0.99, show_default=True)
    @click.option("--step", "step_s", type=float, default=None,
                  help="Simulation step [s] (default 1.25e-3).")
    @click.option("--quiet", is_flag=True, help="No progress bar.")
    @common_options
    def cycle(ctx, model_name, cycle_name, road_class, tracks, n_min, n_max, realizations, seed,
              confidence, step_s, quiet):
        """Drive the models along a driving cycle over N road realizations: cycle-averaged
        harvested power with its confidence interval."""
        from regensus.studies.cycle import DEFAULT_CYCLE_STEP_S, run_cycle_study

        bar = ProgressBar(realizations, "road realizations", enabled=not (quiet or ctx.as_json))
        study = run_cycle_study(_models(model_name), [cycle_name], [road_class], realizations, seed,
                                confidence, ctx.parameters,
                                step_s=DEFAULT_CYCLE_STEP_S if step_s is None else step_s,
                                n_tracks=tracks, band=_band(n_min, n_max), progress=bar.update)
        bar.close()
        (name,) = study.cycle_names
        letter = study.road_classes[0]
        cyc = study.cycles[name]
        data = {"cycle": name, "road_class": letter, "realizations": study.realizations,
                "seed": seed, "confidence": study.confidence, "tracks": tracks,
                "step_s": study.step_s,
                "duration_s": cyc.duration_s, "moving_time_s": cyc.moving_time_s,
                "distance_m": cyc.distance_m}
        lines = [f"{name} ({cyc.duration_s:g} s, {cyc.distance_m / 1000:.2f} km) on ISO 8608 class "
                 f"{letter}, {study.realizations} road realizations, seed {seed}; each model's own "
                 f"total, stops included"]
        for model in study.model_names:
            case = study.cases[(letter, name, model)]
            entry = case.to_dict()
            entry.pop("road_class"), entry.pop("cycle")
            data[model] = entry
            lines.append(
                f"  {model:8s} {case.mean_total_power_w:.6g} W, {100 * case.confidence:g} % CI "
                f"[{case.ci_low_w:.6g}, {case.ci_high_w:.6g}]; moving time {case.mean_moving_power_w:.6g} W; "
                f"quasi-stationary expected {case.expected_total_power_w:.6g} W "
                f"(x{case.vehicle_scale} per vehicle)")
        out = ctx.output_dir()
        if out is not None:
            from regensus.output.files import write_csv, write_json

            write_json(out / "cycle.json", data)
            columns = {"realization": list(range(study.realizations))}
            for model in study.model_names:
                case = study.cases[(letter, name, model)]
                columns[f"{model}_total_power_w"] = case.realizations_w
                columns[f"{model}_moving_power_w"] = case.realizations_moving_w
            write_csv(out / "cycle_realizations.csv", columns,
                      f"{name}, class {letter}, seed {seed}: cycle-averaged total harvested power "
                      f"per realization (model's own total)")
            from regensus.output import plots
            from regensus.output.files import save_figure

            fig = plots.plot_realizations([study.cases[(letter, name, m)] for m in study.model_names],
                                          title=f"{name}, class {letter}")
            save_figure(fig, out / "cycle.png")
            plots.close(fig)
            lines.append(f"wrote cycle.json, cycle_realizations.csv and cycle.png to {out}")
        ctx.emit(data, "\n".join(lines))

    @cli.command()
    @click.argument("numbers", nargs=-1, type=int, required=True)
    @click.option("--realizations", type=int, default=100, show_default=True,
                  help="Road realizations for Fig. 17 (>= 2).")
    @click.option("--seed", type=int, default=1, show_default=True)
    @click.option("--quiet", is_flag=True, help="No progress bar.")
    @common_options
    def figure(ctx, numbers, realizations, seed, quiet):
        """Make figures of the paper by number (7-15, 17): PNG, SVG and CSV into --out."""
        from regensus.output.figures import FIGURES, StudyCache, make_figure
        from regensus.studies.montecarlo import check_realizations

        for number in numbers:
            if number not in FIGURES:
                raise InputError(f"figure {number}: unknown; choose from "
                                 f"{', '.join(str(k) for k in FIGURES)}")
        check_realizations(realizations)
        out = ctx.output_dir()
        if out is None:
            raise InputError("--out: give the directory the figures are written to")
        bar = ProgressBar(realizations, "road realizations (Fig. 17)", enabled=not (quiet or ctx.as_json))
        cache = StudyCache(ctx.parameters, realizations=realizations, seed=seed, progress=bar.update)
        written = {}
        for number in numbers:
            result = make_figure(number, out, cache)
            written[str(number)] = {"png": str(result.png), "svg": str(result.svg),
                                    "csv": str(result.csv), "caption": result.caption}
        bar.close()
        ctx.emit({"figures": written},
                 "\n".join(f"Fig. {k}: {v['png']}, {v['svg']}, {v['csv']}" for k, v in written.items()))

"""CLI commands of the random-road studies: ``road`` and ``cycle``."""

from __future__ import annotations

import click

from regensus.cli.common import MODEL_OPTION, band, common_options, models, road_options
from regensus.cli.progress import ProgressBar
from regensus.errors import InputError

__all__ = ["cycle", "road"]


@click.command()
@click.option("--model", "model_name", type=MODEL_OPTION, default="all", show_default=True)
@click.option("--speed", type=float, default=20.0, show_default=True,
              help="Constant speed [m/s].")
@road_options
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
    study = constant_speed_road_study(models(model_name), road_class, speed, realizations, seed,
                                      duration, confidence, tracks, ctx.parameters,
                                      step_s=step_s, band=band(n_min, n_max),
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

@click.command()
@click.option("--model", "model_name", type=MODEL_OPTION, default="all", show_default=True)
@click.option("--cycle", "cycle_name", default="NEDC", show_default=True,
              help="NEDC, HWFET, UDDS, FTP-75, or a CSV file (time_s and speed_m_per_s or "
                   "speed_km_per_h).")
@road_options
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
    study = run_cycle_study(models(model_name), [cycle_name], [road_class], realizations, seed,
                            confidence, ctx.parameters,
                            step_s=DEFAULT_CYCLE_STEP_S if step_s is None else step_s,
                            n_tracks=tracks, band=band(n_min, n_max), progress=bar.update)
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

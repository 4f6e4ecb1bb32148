"""The ``regensus`` command line.

Every command takes ``--vehicle FILE.toml``, ``--harvester FILE.toml``, repeatable
``--set section.key=value``, ``--json`` (one JSON object on stdout) and ``--out DIR``
(CSV data and PNG plots). Bad input ends with one ``regensus: error: ...`` line on stderr
and a non-zero exit status, never a traceback.
"""

from __future__ import annotations

import sys

import click
import numpy as np

from regensus.cli import figures, roads, sine
from regensus.cli.common import common_options
from regensus.errors import RegensusError

__all__ = ["cli", "main"]

MODEL_CHOICES = ("quarter", "half", "full")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="regensus", prog_name="regensus")
def cli():
    """Power harvested by regenerative shock absorbers on quarter, half and full vehicle
    suspension models (frequency domain, sine roads, ISO 8608 roads, driving cycles)."""


# --- params ------------------------------------------------------------------------------

@cli.command()
@common_options
def params(ctx):
    """Resolved parameters, derived values and natural frequencies of each model."""
    from regensus.model.modal import modal_analysis
    from regensus.model.assembly import MODEL_NAMES, build_model

    data = ctx.parameters.to_dict()
    modal = {}
    for name in MODEL_NAMES:
        analysis = modal_analysis(build_model(name, ctx.parameters))
        modal[name] = {
            "natural_frequency_hz": [m.natural_frequency_hz for m in analysis.oscillatory_modes],
            "damping_ratio": [m.damping_ratio for m in analysis.oscillatory_modes],
            "dominant_dof": [m.dominant_dof for m in analysis.oscillatory_modes],
            "undamped_frequency_hz": analysis.undamped_frequencies_hz,
            "real_poles_1_per_s": [-2 * np.pi * m.natural_frequency_hz
                                   for m in analysis.modes if not m.oscillatory],
        }
    data["modes"] = modal
    lines = []
    for section in ("vehicle", "harvester", "derived"):
        lines.append(f"[{section}]")
        for key, value in data[section].items():
            lines.append(f"  {key:34s} {value:.6g}" if isinstance(value, float) else f"  {key:34s} {value}")
    lines.append("[modes]  natural frequency [Hz] (damping ratio, dominant freedom)")
    for name, m in modal.items():
        parts = [f"{f:.3f} ({z:.3f}, {d})" for f, z, d in
                 zip(m["natural_frequency_hz"], m["damping_ratio"], m["dominant_dof"])]
        lines.append(f"  {name:8s} " + "; ".join(parts))
    out = ctx.output_dir()
    if out is not None:
        from regensus.output import plots
        from regensus.output.files import save_figure, write_csv, write_json

        write_json(out / "params.json", data)
        rows = [(section, key, value) for section in ("vehicle", "harvester", "derived")
                for key, value in data[section].items()]
        write_csv(out / "params.csv", {"section": [r[0] for r in rows], "name": [r[1] for r in rows],
                                       "value": [r[2] for r in rows]},
                  "resolved parameters and derived values (SI units, as in the names)")
        fig = plots.plot_modal_frequencies(modal)
        save_figure(fig, out / "params_modes.png")
        plots.close(fig)
        lines.append(f"wrote params.json, params.csv and params_modes.png to {out}")
    ctx.emit(data, "\n".join(lines))


# --- freq ----------------------------------------------------------------------------------

@cli.command()
@click.option("--model", "model_name", type=click.Choice(MODEL_CHOICES + ("all",)), default="full",
              show_default=True, help="Model; 'all' compares the three (Fig. 7).")
@click.option("--wheel", default=None,
              help="Excited wheel (Q; F or R; FL, FR, RL or RR). Default: the paper's (Q, F, FR).")
@click.option("--fmin", type=float, default=0.0, show_default=True, help="Lowest frequency [Hz].")
@click.option("--fmax", type=float, default=25.0, show_default=True, help="Highest frequency [Hz].")
@click.option("--points", type=int, default=2501, show_default=True, help="Number of frequencies.")
@click.option("--cog", type=click.Choice(("centre", "a", "b", "c"), case_sensitive=False), default=None,
              help="COG position of Fig. 11 (a right, b front, c front right; by half the "
                   "distance from the centre). Explicit distances: --set vehicle.cog_to_front_axle_m=...")
@common_options
def freq(ctx, model_name, wheel, fmin, fmax, points, cog):
    """Power output transmissibility [W/m^2] per RSA and in total (Figs 7, 8, 12, 13)."""
    from regensus.solvers.frequency import frequency_grid, power_transmissibility
    from regensus.model.assembly import build_model
    from regensus.parameters import ParameterSet

    f = frequency_grid(fmin, fmax, points)
    params = ctx.parameters
    if cog is not None:
        explicit = [a for a in ctx.assignments if a.split("=")[0].strip().startswith("vehicle.cog_")]
        if explicit or (ctx.vehicle_file and (ctx.parameters.vehicle.cog_to_front_axle_m is not None
                                              or ctx.parameters.vehicle.cog_to_left_track_m is not None)):
            raise RegensusError(f"--cog {cog}: cannot be combined with explicit COG distances "
                                f"(vehicle.cog_to_front_axle_m / cog_to_left_track_m); give one or the other")
        params = ParameterSet(params.vehicle.with_cog(cog), params.harvester)
    names = MODEL_CHOICES if model_name == "all" else (model_name,)
    if model_name == "all" and wheel is not None:
        raise RegensusError("--wheel: cannot be combined with --model all (each model is excited "
                            "under its paper wheel: Q, F, FR)")
    results = {}
    for name in names:
        model = build_model(name, params)
        if wheel is not None:
            model.corner_index(wheel)  # validates the name for this model
        results[name] = power_transmissibility(model, f, wheel=wheel)

    def as_dict(r):
        return {
            "model": r.model_name,
            "excited_wheel": r.excitation,
            "frequency_hz": r.frequency_hz,
            "power_w_per_m2": r.per_rsa_w_per_m2,
            "total_w_per_m2": r.total_w_per_m2,
            "peaks": [{"frequency_hz": p.frequency_hz, "total_w_per_m2": p.total_w_per_m2}
                      for p in r.peaks],
        }

    if len(names) == 1:
        data = as_dict(results[names[0]])
    else:
        data = {"frequency_hz": f, **{n: as_dict(r) for n, r in results.items()}}
    if cog is not None:
        data["cog"] = cog
    lines = []
    for name, r in results.items():
        peaks = ", ".join(f"{p.frequency_hz:.3f} Hz: {p.total_w_per_m2:.6g} W/m^2" for p in r.peaks)
        lines.append(f"{name:8s} wheel {r.excitation} excited; peaks (highest first): {peaks}")

    out = ctx.output_dir()
    if out is not None:
        from regensus.output import plots
        from regensus.output.files import save_figure, write_csv

        for name, r in results.items():
            columns = {"frequency_hz": r.frequency_hz}
            columns.update({f"power_{c}_w_per_m2": v for c, v in r.per_rsa_w_per_m2.items()})
            columns["total_w_per_m2"] = r.total_w_per_m2
            suffix = f"_cog_{cog}" if cog else ""
            write_csv(out / f"freq_{name}{suffix}.csv", columns,
                      f"{name} model, wheel {r.excitation} excited: mean harvested power / Y^2")
            fig = plots.plot_transmissibility(r)
            save_figure(fig, out / f"freq_{name}{suffix}.png")
            plots.close(fig)
        if len(names) == 3:
            from regensus.studies.frequency import ModelComparison

            fig = plots.plot_fig7(ModelComparison(f, results))
            save_figure(fig, out / "freq_models.png")
            plots.close(fig)
        lines.append(f"wrote CSV and PNG files to {out}")
    ctx.emit(data, "\n".join(lines))


# --- calibrate -------------------------------------------------------------------------------

@cli.command()
@click.option("--target-peak-hz", type=float, required=True, help="Wanted main power peak [Hz].")
@click.option("--model", "model_name", type=click.Choice(MODEL_CHOICES), default="quarter",
              show_default=True)
@click.option("--parameter", default="harvester.flywheel_inertia_kg_m2", show_default=True,
              help="The parameter to solve for, section.key.")
@common_options
def calibrate(ctx, target_peak_hz, model_name, parameter):
    """Solve for one parameter that puts the main power peak at a target frequency."""
    from regensus.studies.calibration import calibrate_peak

    result = calibrate_peak(target_peak_hz, model_name, parameter, ctx.parameters)
    data = {
        "parameter": result.parameter,
        "value": result.value,
        "initial_value": result.initial_value,
        "model": result.model_name,
        "target_peak_hz": result.target_peak_hz,
        "achieved_peak_hz": result.achieved_peak_hz,
        "derived": result.parameters.to_dict()["derived"],
    }
    out = ctx.output_dir()
    if out is not None:
        from regensus.output import plots
        from regensus.solvers.frequency import frequency_grid, power_transmissibility
        from regensus.model.assembly import build_model
        from regensus.output.files import save_figure, write_csv, write_json

        write_json(out / "calibration.json", data)
        grid = frequency_grid()
        before = power_transmissibility(build_model(model_name, ctx.parameters), grid)
        after = power_transmissibility(build_model(model_name, result.parameters), grid)
        write_csv(out / "calibration.csv", {"frequency_hz": grid,
                                            "total_before_w_per_m2": before.total_w_per_m2,
                                            "total_after_w_per_m2": after.total_w_per_m2},
                  f"{model_name} model: total power transmissibility before and after solving "
                  f"{parameter}")
        fig = plots.plot_calibration(before, after, parameter, result.initial_value, result.value)
        save_figure(fig, out / "calibration.png")
        plots.close(fig)
    ctx.emit(data, f"{result.parameter} = {result.value:.6g} puts the {result.model_name} model's "
                   f"main power peak at {result.achieved_peak_hz:.6g} Hz "
                   f"(was {result.initial_value:.6g})")


for _command in (sine.sine, roads.road, roads.cycle, figures.figure, figures.reproduce):
    cli.add_command(_command)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``regensus`` console script; returns the exit status."""
    try:
        result = cli.main(args=argv, prog_name="regensus", standalone_mode=False)
    except click.exceptions.NoArgsIsHelpError as exc:
        click.echo(exc.ctx.get_help() if exc.ctx else str(exc))
        return 0
    except click.UsageError as exc:
        hint = f" (see 'regensus {exc.ctx.info_name if exc.ctx and exc.ctx.parent else ''} --help')"
        click.echo(f"regensus: error: {exc.format_message()}{hint.replace('  ', ' ')}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("regensus: interrupted", err=True)
        return 130
    except KeyboardInterrupt:
        click.echo("regensus: interrupted", err=True)
        return 130
    except RegensusError as exc:
        click.echo(f"regensus: error: {exc}", err=True)
        return 1
    except MemoryError:
        click.echo("regensus: error: out of memory: the run is too large for this machine "
                   "(fewer points, a shorter run or a coarser step)", err=True)
        return 1
    except click.ClickException as exc:
        click.echo(f"regensus: error: {exc.format_message()}", err=True)
        return exc.exit_code or 1
    return result if isinstance(result, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

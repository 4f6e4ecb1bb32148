"""CLI command ``regensus reproduce``."""

from __future__ import annotations

import click

from regensus.errors import InputError

__all__ = ["register"]


def register(cli) -> None:
    from regensus.cli import common_options
    from regensus.cli.progress import ProgressBar

    @cli.command()
    @click.option("--realizations", type=int, default=100, show_default=True,
                  help="Road realizations per case for Fig. 17 (>= 2).")
    @click.option("--seed", type=int, default=1, show_default=True)
    @click.option("--workers", type=int, default=None,
                  help="Processes for the Monte Carlo (default: one per core).")
    @click.option("--quiet", is_flag=True, help="No progress display.")
    @common_options
    def reproduce(ctx, realizations, seed, workers, quiet):
        """Run every analysis of the paper: figures (PNG, SVG, CSV), summary.json, report.html."""
        from regensus.studies.montecarlo import check_realizations
        from regensus.output.reproduce import reproduce as run

        check_realizations(realizations)
        if ctx.out is None:
            raise InputError("--out: give the directory the results are written to, e.g. --out results")
        if workers is not None and workers < 1:
            raise InputError(f"--workers {workers}: must be >= 1")
        show = not (quiet or ctx.as_json)
        bar = ProgressBar(realizations, "road realizations", enabled=show)
        log = (lambda text: click.echo(text, err=True)) if show else None
        summary = run(ctx.out, realizations, seed, ctx.parameters, workers, log, bar.update,
                      command=f"regensus reproduce --out {ctx.out} --realizations {realizations} --seed {seed}")
        bar.close()
        lines = [f"{c['verdict']:>14s}  {c['claim']}" for c in summary["claims"]]
        lines.append(f"results in {ctx.out}: report.html, summary.json, figNN.png/.svg/.csv")
        ctx.emit({"out": str(ctx.out), "figures": summary["figures"], "claims": summary["claims"],
                  "run": summary["run"]}, "\n".join(lines))

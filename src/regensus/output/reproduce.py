"""``regensus reproduce``: every analysis of the paper, its figures, summary and report."""

from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np

from regensus import __version__
from regensus.output.figures import StudyCache, make_figure
from regensus.studies.montecarlo import check_realizations
from regensus.output.files import prepare_output_dir, write_json
from regensus.parameters import ParameterSet
from regensus.output.report import write_report
from regensus.output.claims import VERDICT_RULE, evaluate_claims

__all__ = ["reproduce", "REPRODUCED_FIGURES"]

#: The figures a reproduction writes (Fig. 16 of the paper is a flow diagram).
REPRODUCED_FIGURES = (7, 8, 9, 10, 11, 12, 13, 14, 15, 17)

_STEPS = (
    ("frequency domain: models and COG positions (Figs 7, 8, 11, 12, 13)", (7, 8, 11, 12, 13)),
    ("sine road speed study, exact time domain and steady state (Figs 9, 10)", (9, 10)),
    ("road classes and driving cycles (Figs 14, 15)", (14, 15)),
    ("driving cycles x road classes x models, Monte Carlo (Fig. 17)", (17,)),
)


def _run_info(command, out, n, seed, elapsed_s) -> dict:
    return {
        "command": command or f"regensus reproduce --out {out} --realizations {n} --seed {seed}",
        "regensus version": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "realizations per case (Fig. 17)": n,
        "seed": seed,
        "run time [s]": round(elapsed_s, 1),
    }


def _make_figures(directory: Path, cache: StudyCache, say) -> dict:
    """Every figure of :data:`_STEPS`, step by step with a line before and after each."""
    outputs = {}
    for k, (label, numbers) in enumerate(_STEPS, 1):
        t0 = time.monotonic()
        say(f"[{k}/{len(_STEPS)}] {label} ...")
        for number in numbers:
            outputs[number] = make_figure(number, directory, cache)
        say(f"[{k}/{len(_STEPS)}] done in {time.monotonic() - t0:.1f} s")
    return outputs


def reproduce(out, realizations: int = 100, seed: int = 1, parameters: ParameterSet | None = None,
              workers: int | None = None, log=None, progress=None, command: str | None = None) -> dict:
    """Run everything and write PNG/SVG/CSV per figure, ``summary.json`` and ``report.html``.

    Parameters
    ----------
    out : str or Path
        Output directory (created; must be writable).
    realizations : int, default 100
        Road realizations per case for Fig. 17 (>= 2).
    seed : int, default 1
        Seed of the road realizations.
    parameters : ParameterSet, optional
        Vehicle and harvester; default the paper's baseline.
    workers : int, optional
        Processes for the Monte Carlo (default one per core).
    log : callable, optional
        Called with one line per study (progress display).
    progress : callable, optional
        ``progress(done, total)`` during the Monte Carlo.
    command : str, optional
        The command line shown in the report and summary (default: one built from the
        arguments).

    Returns
    -------
    dict
        The summary written to ``summary.json``: ``run``, ``parameters``, ``figures``,
        ``claims`` (each with its ``parts``) and ``verdict_rule``.
    """
    n = check_realizations(realizations)
    directory = prepare_output_dir(out)
    params = parameters if parameters is not None else ParameterSet()
    cache = StudyCache(params, realizations=n, seed=seed, workers=workers, progress=progress)
    say = log if log is not None else (lambda text: None)
    started = time.monotonic()
    outputs = _make_figures(directory, cache, say)
    claims = evaluate_claims(cache.models(), cache.sine(), cache.cog(), cache.cycles(),
                             sine_curve=cache.sine_curve())
    elapsed = time.monotonic() - started
    run_info = _run_info(command, out, n, seed, elapsed)
    figures = [outputs[k] for k in REPRODUCED_FIGURES]
    summary = {
        "run": run_info,
        "parameters": params.to_dict(),
        "figures": {str(f.number): {"png": f.png.name, "svg": f.svg.name, "csv": f.csv.name,
                                    "caption": f.caption, "data": f.data} for f in figures},
        "claims": [c.to_dict() for c in claims],
        "verdict_rule": VERDICT_RULE,
    }
    write_json(directory / "summary.json", summary)
    write_report(directory / "report.html", params, figures, claims, run_info)
    say(f"wrote {len(figures)} figures, summary.json and report.html to {directory} in {elapsed:.1f} s")
    return summary

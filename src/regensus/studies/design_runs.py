"""How a design sweep runs: its work estimate and refusal, and the designs through the
active executor with each finished one saved as a piece.

The work of a sweep (:class:`SweepWork`) is its designs (and the baseline) times the cost of
one design on the scenario (:func:`~regensus.studies.scenario.evaluation_samples`), checked
against :data:`~regensus.limits.MAX_TOTAL_SAMPLES` and :data:`~regensus.limits.MAX_MEMORY_BYTES`
before anything runs (:func:`check_sweep_work`). :func:`run_designs` maps a picklable task
over the designs with the active executor (:mod:`regensus.studies.executor`) and saves each
result in the pieces store (:class:`~regensus.studies.pieces.RealizationStore`, keyed by the
design's index) as it finishes, so an interrupted sweep or optimization continues with the
missing ones only.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from regensus import checks
from regensus.limits import MAX_MEMORY_BYTES, MAX_TOTAL_SAMPLES
from regensus.parameters import ParameterSet
from regensus.studies.executor import active_executor
from regensus.studies.scenario import Scenario, check_models, evaluation_samples
from regensus.studies.variation import check_variations
from regensus.studies.workload import SAMPLES_PER_S_PER_WORKER, format_bytes, format_duration

__all__ = ["BYTES_PER_ROW", "SweepWork", "check_sweep_work", "run_designs", "sweep_work"]

#: Memory per row of the table and per design kept until the sweep ends [bytes]: the
#: figures, the varied values, the model name and the pandas and bookkeeping around them,
#: rounded up.
BYTES_PER_ROW = 1024

@dataclass(frozen=True)
class SweepWork:
    """The work of a sweep, estimated before it runs.

    Parameters
    ----------
    designs : int
        Combinations of the varied values.
    models : int
        Models evaluated per design.
    samples_per_design : int
        Cost of one design (all models) in the work limits' samples
        (:func:`~regensus.studies.scenario.evaluation_samples`).
    workers : int, optional
        Workers the designs are spread over; default 1.
    extra : int, optional
        Evaluations beyond the designs: 1, the baseline (default); 0 when `designs` counts
        it (an optimizer's evaluations).
    """

    designs: int
    models: int
    samples_per_design: int
    workers: int = 1
    extra: int = 1

    @property
    def total_samples(self) -> int:
        """Samples of the whole sweep, the baseline included."""
        return (self.designs + self.extra) * self.samples_per_design

    @property
    def peak_memory_bytes(self) -> int:
        """Memory of the table and the results kept [bytes]."""
        return (self.designs + self.extra) * self.models * BYTES_PER_ROW

    @property
    def wall_time_s(self) -> float:
        """Approximate wall time [s] (never a limit by itself)."""
        return self.total_samples / (SAMPLES_PER_S_PER_WORKER * max(1, self.workers))

    @property
    def fits(self) -> bool:
        """Whether the sweep is within both work limits."""
        return (self.total_samples <= MAX_TOTAL_SAMPLES
                and self.peak_memory_bytes <= MAX_MEMORY_BYTES)

    def text(self, noun: str = "designs") -> str:
        """``1600 designs x 3 model(s): about 40 s on 2 worker(s)``.

        Parameters
        ----------
        noun : str, optional
            What :attr:`designs` counts; default ``"designs"``.

        Returns
        -------
        str
        """
        return (f"{self.designs} {noun} x {self.models} model(s): about "
                f"{format_duration(self.wall_time_s)} on {self.workers} worker(s)")


def sweep_work(variations, scenario: Scenario, models, parameters: ParameterSet | None = None,
               workers: int = 1) -> SweepWork:
    """The estimated work of a sweep (arithmetic only: nothing is evaluated).

    Parameters
    ----------
    variations : sequence of Variation
        The variations.
    scenario : Scenario
        The scenario.
    models : sequence of str
        The models.
    parameters : ParameterSet, optional
        The base parameters; default the paper's.
    workers : int, optional
        Workers, for the wall time; default 1.

    Returns
    -------
    SweepWork
    """
    params = parameters if parameters is not None else ParameterSet()
    names = check_models(models)
    designs = math.prod(len(v.values) for v in check_variations(variations))
    return SweepWork(designs, len(names), evaluation_samples(scenario, names, params), workers)


def check_sweep_work(work: SweepWork, what: str = "designs", noun: str = "designs") -> SweepWork:
    """Refuse a sweep beyond the work limits, naming the most designs that fit.

    Parameters
    ----------
    work : SweepWork
        The estimate.
    what : str, optional
        The ``NAME`` of the message; default ``"designs"``.
    noun : str, optional
        What the designs are in the message; default ``"designs"``.

    Returns
    -------
    SweepWork
        `work`, when it fits.

    Raises
    ------
    InputError
        ``designs = N: must be at most M for this request (...)``.
    """
    if work.fits:
        return work
    by_samples = MAX_TOTAL_SAMPLES // max(1, work.samples_per_design) - work.extra
    by_memory = MAX_MEMORY_BYTES // (work.models * BYTES_PER_ROW) - work.extra
    most = max(0, min(by_samples, by_memory))
    raise checks.invalid(what, work.designs, f"must be at most {most} for this request "
                         f"({work.designs} {noun} x {work.models} model(s) are about "
                         f"{work.total_samples:.2g} samples' worth, {work.text().split(': ')[1]}, "
                         f"and need about {format_bytes(work.peak_memory_bytes)}; the limits are "
                         f"{MAX_TOTAL_SAMPLES:.2g} samples and {format_bytes(MAX_MEMORY_BYTES)})")


def run_designs(task: Callable, items: list, store=None, seed: int = 0,
                progress: Callable[[int, int], None] | None = None,
                largest_batch: int | None = None) -> list:
    """``task(item)`` for every item through the active executor, each result saved in the
    pieces store as it finishes (keyed by its index) and loaded from it instead of run again.

    Parameters
    ----------
    task : callable
        Picklable; returns an array of numbers (saved) or anything else (not saved).
    items : list
        The items, in order.
    store : RealizationStore, optional
        Where finished results go; default the active store (:func:`regensus.studies.pieces.active_store`).
    seed : int, optional
        Recorded with the pieces (a store's run is seed and count); default 0.
    progress : callable, optional
        ``progress(done, total)`` before the first and after each.
    largest_batch : int, optional
        Most items per task (1 for costly items: each is saved the moment it finishes);
        default the executor's batching.

    Returns
    -------
    list
        The results in item order.
    """
    from regensus.studies.pieces import active_store

    store = active_store() if store is None else store
    pieces = store.open_run(seed, len(items)) if store is not None else None
    results: list = [None] * len(items)
    if pieces is not None:
        for k, value in pieces.load().items():
            results[k] = value
    todo = [k for k in range(len(items)) if results[k] is None]
    done = [len(items) - len(todo)]
    if progress is not None:
        progress(done[0], len(items))

    def finished(j: int, value) -> None:
        results[todo[j]] = value
        if pieces is not None and isinstance(value, np.ndarray):
            pieces.save(todo[j], value)
        done[0] += 1
        if progress is not None:
            progress(done[0], len(items))

    active_executor().map(task, [items[k] for k in todo], on_result=finished,
                          largest_batch=largest_batch)
    return results

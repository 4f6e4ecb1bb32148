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

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from regensus import checks
from regensus.limits import MAX_MEMORY_BYTES, MAX_TOTAL_SAMPLES, largest_fitting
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


def check_sweep_work(work: SweepWork, what: str = "designs", noun: str = "designs",
                     scenario: Scenario | None = None, models=(),
                     parameters: ParameterSet | None = None, fewest: int = 1) -> SweepWork:
    """Refuse a sweep beyond the work limits, naming the most designs that fit, or for a
    cycle whose realizations leave room for fewer than `fewest` designs, the most
    realizations that fit (each design runs its own Monte Carlo over them).

    Parameters
    ----------
    work : SweepWork
        The estimate.
    what : str, optional
        The ``NAME`` of the message; default ``"designs"``.
    noun : str, optional
        What the designs are in the message; default ``"designs"``.
    scenario : Scenario, optional
        The scenario; a cycle's realizations are named when they are what must be cut.
        Default None (the designs are named).
    models : sequence of str, optional
        The models of each design (with `scenario`).
    parameters : ParameterSet, optional
        The base parameters (with `scenario`); default the paper's.
    fewest : int, optional
        The fewest designs the request needs (1 for a sweep; the baseline and one
        population for an optimizer, with ``work.extra = 0``); default 1.

    Returns
    -------
    SweepWork
        `work`, when it fits.

    Raises
    ------
    InputError
        ``designs = N: must be at most M for this request (...)``, or ``realizations = N:
        must be at most M for ...`` when not even `fewest` designs fit.
    """
    if work.fits:
        return work
    by_samples = MAX_TOTAL_SAMPLES // max(1, work.samples_per_design) - work.extra
    by_memory = MAX_MEMORY_BYTES // (work.models * BYTES_PER_ROW) - work.extra
    most = max(0, min(by_samples, by_memory))
    if most < fewest and scenario is not None and scenario.kind == "cycle":
        raise _too_many_realizations(work, scenario, models, parameters, fewest, noun)
    raise checks.invalid(what, work.designs, f"must be at most {most} for this request "
                         f"({work.designs} {noun} x {work.models} model(s) are about "
                         f"{work.total_samples:.2g} samples' worth, {work.text().split(': ')[1]}, "
                         f"and need about {format_bytes(work.peak_memory_bytes)}; "
                         f"{_LIMITS})")


_LIMITS = (f"the limits are {MAX_TOTAL_SAMPLES:.2g} samples and "
           f"{format_bytes(MAX_MEMORY_BYTES)}")


def _too_many_realizations(work: SweepWork, scenario: Scenario, models, parameters,
                           fewest: int, noun: str) -> Exception:
    """The error of a cycle whose realizations leave no room for `fewest` designs: the most
    realizations that fit them (as ``regensus cycle`` names its own)."""
    params = parameters if parameters is not None else ParameterSet()

    def least(n: int) -> SweepWork:
        return dataclasses.replace(work, designs=fewest,
                                   samples_per_design=evaluation_samples(scenario, models,
                                                                         params, n))

    n = scenario.realizations
    what = (f"one design and the baseline" if fewest == 1 and work.extra == 1
            else f"the fewest {noun} of this request ({fewest + work.extra})")
    cost = (f"each design runs its own Monte Carlo over the {n} realizations: {what} are "
            f"about {least(n).total_samples:.2g} samples' worth, "
            f"{least(n).text().split(': ')[1]}; {_LIMITS}")
    largest = largest_fitting(lambda k: least(k).fits, 2, n)
    if largest >= 2:
        return checks.invalid("realizations", n, f"must be at most {largest} for this request "
                              f"({cost})")
    return checks.invalid("realizations", n, f"must be 2 or more, and even 2 do not fit "
                          f"({cost}): a shorter cycle or a coarser --step would")


def run_designs(task: Callable, items: list, store=None, seed: int = 0,
                progress: Callable[[int, int], None] | None = None,
                largest_batch: int | None = None, noun: str = "designs") -> list:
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
    noun : str, optional
        What the items are, in the pieces' messages (``"12 of 40 designs saved in DIR"``);
        default ``"designs"``.

    Returns
    -------
    list
        The results in item order.
    """
    from regensus.studies.pieces import active_store

    store = active_store() if store is None else store
    pieces = store.open_run(seed, len(items), noun=noun) if store is not None else None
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

"""The executor (regensus.studies.executor): the same numbers on one worker, local workers and
a Dask cluster; results in order with one on_result per item; errors and Ctrl-C stop the
work; one BLAS thread in every task; a study's set-up sent once per worker."""

from __future__ import annotations

import multiprocessing
import pickle
import time
import uuid

import numpy as np
import pytest

from regensus.errors import InputError
from regensus.excitation.cycles import DrivingCycle
from regensus.output.files import to_jsonable
from regensus.studies import executor as executor_module
from regensus.studies.cycle import cycle_study
from regensus.studies.drive import DriveSetup, build_models
from regensus.studies.executor import (DaskExecutor, LocalExecutor, active_executor,
                                       executor_for, use_executor)
from regensus.studies.montecarlo import realization_seeds
from regensus.parameters import ParameterSet
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

#: A short cycle (30 s, up to 12 m/s) at the coarsest step that keeps the simulated figures
#: of merit: a real Monte Carlo in about a second.
SHORT = DrivingCycle("short", np.array([0.0, 5.0, 25.0, 30.0]),
                     np.array([0.0, 12.0, 12.0, 0.0]), "test")
STUDY = dict(roads=RoadSpec("C"), drives=DriveSpec(cycle=SHORT, step_s=1.25e-3),
             monte_carlo=MonteCarloSpec(4, 5), models=("full",))


@pytest.fixture(scope="module")
def dask(dask_cluster):
    with DaskExecutor(dask_cluster) as executor:
        yield executor


def engines(dask):
    return {"serial": LocalExecutor(1), "local 2": LocalExecutor(2), "dask": dask}


def numbers(study) -> dict:
    """Every number of a cycle study's cases that comes from the realizations."""
    out = {}
    for key, case in study.cases.items():
        assert case.simulated_merit is not None
        out[key] = (case.realizations_w.tolist(), case.realizations_moving_w.tolist(),
                    {k: (v.mean, v.low, v.high) for k, v in case.simulated_merit.flat.items()
                     if v is not None},
                    to_jsonable(case.to_dict()))
    return out


def test_a_cycle_monte_carlo_is_identical_on_every_engine(dask):
    runs = {}
    for name, engine in engines(dask).items():
        with use_executor(engine):
            runs[name] = numbers(cycle_study(**STUDY))
    # == on floats, not approx: the same roads, the same arithmetic, one BLAS thread.
    assert runs["dask"] == runs["serial"]
    assert runs["local 2"] == runs["serial"]
    (powers, *_), = runs["serial"].values()
    assert len(set(powers)) == 4  # four different roads (not one result repeated)


def _square_with_marker(x):
    return x * x


@pytest.mark.parametrize("largest_batch", [None, 1, 3])
def test_results_in_order_and_on_result_once_per_item(dask, largest_batch):
    items = list(range(23))
    for name, engine in engines(dask).items():
        seen = []
        got = engine.map(_square_with_marker, items, largest_batch=largest_batch,
                         on_result=lambda i, r: seen.append((i, r)))
        assert got == [x * x for x in items], name
        assert sorted(seen) == [(i, i * i) for i in items], name  # each once, its own result


def _fails_at_five(x):
    if x == 5:
        raise ValueError(f"item {x} is bad")
    return x


def test_an_error_in_a_task_propagates_and_stops_the_local_workers():
    before = set(multiprocessing.active_children())
    with pytest.raises(ValueError, match="item 5 is bad"):
        LocalExecutor(2).map(_fails_at_five, range(40), largest_batch=1)
    assert set(multiprocessing.active_children()) <= before  # none left running
    with pytest.raises(ValueError, match="item 5 is bad"):
        LocalExecutor(1).map(_fails_at_five, range(10))


def test_an_error_in_a_task_on_the_cluster_propagates_and_the_executor_stays_usable(dask):
    with pytest.raises(ValueError, match="item 5 is bad"):
        dask.map(_fails_at_five, range(40), largest_batch=1)
    assert dask.map(_square_with_marker, [3, 4]) == [9, 16]  # connects again


class _Marks:
    """Writes one file per item it runs (to count, after a Ctrl-C, which items ran)."""

    def __init__(self, directory) -> None:
        self.directory = directory

    def __call__(self, x):
        (self.directory / f"{x}").write_text("ran")
        time.sleep(0.2)
        return x


@pytest.mark.parametrize("engine", ["local 2", "dask"])
def test_ctrl_c_cancels_the_work_not_yet_started(dask, tmp_path, engine):
    executor = engines(dask)[engine]
    before = set(multiprocessing.active_children())

    def interrupt(index, result):
        raise KeyboardInterrupt  # Ctrl-C in the parent, as the first result comes in

    with pytest.raises(KeyboardInterrupt):
        executor.map(_Marks(tmp_path), range(30), on_result=interrupt, largest_batch=1)
    if engine == "local 2":
        assert set(multiprocessing.active_children()) <= before
    time.sleep(0.5)  # a task already running on a worker finishes there
    assert len(list(tmp_path.iterdir())) < 10  # not the 30: the rest were cancelled
    assert executor.map(_square_with_marker, [2]) == [4]


def _blas_threads(_):
    from threadpoolctl import threadpool_info

    return sorted({pool["num_threads"] for pool in threadpool_info()
                   if pool["user_api"] == "blas"})


def test_every_task_runs_with_one_blas_thread(dask):
    for name, engine in engines(dask).items():
        assert engine.map(_blas_threads, range(4)) == [[1]] * 4, name


class _Token:
    """A callable that draws a new token each time it is unpickled."""

    def __init__(self) -> None:
        self.token = uuid.uuid4().hex

    def __setstate__(self, state) -> None:
        self.token = uuid.uuid4().hex

    def __call__(self, x):
        return self.token


def _functions_held(dask_worker=None) -> int:
    return len(executor_module._FUNCTIONS)


def test_the_function_is_sent_once_per_worker_not_per_task_and_dropped_after(dask,
                                                                              dask_cluster):
    from distributed import Client

    tokens = dask.map(_Token(), range(24), largest_batch=1)  # 24 tasks
    assert 1 <= len(set(tokens)) <= dask.workers == 2
    with Client(dask_cluster, set_as_default=False) as client:  # a study's set-up is large
        assert set(client.run(_functions_held).values()) == {0}


def test_a_drive_setup_pickles_without_its_built_parts_and_gives_the_same_realization():
    from regensus.studies.road import _mean_powers_w

    params = ParameterSet()
    setup = DriveSetup(RoadSpec("C"), [DriveSpec(cycle=SHORT, step_s=2e-3)],
                       build_models(("quarter", "half"), params), params)
    seed = realization_seeds(3, 2)[1]
    expected = setup.realization(seed, _mean_powers_w)  # builds samplers and simulators
    data = pickle.dumps(setup)
    assert len(data) < len(pickle.dumps(setup.samplers)) / 10  # the weights stay behind
    again = pickle.loads(data)
    assert np.array_equal(again.realization(seed, _mean_powers_w), expected)


def test_the_work_estimate_on_a_cluster_counts_its_workers(dask):
    params = ParameterSet()
    setup = DriveSetup(RoadSpec("C"), [DriveSpec(cycle=SHORT, step_s=2e-3)],
                       build_models(("quarter",), params), params)
    with use_executor(dask):
        work = setup.check_work(MonteCarloSpec(10))
    assert work.workers == dask.workers == 2
    # the memory of one worker (each holds its own), not of two on this machine
    assert work.peak_memory_bytes == setup.work(10, 1).peak_memory_bytes
    with use_executor(LocalExecutor(2)):
        assert setup.check_work(MonteCarloSpec(10)).workers == 2


def test_executor_for_follows_the_options_and_the_environment(dask_cluster, monkeypatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    assert isinstance(executor_for(), LocalExecutor) and executor_for().requested is None
    assert executor_for(workers=3).workers == 3
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", dask_cluster)
    with executor_for() as from_environment:
        assert isinstance(from_environment, DaskExecutor) and from_environment.workers == 2
    assert isinstance(executor_for(workers=2), LocalExecutor)  # explicit workers: here
    with pytest.raises(InputError, match=r"^--workers = 2: must not be given with --scheduler"):
        executor_for(workers=2, scheduler=dask_cluster)
    with pytest.raises(InputError, match=r"^--scheduler = 'nonsense': must be the address of "
                                         r"a running Dask scheduler, \[PROTOCOL://\]HOST:PORT"):
        executor_for(scheduler="nonsense")
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "no port")
    with pytest.raises(InputError, match=r"^DASK_SCHEDULER_ADDRESS = 'no port': must be"):
        executor_for()
    with pytest.raises(InputError, match=r"^--workers = 0: must be an integer from 1 to 256"):
        executor_for(workers=0)


def test_the_active_executor_is_the_innermost_block():
    outer, inner = LocalExecutor(2), LocalExecutor(1)
    assert isinstance(active_executor(), LocalExecutor)
    with use_executor(outer):
        with use_executor(inner):
            assert active_executor() is inner
        assert active_executor() is outer
    assert active_executor() not in (outer, inner)
    assert executor_module.CONNECT_TIMEOUT_S < 10  # an unreachable scheduler fails within 10 s


def _pid(_):
    import os

    return os.getpid()


def _children() -> set:
    return set(multiprocessing.active_children())


def _pids(before: set) -> set:
    """The process ids of the children started since `before`."""
    return {p.pid for p in _children() - before}


def test_inside_a_block_the_workers_are_forked_once_for_consecutive_maps_of_a_function():
    # An optimizer's generations: a pool forked per map cost more than the quick designs.
    before = _children()
    executor = LocalExecutor(2)
    with use_executor(executor):
        assert set(executor.map(_pid, range(8))) <= _pids(before)
        first = _pids(before)
        assert len(first) == 2  # kept for the next map
        assert set(executor.map(_pid, range(8), largest_batch=1)) <= first  # the same ones
        assert executor.map(_square_with_marker, range(5)) == [0, 1, 4, 9, 16]
        assert not set(executor.map(_pid, range(8))) & first  # another function came between
        assert len(_pids(before)) == 2  # one kept pool at a time
    assert _children() <= before  # stopped at the end of the block
    assert not set(executor.map(_pid, range(8))) & first and _children() <= before  # outside:
    # forked and stopped with every map, as with an executor never made active


def test_kept_workers_are_stopped_by_an_error_a_ctrl_c_and_another_pool(tmp_path):
    before = _children()
    executor = LocalExecutor(2)
    with use_executor(executor):
        executor.map(_fails_at_five, range(4))
        with pytest.raises(ValueError, match="item 5 is bad"):
            executor.map(_fails_at_five, range(40), largest_batch=1)
        assert _children() <= before  # none left running, inside the block too
        assert executor.map(_fails_at_five, range(4)) == [0, 1, 2, 3]  # forked again

        def interrupt(index, result):
            raise KeyboardInterrupt

        marks = _Marks(tmp_path)
        executor.map(marks, [100, 101])
        with pytest.raises(KeyboardInterrupt):
            executor.map(marks, range(30), on_result=interrupt, largest_batch=1)
        assert _children() <= before
        time.sleep(0.5)
        assert len(list(tmp_path.iterdir())) < 12  # the rest were cancelled
        executor.map(_pid, range(4))
        # A pool of another executor (a study's own workers) closes the kept one first.
        assert set(LocalExecutor(2).map(_pid, range(4))).isdisjoint(_children())
        assert _children() <= before
    assert _children() <= before


def test_a_scheduler_is_connected_on_first_use_not_when_the_executor_is_made(monkeypatch):
    monkeypatch.setattr(executor_module, "CONNECT_TIMEOUT_S", 1.0)
    started = time.monotonic()
    executor = executor_for(scheduler="tcp://127.0.0.1:9")  # a command with no parallel work
    assert isinstance(executor, DaskExecutor) and time.monotonic() - started < 0.5
    for use in (lambda: executor.workers, lambda: executor.map(_square_with_marker, [1, 2])):
        with pytest.raises(InputError, match=r"^--scheduler = 'tcp://127.0.0.1:9': must be the "
                                             r"address of a running Dask scheduler \(no answer "
                                             r"within 1 s\)$"):
            use()
    executor.close()

"""Finished realizations saved as they finish (RealizationStore): a run continued from its
pieces runs only the missing ones and gives bitwise the numbers of an uninterrupted run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from regensus.errors import InputError
from regensus.studies.montecarlo import run_realizations
from regensus.studies.pieces import RealizationStore, realization_store


def draw(seq):
    return np.random.default_rng(seq).standard_normal(3)


class Interrupting:
    """`draw`, with a Ctrl-C at the `at`-th call; counts the calls."""

    def __init__(self, at=None):
        self.at, self.calls = at, 0

    def __call__(self, seq):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        return draw(seq)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_continued_run_runs_only_the_missing_realizations(tmp_path, workers):
    identity = {"seed": 5, "what": "test"}
    expected = np.array(run_realizations(draw, 5, 7, workers=1))
    store = RealizationStore(tmp_path / "p", identity)
    with pytest.raises(KeyboardInterrupt):
        run_realizations(Interrupting(at=4), 5, 7, workers=1, store=store)
    assert store.saved == 3 and store.total == 7
    assert sorted(p.name for p in (tmp_path / "p" / "run-1").iterdir()) == [
        "manifest.json", "r000000.npy", "r000001.npy", "r000002.npy"]
    again = RealizationStore(tmp_path / "p", identity)
    task = Interrupting()
    done = []
    rows = run_realizations(task, 5, 7, workers=workers, store=again, progress=done.append)
    assert np.array_equal(np.array(rows), expected)  # bitwise
    assert task.calls == (4 if workers == 1 else 0)  # in this process only when serial
    assert done[0] == 3 and done[-1] == 7
    assert again.saved == 7
    again.remove()
    assert not (tmp_path / "p").exists()


def test_the_store_of_the_block_is_used_by_default(tmp_path):
    store = RealizationStore(None, {"a": 1}, default_directory=lambda sha: tmp_path / sha[:8])
    with realization_store(store):
        run_realizations(draw, 1, 3, workers=1)
    assert store.saved == 3 and store.directory.parent == tmp_path
    manifest = json.loads((store.directory / "manifest.json").read_text())
    assert manifest["identity"] == {"a": 1} and manifest["sha256"] == store.sha256


def test_pieces_of_another_request_are_refused(tmp_path):
    store = RealizationStore(tmp_path / "p", {"options": {"seed": 1, "speed": 20.0}})
    run_realizations(draw, 1, 2, workers=1, store=store)
    other = RealizationStore(tmp_path / "p", {"options": {"seed": 2, "speed": 20.0}})
    with pytest.raises(InputError) as info:
        other.prepare()
    assert str(info.value) == (f"--resume = {str(tmp_path / 'p')!r}: must hold the pieces of "
                               "this same run (they are of another: options.seed = 1 (this "
                               "run: 2))")
    (tmp_path / "q").mkdir()
    (tmp_path / "q" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="it holds other files"):
        RealizationStore(tmp_path / "q", {}).prepare()
    # the same request with another number of realizations is another run, refused too
    same = RealizationStore(tmp_path / "p", {"options": {"seed": 1, "speed": 20.0}})
    with pytest.raises(InputError, match="run-1 is of"):
        run_realizations(draw, 1, 3, workers=1, store=same)


def test_interrupted_text(tmp_path):
    store = RealizationStore(tmp_path / "p", {})
    with pytest.raises(KeyboardInterrupt):
        run_realizations(Interrupting(at=3), 1, 5, workers=1, store=store)
    where = tmp_path / "p"
    assert store.interrupted_text() == (f"2 of 5 realizations saved in {where}; continue with "
                                        f"--resume {where}")
    empty = RealizationStore(tmp_path / "e", {})
    with pytest.raises(KeyboardInterrupt):
        run_realizations(Interrupting(at=1), 1, 5, workers=1, store=empty)
    assert empty.interrupted_text() == "" and not (tmp_path / "e").exists()


def test_pieces_of_an_earlier_format_or_another_shape_are_refused(tmp_path):
    identity = {"seed": 5, "what": "test"}
    store = RealizationStore(tmp_path / "p", identity)
    with pytest.raises(KeyboardInterrupt):
        run_realizations(Interrupting(at=3), 5, 6, workers=1, store=store)
    # a result of another shape (a version that measured more per realization)
    longer = RealizationStore(tmp_path / "p", identity)
    with pytest.raises(InputError, match=r"must hold the pieces of this same run \(they hold "
                                         r"3 numbers per realization, this run 4\)"):
        run_realizations(lambda seq: np.zeros(4), 5, 6, workers=1, store=longer)
    # a manifest of the first format (before the figures of merit joined the powers)
    manifest = tmp_path / "p" / "manifest.json"
    data = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**data, "format": "regensus realization pieces 1"}))
    with pytest.raises(InputError, match="an earlier format, which this version cannot "
                                         "continue: remove the directory"):
        RealizationStore(tmp_path / "p", identity).prepare()

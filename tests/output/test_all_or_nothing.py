"""A command's files are all-or-nothing: a write that fails part way (disk full) leaves no
new file of the run under a final name, and ends in one error line."""

from __future__ import annotations

import errno
import os

import pytest

import regensus.atomic
from cli_helpers import DiskFullAt as _DiskFullAt, run


@pytest.fixture
def short_cycle(tmp_path):
    path = tmp_path / "short.csv"
    rows = [(0, 0), (1, 0), (4, 8), (10, 8), (13, 0), (15, 0), (18, 10), (25, 10), (28, 0)]
    path.write_text("time_s,speed_m_per_s\n" + "".join(f"{t},{v}\n" for t, v in rows))
    return path


@pytest.mark.parametrize("command, at", [
    (("road", "--model", "quarter"), 2),
    (("road", "--model", "quarter"), 3),
    (("cycle", "--model", "quarter", "--realizations", "2", "--quiet"), 3),
    (("figure", "9", "7", "--quiet"), 2),
    (("figure", "9", "7", "--quiet"), 5),
    (("reproduce", "--realizations", "2", "--quiet"), 3),
])
def test_a_failed_write_leaves_nothing(tmp_path, monkeypatch, capsys, short_cycle, command, at):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("a file of the user's")  # never touched
    if command[0] == "cycle":
        command = (*command, "--cycle", str(short_cycle))
    disk = _DiskFullAt(at)
    monkeypatch.setattr(regensus.atomic, "atomic_write_bytes", disk)
    code, stdout, err = run(capsys, *command, "--out", out)
    assert disk.count == at  # the run stopped at the failed write
    failed = disk.names[at - 1]
    assert (code, stdout) == (1, "")
    expected = (f"regensus: error: --out = {str(out)!r}: must be writable (No space left on "
                f"device writing {failed}); nothing was written")
    left = sorted(os.listdir(out))
    if command[0] == "cycle":
        # the finished realizations are kept (hidden in --out) and the line says where
        (pieces,) = [name for name in left if name.startswith(".regensus-pieces-")]
        assert err == (f"{expected} (2 realizations kept in {out / pieces}; the same command "
                       f"or --resume {out / pieces} continues from them)\n")
        left.remove(pieces)
        assert run(capsys, *command, "--out", out)[0] == 0  # space again: it continues
        assert not any(name.startswith(".") for name in os.listdir(out))  # pieces removed
    else:
        assert err == expected + "\n"
    assert left == ["keep.txt"]  # no file of the run, no staging left


def test_a_failed_write_keeps_the_files_of_an_earlier_run(tmp_path, monkeypatch, capsys):
    """road.json of a first run is not replaced by half a second run."""
    out = tmp_path / "out"
    assert run(capsys, "road", "--model", "quarter", "--out", out)[0] == 0
    before = {name: (out / name).read_bytes() for name in os.listdir(out)}
    monkeypatch.setattr(regensus.atomic, "atomic_write_bytes", _DiskFullAt(3))
    code, _, err = run(capsys, "road", "--model", "half", "--out", out)
    assert code == 1 and "nothing was written" in err
    assert {name: (out / name).read_bytes() for name in os.listdir(out)} == before


def test_a_failed_rename_takes_back_the_files_already_moved(tmp_path, monkeypatch, capsys):
    """The second rename into place fails: the first file moved is taken back and the file
    it replaced restored."""
    import regensus.output.files as files

    out = tmp_path / "out"
    assert run(capsys, "road", "--model", "quarter", "--out", out)[0] == 0
    before = {name: (out / name).read_bytes() for name in os.listdir(out)}
    real, calls = os.replace, []

    def replace(src, dst):
        calls.append(os.path.basename(dst))
        if len(calls) == 4:  # backup, move, backup, move: the second move fails
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(dst))
        return real(src, dst)

    monkeypatch.setattr(files.os, "replace", replace)
    code, _, err = run(capsys, "road", "--model", "half", "--out", out)
    monkeypatch.undo()
    assert code == 1
    assert err.startswith(f"regensus: error: --out = {str(out)!r}: must be writable "
                          f"(Permission denied writing ")
    assert {name: (out / name).read_bytes() for name in os.listdir(out)} == before


@pytest.mark.parametrize("command", [("road", "--model", "quarter"), ("figure", "9"),
                                     ("freq", "--model", "quarter", "--points", "51")])
def test_a_failed_write_leaves_no_directory_it_made_either(tmp_path, monkeypatch, capsys, command):
    out = tmp_path / "new" / "out"  # neither exists before the run
    monkeypatch.setattr(regensus.atomic, "atomic_write_bytes", _DiskFullAt(1))
    code, _, err = run(capsys, *command, "--out", out)
    assert code == 1 and "nothing was written" in err
    assert list(tmp_path.iterdir()) == []  # not even the directories made for --out

"""Paths that name no regular file: a FIFO or a device would make a plain read wait or fill
memory for ever, a loop of symbolic links fails inside open(). Each must be one error line
naming the file, within the fuzzer's time box (a hang fails the case)."""

from __future__ import annotations

import os

import pytest

from fuzz_cli import check_case

from regensus import input_files


@pytest.fixture
def specials(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    loop_a, loop_b = tmp_path / "loop_a", tmp_path / "loop_b"
    loop_a.symlink_to(loop_b)
    loop_b.symlink_to(loop_a)
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere" / "x")
    return {"fifo": fifo, "loop": loop_a, "dangling": dangling, "zero": "/dev/zero"}


CASES = [
    (("params", "--vehicle"), "fifo", "vehicle file = ", "which may never end"),
    (("params", "--harvester"), "zero", "harvester file = '/dev/zero'", "which may never end"),
    (("params", "--vehicle"), "loop", "vehicle file = ", "loop of symbolic links"),
    (("cycle", "--model", "quarter", "--realizations", "2", "--cycle"), "fifo",
     "cycle file = ", "which may never end"),
    (("cycle", "--model", "quarter", "--realizations", "2", "--cycle"), "zero",
     "cycle file = '/dev/zero'", "which may never end"),
    (("rerun",), "zero", None, "must be a .json or .csv result file"),
    (("params", "--out"), "loop", "--out = ", "loop of symbolic links"),
    (("params", "--out"), "dangling", "--out = ", "symbolic link to nothing"),
]


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
@pytest.mark.parametrize("prefix, special, name, rule", CASES,
                         ids=[f"{c[0][0]}-{c[1]}" for c in CASES])
def test_a_path_that_is_no_regular_file_is_one_line(specials, prefix, special, name, rule):
    code, out, err = check_case([*prefix, str(specials[special])])
    assert code == 2 and out == ""
    assert rule in err and (name is None or name in err), err


def test_a_file_beyond_the_input_size_limit_is_refused_unread(tmp_path, monkeypatch):
    monkeypatch.setattr(input_files, "MAX_INPUT_FILE_BYTES", 1000)
    big = tmp_path / "big.csv"
    big.write_text("time_s,speed_m_per_s\n" + "".join(f"{t},1\n" for t in range(400)))
    code, _, err = check_case(["cycle", "--model", "quarter", "--realizations", "2", "--cycle",
                               str(big)])
    assert code == 2
    assert "must be at most 0.000954 MiB (it is 0.0022 MiB)" in err, err

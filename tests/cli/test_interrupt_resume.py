"""Ctrl-C and a killed run: one line, exit 130, no orphan worker, no partial file; and
``--resume DIR`` ends with exactly the numbers of an uninterrupted run."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import regensus.studies.pieces as pieces_module
from cli_helpers import run

ROAD = ["road", "--model", "quarter", "--duration", "5", "--seed", "3", "--quiet"]


def numbers(path: Path) -> dict:
    data = json.loads(path.read_text())
    data.pop("provenance")
    return data


def pieces(directory: Path) -> list[Path]:
    return sorted(directory.glob("run-*/r*.npy"))


def test_interrupt_then_resume_in_process(tmp_path, monkeypatch, capsys):
    assert run(capsys, *ROAD, "--realizations", "5", "--out", tmp_path / "whole")[0] == 0
    assert not any(p.name.startswith(".") for p in (tmp_path / "whole").iterdir())  # pieces removed
    real, calls = pieces_module.RunPieces.save, []

    def interrupted(self, r, value):  # Ctrl-C in the parent, as the third piece comes in
        calls.append(r)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, r, value)

    monkeypatch.setattr(pieces_module.RunPieces, "save", interrupted)
    out, where = tmp_path / "o", tmp_path / "p"
    code, stdout, err = run(capsys, *ROAD, "--realizations", "5", "--out", out, "--resume", where)
    assert (code, stdout) == (130, "")
    assert err == (f"regensus: interrupted: 2 of 5 realizations saved in {where}; continue "
                   f"with --resume {where}\n")
    assert not out.exists() and len(pieces(where)) == 2
    # another seed may not continue these pieces
    code, _, err = run(capsys, *ROAD[:-2], "4", "--realizations", "5", "--resume", where)
    assert code == 2 and err == (f"regensus: error: --resume = {str(where)!r}: must hold the "
                                 "pieces of this same run (they are of another: options.seed "
                                 "= 3 (this run: 4))\n")
    monkeypatch.setattr(pieces_module.RunPieces, "save", real)
    code, _, err = run(capsys, *ROAD, "--realizations", "5", "--out", out, "--resume", where)
    assert (code, err) == (0, "")
    assert numbers(out / "road.json") == numbers(tmp_path / "whole" / "road.json")
    assert not where.exists()  # pieces removed once the run completed


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(x) for x in path.read_text().split()] if path.exists() else []


def _start(args, cwd) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    # SIGINT at its default in the child, whatever the shell that started the tests did
    return subprocess.Popen([sys.executable, "-m", "regensus.cli", *map(str, args)], cwd=cwd,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for_pieces(process, where: Path, count: int) -> None:
    deadline = time.monotonic() + 120
    while len(pieces(where)) < count:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no pieces saved"
        time.sleep(0.02)


def _gone(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] == "Z"
    except FileNotFoundError:
        return True


needs_proc = pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs /proc (Linux)")


@needs_proc
def test_ctrl_c_stops_cleanly(tmp_path):
    where, out = tmp_path / "p", tmp_path / "o"
    # far more work than the test waits for: it is interrupted long before the end
    process = _start(["road", "--model", "quarter", "--realizations", "200", "--duration", "300",
                      "--quiet", "--resume", where, "--out", out], tmp_path)
    _wait_for_pieces(process, where, 2)
    workers = _children(process.pid)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130 and stdout == ""
    match = re.fullmatch(rf"regensus: interrupted: (\d+) of 200 realizations saved in "
                         rf"{re.escape(str(where))}; continue with --resume "
                         rf"{re.escape(str(where))}\n", stderr)
    assert match, stderr  # one line, no traceback
    assert int(match.group(1)) == len(pieces(where)) >= 2
    assert all(_gone(pid) for pid in workers)  # stopped and waited for
    assert not out.exists()  # no file of the run
    assert not [p for p in where.rglob("*") if p.name.endswith(".part")]


@needs_proc
def test_a_killed_run_resumes_to_the_same_numbers(tmp_path, capsys):
    args = ["road", "--model", "quarter", "--realizations", "8", "--duration", "300",
            "--seed", "7", "--quiet"]
    where = tmp_path / "p"
    process = _start([*args, "--resume", where, "--out", tmp_path / "killed"], tmp_path)
    _wait_for_pieces(process, where, 2)
    workers = _children(process.pid)
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=60)
    saved = len(pieces(where))
    assert 2 <= saved < 8  # part way
    deadline = time.monotonic() + 10
    while not all(_gone(pid) for pid in workers):  # they die with their parent
        assert time.monotonic() < deadline, "orphan workers left running"
        time.sleep(0.02)
    assert (where / "manifest.json").is_file()
    assert not [p for p in where.rglob("*") if p.name.endswith(".part")]
    code, _, err = run(capsys, *args, "--resume", where, "--out", tmp_path / "killed")
    assert (code, err) == (0, "")
    assert run(capsys, *args, "--out", tmp_path / "whole")[0] == 0
    assert numbers(tmp_path / "killed" / "road.json") == numbers(tmp_path / "whole" / "road.json")
    assert not where.exists()


def test_a_refusal_after_the_realizations_removes_the_pieces(tmp_path, monkeypatch, capsys):
    """Refused after the Monte Carlo (here: at writing), the same command would be refused
    again, so nothing is kept; a failed write keeps them (tests/output/test_all_or_nothing)."""
    from regensus import checks
    from regensus.cli.common import Context

    def refuse(self, data, lines, write_files):
        raise checks.invalid("result", "x", "must be finite")

    monkeypatch.setattr(Context, "finish", refuse)
    where = tmp_path / "p"
    code, _, err = run(capsys, *ROAD, "--realizations", "2", "--resume", where)
    assert code == 2 and err == "regensus: error: result = 'x': must be finite\n"
    assert not where.exists()

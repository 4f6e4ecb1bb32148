"""SIGTERM (``kill PID``, a service manager's stop) ends a run as Ctrl-C does: the workers
stopped, the pieces kept, one ``regensus: interrupted`` line, exit 143 (128 + 15). It
ended the run with no message at all."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cli_helpers import run
from regensus.cli import TERMINATED_STATUS


def _pieces(directory: Path) -> list[Path]:
    return sorted(directory.glob("run-*/r*.npy"))


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(x) for x in path.read_text().split()] if path.exists() else []


def _gone(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] == "Z"
    except FileNotFoundError:
        return True


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs /proc (Linux)")
def test_sigterm_stops_cleanly_keeping_the_pieces(tmp_path):
    where, out = tmp_path / "p", tmp_path / "o"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    # far more work than the test waits for: it is stopped long before the end
    process = subprocess.Popen(
        [sys.executable, "-m", "regensus.cli", "road", "--model", "quarter", "--realizations",
         "200", "--duration", "300", "--quiet", "--resume", str(where), "--out", str(out)],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGTERM, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while len(_pieces(where)) < 2:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no pieces saved"
        time.sleep(0.02)
    workers = _children(process.pid)
    process.send_signal(signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=60)
    assert (process.returncode, stdout) == (TERMINATED_STATUS, "") and TERMINATED_STATUS == 143
    match = re.fullmatch(rf"regensus: interrupted: (\d+) of 200 realizations saved in "
                         rf"{re.escape(str(where))}; continue with --resume "
                         rf"{re.escape(str(where))}\n", stderr)
    assert match, stderr  # one line, no traceback (none from a worker either)
    assert int(match.group(1)) == len(_pieces(where)) >= 2
    assert all(_gone(pid) for pid in workers)  # stopped and waited for
    assert not out.exists()
    assert not [p for p in where.rglob("*") if p.name.endswith(".part")]


def test_the_handler_is_installed_only_while_main_runs(capsys):
    def mine(signum, frame):  # pragma: no cover - never called
        pass

    previous = signal.signal(signal.SIGTERM, mine)
    try:
        seen = []
        import regensus.cli.frequency as frequency

        real = frequency.params.callback

        def spy(*args, **kwargs):
            seen.append(signal.getsignal(signal.SIGTERM))
            return real(*args, **kwargs)

        frequency.params.callback = spy
        try:
            assert run(capsys, "params", "--json")[0] == 0
        finally:
            frequency.params.callback = real
        assert seen and seen[0] is not mine  # main's own handler during the command
        assert signal.getsignal(signal.SIGTERM) is mine  # and the caller's again after
    finally:
        signal.signal(signal.SIGTERM, previous)

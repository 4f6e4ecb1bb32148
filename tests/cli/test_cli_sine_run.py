"""``regensus sine --method time`` while it runs: its progress line (in time samples, with
the time left), ``--quiet``, and one line on Ctrl-C."""

from __future__ import annotations

import re

import pytest

from cli_helpers import run
from regensus.solvers.timedomain import TimeDomainSimulator

ARGS = ("sine", "--model", "quarter", "--speeds", "5,10")


def test_time_method_shows_progress_in_samples_with_the_time_left(capsys, slow_clock):
    code, out, err = run(capsys, *ARGS)
    assert code == 0, err
    lines = err.splitlines()
    counts = [re.match(r"\[[#.]{30}\] (\d+)/(\d+) time samples simulated, \d+ s elapsed", line)
              for line in lines]
    assert all(counts), err
    done = [int(m.group(1)) for m in counts]
    total = {int(m.group(2)) for m in counts}
    assert len(total) == 1 and done[-1] == total.pop()
    # At 10 m/s the 1 m road's step is half that of 5 m/s: the second case is the larger.
    assert done[1] - done[0] > done[0]
    assert "left" in lines[0] and "left" not in lines[-1]
    assert "quarter" in out


def test_quiet_and_json_hide_the_progress(capsys, slow_clock):
    code, _, err = run(capsys, *ARGS, "--quiet")
    assert code == 0 and err == ""
    code, _, err = run(capsys, *ARGS, "--json")
    assert code == 0 and err == ""


def test_ctrl_c_is_exactly_one_line_off_a_terminal(capsys, monkeypatch):
    # click's own Ctrl-C handling writes a blank line before its Abort: not here.
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(TimeDomainSimulator, "run", interrupted)
    code, out, err = run(capsys, *ARGS)
    assert code == 130
    assert out == ""
    assert err == "regensus: interrupted\n"


def test_a_work_refusal_names_the_options_not_the_parameters(capsys):
    code, _, err = run(capsys, "sine", "--speeds", "1e-5")
    assert code == 2
    assert err.startswith("regensus: error: --speeds = 1e-05: must be >= ")
    assert "at --wavelength 1 for the time method" in err and "--method frequency" in err
    assert "_m" not in err and "method =" not in err

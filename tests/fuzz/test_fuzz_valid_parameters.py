"""Fuzzing inside the valid parameter ranges: any vehicle and harvester the ranges accept
must give a valid result (or a one-line refusal of a combination) in the cheap commands.

Values are drawn log-uniformly over each range of :data:`regensus.parameters.ranges.VALID_RANGES`
(uniformly for ranges starting at 0), several at a time, through ``--set``.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from fuzz_cli import SCALE, check_case
from regensus.parameters.ranges import VALID_RANGES

EXAMPLES = 60

COMMANDS = [["params", "--json"], ["freq", "--points", "7", "--json"],
            ["freq", "--model", "all", "--points", "5"], ["road", "--json"],
            ["sine", "--method", "frequency", "--speeds", "3,20", "--json"],
            ["calibrate", "--target-peak-hz", "8", "--json"]]

def _in_range(valid):
    if valid.low > 0:
        return st.floats(math.log10(valid.low), math.log10(valid.high)).map(lambda e: 10.0 ** e)
    return st.floats(valid.low, valid.high, exclude_min=valid.low_open)


@st.composite
def assignments(draw) -> list[str]:
    argv = []
    for key in draw(st.lists(st.sampled_from(sorted(VALID_RANGES)), min_size=1, max_size=6,
                             unique=True)):
        argv += ["--set", f"{key}={draw(_in_range(VALID_RANGES[key]))!r}"]
    return argv


@settings(max_examples=EXAMPLES * SCALE, deadline=None)
@given(command=st.sampled_from(COMMANDS), settings_=assignments())
def test_valid_parameters_give_a_result(command, settings_):
    check_case(command + settings_)

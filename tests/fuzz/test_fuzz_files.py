"""Fuzzing the input files: parameter TOML and cycle CSV files, malformed in every way.

Each generated file goes through the CLI in-process (:func:`fuzz_cli.check_case`): a clean
one-line refusal or a valid, finite result, within the case's time box. Road CSV files are
not fuzzed: the CLI reads no road file yet.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzz_cli import SCALE, check_case, write_input
from fuzz_strategies import assignment, cycle_csv_bytes, plausible_cycle_csv_bytes, toml_bytes

# Each case is cheap (params: a few ms; a cycle of at most a minute, 2 realizations, the
# quarter model: < 0.5 s); the counts keep the folder within its CI budget.
TOML_EXAMPLES = 150
CYCLE_EXAMPLES = 60
PLAUSIBLE_CYCLE_EXAMPLES = 25


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """One folder for the generated files (hypothesis reruns the test body in it)."""
    return tmp_path_factory.mktemp("fuzz_files")


@settings(max_examples=TOML_EXAMPLES * SCALE, deadline=None)
@given(content=toml_bytes(), option=st.sampled_from(["--vehicle", "--harvester"]),
       extra=st.lists(assignment(), max_size=2),
       command=st.sampled_from([["params", "--json"], ["params"],
                                ["freq", "--points", "5", "--json"]]))
def test_parameter_toml_files(folder, content, option, extra, command):
    path = write_input(folder, "p.toml", content)
    argv = [*command, option, str(path)]
    for text in extra:
        argv += ["--set", text]
    check_case(argv)


@settings(max_examples=CYCLE_EXAMPLES * SCALE, deadline=None)
@given(content=cycle_csv_bytes(), json_output=st.booleans())
def test_cycle_csv_files(folder, content, json_output):
    path = write_input(folder, "c.csv", content)
    argv = ["cycle", "--cycle", str(path), "--model", "quarter", "--realizations", "2",
            "--quiet", "--step", "0.005"]
    check_case(argv + (["--json"] if json_output else []))


@settings(max_examples=PLAUSIBLE_CYCLE_EXAMPLES * SCALE, deadline=None)
@given(content=plausible_cycle_csv_bytes())
def test_plausible_cycle_csv_files(folder, content):
    path = write_input(folder, "plausible.csv", content)
    check_case(["cycle", "--cycle", str(path), "--model", "quarter", "--realizations", "2",
                "--quiet", "--json"])

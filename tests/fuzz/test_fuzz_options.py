"""Fuzzing the command line: random option values for every command.

Cheap commands (``params``, ``freq`` with few points, ``calibrate``, ``road`` without or
with a tiny Monte Carlo, ``sine --method frequency``) run with random values of every
option. Expensive ones (``road``/``cycle`` Monte Carlo, ``sine --method time``, ``figure``,
``reproduce``) run with mostly sensible values and at least one value that is wrong for
sure: they must refuse it, quickly, before the work starts.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzz_cli import SCALE, check_case
from fuzz_strategies import PARAMETER_KEYS, assignment, number_text

CHEAP_EXAMPLES = 40   # per cheap command
BAD_EXAMPLES = 25     # per expensive command

_MODELS = st.sampled_from(["quarter", "half", "full", "all", "quater", "", "QUARTER"])
_SMALL_POINTS = st.one_of(st.integers(-3, 40).map(str),
                          st.sampled_from(["1e3", "x", "10000001", str(2**63), str(10**30)]))
_CLASSES = st.sampled_from(list("ABCDEFGH") + ["a", "Z", "", "AB", "C "])


@st.composite
def _option_list(draw, table: dict) -> list[str]:
    """Some of the options in `table` (name -> strategy of its value text), in any order."""
    names = draw(st.lists(st.sampled_from(sorted(table)), unique=True, max_size=len(table)))
    argv = []
    for name in names:
        value = draw(table[name])
        argv += [name] if value is None else [name, value]
    if draw(st.integers(0, 9)) == 0:
        argv.append(draw(st.sampled_from(["--bogus", "-x", "--json=1", "extra"])))
    for text in draw(st.lists(assignment(), max_size=1)):
        argv += ["--set", text]
    return argv


CHEAP = {
    "params": {"--json": st.none()},
    "freq": {"--model": _MODELS, "--points": _SMALL_POINTS, "--fmin": number_text,
             "--fmax": number_text, "--wheel": st.sampled_from(["Q", "F", "R", "FL", "FR", "RL",
                                                               "RR", "X", "", "fr"]),
             "--cog": st.sampled_from(["centre", "a", "b", "c", "d"]), "--json": st.none()},
    "calibrate": {"--target-peak-hz": number_text,
                  "--model": st.sampled_from(["quarter", "half", "full", "all"]),
                  "--parameter": st.one_of(st.sampled_from(PARAMETER_KEYS),
                                           st.sampled_from(["vehicle.x", "x", ""])),
                  "--json": st.none()},
    "road": {"--model": _MODELS, "--speed": number_text, "--road-class": _CLASSES,
             "--tracks": st.sampled_from(["1", "2", "0", "3", "x"]), "--n-min": number_text,
             "--n-max": number_text, "--confidence": number_text, "--json": st.none(),
             # a Monte Carlo only when tiny: 2 realizations of at most a second
             "--realizations": st.sampled_from(["0", "0", "2", "-1", "1", "x"]),
             "--duration": st.sampled_from(["0.5", "1", "0", "-1", "nan", "inf", "x"]),
             "--step": st.sampled_from(["0.002", "0.01", "0", "-1", "nan", "x"]),
             "--seed": st.sampled_from(["0", "1", "-1", "x", str(2**64)]), "--quiet": st.none()},
    "sine": {"--model": _MODELS, "--speeds": st.lists(number_text, max_size=3).map(",".join),
             "--amplitude": number_text, "--wavelength": number_text,
             "--json": st.none()},
}

# Fixed options of a cheap command (sine's time-domain method is an expensive command).
CHEAP_FIXED = {"sine": ["--method", "frequency"]}


@pytest.mark.parametrize("command", sorted(CHEAP))
@settings(max_examples=CHEAP_EXAMPLES * SCALE, deadline=None)
@given(data=st.data())
def test_cheap_commands_take_any_option_values(command, data):
    argv = [command, *CHEAP_FIXED.get(command, [])] + data.draw(_option_list(CHEAP[command]))
    check_case(argv)


# For the expensive commands: values that are wrong for sure, by option.
BAD_VALUES = {
    "--realizations": ["-1", "1", "x", "2.5", "1e3"],
    "--seed": ["-1", "x", "1.5"],
    "--duration": ["-1", "0", "nan", "inf", "x"],
    "--step": ["0", "-1e-3", "nan", "inf", "x"],
    "--confidence": ["0", "1", "1.5", "-0.5", "nan"],
    "--speed": ["-1", "nan", "inf", "x"],
    "--road-class": ["Z", "", "AA"],
    "--tracks": ["0", "3", "x"],
    "--n-min": ["-1", "nan", "inf", "x"],
    "--n-max": ["-2", "nan", "x"],
    "--model": ["quad", "", "all,half"],
    "--cycle": ["NOPE", ""],
    "--workers": ["0", "-2", "x"],
    "--speeds": ["", "a", "-5", "nan", "1,,2"],
    "--amplitude": ["-1", "nan", "inf", "x"],
    "--wavelength": ["0", "-1", "nan", "x"],
    "--set": ["harvester.nope=1", "vehicle.body_mass_kg=-1", "x", "vehicle.wheel_mass_kg=nan"],
    "--vehicle": ["missing.toml"],
}

# Sensible values of the options each expensive command is run with (the runs they would
# start are still far beyond a fuzz case's budget, so a missed refusal shows as a hang).
EXPENSIVE = {
    "road": {"--realizations": "200", "--duration": "600", "--model": "all", "--speed": "20",
             "--road-class": "C", "--tracks": "2", "--seed": "3", "--confidence": "0.95",
             "--step": "0.001", "--n-min": "0.011", "--n-max": "2.83"},
    "cycle": {"--realizations": "50", "--cycle": "FTP-75", "--model": "all", "--road-class": "D",
              "--tracks": "2", "--seed": "4", "--confidence": "0.9", "--step": "0.00125",
              "--n-min": "0.011", "--n-max": "2.83"},
    "sine": {"--method": "time", "--model": "all", "--speeds": "1,5,30", "--amplitude": "0.03",
             "--wavelength": "1"},
    "figure": {"--realizations": "100", "--seed": "1"},
    "reproduce": {"--realizations": "100", "--seed": "1", "--workers": "1"},
}


@st.composite
def _expensive_argv(draw, command: str) -> list[str]:
    options = dict(EXPENSIVE[command])
    bad_names = [name for name in BAD_VALUES if name in options or name in ("--set", "--vehicle")]
    bad = draw(st.lists(st.sampled_from(bad_names), min_size=1, max_size=2, unique=True))
    for name in bad:
        options[name] = draw(st.sampled_from(BAD_VALUES[name]))
    argv = [command] + (["17"] if command == "figure" else [])
    for name in draw(st.permutations(sorted(options))):
        argv += [name, options[name]]
    return argv + ["--quiet"] + (["--json"] if draw(st.booleans()) else [])


@pytest.mark.parametrize("command", sorted(EXPENSIVE))
@settings(max_examples=BAD_EXAMPLES * SCALE, deadline=None)
@given(data=st.data())
def test_expensive_commands_refuse_a_bad_value_at_once(command, data, tmp_path_factory):
    argv = data.draw(_expensive_argv(command))
    out = tmp_path_factory.mktemp("fuzz_out") / "results"
    if command in ("figure", "reproduce") or data.draw(st.booleans()):
        argv += ["--out", str(out)]
    code, _, _ = check_case(argv)
    assert code != 0, f"regensus {' '.join(argv)}: accepted a wrong value"
    # A refusal comes before any work, so it leaves nothing behind.
    assert not out.exists() or not any(out.iterdir()), f"regensus {' '.join(argv)}: wrote files"


@settings(max_examples=BAD_EXAMPLES * SCALE, deadline=None)
@given(numbers=st.lists(st.sampled_from(["99", "0", "x", "-7", "16", "7.5", ""]), min_size=1,
                        max_size=3))
def test_figure_numbers(numbers, tmp_path_factory):
    argv = ["figure", *numbers, "--realizations", "100", "--quiet",
            "--out", str(tmp_path_factory.getbasetemp() / "fuzz_fig")]
    code, _, _ = check_case(argv)
    assert code != 0

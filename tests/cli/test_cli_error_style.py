"""Every error a user can cause reads ``regensus: error: NAME = VALUE: RULE`` on one line.

A sample of user mistakes of every kind (``--set`` values and keys, preset-like choices,
TOML files, cycle CSV files, ``--out``) is run through the CLI in-process; stderr must be
exactly one line in the project's message style, the rule starting with "must", and the
exit status 2 (a refusal of the request, whether click or regensus refuses it). Usage errors found while
click parses the command line end with a pointer to ``--help``, which the pattern allows.
Every case in the sample fits the pattern; none needed an exception.
"""

from __future__ import annotations

import re

import pytest

from cli_helpers import run

STYLE = re.compile(r"^regensus: error: .+ = .+: must .+")

CYCLE_CSV = {
    "not_a_number.csv": "time_s,speed_m_per_s\n0,0\n1,fast\n",
    "time_back.csv": "time_s,speed_m_per_s\n0,0\n2,1\n1,0\n",
    "negative.csv": "time_s,speed_km_per_h\n0,0\n1,-3\n",
    "no_speed.csv": "time_s,velocity\n0,0\n1,1\n",
    "two_speeds.csv": "time_s,speed_m_per_s,speed_km_per_h\n0,0,0\n1,1,3.6\n",
    "one_row.csv": "time_s,speed_m_per_s\n0,0\n",
    "empty.csv": "",
    "blank_cell.csv": "time_s,speed_m_per_s\n0,0\n1,\n",
}

TOML = {
    "bad.toml": "[vehicle\nbody_mass_kg = 1\n",
    "harvester_only.toml": "[harvester]\ngear_ratio = 20.0\n",
    "typo_section.toml": "[vehicel]\nbody_mass_kg = 1.0\n[vehicle]\n",
    "unknown_key.toml": "[vehicle]\nwheel_mass = 40.0\n",
    "negative.toml": "[vehicle]\nwheel_mass_kg = -40.0\n",
    "text_value.toml": "[vehicle]\nwheel_mass_kg = \"heavy\"\n",
    "not_a_table.toml": "vehicle = 3\n",
}

CASES = [
    # --set values
    ["params", "--set", "vehicle.wheel_mass_kg=-1"],
    ["params", "--set", "vehicle.wheel_mass_kg=abc"],
    ["params", "--set", "vehicle.wheel_mass_kg=nan"],
    ["params", "--set", "harvester.loss_damping_n_s_per_m=eq4"],
    ["params", "--set", "harvester.efficiency_generator=1.5"],
    ["params", "--set", "vehicle.cog_to_front_axle_m=9"],
    ["params", "--set", "harvester.load_resistance_ohm=1e308"],
    # --set keys
    ["params", "--set", "vehicle.nope=1"],
    ["params", "--set", "vehicle.wheel_mass=1"],
    ["params", "--set", "nope.x=1"],
    ["params", "--set", "wheel_mass_kg=1"],
    ["params", "--set", "vehicle.wheel_mass_kg"],
    ["params", "--set", "=3"],
    # choices standing for presets: model, COG position, wheel, road class, cycle name
    ["freq", "--model", "quater"],
    ["freq", "--model", "quarter", "--cog", "d"],
    ["freq", "--model", "half", "--wheel", "FL"],
    ["road", "--model", "quarter", "--road-class", "Z"],
    ["cycle", "--model", "quarter", "--cycle", "WLTP"],
    # TOML files
    *[["params", "--vehicle", "{tmp}/" + name] for name in TOML],
    ["params", "--vehicle", "{tmp}/missing.toml"],
    ["params", "--vehicle", "{tmp}"],
    ["params", "--harvester", "{tmp}/latin1.toml"],
    # cycle CSV files
    *[["cycle", "--model", "quarter", "--cycle", "{tmp}/" + name] for name in CYCLE_CSV],
    ["cycle", "--model", "quarter", "--cycle", "{tmp}/absent.csv"],
    # --out
    ["params", "--out", "{tmp}/a_file"],
    ["road", "--model", "quarter", "--out", "{tmp}/a_file/below"],
    # numbers out of range
    ["road", "--model", "quarter", "--speed", "-1"],
    ["sine", "--model", "quarter", "--speeds", "1e6"],
]


@pytest.fixture
def files(tmp_path):
    for name, text in {**TOML, **CYCLE_CSV}.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    (tmp_path / "latin1.toml").write_bytes("[harvester]\n# r\xe9sistance\n".encode("latin-1"))
    (tmp_path / "a_file").write_text("not a directory\n")
    return tmp_path


@pytest.mark.parametrize("args", CASES, ids=[" ".join(a) for a in CASES])
def test_user_error_is_one_line_in_the_message_style(capsys, files, args):
    code, out, err = run(capsys, *[a.format(tmp=files) for a in args])
    assert code == 2, (code, err)
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert STYLE.match(lines[0]), lines[0]
    assert str(files) not in out

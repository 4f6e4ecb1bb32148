"""A single-value common option given twice is refused, not silently replaced by the last."""

from __future__ import annotations

import pytest

from cli_helpers import run


@pytest.mark.parametrize("option,values", [("--vehicle", ("a.toml", "b.toml")),
                                           ("--harvester", ("a.toml", "b.toml")),
                                           ("--out", ("first", "second"))])
@pytest.mark.parametrize("command", [["params"], ["freq", "--points", "11"]])
def test_repeated_option_is_refused_before_anything_is_done(tmp_path, capsys, command, option, values):
    argv = list(command)
    for value in values:
        argv += [option, str(tmp_path / value)]
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"regensus: error: {option} = [")
    assert lines[0].endswith(": must be given at most once")
    assert list(tmp_path.iterdir()) == []  # no --out directory made, no file read


def test_one_vehicle_file_still_applies(tmp_path, capsys):
    vehicle = tmp_path / "v.toml"
    vehicle.write_text("[vehicle]\nbody_mass_kg = 1500.0\n", encoding="utf-8")
    code, out, err = run(capsys, "params", "--vehicle", vehicle, "--json")
    assert code == 0, err
    assert '"body_mass_kg": 1500.0' in out

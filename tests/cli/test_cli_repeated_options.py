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


def _value_options(command):
    import click

    return [p for p in command.params if isinstance(p, click.Option) and not p.multiple
            and not p.is_flag and p.nargs == 1]


def test_every_single_value_option_of_every_command_given_twice_is_refused(capsys):
    # Click keeps the last of a repeated option in silence (--speed 1 --speed 2 ran at 2 m/s).
    from regensus.cli import cli

    checked = 0
    for name, command in cli.commands.items():
        for param in _value_options(command):
            option = [o for o in param.opts if o.startswith("--")][0]
            code, out, err = run(capsys, name, option, "1", f"{option}=2")
            assert code == 2 and out == "", (name, option, err)
            assert err == (f"regensus: error: {option} = ['1', '2']: must be given at most "
                           f"once (see 'regensus {name} --help')\n"), err
            checked += 1
    assert checked >= 30


def test_repeatable_options_stay_repeatable(capsys):
    code, out, err = run(capsys, "params", "--set", "vehicle.body_mass_kg=1000", "--set",
                         "vehicle.wheel_mass_kg=45", "--json")
    assert code == 0, err
    assert '"body_mass_kg": 1000.0' in out and '"wheel_mass_kg": 45.0' in out

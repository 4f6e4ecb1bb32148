"""Bad input at the edges: each gives one 'regensus: error:' line, a non-zero exit, no traceback."""

from __future__ import annotations

import pytest

from regensus.cli import main


def one_error(capsys, *args, contains=()):
    code = main([str(a) for a in args])
    captured = capsys.readouterr()
    lines = [line for line in captured.err.splitlines() if line.strip()]
    assert code != 0
    assert len(lines) == 1 and lines[0].startswith("regensus: error:"), captured.err
    assert "Traceback" not in captured.err
    for fragment in (contains if isinstance(contains, tuple) else (contains,)):
        assert fragment in lines[0], lines[0]
    return lines[0]


def test_cycle_that_never_moves(capsys, tmp_path):
    path = tmp_path / "still.csv"
    path.write_text("time_s,speed_m_per_s\n0,0\n1,0\n2,0\n")
    one_error(capsys, "cycle", "--model", "quarter", "--cycle", path, "--realizations", "2",
              contains="never moves")


def test_parameter_file_not_utf8(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_bytes(b'[vehicle]\nbody_mass_kg = "\xff"\n')
    one_error(capsys, "params", "--vehicle", path, contains=("bad.toml", "UTF-8"))


def test_parameter_file_with_byte_order_mark_is_read(capsys, tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf[vehicle]\nbody_mass_kg = 1000\n")
    assert main(["params", "--vehicle", str(path), "--json"]) == 0
    assert '"body_mass_kg": 1000.0' in capsys.readouterr().out


@pytest.mark.parametrize("args, fragment", [
    (("freq", "--model", "quarter", "--points", "1000000000000"), "points"),
    (("sine", "--model", "quarter", "--speeds", "1e6"), "must lie in [0, 150] m/s"),
    (("sine", "--model", "quarter", "--speeds", "0.001", "--wavelength", "10000"), "samples"),
    (("road", "--model", "quarter", "--realizations", "2", "--duration", "1e9"), "duration"),
    (("params", "--set", "harvester.load_resistance_ohm=1e308"), "must lie in [0.001, 1e+06] ohm"),
    (("road", "--model", "quarter", "--speed", "1e300"), "must lie in [0, 150] m/s"),
    (("freq", "--model", "full", "--points", "3", "--cog", "a", "--set",
      "vehicle.cog_to_front_axle_m=1.0"), "--cog"),
    (("cycle", "--cycle", ""), "cycle = ''"),
    (("figure", "14", "--out", ""), "--out"),
])
def test_out_of_range_requests(capsys, args, fragment):
    one_error(capsys, *args, contains=fragment)


def test_road_monte_carlo_step_follows_the_speed(capsys):
    # At 50 m/s the band's top (141 Hz) needs a step below 1 ms: chosen automatically.
    assert main(["road", "--model", "quarter", "--speed", "50", "--realizations", "2",
                 "--duration", "5", "--json"]) == 0

"""Provenance in every result file, and ``regensus rerun RESULT`` repeating the run from it."""

from __future__ import annotations

import json

import pytest

from cli_helpers import run
from regensus import __version__


@pytest.fixture
def short_cycle(tmp_path):
    path = tmp_path / "short.csv"
    rows = [(0, 0), (1, 0), (4, 8), (10, 8), (13, 0), (15, 0), (18, 10), (25, 10), (28, 0)]
    path.write_text("time_s,speed_m_per_s\n" + "".join(f"{t},{v}\n" for t, v in rows))
    return path


def csv_record(path):
    (line,) = [ln for ln in path.read_text().splitlines() if ln.startswith("# provenance: ")]
    return json.loads(line[len("# provenance: "):])


def test_road_files_record_what_made_them(tmp_path, capsys):
    vehicle = tmp_path / "v.toml"
    vehicle.write_text("[vehicle]\nbody_mass_kg = 1000.0\n")
    out = tmp_path / "o"
    args = ["road", "--model", "quarter", "--vehicle", str(vehicle), "--set",
            "harvester.load_resistance_ohm=20", "--out", str(out)]
    assert run(capsys, *args)[0] == 0
    record = json.loads((out / "road.json").read_text())["provenance"]
    assert record["software"] == "regensus" and record["version"] == __version__
    assert record["argv"] == args and record["command"] == "road"
    assert record["parameters"]["vehicle"]["body_mass_kg"] == 1000.0  # the file's value
    assert record["parameters"]["harvester"]["load_resistance_ohm"] == 20.0  # --set's
    assert record["parameters"]["harvester"]["coil_resistance_ohm"] == 10.0  # Table 2's
    assert record["options"]["speed"] == 20.0 and record["models"] == ["quarter"]
    assert record["created_utc"].endswith("Z")
    lines = (out / "road.csv").read_text().splitlines()
    assert lines[0].startswith("# class C at 20 m/s") and lines[1].startswith("# provenance: ")
    assert csv_record(out / "road.csv") == record


def test_rerun_road_expected_values(tmp_path, capsys):
    vehicle = tmp_path / "v.toml"
    vehicle.write_text("[vehicle]\nbody_mass_kg = 1000.0\n")
    out = tmp_path / "o"
    assert run(capsys, "road", "--model", "all", "--vehicle", vehicle, "--set",
               "harvester.loss_damping_n_s_per_m=eq3", "--speed", "13.5", "--out", out)[0] == 0
    vehicle.unlink()  # the record holds every value: the file is not needed
    code, stdout, err = run(capsys, "rerun", out / "road.json")
    assert (code, err) == (0, "")
    n = sum(1 for _ in _numbers(json.loads((out / "road.json").read_text())))
    assert stdout == f"same numbers: {n} values in road.json match (max relative difference 0)\n"
    code, stdout, _ = run(capsys, "rerun", out / "road.csv")
    # vehicle_scale and expected_total_power_w, and the 13 flat figures of merit of each model
    # but the quarter model's pitch and roll and the half model's roll (empty cells).
    assert code == 0 and stdout.startswith("same numbers: 42 values in road.csv match")


def _numbers(data):
    if isinstance(data, dict):
        for key, value in data.items():
            if key != "provenance":
                yield from _numbers(value)
    elif isinstance(data, list):
        for value in data:
            yield from _numbers(value)
    elif isinstance(data, (int, float)):
        yield data


def test_rerun_road_realizations_and_a_tampered_number(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(capsys, "road", "--model", "quarter", "--realizations", "2", "--duration", "5",
               "--seed", "4", "--quiet", "--out", out)[0] == 0
    assert run(capsys, "rerun", out / "road.json")[0] == 0
    data = json.loads((out / "road.json").read_text())
    true = data["quarter"]["realizations_w"][1]
    data["quarter"]["realizations_w"][1] = true * (1 + 1e-9)
    (out / "road.json").write_text(json.dumps(data))
    code, stdout, err = run(capsys, "rerun", out / "road.json")
    assert (code, stdout) == (1, "")
    assert err == (f"regensus: error: RESULT = {str(out / 'road.json')!r}: must give the same "
                   f"numbers when rerun (quarter.realizations_w[1] = {true * (1 + 1e-9)!r} in the "
                   f"file, {true!r} in the rerun: relative difference 1e-09 > 1e-12)\n")


def test_rerun_cycle_from_a_csv_cycle(tmp_path, capsys, short_cycle):
    out = tmp_path / "o"
    assert run(capsys, "cycle", "--model", "quarter", "--cycle", short_cycle, "--realizations",
               "2", "--quiet", "--out", out)[0] == 0
    code, stdout, _ = run(capsys, "rerun", out / "cycle_realizations.csv")
    assert code == 0 and "values in cycle_realizations.csv match" in stdout
    # a changed cycle file cannot rerun the recorded run
    short_cycle.write_text(short_cycle.read_text().replace("25,10", "25,11"))
    code, _, err = run(capsys, "rerun", out / "cycle.json")
    assert code == 2 and err.count("\n") == 1
    assert "must have its cycle file" in err and "changed since the run" in err


def test_rerun_a_figure_table(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(capsys, "figure", "9", "--out", out)[0] == 0
    code, stdout, _ = run(capsys, "rerun", out / "fig09.csv")
    assert code == 0 and "values in fig09.csv match (max relative difference 0)" in stdout
    rows = (out / "fig09.csv").read_text().splitlines()
    body = [i for i, r in enumerate(rows) if not r.startswith("#")][2]  # a data row
    first, second = rows[body].split(",")
    rows[body] = f"{first},{float(second) + 1e-3!r}"
    (out / "fig09.csv").write_text("\n".join(rows) + "\n")
    code, _, err = run(capsys, "rerun", out / "fig09.csv")
    assert code == 1 and "elevation_m[1] = " in err and err.count("\n") == 1


@pytest.mark.parametrize("content, rule", [
    ('{"a": 1}', "must hold the provenance record regensus writes"),
    ('{"a": 1, "provenance": {"software": "regensus"}}', "must hold a whole provenance record (no 'version')"),
    ("not json", "must be a JSON file"),
])
def test_rerun_refuses_a_file_without_a_whole_record(tmp_path, capsys, content, rule):
    path = tmp_path / "r.json"
    path.write_text(content)
    code, stdout, err = run(capsys, "rerun", path)
    assert (code, stdout) == (2, "")
    assert err.startswith(f"regensus: error: RESULT = {str(path)!r}: {rule}")
    assert err.count("\n") == 1


def test_rerun_refuses_another_version_and_a_broken_csv_record(tmp_path, capsys):
    out = tmp_path / "o"
    assert run(capsys, "road", "--model", "quarter", "--out", out)[0] == 0
    data = json.loads((out / "road.json").read_text())
    data["provenance"]["version"] = "0.0.1"
    (out / "road.json").write_text(json.dumps(data))
    code, _, err = run(capsys, "rerun", out / "road.json")
    assert code == 2 and err == (f"regensus: error: RESULT = {str(out / 'road.json')!r}: must "
                                 f"come from this version of regensus ({__version__}; it was "
                                 f"written by 0.0.1)\n")
    text = (out / "road.csv").read_text().replace('"command":"road"', '"command":"road"}{')
    (out / "road.csv").write_text(text)
    code, _, err = run(capsys, "rerun", out / "road.csv")
    assert code == 2 and "must hold a whole provenance record (not JSON" in err


def test_reproduce_records_its_provenance(reproduce_run):
    """summary.json, the figure tables and report.html of a reproduction carry the record."""
    from regensus.output.provenance import HTML_ID

    assert reproduce_run.code == 0
    record = json.loads((reproduce_run.out / "summary.json").read_text())["provenance"]
    assert record["command"] == "reproduce" and record["realizations"] == 2
    assert record["seed"] == 1 and record["models"] == ["quarter", "half", "full"]
    assert csv_record(reproduce_run.out / "fig17.csv") == record
    page = (reproduce_run.out / "report.html").read_text()
    start = page.index(f'<script type="application/json" id="{HTML_ID}">')
    body = page[start:].split(">", 1)[1].split("</script>", 1)[0]
    assert json.loads(body.replace("<\\/", "</")) == record


def test_rerun_keeps_a_cog_option(tmp_path, capsys):
    """--cog a moves the COG itself: the rerun's vehicle file must not fix it at the centre
    (explicit distances beside --cog are refused)."""
    out = tmp_path / "o"
    assert run(capsys, "freq", "--model", "full", "--cog", "a", "--points", "40", "--out", out)[0] == 0
    code, stdout, err = run(capsys, "rerun", out / "freq_full_cog_a.csv")
    assert code == 0, err
    assert stdout.startswith("same numbers: ") and "in freq_full_cog_a.csv match" in stdout

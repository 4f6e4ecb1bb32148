"""A clutch transmission is refused wherever the linear model would be computed in its place.

``harvester.transmission`` may be set (``params`` shows it; ``regensus.simulate_hybrid``
simulates it), but the commands and studies compute the paper's linear RSA only: a clutch
given to them must be refused in one line, never answered with the linear model's numbers.
"""

from __future__ import annotations

import pytest

import regensus
from regensus.errors import ParameterError
from regensus.parameters import ParameterSet
from regensus.studies.design import Scenario
from tests.cli_helpers import run

CLUTCH = ("--set", "harvester.transmission=one-way-clutch")
COMMANDS = [
    ("road", "--model", "quarter"),
    ("road", "--model", "quarter", "--realizations", "2"),
    ("cycle", "--model", "quarter", "--realizations", "2"),
    ("sine", "--model", "quarter", "--speeds", "10"),
    ("freq", "--model", "quarter"),
    ("figure", "17"),
    ("reproduce",),
    ("sweep", "--model", "quarter", "--road-class", "C", "--speed", "20", "--vary",
     "harvester.gear_ratio=5:10:2"),
    ("optimize", "--model", "quarter", "--road-class", "C", "--speed", "20", "--vary",
     "harvester.gear_ratio=5:10", "--objective", "max:harvested_power_w"),
]


@pytest.mark.parametrize("args", COMMANDS, ids=lambda a: " ".join(a[:2]))
def test_every_command_refuses_a_clutch_in_one_line(capsys, tmp_path, args):
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, *args, *CLUTCH, "--out", out_dir)
    assert code == 2 and out == ""
    assert err.splitlines() == [err.strip()] and "Traceback" not in err
    assert err.startswith("regensus: error: harvester.transmission = 'one-way-clutch': must be "
                          f"linear in 'regensus {args[0]}'")
    assert not out_dir.exists()  # refused before any work or file


def test_params_shows_the_transmission(capsys):
    code, out, err = run(capsys, "params", "--set", "harvester.transmission=motion-rectifier")
    assert code == 0 and err == ""
    assert any(line.split()[:2] == ["transmission", "motion-rectifier"] for line in out.splitlines())


CLUTCH_PARAMS = ParameterSet().with_assignments(["harvester.transmission=one-way-clutch"])


@pytest.mark.parametrize("call", [
    lambda: regensus.road_study(models="quarter", parameters=CLUTCH_PARAMS),
    lambda: regensus.sine_speed_study("quarter", [10.0], parameters=CLUTCH_PARAMS,
                                      method="frequency"),
    lambda: Scenario("random", speed_m_per_s=20.0, road_class="C").evaluate(CLUTCH_PARAMS,
                                                                            "quarter"),
    lambda: regensus.sweep(["harvester.gear_ratio=5:10:2"],
                           Scenario("random", speed_m_per_s=20.0, road_class="C"),
                           models="quarter", parameters=CLUTCH_PARAMS),
    lambda: regensus.optimize(["harvester.gear_ratio=5:10"],
                              Scenario("random", speed_m_per_s=20.0, road_class="C"),
                              "max:harvested_power_w", model="quarter", parameters=CLUTCH_PARAMS,
                              max_evaluations=30),
], ids=["road_study", "sine_speed_study", "scenario", "sweep", "optimize"])
def test_the_studies_refuse_a_clutch(call):
    with pytest.raises(ParameterError, match="harvester.transmission = 'one-way-clutch': must be "
                                             "linear in the studies"):
        call()

"""Design sweeps: the --vary text, the scenarios against the single runs, skipped designs, the
work limit, pieces, and the optimum load resistance against the circuit's own physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from regensus.errors import InputError, ParameterError
from regensus.parameters import ParameterSet
from regensus.studies.design import (FIGURE_NAMES, Scenario, Variation, check_variations,
                                     sweep)
from regensus.studies.executor import DaskExecutor, LocalExecutor, use_executor
from regensus.studies.pieces import RealizationStore

RANDOM = Scenario("random", speed_m_per_s=20.0, road_class="C")


# ------------------------------------------------------------------------------ --vary text


def test_a_range_gives_exact_decimals_and_its_ends():
    assert Variation.from_text("harvester.load_resistance_ohm=0.1:0.5:5").values == (
        0.1, 0.2, 0.3, 0.4, 0.5)  # not 0.30000000000000004
    log = Variation.from_text("harvester.load_resistance_ohm = 1:100:5:log")
    assert log.values == (1.0, 3.16227766016838, 10.0, 31.6227766016838, 100.0) and log.log
    assert log.bounds == (1.0, 100.0)
    listed = Variation.from_text("vehicle.shock_damping_n_s_per_m=520,0,100")
    assert listed.values == (520.0, 0.0, 100.0) and listed.bounds == (0.0, 520.0)
    assert Variation.from_text("harvester.gear_ratio=3:3:1").values == (3.0,)


@pytest.mark.parametrize("text, rule", [
    ("harvester.load_resistanc=1:2:3", "did you mean 'harvester.load_resistance_ohm'"),
    ("harvester.load_resistance_ohm=5:1:3", "must have START <= STOP"),
    ("harvester.load_resistance_ohm=1:2:0", "must have N >= 1 points (N = 0 gives none)"),
    ("harvester.load_resistance_ohm=1:2:1", "must have START = STOP for N = 1"),
    ("harvester.load_resistance_ohm=2:2:3", "must have START < STOP for N = 3"),
    ("harvester.load_resistance_ohm=0:2:3:log", "must have START > 0 for a log range"),
    ("harvester.load_resistance_ohm=1:2:3:lin", "must end in :log"),
    ("harvester.load_resistance_ohm=1:nan:3", "must hold finite numbers ('nan' is not)"),
    ("harvester.load_resistance_ohm=1,inf", "must hold finite numbers"),
    ("harvester.load_resistance_ohm=1:x:3", "('x' is not a number)"),
    ("harvester.load_resistance_ohm=1:2:2.5", "must have a whole number of points"),
    ("harvester.load_resistance_ohm=1:2:1000000000", "must have at most 100000 points"),
    ("harvester.load_resistance_ohm=1,2,1", "must list each value once (1.0 is given twice)"),
    ("harvester.load_resistance_ohm", "must be written section.key=START:STOP:N[:log]"),
    ("harvester.load_resistance_ohm=1:2", "must be written section.key=START:STOP:N[:log]"),
])
def test_bad_vary_text_is_one_line_naming_the_option(text, rule):
    with pytest.raises(ParameterError) as info:
        Variation.from_text(text)
    message = str(info.value)
    assert message.startswith("--vary = ") and rule in message and "\n" not in message


def test_a_key_varied_twice_or_also_set_is_refused():
    with pytest.raises(ParameterError, match="must vary a parameter once"):
        check_variations(["harvester.gear_ratio=1,2", "harvester.gear_ratio=3"])
    with pytest.raises(ParameterError, match="not also given to --set"):
        check_variations(["harvester.gear_ratio=1,2"], fixed_keys=["harvester.gear_ratio"])


def test_a_scenario_takes_only_its_own_fields():
    with pytest.raises(InputError, match="realizations = 5: must be given only for a cycle"):
        Scenario("random", speed_m_per_s=20.0, road_class="C", realizations=5)
    with pytest.raises(InputError, match="speed_m_per_s = None: must be given"):
        Scenario("sine")
    with pytest.raises(InputError, match="step_s = 0.002: must be at most 0.00125 s"):
        Scenario("cycle", cycle="NEDC", road_class="C", realizations=2, step_s=0.002)


# ----------------------------------------------------------- a sweep of one point = the run


def test_random_sweep_of_one_point_equals_the_road_study():
    from regensus.studies.road import road_study
    from regensus.studies.specs import DriveSpec, RoadSpec

    result = sweep(["harvester.load_resistance_ohm=20"], RANDOM)
    params = ParameterSet().with_assignments(["harvester.load_resistance_ohm=20"])
    study = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=20.0), parameters=params)
    for name in ("quarter", "half", "full"):
        row = result.table[result.table["model"] == name].iloc[0]
        expected = study[name].expected_merit.flat()
        for figure in FIGURE_NAMES:
            if expected[figure] is None:
                assert math.isnan(row[figure])
            else:
                assert row[figure] == expected[figure], (name, figure)
        assert result.baseline[name] == road_study(
            RoadSpec("C"), DriveSpec(speed_m_per_s=20.0), models=name)[name].expected_merit.flat()
    assert list(result.table.columns) == ["model", "harvester.load_resistance_ohm",
                                          *FIGURE_NAMES]


def test_sine_sweep_of_one_point_equals_the_sine_study():
    from regensus.studies.sine import sine_speed_study

    result = sweep(["vehicle.shock_damping_n_s_per_m=300"], Scenario("sine", speed_m_per_s=10.0),
                   models=("quarter", "full"))
    params = ParameterSet().with_assignments(["vehicle.shock_damping_n_s_per_m=300"])
    study = sine_speed_study(("quarter", "full"), [10.0], method="frequency", parameters=params)
    for name in ("quarter", "full"):
        row = result.table[result.table["model"] == name].iloc[0]
        flat = study[name].merit[0].flat()
        assert row["harvested_power_w"] == pytest.approx(study[name].total_power_w[0], rel=1e-9)
        assert all(row[f] == flat[f] for f in FIGURE_NAMES if flat[f] is not None)


def test_cycle_sweep_of_one_point_equals_the_cycle_study(tmp_path):
    from regensus.studies.cycle import cycle_study
    from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

    short = tmp_path / "short.csv"
    short.write_text("time_s,speed_m_per_s\n0,0\n5,10\n25,10\n30,0\n", encoding="utf-8")
    scenario = Scenario("cycle", cycle=str(short), road_class="C", realizations=2, seed=3)
    result = sweep(["harvester.load_resistance_ohm=5"], scenario, models="quarter")
    params = ParameterSet().with_assignments(["harvester.load_resistance_ohm=5"])
    study = cycle_study(RoadSpec("C"), DriveSpec(cycle=str(short)), MonteCarloSpec(2, 3, workers=1),
                        "quarter", params)
    means = {k: v.mean for k, v in study[("C", "short", "quarter")].simulated_merit.flat.items()}
    row = result.table.iloc[0]
    assert set(means) < set(FIGURE_NAMES) and means["harvested_power_w"] > 0
    assert all(row[f] == means[f] for f in means)


# ----------------------------------------------------------------------- skipped and limits


def test_an_invalid_value_is_skipped_with_its_reason_and_all_invalid_is_refused():
    result = sweep(["harvester.load_resistance_ohm=0,10", "vehicle.wheel_mass_kg=40,-1"],
                   Scenario("sine", speed_m_per_s=10.0), models="quarter")
    assert len(result.table) == 1 and result.table["harvester.load_resistance_ohm"].iloc[0] == 10
    reasons = dict((tuple(d.values()), r) for d, r in result.skipped)
    assert set(reasons) == {(0.0, 40.0), (0.0, -1.0), (10.0, -1.0)}
    assert reasons[(0.0, 40.0)].startswith("harvester.load_resistance_ohm = 0.0: must lie in")
    assert reasons[(10.0, -1.0)].startswith("vehicle.wheel_mass_kg = -1.0: must")
    with pytest.raises(ParameterError, match=r"must leave at least one valid design \(all 2 "
                       r"are invalid; the first: harvester.load_resistance_ohm = 0.0"):
        sweep(["harvester.load_resistance_ohm=0,-5"], RANDOM, models="quarter")


def test_a_sweep_beyond_the_work_limits_is_refused_before_it_runs():
    with pytest.raises(InputError) as info:
        sweep(["harvester.gear_ratio=1:50:1000", "harvester.load_resistance_ohm=1:100:1000"],
              RANDOM)
    message = str(info.value)
    assert message.startswith("designs = 1000000: must be at most ")
    most = int(message.split("at most ")[1].split()[0])
    assert 1000 < most < 1_000_000 and "\n" not in message
    # A cycle's design costs its Monte Carlo run: 100 realizations of FTP-75 (about 4.9e8
    # samples for the three models) let about 40 designs fit, not 100.
    cycle = Scenario("cycle", cycle="FTP-75", road_class="C", realizations=100)
    with pytest.raises(InputError, match=r"^designs = 100: must be at most (3\d|4\d) for this"):
        sweep(["harvester.gear_ratio=1:50:100"], cycle)


def test_a_cycle_with_no_room_for_one_design_names_the_realizations_that_fit():
    # Not "designs = 3: must be at most 0": it is the realizations that must come down, to
    # the most that fit one design and the baseline, each its own Monte Carlo run.
    from regensus.limits import MAX_TOTAL_SAMPLES
    from regensus.studies.scenario import evaluation_samples

    huge = Scenario("cycle", cycle="NEDC", road_class="C", realizations=10**9)
    with pytest.raises(InputError) as info:
        sweep(["harvester.gear_ratio=10:30:3"], huge, models="quarter")
    message = str(info.value)
    assert message.startswith("realizations = 1000000000: must be at most ") and "\n" not in message
    most = int(message.split("at most ")[1].split()[0])
    one = evaluation_samples(huge, ("quarter",), ParameterSet(), 1)  # linear in realizations
    assert 2 * most * one <= MAX_TOTAL_SAMPLES < 2 * (most + 1) * one


def test_each_design_is_checked_once_and_its_parameters_sent_with_its_task(monkeypatch):
    import regensus.studies.design as design_module

    calls = []
    original = design_module.design_parameters

    def counted(parameters, keys, values):
        calls.append(tuple(values))
        return original(parameters, keys, values)

    monkeypatch.setattr(design_module, "design_parameters", counted)
    variations = ["harvester.load_resistance_ohm=0,5,20", "harvester.gear_ratio=10,30"]
    with _serial():
        result = sweep(variations, RANDOM, models="quarter")
    assert sorted(calls) == sorted((r, g) for r in (0.0, 5.0, 20.0) for g in (10.0, 30.0))
    assert len(result.table) == 4 and len(result.skipped) == 2  # 0 ohm: invalid, listed
    # The same numbers as each design evaluated on its own.
    row = result.table.iloc[-1]
    alone = RANDOM.evaluate(ParameterSet().with_assignments(
        ["harvester.load_resistance_ohm=20.0", "harvester.gear_ratio=30.0"]), "quarter")
    assert row["harvested_power_w"] == alone["harvested_power_w"]


# -------------------------------------------------------------------------------- pieces


def test_an_interrupted_sweep_continues_with_the_missing_designs(tmp_path, monkeypatch):
    identity = {"request": "test"}
    variations = ["harvester.load_resistance_ohm=5:40:6"]
    scenario = Scenario("sine", speed_m_per_s=10.0)
    whole = sweep(variations, scenario, models="quarter")
    calls = []
    interrupt = [True]
    original = Scenario.evaluate_models

    def counted(self, parameters, models):
        calls.append(parameters.harvester.load_resistance_ohm)
        if len(calls) == 4 and interrupt and interrupt.pop():  # Ctrl-C during the fourth design, once
            raise KeyboardInterrupt
        return original(self, parameters, models)

    monkeypatch.setattr(Scenario, "evaluate_models", counted)
    with _serial(), pytest.raises(KeyboardInterrupt):
        sweep(variations, scenario, models="quarter",
              store=RealizationStore(tmp_path / "p", identity))
    calls.clear()
    with _serial():
        again = sweep(variations, scenario, models="quarter",
                      store=RealizationStore(tmp_path / "p", identity))
    assert calls == [26.0, 33.0, 40.0, 10.0]  # three designs and the baseline, no more
    assert again.table.equals(whole.table) and again.baseline == whole.baseline


def _serial():
    """This process alone (the monkeypatched evaluation must be the one that runs)."""
    return use_executor(LocalExecutor(1))


def test_a_sweep_on_a_dask_cluster_equals_the_serial_sweep_value_for_value(dask_cluster):
    variations = ["harvester.load_resistance_ohm=2,10,0,40", "vehicle.shock_damping_n_s_per_m=0,600"]
    with _serial():
        serial = sweep(variations, RANDOM, models=("quarter", "full"))
    with DaskExecutor(dask_cluster) as cluster, use_executor(cluster):
        remote = sweep(variations, RANDOM, models=("quarter", "full"))
    assert remote.table.equals(serial.table) and len(serial.table) == 12
    assert remote.skipped == serial.skipped and len(serial.skipped) == 2
    assert remote.baseline == serial.baseline


# --------------------------------------------------- the optimum load resistance, derived


def _quarter_sine_power(params: ParameterSet, resistance: float, speed: float,
                        amplitude: float = 0.03, wavelength: float = 1.0) -> float:
    """Mean harvested power of the quarter model on the sine road, from its equations built
    here: body and wheel, tyre spring and damper to the road, suspension spring, shock and
    loss damping and the inerter on the stroke, the coil's EMF kappa s' driving its current
    through L, R and the load R_e, whose force kappa I opposes the stroke."""
    v, h = params.vehicle, params.harvester.with_values(load_resistance_ohm=resistance)
    d = h.derived()
    w = 2 * math.pi * speed / wavelength
    S = np.array([-1.0, 1.0])  # stroke = wheel - body
    E = np.array([0.0, 1.0])
    M = np.diag([v.body_mass_kg / 4, v.wheel_mass_kg]) + d.equivalent_mass_kg * np.outer(S, S)
    C = (v.tyre_damping_n_s_per_m * np.outer(E, E)
         + (v.shock_damping_n_s_per_m + d.loss_damping_n_s_per_m) * np.outer(S, S))
    K = v.tyre_stiffness_n_per_m * np.outer(E, E) + v.suspension_stiffness_n_per_m * np.outer(S, S)
    A = np.zeros((3, 3), dtype=complex)
    A[:2, :2] = -w**2 * M + 1j * w * C + K
    A[:2, 2] = d.kappa_v_s_per_m * S
    A[2, :2] = -1j * w * d.kappa_v_s_per_m * S
    A[2, 2] = 1j * w * h.coil_inductance_h + h.coil_resistance_ohm + resistance
    b = np.zeros(3, dtype=complex)
    b[:2] = E * (v.tyre_stiffness_n_per_m + 1j * w * v.tyre_damping_n_s_per_m) * amplitude
    current = np.linalg.solve(A, b)[2]
    return resistance * abs(current) ** 2 / 2


def test_the_swept_optimum_load_resistance_is_the_circuits_own_and_not_the_coils():
    # A strong generator at the wheel-hop resonance: its damping changes the motion, so the
    # load that maximizes R_e I^2 is not the matched R_e = R of a fixed EMF.
    params = ParameterSet().with_assignments(["harvester.generator_constant_v_s_per_rad=0.1",
                                              "vehicle.shock_damping_n_s_per_m=100"])
    speed = 8.0
    best = minimize_scalar(lambda r: -_quarter_sine_power(params, r, speed), bounds=(1, 100),
                           method="bounded", options={"xatol": 1e-6}).x
    result = sweep(["harvester.load_resistance_ohm=5:40:71"], Scenario("sine", speed_m_per_s=speed),
                   models="quarter", parameters=params)
    grid = result.table["harvester.load_resistance_ohm"].to_numpy()
    power = result.table["harvested_power_w"].to_numpy()
    derived = np.array([_quarter_sine_power(params, r, speed) for r in grid])
    np.testing.assert_allclose(power, derived, rtol=1e-9)  # every point, not only the peak
    found = grid[np.argmax(power)]
    assert abs(found - best) <= 0.5 / 2 + 1e-12  # within half the grid's 0.5 ohm spacing
    coil = params.harvester.coil_resistance_ohm
    assert best - coil > 5  # 16 ohm, well above R = 10 ohm: the generator's damping moves it
    assert result.best("quarter")["harvested_power_w"]["parameters"] == {
        "harvester.load_resistance_ohm": found}

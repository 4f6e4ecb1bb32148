"""Tests of regensus.studies.drive: the one drive set-up of the road and cycle studies.

Time grids, the start transient, road length, default steps, stop windows, progress, and
that both studies run their realizations through it (so their numbers are its numbers).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from regensus.errors import InputError
from regensus.excitation.cycles import DrivingCycle, load_cycle
from regensus.excitation.wheel_inputs import wheel_inputs
from regensus.model.assembly import build_model
from regensus.parameters import ParameterSet
from regensus.solvers.timedomain import TimeDomainSimulator
from regensus.studies import drive as drive_module
from regensus.studies.cycle import cycle_study
from regensus.studies.drive import (
    DEFAULT_CYCLE_STEP_S,
    ROAD_MARGIN_M,
    DriveSetup,
    build_models,
    default_step_s,
    prepare_drive,
    stop_windows_s,
)
from regensus.studies.run_length import slowest_decay_rate_1_per_s, transient_time_s
from regensus.studies.montecarlo import realization_seeds
from regensus.studies.road import road_study
from regensus.studies.specs import DriveSpec, MonteCarloSpec, RoadSpec

PARAMS = ParameterSet()
WHEELBASE = PARAMS.vehicle.wheelbase_m
STOP_GO = DrivingCycle("stop-go", [5.0, 8.0, 12.0, 20.0, 24.0, 30.0, 33.0, 40.0],
                       [0.0, 0.0, 8.0, 12.0, 0.0, 0.0, 6.0, 0.0])


@pytest.fixture(scope="module")
def models():
    return build_models(("quarter", "full"), PARAMS)


def test_default_steps():
    road = RoadSpec("C")
    assert default_step_s(DriveSpec(cycle="NEDC"), road) == DEFAULT_CYCLE_STEP_S == 1.25e-3
    assert default_step_s(DriveSpec(cycle="NEDC", step_s=2e-3), road) == 2e-3
    # 1 ms until the road content v n_max needs finer: 10 samples per period of it.
    assert default_step_s(DriveSpec(speed_m_per_s=20.0), road) == 1e-3
    fast = default_step_s(DriveSpec(speed_m_per_s=50.0), road)
    assert fast == pytest.approx(1.0 / (10.0 * 50.0 * 2.83), rel=1e-15) and fast < 1e-3
    narrow = RoadSpec("C", n_max_cycles_per_m=1.0)
    assert default_step_s(DriveSpec(speed_m_per_s=50.0), narrow) == 1e-3


def test_constant_speed_grid_waits_out_the_start_transient(models):
    drive = prepare_drive(DriveSpec(speed_m_per_s=15.0, duration_s=4.5, transient_tolerance=1e-4),
                          RoadSpec(), models)
    settle = max(math.log(1e4) / slowest_decay_rate_1_per_s(m) for m in models)
    assert drive.transient_s == pytest.approx(settle, rel=1e-15)
    assert drive.transient_s == max(transient_time_s(m, 1e-4) for m in models)
    # The envelope exp(-sigma t) of the slowest mode is down to the tolerance by then.
    sigma = min(slowest_decay_rate_1_per_s(m) for m in models)
    assert math.exp(-sigma * drive.transient_s) == pytest.approx(1e-4, rel=1e-12)
    step = drive.step_s
    assert drive.averaging_start_s == math.ceil(settle / step) * step >= settle
    assert drive.averaging_s == pytest.approx(4.5, abs=step)
    assert drive.time_s[0] == 0.0 and np.allclose(np.diff(drive.time_s), step)
    assert drive.time_s[-1] == pytest.approx(drive.averaging_start_s + drive.averaging_s, rel=1e-12)
    assert drive.distance_m == 15.0 * drive.time_s[-1]
    assert drive.stop_windows_s == () and drive.cycle is None


def test_cycle_grid_is_the_cycle_from_zero(models):
    drive = prepare_drive(DriveSpec(cycle=STOP_GO, step_s=1e-2), RoadSpec(), models)
    assert drive.name == "stop-go" and drive.cycle is STOP_GO
    assert drive.averaging_start_s == 0.0 and drive.transient_s == 0.0
    assert drive.time_s[0] == 0.0 and drive.time_s[-1] == pytest.approx(35.0, abs=1e-9)
    assert drive.averaging_s == drive.time_s[-1]
    # The shifted cycle drives the same distance at the same speeds, from t = 0.
    assert drive.speed.time_s[0] == 0.0
    assert drive.speed.position_at(35.0) == pytest.approx(STOP_GO.distance_m, rel=1e-15)
    assert drive.distance_m == STOP_GO.distance_m and drive.max_speed_m_per_s == 12.0
    assert drive.stop_windows_s == ((0.0, 3.0), (19.0, 25.0))


def test_stop_windows_are_the_spans_of_zero_speed():
    assert stop_windows_s(STOP_GO) == [(0.0, 3.0), (19.0, 25.0)]
    assert stop_windows_s(DrivingCycle("moving", [0.0, 5.0], [1.0, 2.0])) == []
    # A single zero sample is a moment, not a stop.
    assert stop_windows_s(DrivingCycle("touch", [0.0, 1.0, 2.0], [3.0, 0.0, 3.0])) == []
    nedc = load_cycle("NEDC")
    windows = stop_windows_s(nedc)
    stopped_s = sum(b - a for a, b in windows)
    assert stopped_s == pytest.approx(nedc.duration_s - nedc.moving_time_s, abs=1e-9)


def test_the_road_covers_the_longest_drive_from_a_wheelbase_behind(models):
    road = RoadSpec("C", spacing_m=0.04)
    drives = [DriveSpec(cycle=STOP_GO), DriveSpec(speed_m_per_s=10.0, duration_s=5.0)]
    setup = DriveSetup(road, drives, models, PARAMS)
    longest = max(d.distance_m for d in setup.drives)
    length = (setup.n_points - 1) * road.spacing_m
    assert length >= longest + WHEELBASE + ROAD_MARGIN_M > length - road.spacing_m
    profile = setup.road_realization(realization_seeds(1, 1)[0])
    assert profile.n_points == setup.n_points and profile.spacing_m == 0.04
    assert profile.n_tracks == 1
    two = DriveSetup(RoadSpec(tracks=2), drives[:1], models, PARAMS)
    assert two.road_realization(realization_seeds(1, 1)[0]).n_tracks == 2


def test_a_realization_is_each_model_from_equilibrium_on_the_seeded_road(models):
    """One realization by hand: the same road, wheel inputs by wheel_inputs, a new simulator."""
    road = RoadSpec("C")
    setup = DriveSetup(road, [DriveSpec(cycle=STOP_GO)], models, PARAMS)
    seed = realization_seeds(7, 3)[1]
    got = setup.realization(seed, lambda run: (run.energy.harvested_j,
                                               sum(run.window_harvested_j)))
    assert got.shape == (1, 2, 2)
    profile = setup.road_realization(seed)
    drive = setup.drives[0]
    for j, model in enumerate(models):
        inputs = wheel_inputs(model, profile, drive.speed, drive.time_s, start_m=WHEELBASE)
        run = TimeDomainSimulator(model, drive.step_s).run(
            inputs, x0="equilibrium", keep_series=False, harvest_windows_s=drive.stop_windows_s)
        assert got[0, j, 0] == pytest.approx(run.energy.harvested_j, rel=1e-9)
        assert got[0, j, 1] == pytest.approx(sum(run.window_harvested_j), rel=1e-9, abs=1e-15)


def test_progress_counts_every_realization(models):
    setup = DriveSetup(RoadSpec(), [DriveSpec(speed_m_per_s=10.0, duration_s=5.0)], models[:1],
                       PARAMS)
    calls = []
    rows = setup.monte_carlo(lambda run: (run.mean_total_power_w,), MonteCarloSpec(3, workers=1),
                             lambda done, total: calls.append((done, total)))
    assert rows.shape == (3, 1, 1, 1)
    assert calls == [(0, 3), (1, 3), (2, 3), (3, 3)]


def test_both_studies_drive_through_the_shared_set_up(monkeypatch):
    seen = []
    original = DriveSetup.monte_carlo

    def spy(self, measure, monte_carlo, progress=None, merit=None):
        seen.append(tuple(d.name for d in self.drives))
        return original(self, measure, monte_carlo, progress, merit)

    monkeypatch.setattr(drive_module.DriveSetup, "monte_carlo", spy)
    runs = MonteCarloSpec(2, seed=3, workers=1)
    road = road_study(RoadSpec("C"), DriveSpec(speed_m_per_s=12.0, duration_s=5.0), runs,
                      models=("quarter",))
    cycle = cycle_study(RoadSpec("C"), DriveSpec(cycle=STOP_GO), runs, models=("quarter",))
    assert seen == [("12 m/s",), ("stop-go",)]
    # Their numbers are the set-up's numbers.
    setup = DriveSetup(RoadSpec("C"), [DriveSpec(speed_m_per_s=12.0, duration_s=5.0)],
                       build_models(("quarter",), PARAMS), PARAMS)
    rows = original(setup, lambda run: (run.mean_total_power_w,), runs)
    assert road["quarter"].realizations_w.tolist() == rows[:, 0, 0, 0].tolist()
    assert cycle.step_s == DEFAULT_CYCLE_STEP_S and cycle.monte_carlo == runs


def test_set_up_errors(models):
    with pytest.raises(InputError, match=r"speed_m_per_s = 0\.0: must be > 0 for a Monte Carlo"):
        DriveSetup(RoadSpec(), [DriveSpec(speed_m_per_s=0.0)], models, PARAMS)
    with pytest.raises(InputError, match=r"step_s = 0\.5: must be at most half the 0\.8 s"):
        DriveSetup(RoadSpec(), [DriveSpec(cycle=DrivingCycle("blip", [0.0, 0.8], [1.0, 1.0]),
                                          step_s=0.5)], models, PARAMS)
    with pytest.raises(InputError, match=r"step_s = 0.01: must be <= .* too coarse for the road content"):
        DriveSetup(RoadSpec(), [DriveSpec(cycle="HWFET", step_s=1e-2)], models, PARAMS)
    with pytest.raises(InputError, match="drives = \\(\\): must hold at least one drive"):
        DriveSetup(RoadSpec(), [], models, PARAMS)
    with pytest.raises(InputError, match="models = \\(\\): must name at least one model"):
        build_models((), PARAMS)

"""The optimizer: a constrained optimum meets its constraints and beats the sweep's grid, the
same seed gives the same design on any number of workers, a two-objective front, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from regensus.errors import InputError, ParameterError
from regensus.studies.design import FIGURE_NAMES, Scenario, Variation, sweep
from regensus.studies.executor import LocalExecutor, use_executor
from regensus.studies.optimize import Constraint, Objective, optimize
from regensus.studies.pareto import dominates

RANDOM = Scenario("random", speed_m_per_s=20.0, road_class="C")
# More generator, less viscous damping: the trade the issue asks about.
VARY = ("harvester.generator_constant_v_s_per_rad=0.005:0.1:6:log",
        "vehicle.shock_damping_n_s_per_m=0:1000:6")
COMFORT = "weighted_acceleration_rms_m_per_s2<=baseline"


def _local(workers: int):
    return use_executor(LocalExecutor(workers))


def test_constrained_optimum_meets_its_constraint_and_beats_the_grid():
    with _local(1):  # small batches: this process is quicker than starting workers for each
        _constrained_optimum()


def _constrained_optimum():
    grid = sweep(VARY, RANDOM, models="quarter").table
    limit = RANDOM.evaluate(__import__("regensus").ParameterSet(), "quarter")[
        "weighted_acceleration_rms_m_per_s2"]
    feasible = grid[grid["weighted_acceleration_rms_m_per_s2"] <= limit]
    best_on_grid = feasible["harvested_power_w"].max()
    result = optimize(VARY, RANDOM, "max:harvested_power_w", [COMFORT], model="quarter",
                      max_evaluations=250)
    assert result.constraints_met
    assert result.best_figures["weighted_acceleration_rms_m_per_s2"] <= limit
    assert result.best_figures["harvested_power_w"] >= best_on_grid
    assert result.best_figures["harvested_power_w"] > 3 * result.baseline_figures["harvested_power_w"]
    assert result.evaluations <= 250
    # The figures reported are those of the parameters reported.
    from regensus.parameters import ParameterSet

    again = RANDOM.evaluate(ParameterSet().with_assignments(
        [f"{k}={v!r}" for k, v in result.best_parameters.items()]), "quarter")
    assert again == result.best_figures
    low, high = 0.005, 0.1
    assert low <= result.best_parameters["harvester.generator_constant_v_s_per_rad"] <= high
    data = result.to_dict()
    assert set(data) >= {"best", "baseline", "evaluations", "constraints_met"}
    assert set(data["best"]) == {"parameters", "figures"} and set(data["baseline"]) == {"figures"}


def test_the_same_seed_gives_the_same_design_on_any_number_of_workers():
    runs = []
    for workers in (1, 2):
        with _local(workers):
            runs.append(optimize(VARY, RANDOM, "min:tyre_load_ratio_max",
                                 ["harvested_power_w>=0.5"], model="quarter", seed=7,
                                 max_evaluations=81))
    assert runs[0].to_dict() == runs[1].to_dict()
    assert runs[0].best_figures["harvested_power_w"] >= 0.5


def test_two_objectives_give_a_feasible_non_dominated_front():
    with _local(1):
        result = optimize(VARY, RANDOM, ["max:harvested_power_w", "min:weighted_acceleration_rms_m_per_s2"],
                          ["tyre_load_ratio_max<=0.3"], model="quarter", max_evaluations=121)
    front = result.front
    assert len(front) >= 3 and result.evaluations <= 121
    assert (front["tyre_load_ratio_max"] <= 0.3).all()
    values = front[["harvested_power_w", "weighted_acceleration_rms_m_per_s2"]].to_numpy()
    for i in range(len(values)):
        assert not any(dominates(values[j], values[i], ("max", "min")) for j in range(len(values)))
    # "best" is the front's point best in the first objective.
    assert result.best_figures["harvested_power_w"] == front["harvested_power_w"].max()
    assert list(front.columns) == [*result.best_parameters, *FIGURE_NAMES]


@pytest.mark.parametrize("call, message", [
    (lambda: Objective.from_text("max:power"), "--objective = 'max:power': must name a figure "
     "of merit: one of harvested_power_w, road_input_power_w"),
    (lambda: Objective.from_text("harvested_power_w"), "must be written max:NAME or min:NAME"),
    (lambda: Constraint.from_text("tyre_load<=1"), "--constraint = 'tyre_load<=1': must name a "
     "figure of merit: one of harvested_power_w"),
    (lambda: Constraint.from_text("tyre_load_ratio_max<1"), "must be written NAME<=VALUE or "
     "NAME>=VALUE"),
    (lambda: Constraint.from_text("tyre_load_ratio_max<=lots"), "must be written NAME<=VALUE"),
    (lambda: Constraint.from_text("tyre_load_ratio_max<=nan"), "must bound the figure by a "
     "finite number or baseline"),
    (lambda: optimize(VARY, RANDOM, "min:pitch_acceleration_rms_rad_per_s2", model="quarter",
                      max_evaluations=100), "must name a figure the quarter model has"),
    (lambda: optimize(["harvester.gear_ratio=20"], RANDOM, "max:harvested_power_w"),
     "--vary = 'harvester.gear_ratio=20': must be a range LOW:HIGH[:log] for the optimizer"),
    (lambda: optimize([Variation("harvester.gear_ratio", (20.0,))], RANDOM,
                      "max:harvested_power_w"),
     "--vary = 'harvester.gear_ratio': must span a range to optimize over"),
    (lambda: optimize(["harvester.gear_ratio=20,30"], RANDOM, "max:harvested_power_w"),
     "a list of values is for regensus sweep"),
    (lambda: optimize(["harvester.load_resistance_ohm=1e-300:1e300:log"], RANDOM,
                      "max:harvested_power_w"),
     "must have bounds inside the valid range [0.001, 1e+06] ohm"),
    (lambda: optimize(["harvester.load_resistance_ohm=5:5"], RANDOM, "max:harvested_power_w"),
     "must have LOW < HIGH"),
    (lambda: optimize(["harvester.transmission=1:2"], RANDOM, "max:harvested_power_w"),
     "--vary = 'harvester.transmission': must name a numeric parameter"),
    (lambda: optimize(VARY, RANDOM, "max:harvested_power_w", ["roll_acceleration_rms_rad_per_s2"
                                                               "<=1"], model="half"),
     "--constraint = 'roll_acceleration_rms_rad_per_s2<=1.0': must name a figure the half "
     "model has"),
    (lambda: optimize(VARY, RANDOM, "max:harvested_power_w", max_evaluations=10),
     "max_evaluations = 10: must be at least 21"),
    (lambda: optimize(VARY, RANDOM, "max:harvested_power_w", max_evaluations=10**9),
     "max_evaluations = 1000000000: must be at most"),
    (lambda: optimize(VARY, RANDOM, ["max:harvested_power_w"] * 2),
     "must name two different figures"),
])
def test_bad_input_is_one_line(call, message):
    with pytest.raises((InputError, ParameterError)) as info:
        call()
    assert message in str(info.value) and "\n" not in str(info.value)


def test_every_evaluation_is_counted_and_the_baseline_is_the_first():
    calls = []
    original = Scenario.evaluate

    def counted(self, parameters, model_name):
        calls.append(parameters)
        return original(self, parameters, model_name)

    mp = pytest.MonkeyPatch()
    mp.setattr(Scenario, "evaluate", counted)
    try:
        with _local(1):
            result = optimize(VARY, RANDOM, "max:harvested_power_w", model="quarter",
                              max_evaluations=50)
    finally:
        mp.undo()
    # The baseline, one population of 20 and compass steps of at most 4, within the budget.
    assert result.evaluations == len(calls) and 45 < len(calls) <= 50
    assert calls[0].harvester.generator_constant_v_s_per_rad == 0.018
    assert np.isfinite(result.best_figures["harvested_power_w"])


def test_an_interrupted_optimization_replays_its_saved_batches(tmp_path):
    from regensus.studies.pieces import RealizationStore

    stores = []

    def run(progress=None):
        stores.append(RealizationStore(tmp_path / "p", {"request": "test"}))
        with _local(1):
            return optimize(VARY, RANDOM, "max:harvested_power_w", [COMFORT], model="quarter",
                            max_evaluations=61, progress=progress, store=stores[-1])

    def stop(done: int, _total: int) -> None:
        if done >= 30:  # Ctrl-C in the second population
            raise KeyboardInterrupt

    whole = optimize(VARY, RANDOM, "max:harvested_power_w", [COMFORT], model="quarter",
                     max_evaluations=61)
    with pytest.raises(KeyboardInterrupt):
        run(stop)
    saved = sorted(p.name for p in (tmp_path / "p").glob("run-*"))
    assert saved[:2] == ["run-1", "run-2"]  # the baseline and the first population kept
    # Evaluations, batch by batch: no total (the budget is not what was started).
    where = tmp_path / "p"
    assert stores[0].interrupted_text().startswith(
        f"{stores[0].saved} evaluations saved in {where} ({len(stores[0].runs)} batches); "
        f"continue with --resume {where}")
    seen = []
    resumed = run(lambda done, total: seen.append(done))
    assert resumed.to_dict() == whole.to_dict()
    assert seen[:2] == [1, 21]  # the saved baseline, then the saved population at once


def test_bounds_are_low_high_and_a_sweeps_n_is_only_warned_about():
    from regensus.studies.design import check_bounds

    warnings: list = []
    (plain, log, gridded) = check_bounds(["harvester.gear_ratio=10:40",
                                          "harvester.load_resistance_ohm=1:100:log",
                                          "vehicle.shock_damping_n_s_per_m=0:1000:6"],
                                         warnings=warnings)
    assert plain.bounds == (10.0, 40.0) and not plain.log
    assert log.bounds == (1.0, 100.0) and log.log
    assert gridded.bounds == (0.0, 1000.0) and not gridded.log
    assert warnings == ["--vary vehicle.shock_damping_n_s_per_m=0:1000:6: N = 6 is not used by "
                        "the optimizer (it searches between 0.0 and 1000.0 at points of its "
                        "own)"]
    # The same search from the bounds alone as from a sweep's grid over them.
    with _local(1):
        runs = [optimize(vary, RANDOM, "max:harvested_power_w", model="quarter",
                         max_evaluations=25)
                for vary in (["harvester.load_resistance_ohm=1:100:log"],
                             ["harvester.load_resistance_ohm=1:100:7:log"])]
    assert runs[0].best_parameters == runs[1].best_parameters
    # Both searches stop on their 25-evaluation budget (said alike); only the grid is extra.
    extra = [w for w in runs[1].warnings if w not in runs[0].warnings]
    assert len(extra) == 1 and "is not used by the optimizer" in extra[0]
    assert all("ran out before the search settled" in w for w in runs[0].warnings)


def test_a_figure_the_model_lacks_is_refused_before_any_evaluation(monkeypatch):
    def never(*_args, **_kwargs):
        raise AssertionError("a design was evaluated")

    monkeypatch.setattr(Scenario, "evaluate", never)
    monkeypatch.setattr(Scenario, "evaluate_models", never)
    with pytest.raises(InputError, match="must name a figure the quarter model has"):
        optimize(VARY, RANDOM, "max:pitch_acceleration_rms_rad_per_s2", model="quarter")
    with pytest.raises(InputError, match="--constraint = 'pitch_acceleration"):
        optimize(VARY, RANDOM, "max:harvested_power_w",
                 ["pitch_acceleration_rms_rad_per_s2<=baseline"], model="quarter")


def test_an_optimization_with_no_valid_design_is_refused():
    # A centre of gravity behind the rear axle (wheelbase 3.2 m) breaks a rule across
    # parameters in every design of the bounds.
    with _local(1), pytest.raises(ParameterError) as info:
        optimize(["vehicle.cog_to_front_axle_m=3.3:4"], RANDOM, "max:harvested_power_w",
                 model="quarter", max_evaluations=12)
    message = str(info.value)
    assert message.startswith("--vary = 'vehicle.cog_to_front_axle_m=3.3:4.0': must hold valid "
                              "designs (all ")
    assert "evaluated are invalid; the first: vehicle.cog_to_front_axle_m = " in message
    assert "\n" not in message


def test_a_budget_that_runs_out_before_the_search_settles_is_said():
    # A short budget stops the compass search with a coarse step: the result says so. A
    # budget large enough for the search to settle says nothing, and finds at least as much.
    with _local(1):
        short = optimize(VARY, RANDOM, "max:harvested_power_w", [COMFORT], model="quarter",
                         max_evaluations=60)
        settled = optimize(VARY, RANDOM, "max:harvested_power_w", [COMFORT], model="quarter",
                           max_evaluations=2000)
    assert any("ran out before the search settled" in w and "--max-evaluations" in w
               for w in short.warnings), short.warnings
    assert settled.evaluations < 2000  # it stopped because its steps settled
    assert not any("ran out" in w for w in settled.warnings), settled.warnings
    assert (settled.best_figures["harvested_power_w"]
            >= short.best_figures["harvested_power_w"])

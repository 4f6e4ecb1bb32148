"""The sweep's files and plots: the tables read back to the same numbers with their
provenance, and the plots draw the data they claim (the front, the grid, the contours)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from regensus.errors import InputError
from regensus.output import design_plots, provenance
from regensus.output.design_tables import (PARQUET_PROVENANCE_KEY, read_sweep_parquet,
                                           sweep_columns, write_sweep_csv, write_sweep_parquet)
from regensus.solvers.merit import FLAT_NAMES

KEYS = ("harvester.load_resistance_ohm", "harvester.gear_ratio")


def _table(models=("quarter", "full")) -> pd.DataFrame:
    """A 5 x 4 grid per model with figures that vary smoothly (and irrationally: exact
    round trips are tested on floats with all their digits)."""
    rows = []
    for m, model in enumerate(models):
        for r in np.geomspace(1.0, 100.0, 5):
            for g in np.linspace(10.0, 30.0, 4):
                row = {"model": model, KEYS[0]: r, KEYS[1]: g}
                for i, name in enumerate(FLAT_NAMES):
                    lacks = model == "quarter" and name.startswith(("pitch", "roll"))
                    row[name] = np.nan if lacks else (g / np.sqrt(r + 1 + i + m)) ** (1 + i % 3)
                rows.append(row)
    # Extra columns and another order: the writers pick and order the sweep's columns.
    table = pd.DataFrame(rows)
    table["scratch"] = 1.0
    return table[list(reversed(table.columns))]


@pytest.fixture
def record():
    made = {"software": "regensus", "version": "x", "command": "sweep", "options": {"k": 1},
            "parameters": {"vehicle": {}, "harvester": {}}}
    with provenance.recording(lambda: made):
        yield made


def test_csv_and_parquet_read_back_to_the_same_numbers_with_provenance(tmp_path, record):
    table = _table()
    write_sweep_csv(tmp_path / "sweep.csv", table, KEYS, "a test sweep")
    write_sweep_parquet(tmp_path / "sweep.parquet", table, KEYS, "a test sweep")
    from_csv = pd.read_csv(tmp_path / "sweep.csv", comment="#")
    from_parquet = pd.read_parquet(tmp_path / "sweep.parquet")  # pandas reads it directly
    expected = table[sweep_columns(KEYS)].reset_index(drop=True)
    assert list(from_csv.columns) == list(from_parquet.columns) == sweep_columns(KEYS)
    # Value for value (floats exact; the figure a model lacks is missing in both, not 0).
    pd.testing.assert_frame_equal(from_csv, expected, check_exact=True)
    pd.testing.assert_frame_equal(from_parquet, expected, check_exact=True)
    assert from_parquet.loc[from_parquet.model == "quarter", "pitch_acceleration_rms_rad_per_s2"].isna().all()
    assert from_parquet.loc[from_parquet.model == "full", "pitch_acceleration_rms_rad_per_s2"].notna().all()
    # Provenance: the CSV's comment line, the Parquet schema's metadata.
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert lines[0] == "# a test sweep"
    assert json.loads(lines[1].removeprefix("# " + provenance.CSV_PREFIX)) == record
    _, description, saved = read_sweep_parquet(tmp_path / "sweep.parquet")
    assert (description, saved) == ("a test sweep", record)
    import pyarrow.parquet as pq

    raw = pq.read_schema(tmp_path / "sweep.parquet").metadata[PARQUET_PROVENANCE_KEY.encode()]
    assert json.loads(raw) == record
    assert provenance.read_provenance(tmp_path / "sweep.csv")[0] == record  # rerun reads it


def test_a_negative_power_or_a_missing_column_writes_nothing(tmp_path):
    table = _table()
    table.loc[3, "harvested_power_w"] = -1e-3
    for writer, name in ((write_sweep_csv, "sweep.csv"), (write_sweep_parquet, "sweep.parquet")):
        with pytest.raises(InputError, match="harvested_power_w.* must be >= 0"):
            writer(tmp_path / name, table, KEYS, "x")
        with pytest.raises(InputError, match="must have the column 'harvester.coil"):
            writer(tmp_path / name, _table(), (*KEYS, "harvester.coil_resistance_ohm"), "x")
    assert list(tmp_path.iterdir()) == []


def test_the_pareto_plot_connects_exactly_the_front_and_marks_the_baseline():
    table = _table()
    x, y = "harvested_power_w", "weighted_acceleration_rms_m_per_s2"
    fronts = {m: table[table.model == m].nlargest(3, x) for m in ("quarter", "full")}
    baseline = {m: {x: 0.5, y: 0.25 + i} for i, m in enumerate(("quarter", "full"))}
    fig = design_plots.plot_sweep_pareto(table, fronts, baseline)
    (ax,) = fig.axes
    by_gid = {a.get_gid(): a for a in ax.get_children() if a.get_gid()}
    for model, front in fronts.items():
        line = by_gid[f"front-{model}"]
        ordered = front.sort_values(x)
        np.testing.assert_array_equal(line.get_xdata(), ordered[x])
        np.testing.assert_array_equal(line.get_ydata(), ordered[y])
        points = by_gid[f"designs-{model}"].get_offsets()
        assert len(points) == (table.model == model).sum()
        assert list(by_gid[f"baseline-{model}"].get_xydata()[0]) == [0.5, baseline[model][y]]
    design_plots.plt.close(fig)


def test_heat_map_cells_and_contours_are_the_data():
    table = _table()
    table = table.drop(index=table.index[(table.model == "full")][[5]])  # a skipped design
    fig = design_plots.plot_sweep_heatmap(table, KEYS, (True, False), baseline_values=(10, 22.6))
    panels = [ax for ax in fig.axes if ax.get_title()]  # the colour bars have no title
    assert len(panels) == 2 * len(design_plots.HEATMAP_FIGURES)
    for ax in panels:
        model, name = next((m, n) for m in ("quarter", "full") for n in design_plots.HEATMAP_FIGURES
                           if ax.get_title().startswith(m) and design_plots.FIGURE_LABELS[n] in ax.get_title())
        part = table[table.model == model]
        grid = part.pivot(index=KEYS[1], columns=KEYS[0], values=name).to_numpy()
        mesh = next(c for c in ax.collections if hasattr(c, "get_array") and c.get_array() is not None
                    and c.get_array().ndim == 2)
        cells = mesh.get_array()
        np.testing.assert_array_equal(cells.filled(np.nan), grid)  # each value at its (x, y)
        assert cells.mask.sum() == np.isnan(grid).sum() == (model == "full")
        contours = next(c for c in ax.collections if c.get_gid() == f"contour-{model}-{name}")
        levels = np.asarray(contours.levels)
        lo, hi = np.nanmin(grid), np.nanmax(grid)
        assert len(levels) >= 4 and lo < levels.min() and levels.max() < hi
        assert ax.get_xscale() == "log" and ax.get_yscale() == "linear"
    design_plots.plt.close(fig)


def test_contour_levels_follow_the_spread():
    assert design_plots.contour_levels([2.0, 2.0, np.nan]).size == 0
    even = design_plots.contour_levels([0.0, 7.0])
    np.testing.assert_allclose(np.diff(even), 1.0)  # 6 levels inside [0, 7]
    wide = design_plots.contour_levels([1e-3, 1e3, np.nan])
    np.testing.assert_allclose(np.diff(np.log10(wide)), 6 / 7)  # even in decades
    assert 1e-3 < wide.min() and wide.max() < 1e3


def test_line_plot_has_one_line_per_model_and_figure_it_has():
    table = _table()
    one = table[table[KEYS[1]] == 10.0]
    baseline = {m: {n: 1.0 for n in FLAT_NAMES} for m in ("quarter", "full")}
    fig = design_plots.plot_sweep_lines(one, KEYS[0], log=True, baseline=baseline,
                                        baseline_value=10.0)
    lines = {line.get_gid(): line for ax in fig.axes for line in ax.lines if line.get_gid()}
    for model in ("quarter", "full"):
        part = one[one.model == model].sort_values(KEYS[0])
        for name in FLAT_NAMES:
            lacks = model == "quarter" and name.startswith(("pitch", "roll"))
            assert (f"line-{model}-{name}" in lines) is not lacks
            if not lacks:
                np.testing.assert_array_equal(lines[f"line-{model}-{name}"].get_ydata(), part[name])
                assert list(lines[f"baseline-{model}-{name}"].get_xdata()) == [10.0]
    assert all(ax.get_xscale() == "log" for ax in fig.axes if ax.get_visible())
    design_plots.plt.close(fig)

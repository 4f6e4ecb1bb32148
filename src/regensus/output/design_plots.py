"""Plots of a design sweep (matplotlib, Agg): lines, heat maps and the Pareto front.

* one varied parameter: each figure of merit against it, one panel per figure, one line
  per model (:func:`plot_sweep_lines`);
* two: heat maps with contour lines of harvested power, Wk-weighted acceleration and tyre
  load ratio, one row of panels per model (:func:`plot_sweep_heatmap`);
* any sweep: harvested power against Wk-weighted acceleration, every design a point, the
  Pareto front marked and connected, the baseline marked (:func:`plot_sweep_pareto`).

Every value is each model's own (a quarter model is one corner), as in the sweep table.
The artists that carry data have a ``gid`` (``"front-full"``, ``"contour-full-harvested_power_w"``)
so tests and users can find them.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from regensus.output.plots import MODEL_LABELS, MODEL_STYLES  # noqa: E402
from regensus.solvers.merit import FLAT_NAMES  # noqa: E402

__all__ = ["FIGURE_LABELS", "HEATMAP_FIGURES", "contour_levels", "plot_sweep_heatmap",
           "plot_sweep_lines", "plot_sweep_pareto"]

#: Axis label of each flat figure of merit.
FIGURE_LABELS = {
    "harvested_power_w": "harvested power [W]",
    "road_input_power_w": "road input power [W]",
    "dissipated_power_w": "dissipated power [W]",
    "harvest_efficiency": "harvest efficiency [-]",
    "body_acceleration_rms_m_per_s2": "RMS body acceleration [m/s$^2$]",
    "weighted_acceleration_rms_m_per_s2": "Wk-weighted RMS body acceleration [m/s$^2$]",
    "pitch_acceleration_rms_rad_per_s2": "RMS pitch acceleration [rad/s$^2$]",
    "roll_acceleration_rms_rad_per_s2": "RMS roll acceleration [rad/s$^2$]",
    "tyre_force_rms_max_n": "largest RMS dynamic tyre force [N]",
    "tyre_load_ratio_max": "largest tyre load ratio [-]",
    "lift_off_probability_max": "largest lift-off probability [-]",
    "stroke_rms_max_m": "largest RMS stroke [m]",
    "stroke_exceedance_max": "largest stroke exceedance [-]",
}
#: The figures a two-parameter sweep shows as heat maps.
HEATMAP_FIGURES = ("harvested_power_w", "weighted_acceleration_rms_m_per_s2",
                   "tyre_load_ratio_max")
#: Contour lines per heat map (inside the data's range, ends left out).
_CONTOURS = 6


def _models(table) -> list[str]:
    return list(dict.fromkeys(str(m) for m in table["model"]))


def _wide(values) -> bool:
    """Whether positive `values` span more than two decades (then a log scale reads best)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return v.size > 1 and v.min() > 0 and v.max() / v.min() > 100


def _style(model: str) -> dict:
    return MODEL_STYLES.get(model, {})


def plot_sweep_lines(table, key: str, log: bool = False, baseline=None, baseline_value=None):
    """Each figure of merit against one varied parameter: one panel per figure that any
    model has, one line per model, the baseline a star.

    Parameters
    ----------
    table : pandas.DataFrame
        The sweep table (``model``, `key`, the flat figures; NaN where a model lacks one).
    key : str
        The varied key (the x axis).
    log : bool, optional
        A log x axis (the variation was ``:log``); default False.
    baseline : dict, optional
        Model -> figures of the unmodified parameters; marked when `baseline_value` is given.
    baseline_value : float, optional
        The unmodified value of `key`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = [n for n in FLAT_NAMES if table[n].notna().any()]
    columns = 4
    rows = -(-len(names) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.0 * rows), squeeze=False,
                             sharex=True)
    for ax, name in zip(axes.flat, names):
        for model in _models(table):
            part = table[table["model"] == model].sort_values(key)
            if part[name].isna().all():
                continue
            ax.plot(part[key], part[name], marker=".", label=MODEL_LABELS.get(model, model),
                    gid=f"line-{model}-{name}", **_style(model))
            if baseline is not None and baseline_value is not None \
                    and baseline.get(model, {}).get(name) is not None:
                ax.plot([baseline_value], [baseline[model][name]], marker="*", markersize=11,
                        linestyle="none", color=_style(model).get("color", "k"),
                        markeredgecolor="k", gid=f"baseline-{model}-{name}")
        if log:
            ax.set_xscale("log")
        if _wide(table[name]):
            ax.set_yscale("log")
        ax.set_ylabel(FIGURE_LABELS[name], fontsize=8)
        ax.grid(True, which="both", alpha=0.25)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    for ax in axes.flat:  # every panel labelled: the last row may be short
        ax.tick_params(labelbottom=True, labelsize=7)
        ax.set_xlabel(key, fontsize=8)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=max(1, len(labels)), fontsize=8)
    fig.suptitle(f"figures of merit against {key} (each model's own; star: the baseline)",
                 fontsize=10)
    # Fixed margins: tight_layout measures every tick label of 13 panels (seconds).
    height = 3.0 * rows  # margins in inches: the title above, the x labels and legend below
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.8 / height, top=1 - 0.5 / height,
                        wspace=0.38, hspace=0.5)
    return fig


def contour_levels(values, count: int = _CONTOURS) -> np.ndarray:
    """Contour levels strictly inside the range of `values`: evenly spaced, or evenly on a
    log scale when the positive values span more than two decades.

    Parameters
    ----------
    values : array_like
        The heat map's values (NaN ignored).
    count : int, optional
        How many levels; default 6.

    Returns
    -------
    numpy.ndarray
        Increasing levels, none at the ends of the range; empty when the values are all
        equal (or fewer than two are finite).
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 2 or v.max() <= v.min():
        return np.empty(0)
    spaced = np.geomspace if _wide(v) else np.linspace
    return spaced(v.min(), v.max(), count + 2)[1:-1]


def _edges(centres: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around the grid's centres (midpoints, on a log scale for a log axis)."""
    c = np.log(centres) if log else centres
    if c.size == 1:
        mid = np.array([c[0] - 0.5, c[0] + 0.5]) if not log else np.array([c[0] - 0.1, c[0] + 0.1])
    else:
        inner = (c[1:] + c[:-1]) / 2
        mid = np.concatenate([[2 * c[0] - inner[0]], inner, [2 * c[-1] - inner[-1]]])
    return np.exp(mid) if log else mid


def _grid(part, keys, name):
    """The values of `name` on the (x, y) grid of the varied values (NaN: skipped)."""
    xs = np.unique(np.asarray(part[keys[0]], dtype=float))
    ys = np.unique(np.asarray(part[keys[1]], dtype=float))
    z = np.full((ys.size, xs.size), np.nan)
    ix = np.searchsorted(xs, np.asarray(part[keys[0]], dtype=float))
    iy = np.searchsorted(ys, np.asarray(part[keys[1]], dtype=float))
    z[iy, ix] = np.asarray(part[name], dtype=float)
    return xs, ys, z


def _heat_panel(ax, fig, part, keys, logs, name, gid):
    from matplotlib.colors import LogNorm

    xs, ys, z = _grid(part, keys, name)
    norm = LogNorm() if _wide(z) else None
    mesh = ax.pcolormesh(_edges(xs, logs[0]), _edges(ys, logs[1]), np.ma.masked_invalid(z),
                         cmap="viridis", norm=norm, shading="flat")
    fig.colorbar(mesh, ax=ax).set_label(FIGURE_LABELS[name], fontsize=8)
    levels = contour_levels(z)
    if xs.size > 1 and ys.size > 1 and levels.size:
        lines = ax.contour(xs, ys, np.ma.masked_invalid(z), levels=levels, colors="w",
                           linewidths=0.8)
        lines.set_gid(gid)
        ax.clabel(lines, fontsize=7, fmt="%.3g")
    for axis, log in zip((ax.set_xscale, ax.set_yscale), logs):
        if log:
            axis("log")
    ax.set_xlabel(keys[0], fontsize=8)
    ax.set_ylabel(keys[1], fontsize=8)


def plot_sweep_heatmap(table, keys, logs=(False, False), baseline_values=None):
    """Heat maps with contour lines over two varied parameters: harvested power, Wk-weighted
    acceleration and tyre load ratio (:data:`HEATMAP_FIGURES`), one row per model.

    Parameters
    ----------
    table : pandas.DataFrame
        The sweep table; skipped designs are blank cells.
    keys : tuple of str
        The two varied keys: x axis, y axis.
    logs : tuple of bool, optional
        Log axes (the variations were ``:log``); default linear.
    baseline_values : tuple of float, optional
        The unmodified values of the two keys: marked with a star.

    Returns
    -------
    matplotlib.figure.Figure
    """
    models = _models(table)
    fig, axes = plt.subplots(len(models), len(HEATMAP_FIGURES), squeeze=False,
                             figsize=(5.2 * len(HEATMAP_FIGURES), 4.0 * len(models)))
    for row, model in zip(axes, models):
        part = table[table["model"] == model]
        for ax, name in zip(row, HEATMAP_FIGURES):
            _heat_panel(ax, fig, part, keys, logs, name, f"contour-{model}-{name}")
            ax.set_title(f"{MODEL_LABELS.get(model, model)}: {FIGURE_LABELS[name]}", fontsize=9)
            if baseline_values is not None:
                ax.plot(*baseline_values, marker="*", markersize=13, color="tab:red",
                        markeredgecolor="k", linestyle="none", gid=f"baseline-{model}")
    fig.suptitle("each model's own values; white lines: contours; star: the baseline",
                 fontsize=10)
    height = 4.0 * len(models)  # margins in inches
    fig.subplots_adjust(left=0.06, right=0.97, bottom=0.6 / height, top=1 - 0.6 / height,
                        wspace=0.5, hspace=0.45)
    return fig


def plot_sweep_pareto(table, fronts, baseline=None, x="harvested_power_w",
                      y="weighted_acceleration_rms_m_per_s2",
                      title="designs and their Pareto front (each model's own values)"):
    """Every design as a point of `x` against `y`, each model's Pareto front connected
    and its baseline a star.

    Parameters
    ----------
    table : pandas.DataFrame
        The designs (a sweep table, or an optimizer's evaluated points), ``model`` and the
        columns `x`, `y`.
    fronts : dict
        Model -> the rows of its front (a DataFrame with `x` and `y`).
    baseline : dict, optional
        Model -> figures of the unmodified parameters.
    x, y : str, optional
        The figures on the axes; default harvested power (x) and Wk-weighted acceleration.
    title : str, optional
        The plot's title; default says what a sweep's plot shows.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for model in _models(table):
        style = _style(model)
        colour = style.get("color", "0.3")
        part = table[table["model"] == model]
        ax.scatter(part[x], part[y], s=10, color=colour, alpha=0.35, gid=f"designs-{model}",
                   label=f"{MODEL_LABELS.get(model, model)}: designs")
        if model in fronts and len(fronts[model]):
            front = fronts[model].sort_values(x)
            ax.plot(front[x], front[y], marker="o", markersize=5, gid=f"front-{model}",
                    label=f"{MODEL_LABELS.get(model, model)}: Pareto front", **style)
        if baseline is not None and model in baseline:
            ax.plot([baseline[model][x]], [baseline[model][y]], marker="*", markersize=14,
                    color=colour, markeredgecolor="k", linestyle="none",
                    gid=f"baseline-{model}", label=f"{MODEL_LABELS.get(model, model)}: baseline")
    if _wide(table[x]):
        ax.set_xscale("log")
    if _wide(table[y]):
        ax.set_yscale("log")
    ax.set_xlabel(FIGURE_LABELS.get(x, x))
    ax.set_ylabel(FIGURE_LABELS.get(y, y))
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig

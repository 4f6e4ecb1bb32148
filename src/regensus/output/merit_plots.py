"""Figures of the figures of merit: output transmissibility, the trade-off of harvested power
against comfort and road holding, and the energy flow (matplotlib, Agg backend).

The looks of the models, RSAs and road classes are those of :mod:`regensus.output.plots`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from regensus.model.assembly import MODEL_NAMES
from regensus.output.plots import CLASS_COLORS, MODEL_LABELS, MODEL_STYLES, RSA_LABELS

__all__ = ["QUANTITY_LABELS", "CLASS_MARKERS", "plot_output_transmissibility",
           "plot_output_models", "plot_tradeoff", "plot_energy_flow", "ENERGY_FLOW_LABELS"]

#: Axis label of each quantity of ``regensus freq --quantity`` (not power).
QUANTITY_LABELS = {
    "body_acceleration": "|body acceleration| / Y [(m/s$^2$)/m]",
    "weighted_body_acceleration": "|Wk-weighted body acceleration| / Y [(m/s$^2$)/m]",
    "tyre_force": "|dynamic tyre force| / Y [N/m]",
    "stroke": "|stroke| / Y [m/m]",
}


def _curve_label(key: str) -> str:
    if key == "body":
        return "body (at the COG)"
    return f"{key} ({RSA_LABELS[key].removesuffix(' RSA')})" if key in RSA_LABELS else key


def _draw_curves(ax, result, style=None, prefix="") -> None:
    for key, values in result.curves.items():
        ax.plot(result.frequency_hz, values, label=f"{prefix}{_curve_label(key)}",
                linewidth=1.2, **(style or {}))
    ax.set_xlabel("excitation frequency [Hz]")
    ax.set_ylabel(QUANTITY_LABELS[result.quantity])
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def plot_output_transmissibility(result):
    """One model: the transmissibility of one output against frequency.

    Parameters
    ----------
    result : OutputTransmissibility
        One model's curves (``body``, or one per corner) in the quantity's unit.
    """
    fig, ax = plt.subplots(figsize=(7, 4.5))
    _draw_curves(ax, result)
    ax.set_title(f"{MODEL_LABELS.get(result.model_name, result.model_name)} model, wheel "
                 f"{result.excitation} excited", fontsize=10)
    fig.tight_layout()
    return fig


def plot_output_models(results):
    """The models side by side: one output's transmissibility, each model under its wheel.

    Parameters
    ----------
    results : dict of str to OutputTransmissibility
        Per model name (one quantity); a body quantity is one panel with every model, a
        per-corner one a panel per model.
    """
    first = next(iter(results.values()))
    if set(first.curves) == {"body"}:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for name, r in results.items():
            ax.plot(r.frequency_hz, r.curves["body"], label=f"{MODEL_LABELS.get(name, name)}, "
                    f"wheel {r.excitation} excited", **MODEL_STYLES.get(name, {}))
        ax.set_xlabel("excitation frequency [Hz]")
        ax.set_ylabel(QUANTITY_LABELS[first.quantity])
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        return fig
    fig, axes = plt.subplots(1, len(results), figsize=(4.4 * len(results), 4.5), sharey=True,
                             squeeze=False)
    for ax, (name, r) in zip(axes[0], results.items()):
        _draw_curves(ax, r)
        ax.set_title(f"{MODEL_LABELS.get(name, name)}, wheel {r.excitation} excited", fontsize=10)
    for ax in axes[0][1:]:
        ax.set_ylabel("")
    fig.tight_layout()
    return fig


#: Marker of each ISO 8608 class in the trade-off figure.
CLASS_MARKERS = dict(zip("ABCDEFGH", "os^Dv<>p"))


def _comfort_bands(ax) -> None:
    """ISO 2631-1 Annex C's bands: a dotted line and the band's name at each lower bound."""
    from regensus.solvers.weighting import COMFORT_BANDS

    low, high = ax.get_xlim()
    for text, lower, _ in COMFORT_BANDS:
        if low < lower < high:
            ax.axvline(lower, color="0.5", linestyle=":", linewidth=0.9)
            ax.text(lower, 0.02, f" {text}", rotation=90, fontsize=7, color="0.35",
                    transform=ax.get_xaxis_transform(), va="bottom", ha="right")


def _tradeoff_legend(fig, models, classes) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], label=MODEL_LABELS.get(n, n), **MODEL_STYLES.get(n, {}))
               for n in models]
    handles += [Line2D([], [], color="0.3", linestyle="none", marker=CLASS_MARKERS[c],
                       label=f"class {c}") for c in classes]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8)


def plot_tradeoff(grid, vehicle_scale):
    """Harvested power against Wk-weighted body acceleration and against tyre load ratio.

    One colour (and line style) per model, one marker per road class, a line along the
    speeds of each model and class, markers every fifth speed; log scales.

    Parameters
    ----------
    grid : dict
        Model name -> road class -> sequence of
        :class:`~regensus.solvers.merit.FiguresOfMerit`, one per speed (increasing).
    vehicle_scale : dict of str to int
        How many of each model make a vehicle (multiplies its power).
    """
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), sharey=True)
    classes = []
    # The most detailed model first and widest: on one track the full model is two half
    # models, and the half model's line must stay visible on top of it.
    for width, name in zip((2.4, 1.2, 1.1), reversed(MODEL_NAMES)):
        if name not in grid:
            continue
        style = {**MODEL_STYLES.get(name, {}), "linewidth": width}
        for letter, cases in grid[name].items():
            classes += [letter] if letter not in classes else []
            flats = [c.flat() for c in cases]
            power = [vehicle_scale[name] * f["harvested_power_w"] for f in flats]
            for ax, key in zip(axes, ("weighted_acceleration_rms_m_per_s2", "tyre_load_ratio_max")):
                ax.plot([f[key] for f in flats], power, marker=CLASS_MARKERS.get(letter, "o"),
                        markevery=5, markersize=5, **style)
    speeds = [c.speed_m_per_s for c in next(iter(next(iter(grid.values())).values()))]
    for ax, label, tag in zip(axes, ("Wk-weighted RMS body acceleration at the COG [m/s$^2$]",
                                     "largest RMS dynamic tyre force / static load [-]"), "ab"):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.grid(True, which="both", alpha=0.25)
        ax.set_title(f"({tag}) " + ("ride comfort (ISO 2631-1 Annex C bands)" if tag == "a"
                                    else "road holding"), fontsize=10)
    _comfort_bands(axes[0])
    axes[0].set_ylabel("expected harvested power, scaled to a vehicle [W]")
    _tradeoff_legend(fig, [n for n in MODEL_NAMES if n in grid], classes)
    fig.suptitle(f"Each line: one model on one road class from {speeds[0]:g} to {speeds[-1]:g} "
                 f"m/s (markers every {speeds[5] - speeds[0]:g} m/s, from {speeds[0]:g}); "
                 f"on one track the full model is two half models: their lines coincide",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig


#: Legend of each part of the energy flow, and its colour.
ENERGY_FLOW_LABELS = {"tyre_damping_w": ("tyre damping c_t", "tab:gray"),
                      "shock_damping_w": ("shock damping c_s", "tab:blue"),
                      "loss_damping_w": ("loss damping c_L", "tab:purple"),
                      "coil_w": ("coil resistance R", "tab:orange"),
                      "harvested_w": ("harvested in the load R_e", "tab:green")}


def plot_energy_flow(rows, parts):
    """Where the road's power goes, one case per column: (a) the road's input and the
    harvested power [W] on a log scale, (b) stacked bars of the parts' shares of the input.

    Parameters
    ----------
    rows : sequence of dict
        Per case: ``case`` (the label), ``road_input_w``, ``harvested_w`` and each of
        `parts` [W].
    parts : sequence of str
        The keys stacked in (b), bottom first; they add up to ``road_input_w``.
    """
    fig, (top, bottom_ax) = plt.subplots(2, 1, figsize=(11, 8.2), sharex=True,
                                         gridspec_kw={"height_ratios": (1, 1.3)})
    x = np.arange(len(rows))
    road = np.array([r["road_input_w"] for r in rows])
    harvested = np.array([r["harvested_w"] for r in rows])
    top.bar(x - 0.18, road, width=0.36, color="0.55", label="road input")
    top.bar(x + 0.18, harvested, width=0.36, color=ENERGY_FLOW_LABELS["harvested_w"][1],
            label="harvested")
    for k in x:
        top.text(k - 0.18, road[k], f"{road[k]:.3g}", ha="center", va="bottom", fontsize=7)
        top.text(k + 0.18, harvested[k], f"{harvested[k]:.2g}", ha="center", va="bottom",
                 fontsize=7)
    top.set_yscale("log")
    top.set_ylabel("mean power [W]")
    top.set_title("(a) the power the road puts in, and the power harvested", fontsize=10)
    top.legend(loc="upper left", fontsize=8)
    stacked = np.zeros(len(rows))
    with np.errstate(invalid="ignore", divide="ignore"):
        for part in parts:
            label, colour = ENERGY_FLOW_LABELS.get(part, (part, None))
            share = np.where(road > 0, 100.0 * np.array([r[part] for r in rows]) / road, 0.0)
            bottom_ax.bar(x, share, bottom=stacked, color=colour, label=label, width=0.7)
            stacked += share
    for k in x:
        if road[k] > 0:
            bottom_ax.text(k, 101.0, f"{100 * harvested[k] / road[k]:.2g} %", ha="center",
                           va="bottom", fontsize=7, color=ENERGY_FLOW_LABELS["harvested_w"][1])
    bottom_ax.set_ylim(0, 132)  # room above the bars for the shares and the legend
    bottom_ax.set_yticks(np.arange(0, 101, 20))
    bottom_ax.set_ylabel("share of the road input [%]")
    bottom_ax.set_title("(b) where it goes (the harvested share written above each bar)",
                        fontsize=10)
    bottom_ax.legend(loc="upper center", fontsize=8, ncol=len(parts))
    bottom_ax.set_xticks(x)
    bottom_ax.set_xticklabels([r["case"] for r in rows], rotation=35, ha="right", fontsize=8)
    for ax in (top, bottom_ax):
        ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    return fig

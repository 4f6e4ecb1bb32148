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
           "plot_output_models", "plot_tradeoff"]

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

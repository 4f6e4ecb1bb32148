"""Figures of the figures of merit: output transmissibility, the trade-off of harvested power
against comfort and road holding, and the energy flow (matplotlib, Agg backend).

The looks of the models, RSAs and road classes are those of :mod:`regensus.output.plots`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from regensus.model.assembly import MODEL_NAMES
from regensus.output.plots import CLASS_COLORS, MODEL_LABELS, MODEL_STYLES, RSA_LABELS

__all__ = ["QUANTITY_LABELS", "plot_output_transmissibility", "plot_output_models"]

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

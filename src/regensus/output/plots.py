"""Figures with matplotlib (Agg backend): labelled axes with units, legends naming models.

The model names and how many of each make a vehicle come from
:mod:`regensus.model.assembly` (``MODEL_NAMES``, ``VEHICLE_SCALE``); only their looks are
chosen here.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE, build_model  # noqa: E402

__all__ = [
    "MODEL_LABELS",
    "MODEL_STYLES",
    "VEHICLE_SCALE_LABEL",
    "vehicle_label",
    "plot_transmissibility",
    "plot_fig7",
    "plot_fig8",
    "plot_fig9",
    "plot_fig10",
    "plot_cog_positions",
    "plot_fig12",
    "plot_fig13",
    "plot_fig14",
    "plot_fig15",
    "plot_fig17",
    "plot_modal_frequencies",
    "plot_calibration",
    "plot_model_powers",
    "plot_realizations",
    "close",
]

#: Legend name of each model with its mechanical freedoms, e.g. ``quarter (2 DOF)``.
MODEL_LABELS = {name: f"{name} ({build_model(name).n_dofs} DOF)" for name in MODEL_NAMES}
#: Line style of each model (smallest first, as MODEL_NAMES).
MODEL_STYLES = dict(zip(MODEL_NAMES, (
    dict(color="tab:orange", linestyle="--"),
    dict(color="tab:green", linestyle="-."),
    dict(color="tab:blue", linestyle="-"),
)))
#: Prefix of a model scaled to a whole vehicle: ``4 x `` (quarter), ``2 x `` (half), none (full).
VEHICLE_SCALE_LABEL = {name: f"{scale} x " if scale != 1 else "" for name, scale in VEHICLE_SCALE.items()}


def vehicle_label(name: str, scale: int | None = None) -> str:
    """Legend name of a model scaled to a vehicle, e.g. ``4 x quarter (2 DOF)``.

    Parameters
    ----------
    name : str
        One of ``MODEL_NAMES``.
    scale : int, optional
        How many of the model make the vehicle; default ``VEHICLE_SCALE[name]``. No prefix
        when it is 1.
    """
    scale = VEHICLE_SCALE[name] if scale is None else scale
    return MODEL_LABELS[name] if scale == 1 else f"{scale} x {MODEL_LABELS[name]}"


RSA_LABELS = {"Q": "quarter RSA", "F": "front RSA", "R": "rear RSA", "FL": "front left RSA",
              "FR": "front right RSA", "RL": "rear left RSA", "RR": "rear right RSA"}
COG_LABELS = {"centre": "COG at centre", "a": "COG a (right)", "b": "COG b (front)",
              "c": "COG c (front right)"}
POWER_LABEL = "mean harvested power / Y$^2$ [W/m$^2$]"


def close(figure) -> None:
    """Release a figure's memory.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        A figure made by one of this module's functions.
    """
    plt.close(figure)


def _finish(ax, title=None):
    ax.set_xlabel("excitation frequency [Hz]")
    ax.set_ylabel(POWER_LABEL)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)


def plot_transmissibility(result, title=None):
    """One model: each RSA and the total against frequency.

    Parameters
    ----------
    result : PowerTransmissibility
        One model's power transmissibility [W/m^2] per RSA and in total.
    title : str, optional
        Axes title; default names the model and the excited wheel.
    """
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, values in result.per_rsa_w_per_m2.items():
        ax.plot(result.frequency_hz, values, label=RSA_LABELS.get(name, name), linewidth=1.2)
    if len(result.per_rsa_w_per_m2) > 1:
        ax.plot(result.frequency_hz, result.total_w_per_m2, color="black", linewidth=1.8,
                label="total")
    _finish(ax, title or f"{MODEL_LABELS.get(result.model_name, result.model_name)} model, "
                         f"wheel {result.excitation} excited")
    fig.tight_layout()
    return fig


def plot_fig7(comparison):
    """Fig. 7: total power transmissibility, (a) full vs quarter, (b) full vs half.

    Parameters
    ----------
    comparison : ModelComparison
        The models' power transmissibility on one frequency grid; absent models are skipped.
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    full = MODEL_NAMES[-1]
    for ax, other, tag in zip(axes, MODEL_NAMES[:-1], ("a", "b")):  # each smaller model vs the full
        for name in (full, other):
            if name not in comparison.results:
                continue
            r = comparison.results[name]
            ax.plot(r.frequency_hz, r.total_w_per_m2, label=f"{MODEL_LABELS[name]}, "
                    f"wheel {r.excitation} excited", **MODEL_STYLES[name])
        _finish(ax, f"({tag}) {full} and {other} models: total of all RSAs")
    axes[1].set_ylabel("")
    fig.tight_layout()
    return fig


def _per_rsa_grid(curves_by_label, frequency_hz, suptitle):
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    for k, (ax, rsa, tag) in enumerate(zip(axes.ravel(), ("FR", "FL", "RR", "RL"), "abcd")):
        for label, (per_rsa, style) in curves_by_label.items():
            ax.plot(frequency_hz, per_rsa[rsa], label=label, **style)
        _finish(ax, f"({tag}) {RSA_LABELS[rsa]}")
        if k > 0 or len(curves_by_label) == 1:
            ax.get_legend().remove()  # one legend, in the first panel
    for ax in axes[0]:
        ax.set_xlabel("")  # shared with the row below
    fig.suptitle(suptitle, fontsize=11)
    fig.tight_layout()
    return fig


def plot_fig8(full_result):
    """Fig. 8: each RSA of the full model, front right wheel excited.

    Parameters
    ----------
    full_result : PowerTransmissibility
        The full model's power transmissibility with RSAs FL, FR, RL, RR.
    """
    curves = {MODEL_LABELS[full_result.model_name]: (full_result.per_rsa_w_per_m2,
                                                     dict(color=MODEL_STYLES[full_result.model_name]["color"]))}
    return _per_rsa_grid(curves, full_result.frequency_hz,
                         "Full model, front right wheel excited: power of each RSA")


_COG_STYLES = {"centre": dict(color="black", linestyle=":"), "a": dict(color="tab:red"),
               "b": dict(color="tab:purple", linestyle="--"), "c": dict(color="tab:cyan", linestyle="-.")}


def plot_fig12(cog_comparison):
    """Fig. 12: each RSA of the full model for each COG position (FR excited).

    Parameters
    ----------
    cog_comparison : CogComparison
        The full model's power transmissibility for the COG positions centre, a, b, c.
    """
    curves = {COG_LABELS[p]: (r.per_rsa_w_per_m2, _COG_STYLES[p])
              for p, r in cog_comparison.results.items()}
    return _per_rsa_grid(curves, cog_comparison.frequency_hz,
                         "Full model, front right wheel excited, COG shifted: power of each RSA")


def plot_fig13(cog_comparison):
    """Fig. 13: total of the full model for each COG position (FR excited).

    Parameters
    ----------
    cog_comparison : CogComparison
        The full model's power transmissibility for the COG positions centre, a, b, c.
    """
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(11, 4.5))
    for p, r in cog_comparison.results.items():
        ax.plot(r.frequency_hz, r.total_w_per_m2, label=COG_LABELS[p], **_COG_STYLES[p])
        low = r.frequency_hz <= 5.0
        zoom.plot(r.frequency_hz[low], r.total_w_per_m2[low], label=COG_LABELS[p], **_COG_STYLES[p])
    _finish(ax, "(a) total of the four RSAs, 0 to 25 Hz")
    _finish(zoom, "(b) the same below 5 Hz, where the COG matters")
    fig.suptitle("Full model, front right wheel excited, COG shifted", fontsize=11)
    fig.tight_layout()
    return fig


def plot_cog_positions(distances_by_position, wheelbase_m, track_width_m):
    """Fig. 11: top view of the vehicle with the COG positions.

    Parameters
    ----------
    distances_by_position : dict of str to dict
        Per position (``centre``, ``a``, ``b``, ``c``): ``cog_to_front_axle_m`` and
        ``cog_to_left_track_m`` [m].
    wheelbase_m, track_width_m : float
        The vehicle's wheelbase and track width [m].
    """
    fig, ax = plt.subplots(figsize=(5.5, 6))
    half_track = track_width_m / 2
    # Geometric centre at the origin; x forward (up the page), y to the left.
    ax.add_patch(plt.Rectangle((-half_track, -wheelbase_m / 2), track_width_m, wheelbase_m,
                               fill=False, linewidth=1.5))
    for xw in (-half_track, half_track):
        for yw in (-wheelbase_m / 2, wheelbase_m / 2):
            ax.add_patch(plt.Rectangle((xw - 0.08, yw - 0.2), 0.16, 0.4, color="0.3"))
    for p, d in distances_by_position.items():
        lateral = d["cog_to_left_track_m"] - half_track   # + to the right of centre
        longitudinal = wheelbase_m / 2 - d["cog_to_front_axle_m"]  # + towards the front
        style = _COG_STYLES[p]
        ax.plot(lateral, longitudinal, marker="o", markersize=9, linestyle="none",
                color=style["color"],
                label=f"{COG_LABELS[p]}: $l_f$ = {d['cog_to_front_axle_m']:.2f} m, "
                      f"$l_l$ = {d['cog_to_left_track_m']:.2f} m")
    ax.annotate("front", xy=(0, wheelbase_m / 2 + 0.35), ha="center")
    ax.annotate("rear", xy=(0, -wheelbase_m / 2 - 0.5), ha="center")
    ax.text(-half_track - 0.05, 0, "left", rotation=90, va="center", ha="right")
    ax.text(half_track + 0.05, 0, "right", rotation=90, va="center", ha="left")
    ax.set_xlim(-half_track - 0.5, half_track + 0.5)
    ax.set_ylim(-wheelbase_m / 2 - 0.6, wheelbase_m / 2 + 0.7)
    ax.set_aspect("equal")
    ax.set_xlabel("lateral position [m]\n(from the geometric centre, right positive)")
    ax.set_ylabel("longitudinal position, front positive [m]")
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", fontsize=8)
    ax.set_title("Top view: centre of gravity positions", fontsize=10)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    return fig


def plot_fig9(amplitude_m, wavelength_m, length_m=5.0):
    """Fig. 9: the sine road profile.

    Parameters
    ----------
    amplitude_m, wavelength_m : float
        The sine road's amplitude and wavelength [m].
    length_m : float, default 5.0
        Length of road drawn [m].
    """
    fig, ax = plt.subplots(figsize=(7, 3.2))
    s = np.linspace(0.0, length_m, 1001)
    ax.plot(s, amplitude_m * np.sin(2 * np.pi * s / wavelength_m), color="tab:brown")
    ax.set_xlabel("distance along the road [m]")
    ax.set_ylabel("road elevation [m]")
    ax.set_title(f"Sine road: amplitude {amplitude_m:g} m, wavelength {wavelength_m:g} m "
                 f"(left track = right track)", fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


#: Fig. 10 markers: curves that coincide stay visible, large open circles under smaller markers.
_FIG10_MARKERS = dict(zip(MODEL_NAMES, (
    dict(marker="s", markersize=4),
    dict(marker="^", markersize=7),
    dict(marker="o", markersize=11, markerfacecolor="none", markeredgewidth=1.6),
)))


def _mark_curve_peak(ax, curve) -> None:
    """A dotted vertical line at the speed of the largest model's maximum on the dense curve."""
    name = [n for n in MODEL_NAMES if n in curve.results][-1]
    r = curve.results[name]
    k = int(np.argmax(r.total_power_w))
    speed, power = curve.speeds_m_per_s[k], r.vehicle_scale * r.total_power_w[k]
    ax.axvline(speed, color="0.4", linestyle=":", linewidth=1.0,
               label=f"maximum of the {name} model: {speed:.2f} m/s, {power:.4g} W")


def plot_fig10(study, curve=None):
    """Fig. 10: total averaged harvested power vs speed, scaled to a whole vehicle.

    Parameters
    ----------
    study : SineStudy
        Powers at a few speeds (the paper's), drawn as markers; joined by lines when there
        is no `curve`.
    curve : SineStudy, optional
        The exact steady state (frequency domain) on a dense speed grid, drawn as one line
        per model with its maximum marked.
    """
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name in reversed(MODEL_NAMES):  # the full model first: its open circles underneath
        if name not in study.results:
            continue
        r = study.results[name]
        label = vehicle_label(name, r.vehicle_scale)
        if curve is None:
            ax.plot(study.speeds_m_per_s, r.vehicle_scale * r.total_power_w, label=label,
                    **_FIG10_MARKERS[name], **MODEL_STYLES[name])
            continue
        c = curve.results[name]
        ax.plot(curve.speeds_m_per_s, c.vehicle_scale * c.total_power_w, linewidth=1.3,
                label=f"{label}, exact steady state", **MODEL_STYLES[name])
        ax.plot(study.speeds_m_per_s, r.vehicle_scale * r.total_power_w,
                label=f"{label}, {study.method} domain", **_FIG10_MARKERS[name],
                **{**MODEL_STYLES[name], "linestyle": "none"})
    if curve is not None:
        _mark_curve_peak(ax, curve)
    ax.set_xlabel("vehicle speed [m/s]")
    ax.set_ylabel("total averaged harvested power [W]")
    road = f"Sine road (A = {study.amplitude_m:g} m, wavelength {study.wavelength_m:g} m)"
    ax.set_title(f"{road}, {study.method}-domain" if curve is None else
                 f"{road}: lines exact steady state, markers {study.method} domain", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


CLASS_COLORS = {"A": "tab:green", "B": "tab:olive", "C": "tab:orange", "D": "tab:brown",
                "E": "tab:red", "F": "tab:purple", "G": "tab:pink", "H": "black"}


def plot_fig14(time_s, profiles_by_class, speed_m_per_s):
    """Fig. 14: road profiles of several classes as time histories at one speed.

    Parameters
    ----------
    time_s : ndarray
        Sample times [s].
    profiles_by_class : dict of str to ndarray
        Road elevation under the wheel [m] per ISO 8608 class letter, one panel each.
    speed_m_per_s : float
        The speed the profiles were sampled at [m/s] (shown in the title).
    """
    fig, axes = plt.subplots(len(profiles_by_class), 1, figsize=(8, 2.2 * len(profiles_by_class) + 0.6),
                             sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (letter, z) in zip(axes, profiles_by_class.items()):
        ax.plot(time_s, 1000.0 * z, color=CLASS_COLORS.get(letter, "black"), linewidth=0.8,
                label=f"ISO 8608 class {letter}")
        ax.set_ylabel("elevation [mm]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"Road profiles under a wheel at {speed_m_per_s:.3f} m/s "
                 f"({3.6 * speed_m_per_s:.0f} km/h)", fontsize=10)
    fig.tight_layout()
    return fig


def plot_fig15(cycles):
    """Fig. 15: speed traces of the driving cycles.

    Parameters
    ----------
    cycles : sequence of DrivingCycle
        One panel each, in order.
    """
    fig, axes = plt.subplots(len(cycles), 1, figsize=(8, 2.3 * len(cycles) + 0.4))
    axes = np.atleast_1d(axes)
    for ax, (tag, cycle) in zip(axes, zip("abcdefgh", cycles)):
        ax.plot(cycle.time_s, cycle.speed_m_per_s, color="tab:blue", linewidth=1.0, label=cycle.name)
        ax.set_ylabel("speed [m/s]")
        ax.set_xlabel("time [s]")
        ax.set_title(f"({tag}) {cycle.name}: {cycle.duration_s:.0f} s, {cycle.distance_m / 1000:.2f} km, "
                     f"mean {3.6 * cycle.mean_speed_m_per_s:.1f} km/h", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
        secondary = ax.secondary_yaxis("right", functions=(lambda v: 3.6 * v, lambda k: k / 3.6))
        secondary.set_ylabel("speed [km/h]")
    fig.tight_layout()
    return fig


def plot_fig17(study):
    """Fig. 17: total averaged power with confidence bars, scaled to a whole vehicle.

    Parameters
    ----------
    study : CycleStudy
        Cases keyed by (road class, cycle, model); one panel per road class.
    """
    classes = study.road_classes
    fig, axes = plt.subplots(1, len(classes), figsize=(4.2 * len(classes), 4.6), squeeze=False)
    offsets = dict(zip(MODEL_NAMES, (0.0, 0.22, -0.22)))
    markers = dict(zip(MODEL_NAMES, "s^o"))
    for ax, letter in zip(axes[0], classes):
        for name in sorted(MODEL_NAMES, key=offsets.get):  # left to right, as the legend reads
            if name not in study.model_names:
                continue
            xs, ys, lo, hi = [], [], [], []
            for k, cycle in enumerate(study.cycle_names):
                case = study.cases[(letter, cycle, name)]
                s = case.vehicle_scale
                xs.append(k + offsets[name])
                ys.append(s * case.mean_total_power_w)
                lo.append(s * (case.mean_total_power_w - case.ci_low_w))
                hi.append(s * (case.ci_high_w - case.mean_total_power_w))
            ax.errorbar(xs, ys, yerr=[lo, hi], fmt=markers[name], capsize=5, markersize=6,
                        color=MODEL_STYLES[name]["color"], label=vehicle_label(name))
        ax.set_xticks(range(len(study.cycle_names)))
        ax.set_xticklabels(study.cycle_names)
        ax.set_xlim(-0.6, len(study.cycle_names) - 0.4)
        ax.set_xlabel("driving cycle")
        ax.set_ylabel("total averaged harvested power [W]")
        ax.set_title(f"road class {letter}", fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=9,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(f"Mean over {study.realizations} road realizations with "
                 f"{100 * study.confidence:g} % confidence intervals (stops included)", fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig



def plot_modal_frequencies(modes_by_model):
    """Natural frequencies and damping ratios of each model's oscillatory modes.

    Parameters
    ----------
    modes_by_model : dict of str to dict
        Per model name: ``natural_frequency_hz`` and ``damping_ratio`` of each oscillatory
        mode (marker area grows with the damping ratio).
    """
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for k, (name, modes) in enumerate(modes_by_model.items()):
        f = modes["natural_frequency_hz"]
        ax.scatter(f, [k] * len(f), s=[400 * z for z in modes["damping_ratio"]],
                   color=MODEL_STYLES[name]["color"], alpha=0.7, label=MODEL_LABELS[name])
    ax.set_yticks(range(len(modes_by_model)))
    ax.set_yticklabels([MODEL_LABELS[n] for n in modes_by_model])
    ax.set_ylim(-0.7, len(modes_by_model) - 0.3)
    ax.set_xlabel("natural frequency [Hz] (marker area ~ damping ratio)")
    ax.set_title("Oscillatory modes of the damped models", fontsize=10)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    return fig


def plot_calibration(before, after, parameter, initial, value):
    """Total power transmissibility before and after a calibration.

    Parameters
    ----------
    before, after : PowerTransmissibility
        The model with the initial and with the calibrated parameter value.
    parameter : str
        The calibrated parameter's dotted name.
    initial, value : float
        Its initial and calibrated values (in the parameter's unit).
    """
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(before.frequency_hz, before.total_w_per_m2, color="0.5", linestyle="--",
            label=f"{parameter} = {initial:.4g} (before)")
    ax.plot(after.frequency_hz, after.total_w_per_m2, color="tab:blue",
            label=f"{parameter} = {value:.4g} (calibrated)")
    ax.axvline(after.main_peak.frequency_hz, color="tab:red", linewidth=0.8,
               label=f"main peak {after.main_peak.frequency_hz:.4g} Hz")
    _finish(ax, f"{MODEL_LABELS.get(after.model_name, after.model_name)} model, calibration")
    fig.tight_layout()
    return fig


def plot_model_powers(names, scales, expected_w, mc_mean_w=None, mc_low_w=None, mc_high_w=None,
                      title=""):
    """Per-model power scaled to a vehicle: expected value bars, Monte Carlo mean with CI.

    Parameters
    ----------
    names : sequence of str
        Model names, one bar each.
    scales : sequence of int
        How many of each model make the vehicle (multiplies every power).
    expected_w : sequence of float
        Each model's own expected total power [W].
    mc_mean_w, mc_low_w, mc_high_w : sequence of float, optional
        Monte Carlo mean and confidence bounds [W] (model's own); none drawn if omitted.
    title : str, default ""
        Axes title.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    x = np.arange(len(names))
    labels = [vehicle_label(n, s) for n, s in zip(names, scales)]
    scaled = np.asarray(scales, dtype=float)
    ax.bar(x, scaled * np.asarray(expected_w), color=[MODEL_STYLES[n]["color"] for n in names],
           alpha=0.5, label="expected (from the road PSD)")
    if mc_mean_w is not None:
        mean = scaled * np.asarray(mc_mean_w)
        err = [mean - scaled * np.asarray(mc_low_w), scaled * np.asarray(mc_high_w) - mean]
        ax.errorbar(x, mean, yerr=err, fmt="o", color="black", capsize=6,
                    label="Monte Carlo mean and confidence interval")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, fontsize=8)
    ax.set_ylabel("total harvested power, scaled to a vehicle [W]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


def plot_realizations(cases, title=""):
    """Per-realization cycle-averaged power of each model, scaled to a vehicle.

    Parameters
    ----------
    cases : sequence of CycleCase
        One column each: its realizations as dots, the mean and confidence interval.
    title : str, default ""
        Axes title (a note on the markers is appended).
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for k, case in enumerate(cases):
        s = case.vehicle_scale
        values = s * case.realizations_w
        jitter = np.linspace(-0.15, 0.15, values.size) if values.size > 1 else np.zeros(1)
        ax.plot(k + jitter, values, "o", markersize=3, alpha=0.6, color=MODEL_STYLES[case.model_name]["color"])
        ax.errorbar([k + 0.3], [s * case.mean_total_power_w],
                    yerr=[[s * (case.mean_total_power_w - case.ci_low_w)],
                          [s * (case.ci_high_w - case.mean_total_power_w)]],
                    fmt="s", color="black", capsize=5)
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels([vehicle_label(c.model_name) for c in cases], fontsize=8)
    ax.set_ylabel("cycle-averaged harvested power, scaled to a vehicle [W]")
    ax.set_title(title + " (dots: realizations; square: mean and confidence interval)", fontsize=9)
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    return fig

"""The paper's claims about its results, each tested against this run's numbers.

A claim is split into parts, each a statement tested by its own threshold against a
quantity measured here; one part carries the paper's conclusion (``carries_conclusion``).
The claim's verdict follows from its parts by :func:`claim_verdict` (the rule is
:data:`VERDICT_RULE`): ``does not hold`` when the part that carries the conclusion fails,
``partly`` when it holds and another part fails, ``holds`` when every part holds. Where the
model disagrees, the claim gives the likely physical reason. Nothing here is typed in: the
verdicts follow the numbers of the studies passed in.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from regensus.model.assembly import MODEL_NAMES, VEHICLE_SCALE

__all__ = ["Claim", "ClaimPart", "claim_verdict", "evaluate_claims", "VERDICT_RULE",
           "HOLDS", "PARTLY", "FAILS"]

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"

#: The rule that turns a claim's parts into its verdict, as the report and summary.json state it.
VERDICT_RULE = (f"Each claim is split into parts, each tested by its own rule, and one part carries the "
                f"paper's conclusion. The claim's verdict is '{FAILS}' when that part fails, "
                f"'{PARTLY}' when it holds but another part fails, and '{HOLDS}' when every part holds.")


@dataclass(frozen=True)
class ClaimPart:
    """One testable part of a claim.

    Parameters
    ----------
    statement : str
        What the paper asserts, with the threshold that tests it.
    measured : str
        The value measured in this run.
    holds : bool
        Whether the measured value passes the threshold.
    carries_conclusion : bool, default False
        True for the one part of its claim that carries the paper's conclusion.
    """

    statement: str
    measured: str
    holds: bool
    carries_conclusion: bool = False

    @property
    def verdict(self) -> str:
        """``holds`` or ``does not hold``."""
        return HOLDS if self.holds else FAILS

    def to_dict(self) -> dict:
        """The part as JSON-ready data: statement, measured, verdict, carries_conclusion."""
        return {"statement": self.statement, "measured": self.measured, "verdict": self.verdict,
                "carries_conclusion": self.carries_conclusion}


def claim_verdict(parts) -> str:
    """The verdict of a claim from its parts (the rule :data:`VERDICT_RULE` states).

    Parameters
    ----------
    parts : sequence of ClaimPart
        The claim's parts; exactly one carries the conclusion.

    Returns
    -------
    str
        ``does not hold`` if the part that carries the conclusion fails, ``partly`` if it
        holds and another part fails, ``holds`` if every part holds.

    Raises
    ------
    ValueError
        If not exactly one part carries the conclusion (a claim written wrongly, not a
        user's input).
    """
    keys = [p for p in parts if p.carries_conclusion]
    if len(keys) != 1:
        raise ValueError(f"a claim needs exactly one part that carries its conclusion, got {len(keys)}")
    if not keys[0].holds:
        return FAILS
    return HOLDS if all(p.holds for p in parts) else PARTLY


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and how this run tests it.

    Parameters
    ----------
    key : str
        Short identifier, e.g. ``full_cycles``.
    claim : str
        The paper's statement, in our words.
    quantity : str
        The quantity that tests it.
    measured : str
        The values measured here, all parts together.
    rule : str
        The thresholds of the parts.
    verdict : str
        ``holds``, ``partly`` or ``does not hold``; equal to ``claim_verdict(parts)`` when
        there are parts.
    explanation : str
        Where the model disagrees, the likely physical reason ("" if none).
    values : dict
        The numbers behind the verdict.
    parts : tuple of ClaimPart, default ()
        The claim's parts with their own verdicts.
    """

    key: str
    claim: str
    quantity: str
    measured: str
    rule: str
    verdict: str
    explanation: str
    values: dict
    parts: tuple = field(default=())

    def __post_init__(self):
        if self.parts and self.verdict != claim_verdict(self.parts):
            raise ValueError(f"claim {self.key}: verdict {self.verdict!r} does not follow from its parts")

    @property
    def key_part(self) -> ClaimPart | None:
        """The part that carries the paper's conclusion (None without parts)."""
        return next((p for p in self.parts if p.carries_conclusion), None)

    def to_dict(self) -> dict:
        """The claim as JSON-ready data, its parts under ``parts``."""
        return {"key": self.key, "claim": self.claim, "quantity": self.quantity,
                "measured": self.measured, "rule": self.rule, "verdict": self.verdict,
                "explanation": self.explanation, "values": self.values,
                "parts": [p.to_dict() for p in self.parts]}


def _claim(key, claim, quantity, measured, rule, parts, explanation, values) -> Claim:
    """A claim whose verdict follows from its parts."""
    parts = tuple(parts)
    return Claim(key, claim, quantity, measured, rule, claim_verdict(parts), explanation, values, parts)


def _low_frequency_peak(result, below_hz: float = 5.0):
    """Highest local maximum of the total below `below_hz` (frequency, height) or None."""
    low = [p for p in result.peaks if p.frequency_hz < below_hz]
    return max(low, key=lambda p: p.total_w_per_m2) if low else None


def _claim_main_peak(models) -> Claim:
    peaks = {name: r.main_peak.frequency_hz for name, r in models.results.items()}
    spread = max(peaks.values()) - min(peaks.values())
    listed = ", ".join(f"{n} {f:.3f} Hz" for n, f in peaks.items())
    parts = [
        ClaimPart("every model's main peak lies within 8.6 +/- 0.1 Hz", listed,
                  all(abs(f - 8.6) <= 0.1 for f in peaks.values())),
        ClaimPart("the models' main peaks differ by at most 0.1 Hz", f"spread {spread:.3f} Hz",
                  spread <= 0.1, carries_conclusion=True),
    ]
    return _claim(
        "main_peak", "The main power peak is at 8.6 Hz and the same for the quarter, half and full models.",
        "frequency of the highest peak of the total power transmissibility (Fig. 7)", listed,
        "every model's main peak within 8.6 +/- 0.1 Hz; the models differ by at most 0.1 Hz",
        parts,
        "The flywheel inertia, missing from Table 2, is the notes' value that puts the quarter model's "
        "peak at 8.6 Hz, so the 8.6 Hz of the quarter model is calibrated, not predicted; that the "
        "half and full models share it is a prediction: the wheel-hop mode barely couples to the body.",
        {"main_peak_hz": peaks, "spread_hz": spread})


def _claim_secondary_peak(models) -> Claim:
    quarter = _low_frequency_peak(models["quarter"])
    full = _low_frequency_peak(models["full"])
    near_one = quarter is not None and 0.75 <= quarter.frequency_hz <= 1.25
    more_marked = (quarter is not None and full is not None
                   and quarter.total_w_per_m2 > 1.1 * full.total_w_per_m2)
    q_text = f"{quarter.frequency_hz:.3f} Hz, {quarter.total_w_per_m2:.4g} W/m^2" if quarter else "none"
    f_text = f"{full.frequency_hz:.3f} Hz, {full.total_w_per_m2:.4g} W/m^2" if full else "none"
    ratio = (f", quarter / full = {quarter.total_w_per_m2 / full.total_w_per_m2:.3f}"
             if quarter and full else "")
    parts = [
        ClaimPart("the quarter model's secondary peak lies near 1 Hz (0.75 to 1.25 Hz)",
                  f"{quarter.frequency_hz:.3f} Hz" if quarter else "no peak below 5 Hz", near_one),
        ClaimPart("it is more marked in the quarter model than in the full model "
                  "(quarter peak > 1.1 x full peak)", f"quarter {q_text}; full {f_text}{ratio}",
                  more_marked, carries_conclusion=True),
    ]
    explanation = ""
    if not near_one and quarter is not None:
        explanation = (f"The secondary peak is the body (sprung-mass) mode; with these parameters it "
                       f"lies at {quarter.frequency_hz:.2f} Hz (about sqrt(k_s k_t / (k_s + k_t) / m) / 2 pi "
                       f"for a quarter of the body), not at 1 Hz. ")
    if more_marked:
        explanation += ("In the full model the body's pitch and roll inertia spread the excited corner's "
                        "low-frequency motion over three body modes, so its secondary peak is lower.")
    return _claim(
        "secondary_peak", "A secondary power peak near 1 Hz is more marked in the quarter model than in the full model.",
        "highest low-frequency (< 5 Hz) peak of the total transmissibility, quarter and full",
        f"quarter {q_text}; full {f_text}",
        "'near 1 Hz' = within 0.75 to 1.25 Hz (quarter); 'more marked' = quarter peak > 1.1 x full peak",
        parts, explanation.strip(),
        {"quarter": (quarter.frequency_hz, quarter.total_w_per_m2) if quarter else None,
         "full": (full.frequency_hz, full.total_w_per_m2) if full else None})


def _claim_excited_rsa(models) -> Claim:
    full = models["full"]
    f = full.frequency_hz
    k = int(np.argmin(np.abs(f - full.main_peak.frequency_hz)))
    share = float(full.per_rsa_w_per_m2["FR"][k] / full.total_w_per_m2[k])
    fr_peak = float(np.max(full.per_rsa_w_per_m2["FR"]))
    others = {}
    for rsa in ("FL", "RR", "RL"):
        values = full.per_rsa_w_per_m2[rsa]
        j = int(np.argmax(values))
        others[rsa] = (float(f[j]), float(values[j] / fr_peak))
    parts = [
        ClaimPart("the front right RSA gives at least 90 % of the total at the main peak",
                  f"{100 * share:.2f} %", share >= 0.9, carries_conclusion=True),
        ClaimPart("every other RSA's maximum lies below 5 Hz",
                  ", ".join(f"{rsa} {fr:.2f} Hz" for rsa, (fr, _) in others.items()),
                  all(freq < 5.0 for freq, _ in others.values())),
        ClaimPart("every other RSA's maximum is below 10 % of the front right peak",
                  ", ".join(f"{rsa} {100 * ratio:.2f} %" for rsa, (_, ratio) in others.items()),
                  all(ratio < 0.1 for _, ratio in others.values())),
    ]
    return _claim(
        "excited_rsa", "With the front right wheel excited, the front right RSA gives most of the power at the main peak; the other RSAs have only small peaks at low frequency.",
        "front right share of the total at the main peak; frequency and relative height of the other RSAs' maxima (Fig. 8)",
        f"front right share {100 * share:.2f} %; " + ", ".join(
            f"{rsa} max at {fr:.2f} Hz, {100 * ratio:.2f} % of the front right peak"
            for rsa, (fr, ratio) in others.items()),
        "the share is >= 90 %; every other RSA's maximum is below 5 Hz and below 10 % of the "
        "front right peak",
        parts, "",
        {"front_right_share": share, "others": others})


def _curve_peaks(curve) -> dict:
    """Speed of the largest total power on each model's dense curve [m/s]."""
    return {name: float(curve.speeds_m_per_s[int(np.argmax(r.total_power_w))])
            for name, r in curve.results.items()}


def _claim_sine_peak(sine, curve=None) -> Claim:
    argmax = {name: float(sine.speeds_m_per_s[int(np.argmax(r.total_power_w))])
              for name, r in sine.results.items()}
    grid_text = ", ".join(f"{n} {v:g} m/s" for n, v in argmax.items())
    parts = [ClaimPart("on the paper's speeds, every model's largest power is at a speed within "
                       "10 +/- 2.5 m/s", grid_text, all(abs(v - 10.0) <= 2.5 for v in argmax.values()),
                       carries_conclusion=curve is None)]
    values = {"speed_of_max_m_per_s": argmax}
    measured = grid_text
    if curve is not None:
        exact = _curve_peaks(curve)
        exact_text = ", ".join(f"{n} {v:.2f} m/s" for n, v in exact.items())
        span = f"{curve.speeds_m_per_s[0]:g} to {curve.speeds_m_per_s[-1]:g} m/s"
        parts.append(ClaimPart(f"the exact steady-state curve ({curve.speeds_m_per_s.size} speeds, "
                               f"{span}) peaks within 10 +/- 2.5 m/s for every model", exact_text,
                               all(abs(v - 10.0) <= 2.5 for v in exact.values()),
                               carries_conclusion=True))
        values["exact_speed_of_max_m_per_s"] = exact
        measured = f"paper's speeds: {grid_text}; exact curve: {exact_text}"
    return _claim(
        "sine_speed_peak", "On the sine road the total power peaks at about 10 m/s for every model.",
        "speed of the largest total averaged power on the paper's speeds and on the exact "
        "steady-state curve (Fig. 10)",
        measured, "the largest power at a speed within 10 +/- 2.5 m/s, every model", parts,
        "With a 1 m wavelength the excitation frequency in hertz equals the speed in m/s; the power "
        "peak at 8.6 Hz puts the continuous maximum near 8.6 m/s, and 10 m/s is the nearest grid speed.",
        values)


def _per_vehicle(power, model: str):
    """`power` of one `model` scaled to a whole vehicle (4 x quarter, 2 x half, the full)."""
    return VEHICLE_SCALE[model] * power


def _claim_sine_scaling(sine) -> Claim:
    full, half, quarter = (_per_vehicle(sine[name].total_power_w, name)
                           for name in ("full", "half", "quarter"))
    moving = full > 0
    half_dev = float(np.max(np.abs(half[moving] / full[moving] - 1)))
    quarter_ratio = quarter[moving] / full[moving]
    much_higher = float(np.median(quarter_ratio)) >= 1.2
    ratio_text = (f"4 x quarter / full from {quarter_ratio.min():.4f} to {quarter_ratio.max():.4f} "
                  f"(median {np.median(quarter_ratio):.4f})")
    parts = [
        ClaimPart("2 x half is within 5 % of the full model at every speed",
                  f"max |2 x half / full - 1| = {half_dev:.2e}", half_dev <= 0.05),
        ClaimPart("4 x quarter is much higher than the full model (median 4 x quarter / full >= 1.2)",
                  ratio_text, much_higher, carries_conclusion=True),
    ]
    explanation = ""
    if not much_higher:
        explanation = ("Above the body modes (about 1.3 Hz, i.e. 1.3 m/s on this road) the body "
                       "hardly moves, so each corner works like an independent quarter model and "
                       "4 x quarter is within a few per cent of the full model; only near the body "
                       "modes, where pitch couples front and rear, do they differ. "
                       "With identical left and right tracks the full model is exactly two half models.")
    return _claim(
        "sine_model_scaling", "On the sine road 2 x half almost coincides with the full model, while 4 x quarter is much higher than the full model.",
        "2 x half / full and 4 x quarter / full over the speeds (Fig. 10)",
        f"max |2 x half / full - 1| = {half_dev:.2e}; {ratio_text}",
        "'almost coincides' = within 5 % at every speed; 'much higher' = median ratio >= 1.2",
        parts, explanation,
        {"half_max_relative_deviation": half_dev, "quarter_over_full": quarter_ratio.tolist()})


def _claim_cog(cog) -> Claim:
    centre = cog.results["centre"]
    f = centre.frequency_hz
    above = f >= 5.0
    high_changes, peak_changes, low_changes = {}, {}, {}
    for p in ("a", "b", "c"):
        r = cog.results[p]
        rel = np.abs(r.total_w_per_m2[above] / centre.total_w_per_m2[above] - 1)
        high_changes[p] = float(rel.max())
        peak_changes[p] = float(r.main_peak.total_w_per_m2 / centre.main_peak.total_w_per_m2 - 1)
        below = (f > 0) & (f < 5.0)
        low_changes[p] = float(np.max(np.abs(r.total_w_per_m2[below] - centre.total_w_per_m2[below]))
                               / centre.main_peak.total_w_per_m2)
    parts = [
        ClaimPart("above 5 Hz every COG position changes the total by at most 5 %",
                  ", ".join(f"{p} {100 * v:.2f} %" for p, v in high_changes.items()),
                  all(v <= 0.05 for v in high_changes.values()), carries_conclusion=True),
        ClaimPart("every COG position changes the main peak's height by at most 2 %",
                  ", ".join(f"{p} {100 * v:+.2f} %" for p, v in peak_changes.items()),
                  all(abs(v) <= 0.02 for v in peak_changes.values())),
    ]
    return _claim(
        "cog_shift", "Shifting the centre of gravity changes the power only below about 5 Hz, and negligibly at the main peak.",
        "largest relative change of the total transmissibility above 5 Hz, and of the main peak height, for COG a, b, c vs centre (Fig. 13)",
        "; ".join(f"{p}: above 5 Hz {100 * high_changes[p]:.2f} %, main peak {100 * peak_changes[p]:+.2f} %, "
                  f"below 5 Hz up to {100 * low_changes[p]:.2f} % of the main peak" for p in high_changes),
        "every change above 5 Hz is <= 5 %; every main-peak change is within 2 %",
        parts, "",
        {"above_5_hz": high_changes, "main_peak": peak_changes, "below_5_hz_vs_peak": low_changes})


def _claim_road_class(cycles) -> Claim:
    order = sorted(cycles.road_classes)
    increasing = []
    ratios = []
    for cycle in cycles.cycle_names:
        for model in cycles.model_names:
            means = [cycles.cases[(k, cycle, model)].mean_total_power_w for k in order]
            increasing.append(all(b > a for a, b in zip(means, means[1:])))
            ratios.append(means[-1] / means[0])
    measured = (f"increasing in {sum(increasing)} of {len(increasing)} cases; class {order[-1]} / "
                f"class {order[0]} = {min(ratios):.4g} to {max(ratios):.4g}")
    parts = [ClaimPart("the mean power increases with the class in every (model, cycle) case",
                       measured, all(increasing), carries_conclusion=True)]
    return _claim(
        "road_class", "A rougher road class gives more power for every model and every driving cycle.",
        f"mean power ordered by class {', '.join(order)} for every model and cycle (Fig. 17)",
        measured, "the mean power increases with the class in every (model, cycle) case", parts,
        "The model is linear, so the power is exactly proportional to the class value Gd(n0) "
        "(16 x per two classes) for the same road phases.",
        {"cases_increasing": int(sum(increasing)), "cases": len(increasing)})


def _cycle_means(cycles, model, letter):
    return {c: cycles.cases[(letter, c, model)].mean_total_power_w for c in cycles.cycle_names}


def _reference_class(cycles):
    return "C" if "C" in cycles.road_classes else cycles.road_classes[0]


def _claim_full_cycles(cycles) -> Claim:
    letter = _reference_class(cycles)
    m = _cycle_means(cycles, "full", letter)
    parts = [
        ClaimPart("NEDC and FTP-75 give similar power (|FTP-75 / NEDC - 1| <= 10 %)",
                  f"FTP-75 / NEDC = {m['FTP-75'] / m['NEDC']:.4f}",
                  abs(m["FTP-75"] / m["NEDC"] - 1) <= 0.10),
        ClaimPart("NEDC and FTP-75 both give more power than HWFET",
                  f"HWFET / NEDC = {m['HWFET'] / m['NEDC']:.3f}, HWFET / FTP-75 = "
                  f"{m['HWFET'] / m['FTP-75']:.3f}",
                  m["NEDC"] > m["HWFET"] and m["FTP-75"] > m["HWFET"], carries_conclusion=True),
        ClaimPart("FTP-75 gives slightly more power than NEDC",
                  f"FTP-75 {m['FTP-75']:.4g} W, NEDC {m['NEDC']:.4g} W", m["FTP-75"] > m["NEDC"]),
    ]
    explanation = ""
    if not parts[1].holds:
        cyc = cycles.cycles
        explanation = (f"In a linear model on an ISO 8608 road (waviness 2) the road velocity spectrum is "
                       f"white and its level grows with speed, so the harvested power is nearly "
                       f"proportional to speed; speed changes as such add nothing (the quasi-stationary "
                       f"estimate matches the simulation). HWFET's mean speed "
                       f"({3.6 * cyc['HWFET'].mean_speed_m_per_s:.1f} km/h) is more than twice NEDC's "
                       f"({3.6 * cyc['NEDC'].mean_speed_m_per_s:.1f}) and FTP-75's "
                       f"({3.6 * cyc['FTP-75'].mean_speed_m_per_s:.1f}), so it gives the most power.")
    return _claim(
        "full_cycles", "Full model: NEDC and FTP-75 give similar power, both above HWFET, and FTP-75 slightly above NEDC.",
        f"full model mean power per cycle, class {letter} (the ratios are the same for every class)",
        ", ".join(f"{c} {v:.4g} W" for c, v in m.items()),
        "three parts: |FTP-75 / NEDC - 1| <= 10 %; NEDC and FTP-75 both above HWFET; FTP-75 above NEDC",
        parts, explanation, {"class": letter, "means_w": m})


def _claim_quarter_cycles(cycles) -> Claim:
    letter = _reference_class(cycles)
    m = _cycle_means(cycles, "quarter", letter)
    spread = max(m.values()) / min(m.values())
    measured = f"{spread:.3f} (" + ", ".join(f"{c} {v:.4g} W" for c, v in m.items()) + ")"
    parts = [ClaimPart("the largest quarter-model mean power over the cycles is at most 1.2 x the "
                       "smallest", measured, spread <= 1.2, carries_conclusion=True)]
    return _claim(
        "quarter_cycles", "The quarter model's prediction hardly changes with the driving cycle.",
        f"largest / smallest quarter-model mean power over the cycles, class {letter}",
        measured, "holds if largest / smallest <= 1.2", parts,
        "" if parts[0].holds else
        "The quarter model's power also grows nearly in proportion to speed, like the full model's; "
        "it follows the cycles' mean speeds.",
        {"class": letter, "means_w": m, "max_over_min": spread})


def _claim_half_vs_quarter(cycles) -> Claim:
    closer_cases, total_cases = 0, 0
    hwfet_quarter_above = []
    for letter in cycles.road_classes:
        for cycle in cycles.cycle_names:
            full, half, quarter = (
                _per_vehicle(cycles.cases[(letter, cycle, name)].mean_total_power_w, name)
                for name in ("full", "half", "quarter"))
            if cycle == "HWFET":
                hwfet_quarter_above.append(quarter > half)
            else:
                total_cases += 1
                closer_cases += abs(half - full) < abs(quarter - full)
    letter = _reference_class(cycles)
    q, h = (_per_vehicle(cycles.cases[(letter, "HWFET", name)].mean_total_power_w, name)
            for name in ("quarter", "half"))
    parts = [
        ClaimPart("2 x half is closer to the full model than 4 x quarter in every non-HWFET case",
                  f"in {closer_cases} of {total_cases} cases", closer_cases == total_cases,
                  carries_conclusion=True),
        ClaimPart("on HWFET 4 x quarter gives more than 2 x half, for every class",
                  f"in {sum(hwfet_quarter_above)} of {len(hwfet_quarter_above)} classes; class "
                  f"{letter}: 4 x quarter {q:.4g} W, 2 x half {h:.4g} W",
                  bool(hwfet_quarter_above) and all(hwfet_quarter_above)),
    ]
    explanation = ""
    if not parts[1].holds:
        explanation = ("With identical left and right tracks the full model is exactly two half "
                       "models, so 2 x half equals the full model on every cycle, HWFET included; "
                       "4 x quarter differs from it by a few per cent in either direction.")
    return _claim(
        "half_vs_quarter", "The half model is closer to the full than the quarter in every case but HWFET, where the quarter predicts more than the half.",
        "|2 x half - full| vs |4 x quarter - full| for every non-HWFET case; 4 x quarter vs 2 x half on HWFET",
        f"half closer in {closer_cases} of {total_cases} non-HWFET cases; HWFET class {letter}: "
        f"4 x quarter {q:.4g} W, 2 x half {h:.4g} W",
        "two parts: half closer in every non-HWFET case; 4 x quarter > 2 x half on HWFET for every class",
        parts, explanation,
        {"closer_cases": closer_cases, "non_hwfet_cases": total_cases,
         "hwfet_quarter_above_half": hwfet_quarter_above})


def evaluate_claims(models, sine, cog, cycles, sine_curve=None) -> list[Claim]:
    """All claims, in the order of the paper's discussion.

    Parameters
    ----------
    models : ModelComparison
        Power transmissibility of the quarter, half and full models (Fig. 7).
    sine : SineStudy
        The sine-road study at the paper's speeds (Fig. 10 markers).
    cog : CogComparison
        The full model for the COG positions (Figs 12, 13).
    cycles : CycleStudy
        Driving cycles x road classes x models (Fig. 17); the cycle claims need NEDC, HWFET,
        FTP-75 and all three models, and are left out otherwise.
    sine_curve : SineStudy, optional
        The exact steady state on a dense speed grid (Fig. 10 curve); when given, the
        sine-peak claim is carried by that curve's peak rather than by the paper's speeds.

    Returns
    -------
    list of Claim
    """
    claims = [_claim_main_peak(models), _claim_secondary_peak(models), _claim_excited_rsa(models),
              _claim_sine_peak(sine, sine_curve), _claim_sine_scaling(sine), _claim_cog(cog)]
    needed = {"NEDC", "HWFET", "FTP-75"}
    if needed <= set(cycles.cycle_names) and set(MODEL_NAMES) <= set(cycles.model_names):
        claims += [_claim_road_class(cycles), _claim_full_cycles(cycles),
                   _claim_quarter_cycles(cycles), _claim_half_vs_quarter(cycles)]
    return claims

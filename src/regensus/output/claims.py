"""The paper's claims about its results, each tested against this run's numbers.

Every claim carries the quantity that tests it, the value measured here, a verdict
(``holds``, ``partly``, ``does not hold``) computed by a stated rule, and, where the model
disagrees, the likely physical reason. Nothing here is typed in: the verdicts follow the
numbers of the studies passed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Claim", "evaluate_claims", "HOLDS", "PARTLY", "FAILS"]

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and how this run tests it."""

    key: str
    claim: str
    quantity: str
    measured: str
    rule: str
    verdict: str
    explanation: str
    values: dict

    def to_dict(self) -> dict:
        return {"key": self.key, "claim": self.claim, "quantity": self.quantity,
                "measured": self.measured, "rule": self.rule, "verdict": self.verdict,
                "explanation": self.explanation, "values": self.values}


def _combine(parts: list[bool]) -> str:
    if all(parts):
        return HOLDS
    if any(parts):
        return PARTLY
    return FAILS


def _low_frequency_peak(result, below_hz: float = 5.0):
    """Highest local maximum of the total below `below_hz` (frequency, height) or None."""
    low = [p for p in result.peaks if p.frequency_hz < below_hz]
    return max(low, key=lambda p: p.total_w_per_m2) if low else None


def _claim_main_peak(models) -> Claim:
    peaks = {name: r.main_peak.frequency_hz for name, r in models.results.items()}
    spread = max(peaks.values()) - min(peaks.values())
    at_target = all(abs(f - 8.6) <= 0.1 for f in peaks.values())
    same = spread <= 0.1
    verdict = _combine([at_target, same])
    return Claim(
        "main_peak", "The main power peak is at 8.6 Hz and the same for the quarter, half and full models.",
        "frequency of the highest peak of the total power transmissibility (Fig. 7)",
        ", ".join(f"{n} {f:.3f} Hz" for n, f in peaks.items()),
        "holds if every model's main peak lies within 8.6 +/- 0.1 Hz and they differ by at most 0.1 Hz",
        verdict,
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
    verdict = _combine([near_one, more_marked])
    q_text = f"{quarter.frequency_hz:.3f} Hz, {quarter.total_w_per_m2:.4g} W/m^2" if quarter else "none"
    f_text = f"{full.frequency_hz:.3f} Hz, {full.total_w_per_m2:.4g} W/m^2" if full else "none"
    explanation = ""
    if not near_one and quarter is not None:
        explanation = (f"The secondary peak is the body (sprung-mass) mode; with these parameters it "
                       f"lies at {quarter.frequency_hz:.2f} Hz (about sqrt(k_s k_t / (k_s + k_t) / m) / 2 pi "
                       f"for a quarter of the body), not at 1 Hz. ")
    if more_marked:
        explanation += ("In the full model the body's pitch and roll inertia spread the excited corner's "
                        "low-frequency motion over three body modes, so its secondary peak is lower.")
    return Claim(
        "secondary_peak", "A secondary power peak near 1 Hz is more marked in the quarter model than in the full model.",
        "highest low-frequency (< 5 Hz) peak of the total transmissibility, quarter and full",
        f"quarter {q_text}; full {f_text}",
        "'near 1 Hz' = within 0.75 to 1.25 Hz (quarter); 'more marked' = quarter peak > 1.1 x full peak; "
        "holds if both, partly if one",
        verdict, explanation.strip(),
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
    low = all(freq < 5.0 for freq, _ in others.values())
    small = all(ratio < 0.1 for _, ratio in others.values())
    verdict = _combine([share >= 0.9, low and small])
    return Claim(
        "excited_rsa", "With the front right wheel excited, the front right RSA gives most of the power at the main peak; the other RSAs have only small peaks at low frequency.",
        "front right share of the total at the main peak; frequency and relative height of the other RSAs' maxima (Fig. 8)",
        f"front right share {100 * share:.2f} %; " + ", ".join(
            f"{rsa} max at {fr:.2f} Hz, {100 * ratio:.2f} % of the front right peak"
            for rsa, (fr, ratio) in others.items()),
        "holds if the share is >= 90 % and every other RSA's maximum is below 5 Hz and below 10 % of the "
        "front right peak",
        verdict, "",
        {"front_right_share": share, "others": others})


def _claim_sine_peak(sine) -> Claim:
    argmax = {name: float(sine.speeds_m_per_s[int(np.argmax(r.total_power_w))])
              for name, r in sine.results.items()}
    verdict = HOLDS if all(abs(v - 10.0) <= 2.5 for v in argmax.values()) else FAILS
    return Claim(
        "sine_speed_peak", "On the sine road the total power peaks at about 10 m/s for every model.",
        "speed of the largest total averaged power on the speed grid (Fig. 10)",
        ", ".join(f"{n} {v:g} m/s" for n, v in argmax.items()),
        "holds if every model's largest power is at a grid speed within 10 +/- 2.5 m/s",
        verdict,
        "With a 1 m wavelength the excitation frequency in hertz equals the speed in m/s; the power "
        "peak at 8.6 Hz puts the continuous maximum near 8.6 m/s, and 10 m/s is the nearest grid speed.",
        {"speed_of_max_m_per_s": argmax})


def _claim_sine_scaling(sine) -> Claim:
    full = sine["full"].total_power_w
    half = 2 * sine["half"].total_power_w
    quarter = 4 * sine["quarter"].total_power_w
    moving = full > 0
    half_dev = float(np.max(np.abs(half[moving] / full[moving] - 1)))
    quarter_ratio = quarter[moving] / full[moving]
    coincide = half_dev <= 0.05
    much_higher = float(np.median(quarter_ratio)) >= 1.2
    verdict = _combine([coincide, much_higher])
    explanation = ""
    if not much_higher:
        explanation = ("Above the body modes (about 1.3 Hz, i.e. 1.3 m/s on this road) the body "
                       "hardly moves, so each corner works like an independent quarter model and "
                       "4 x quarter is within a few per cent of the full model; only near the body "
                       "modes, where pitch couples front and rear, do they differ. "
                       "With identical left and right tracks the full model is exactly two half models.")
    return Claim(
        "sine_model_scaling", "On the sine road 2 x half almost coincides with the full model, while 4 x quarter is much higher than the full model.",
        "2 x half / full and 4 x quarter / full over the speeds (Fig. 10)",
        f"max |2 x half / full - 1| = {half_dev:.2e}; 4 x quarter / full from {quarter_ratio.min():.4f} "
        f"to {quarter_ratio.max():.4f} (median {np.median(quarter_ratio):.4f})",
        "'almost coincides' = within 5 % at every speed; 'much higher' = median ratio >= 1.2; holds if "
        "both, partly if one",
        verdict, explanation,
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
    only_low = all(v <= 0.05 for v in high_changes.values())
    peak_negligible = all(abs(v) <= 0.02 for v in peak_changes.values())
    verdict = _combine([only_low, peak_negligible])
    return Claim(
        "cog_shift", "Shifting the centre of gravity changes the power only below about 5 Hz, and negligibly at the main peak.",
        "largest relative change of the total transmissibility above 5 Hz, and of the main peak height, for COG a, b, c vs centre (Fig. 13)",
        "; ".join(f"{p}: above 5 Hz {100 * high_changes[p]:.2f} %, main peak {100 * peak_changes[p]:+.2f} %, "
                  f"below 5 Hz up to {100 * low_changes[p]:.2f} % of the main peak" for p in high_changes),
        "holds if every change above 5 Hz is <= 5 % and every main-peak change is within 2 %",
        verdict, "",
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
    verdict = HOLDS if all(increasing) else (PARTLY if any(increasing) else FAILS)
    return Claim(
        "road_class", "A rougher road class gives more power for every model and every driving cycle.",
        f"mean power ordered by class {', '.join(order)} for every model and cycle (Fig. 17)",
        f"increasing in {sum(increasing)} of {len(increasing)} cases; class {order[-1]} / class {order[0]} = "
        f"{min(ratios):.4g} to {max(ratios):.4g}",
        "holds if the mean power increases with the class in every (model, cycle) case",
        verdict,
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
    similar = abs(m["FTP-75"] / m["NEDC"] - 1) <= 0.10
    above = m["NEDC"] > m["HWFET"] and m["FTP-75"] > m["HWFET"]
    slightly = m["FTP-75"] > m["NEDC"]
    verdict = _combine([similar, above, slightly])
    explanation = ""
    if not above:
        cyc = cycles.cycles
        explanation = (f"In a linear model on an ISO 8608 road (waviness 2) the road velocity spectrum is "
                       f"white and its level grows with speed, so the harvested power is nearly "
                       f"proportional to speed; speed changes as such add nothing (the quasi-stationary "
                       f"estimate matches the simulation). HWFET's mean speed "
                       f"({3.6 * cyc['HWFET'].mean_speed_m_per_s:.1f} km/h) is more than twice NEDC's "
                       f"({3.6 * cyc['NEDC'].mean_speed_m_per_s:.1f}) and FTP-75's "
                       f"({3.6 * cyc['FTP-75'].mean_speed_m_per_s:.1f}), so it gives the most power.")
    return Claim(
        "full_cycles", "Full model: NEDC and FTP-75 give similar power, both above HWFET, and FTP-75 slightly above NEDC.",
        f"full model mean power per cycle, class {letter} (the ratios are the same for every class)",
        ", ".join(f"{c} {v:.4g} W" for c, v in m.items()),
        "three parts: |FTP-75 / NEDC - 1| <= 10 %; NEDC and FTP-75 both above HWFET; FTP-75 above NEDC; "
        "holds if all three, partly if some",
        verdict, explanation, {"class": letter, "means_w": m})


def _claim_quarter_cycles(cycles) -> Claim:
    letter = _reference_class(cycles)
    m = _cycle_means(cycles, "quarter", letter)
    spread = max(m.values()) / min(m.values())
    verdict = HOLDS if spread <= 1.2 else FAILS
    return Claim(
        "quarter_cycles", "The quarter model's prediction hardly changes with the driving cycle.",
        f"largest / smallest quarter-model mean power over the cycles, class {letter}",
        f"{spread:.3f} (" + ", ".join(f"{c} {v:.4g} W" for c, v in m.items()) + ")",
        "holds if largest / smallest <= 1.2",
        verdict,
        "" if verdict == HOLDS else
        "The quarter model's power also grows nearly in proportion to speed, like the full model's; "
        "it follows the cycles' mean speeds.",
        {"class": letter, "means_w": m, "max_over_min": spread})


def _claim_half_vs_quarter(cycles) -> Claim:
    closer_cases, total_cases = 0, 0
    hwfet_quarter_above = []
    for letter in cycles.road_classes:
        for cycle in cycles.cycle_names:
            full = cycles.cases[(letter, cycle, "full")].mean_total_power_w
            half = 2 * cycles.cases[(letter, cycle, "half")].mean_total_power_w
            quarter = 4 * cycles.cases[(letter, cycle, "quarter")].mean_total_power_w
            if cycle == "HWFET":
                hwfet_quarter_above.append(quarter > half)
            else:
                total_cases += 1
                closer_cases += abs(half - full) < abs(quarter - full)
    part1 = closer_cases == total_cases
    part2 = bool(hwfet_quarter_above) and all(hwfet_quarter_above)
    verdict = _combine([part1, part2])
    letter = _reference_class(cycles)
    q = 4 * cycles.cases[(letter, "HWFET", "quarter")].mean_total_power_w
    h = 2 * cycles.cases[(letter, "HWFET", "half")].mean_total_power_w
    explanation = ""
    if not part2:
        explanation = ("With identical left and right tracks the full model is exactly two half "
                       "models, so 2 x half equals the full model on every cycle, HWFET included; "
                       "4 x quarter differs from it by a few per cent in either direction.")
    return Claim(
        "half_vs_quarter", "The half model is closer to the full than the quarter in every case but HWFET, where the quarter predicts more than the half.",
        "|2 x half - full| vs |4 x quarter - full| for every non-HWFET case; 4 x quarter vs 2 x half on HWFET",
        f"half closer in {closer_cases} of {total_cases} non-HWFET cases; HWFET class {letter}: "
        f"4 x quarter {q:.4g} W, 2 x half {h:.4g} W",
        "two parts: half closer in every non-HWFET case; 4 x quarter > 2 x half on HWFET for every class; "
        "holds if both, partly if one",
        verdict, explanation,
        {"closer_cases": closer_cases, "non_hwfet_cases": total_cases,
         "hwfet_quarter_above_half": hwfet_quarter_above})


def evaluate_claims(models, sine, cog, cycles) -> list[Claim]:
    """All claims, in the order of the paper's discussion."""
    claims = [_claim_main_peak(models), _claim_secondary_peak(models), _claim_excited_rsa(models),
              _claim_sine_peak(sine), _claim_sine_scaling(sine), _claim_cog(cog)]
    needed = {"NEDC", "HWFET", "FTP-75"}
    if needed <= set(cycles.cycle_names) and {"quarter", "half", "full"} <= set(cycles.model_names):
        claims += [_claim_road_class(cycles), _claim_full_cycles(cycles),
                   _claim_quarter_cycles(cycles), _claim_half_vs_quarter(cycles)]
    return claims

"""The claims' verdict rule: on synthetic parts (every outcome), and on a real reproduction run.

The rule (``regensus.output.claims.claim_verdict``): a claim ``does not hold`` when the part
that carries the paper's conclusion fails, holds ``partly`` when that part holds and another
fails, and ``holds`` when every part holds. The run is the session fixture ``run``
of conftest.py (2 realizations).
"""

from __future__ import annotations

import html

import pytest

from regensus.output.claims import (FAILS, HOLDS, PARTLY, VERDICT_RULE, Claim, ClaimPart,
                                    claim_verdict)
from regensus.output.files import read_csv

VERDICTS = (HOLDS, PARTLY, FAILS)


def part(holds: bool, key: bool = False) -> ClaimPart:
    return ClaimPart(f"a part that {'holds' if holds else 'fails'}", "1.0", holds, key)


# --- the rule on synthetic parts ----------------------------------------------------------------

@pytest.mark.parametrize("parts, verdict", [
    ([part(True, key=True)], HOLDS),
    ([part(False, key=True)], FAILS),
    ([part(True, key=True), part(True), part(True)], HOLDS),
    ([part(True, key=True), part(False), part(True)], PARTLY),
    ([part(True), part(True, key=True), part(False)], PARTLY),
    # the conclusion fails: no matter how many other parts hold, the claim does not hold
    ([part(True), part(False, key=True), part(True)], FAILS),
    ([part(False), part(False, key=True)], FAILS),
], ids=["one part holds", "one part fails", "all hold", "key holds, other fails",
        "key in the middle holds", "key fails, others hold", "all fail"])
def test_claim_verdict(parts, verdict):
    assert claim_verdict(parts) == verdict


@pytest.mark.parametrize("parts", [[part(True), part(False)], [part(True, key=True), part(True, key=True)],
                                   []], ids=["no key part", "two key parts", "no parts"])
def test_claim_verdict_needs_exactly_one_key_part(parts):
    with pytest.raises(ValueError, match="exactly one part"):
        claim_verdict(parts)


def test_part_verdict_and_dict():
    good, bad = part(True, key=True), part(False)
    assert (good.verdict, bad.verdict) == (HOLDS, FAILS)
    assert good.to_dict() == {"statement": "a part that holds", "measured": "1.0", "verdict": HOLDS,
                              "carries_conclusion": True}


def test_claim_verdict_must_follow_its_parts():
    parts = (part(True, key=True), part(False))
    claim = Claim("k", "A claim.", "q", "m", "r", PARTLY, "", {}, parts)
    assert claim.key_part is parts[0]
    assert claim.to_dict()["parts"] == [p.to_dict() for p in parts]
    with pytest.raises(ValueError, match="does not follow"):
        Claim("k", "A claim.", "q", "m", "r", HOLDS, "", {}, parts)


def test_claim_without_parts_keeps_its_given_verdict():
    claim = Claim("k", "A claim.", "q", "m", "r", HOLDS, "", {})
    assert claim.key_part is None
    assert claim.to_dict()["parts"] == []


def test_rule_text_names_every_verdict():
    for verdict in VERDICTS:
        assert f"'{verdict}'" in VERDICT_RULE


# --- the real run -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def claims(summary):
    return {c["key"]: c for c in summary["claims"]}


def test_every_claim_has_parts_with_one_key_and_a_verdict_that_follows(summary):
    assert summary["verdict_rule"] == VERDICT_RULE
    for c in summary["claims"]:
        parts = c["parts"]
        assert parts, c["key"]
        for p in parts:
            assert set(p) == {"statement", "measured", "verdict", "carries_conclusion"}, p
            assert p["statement"].strip() and p["measured"].strip(), p
            assert p["verdict"] in (HOLDS, FAILS), p
        assert sum(p["carries_conclusion"] for p in parts) == 1, c["key"]
        rebuilt = [ClaimPart(p["statement"], p["measured"], p["verdict"] == HOLDS, p["carries_conclusion"])
                   for p in parts]
        assert c["verdict"] == claim_verdict(rebuilt), c["key"]
        # the fields claims had before they had parts are still there
        for key in ("key", "claim", "quantity", "measured", "rule", "verdict", "explanation", "values"):
            assert key in c, (c["key"], key)


def _full_means_w(run, letter="C") -> dict:
    table = read_csv(run.out / "fig17.csv")
    return {cycle: float(mean) for k, cycle, model, mean in
            zip(table["road_class"], table["cycle"], table["model"], table["mean_total_power_w"])
            if k == letter and model == "full"}


def test_cycles_claim_does_not_hold_when_hwfet_gives_the_most_power(run, claims):
    """The paper: NEDC and FTP-75 both above HWFET. Decide from this run's Fig. 17 numbers."""
    claim = claims["full_cycles"]
    means = _full_means_w(run)
    assert claim["values"]["means_w"] == pytest.approx(means, rel=1e-12)
    key = [p for p in claim["parts"] if p["carries_conclusion"]]
    assert len(key) == 1 and "HWFET" in key[0]["statement"]
    hwfet_above = means["HWFET"] > means["NEDC"] or means["HWFET"] > means["FTP-75"]
    assert key[0]["verdict"] == (FAILS if hwfet_above else HOLDS)
    if hwfet_above:
        assert claim["verdict"] == FAILS
        assert claim["explanation"], "a contradicted claim says why"
    # this model: HWFET's mean speed is more than twice NEDC's and the power follows speed
    assert means["HWFET"] / means["NEDC"] > 2
    assert claim["verdict"] == FAILS


def test_quarter_vs_full_on_the_sine_road_does_not_hold(run, claims):
    """'4 x quarter is much higher than the full model' carries the claim; from fig10.csv."""
    claim = claims["sine_model_scaling"]
    table = read_csv(run.out / "fig10.csv")
    ratios = [float(q) / float(f) for q, f, m in zip(table["quarter_vehicle_scaled_power_w"],
                                                     table["full_vehicle_scaled_power_w"], table["method"])
              if m == "time"]
    key = next(p for p in claim["parts"] if p["carries_conclusion"])
    assert "4 x quarter" in key["statement"]
    much_higher = sorted(ratios)[len(ratios) // 2] >= 1.2
    assert key["verdict"] == (HOLDS if much_higher else FAILS)
    assert claim["verdict"] == (HOLDS if much_higher else FAILS)  # the other part (2 x half) holds


def test_report_shows_the_rule_and_every_part(run, summary):
    text = (run.out / "report.html").read_text(encoding="utf-8")
    assert html.escape(VERDICT_RULE) in text
    for c in summary["claims"]:
        row_start = text.index(html.escape(c["claim"]))
        row = text[row_start:text.index("</tr>", row_start)]
        for p in c["parts"]:
            assert html.escape(p["statement"]) in row, (c["key"], p["statement"])
            assert html.escape(p["measured"]) in row, (c["key"], p["measured"])
        assert row.count("(carries the conclusion)") == 1, c["key"]
        assert row.count("<li class='part'>") == len(c["parts"])

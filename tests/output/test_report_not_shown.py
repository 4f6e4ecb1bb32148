"""The report's section "What the paper does not show": the baseline's energy flow on the
paper's roads and cycles, its numbers against the figures of merit computed alone, and the
comfort bands of ISO 2631-1 Annex C. The run is the session fixture ``reproduce_run``."""

from __future__ import annotations

from html.parser import HTMLParser

import pytest

from regensus.excitation.cycles import load_cycle
from regensus.excitation.iso8608 import RoadSpectrum
from regensus.model.assembly import build_model
from regensus.output.files import read_csv
from regensus.output.report import NOT_SHOWN_TITLE
from regensus.solvers.merit import expected_merit
from regensus.solvers.weighting import COMFORT_BANDS, comfort_band

PARTS = ("tyre_damping_w", "shock_damping_w", "loss_damping_w", "coil_w", "harvested_w")


class _Section(HTMLParser):
    """The section's heading, the rows of its table and the ids of its figures."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.headings, self.rows, self.figures = [], [], []
        self._where = None  # "h2", "table"
        self._cell = None
        self._in_section = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "h2":
            self._where, self._text = "h2", []
            self._in_section = a.get("id") == "not-shown"
        elif tag == "table" and a.get("id") == "energy-flow":
            self._where = "table"
        elif self._where == "table" and tag == "tr":
            self.rows.append([])
        elif self._where == "table" and tag in ("td", "th"):
            self._cell = []
        elif tag == "figure" and self._in_section:
            self.figures.append(a.get("id"))

    def handle_endtag(self, tag):
        if tag == "h2":
            self.headings.append(("".join(self._text).strip(), self._in_section))
            self._where = None
        elif tag in ("td", "th") and self._cell is not None:
            self.rows[-1].append("".join(self._cell).strip())
            self._cell = None
        elif tag == "table" and self._where == "table":
            self._where = None

    def handle_data(self, data):
        if self._where == "h2":
            self._text.append(data)
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def section(run):
    parser = _Section()
    parser.feed((run.out / "report.html").read_text(encoding="utf-8"))
    header, *rows = parser.rows
    return parser, [dict(zip(header, r)) for r in rows]


@pytest.fixture(scope="module")
def bars(run):
    columns = read_csv(run.out / "energy_flow.csv")
    return [dict(zip(columns, values)) for values in zip(*columns.values())]


def test_the_section_is_there_with_its_figures(section):
    parser, rows = section
    assert (NOT_SHOWN_TITLE, True) in parser.headings
    assert NOT_SHOWN_TITLE == "What the paper does not show"
    assert parser.figures == ["figenergy_flow", "figtradeoff"]
    cases = [r["case"] for r in rows]
    assert cases[:5] == [f"class {c} at 20 m/s" for c in "ABCDE"]
    assert set(cases[5:]) == {f"{cycle} on class {c}" for cycle in ("NEDC", "HWFET", "FTP-75")
                              for c in "ACE"}


def test_the_table_shows_the_bars_numbers_and_they_add_up(section, bars):
    _, rows = section
    assert [r["case"] for r in rows] == [b["case"] for b in bars]
    for row, bar in zip(rows, bars):
        road = float(bar["road_input_w"])
        assert sum(float(bar[p]) for p in PARTS) == pytest.approx(road, rel=1e-9)
        assert float(row["road input [W]"]) == pytest.approx(road, rel=1e-5)
        assert float(row["harvested [W]"]) == pytest.approx(float(bar["harvested_w"]), rel=1e-5)
        assert float(row["harvested / road input"]) == pytest.approx(
            float(bar["harvested_w"]) / road, rel=1e-5)


@pytest.mark.parametrize("case", ["class C at 20 m/s", "class E at 20 m/s"])
def test_steady_numbers_are_the_full_models_expected_merit(bars, case):
    """A constant-speed bar is expected_merit of the full model computed alone."""
    bar = next(b for b in bars if b["case"] == case)
    assert float(bar["speed_m_per_s"]) == 20.0 and bar["cycle"] == ""
    alone = expected_merit(build_model("full"), RoadSpectrum.from_class(bar["road_class"]), 20.0)
    flow = alone.energy_flow
    assert float(bar["road_input_w"]) == pytest.approx(flow.road_input_w, rel=1e-9)
    for part in PARTS:
        assert float(bar[part]) == pytest.approx(getattr(flow, part), rel=1e-9)
    assert float(bar["weighted_acceleration_rms_m_per_s2"]) == pytest.approx(
        alone.comfort.weighted_acceleration_rms_m_per_s2, rel=1e-9)


def test_cycle_bars_are_the_cycle_studys_quasi_stationary_values(run, bars):
    """A cycle's harvested power is Fig. 17's expected total power of the full model (the
    cycle study's quasi-stationary value, computed there from expected_power), and it lies
    between the values at the cycle's slowest and fastest constant speeds."""
    fig17 = read_csv(run.out / "fig17.csv")
    expected = {(c, cyc): float(p) for c, cyc, m, p in zip(
        fig17["road_class"], fig17["cycle"], fig17["model"], fig17["expected_total_power_w"])
        if m == "full"}
    cycle_bars = [b for b in bars if b["cycle"]]
    assert len(cycle_bars) == 9
    for bar in cycle_bars:
        assert bar["basis"].startswith("quasi-stationary")
        assert float(bar["harvested_w"]) == pytest.approx(
            expected[(bar["road_class"], bar["cycle"])], rel=1e-9)
        cycle = load_cycle(bar["cycle"])
        assert float(bar["speed_m_per_s"]) == pytest.approx(cycle.mean_speed_m_per_s, rel=1e-12)
        top = expected_merit(build_model("full"), RoadSpectrum.from_class(bar["road_class"]),
                             cycle.max_speed_m_per_s)
        assert 0 < float(bar["road_input_w"]) < top.energy_flow.road_input_w


def test_comfort_bands_are_annex_cs(section, bars):
    texts = [text for text, _, _ in COMFORT_BANDS]
    seen = set()
    for row, bar in zip(section[1], bars):
        band = row["ISO 2631-1 Annex C comfort band"]
        assert band == bar["comfort_band"]
        assert band == comfort_band(float(bar["weighted_acceleration_rms_m_per_s2"]))
        names = band.split(" to ")
        assert all(name in texts for name in names), band
        if len(names) == 2:  # an overlap of two neighbouring bands
            assert texts.index(names[1]) == texts.index(names[0]) + 1
        seen.add(band)
    assert len(seen) >= 4  # classes A to E span most of Annex C

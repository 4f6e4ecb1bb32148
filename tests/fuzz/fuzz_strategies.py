"""Hypothesis strategies for malformed inputs: numbers as text, TOML files, cycle CSV files."""

from __future__ import annotations

import json
import math

from hypothesis import strategies as st

from regensus.parameters import HarvesterParameters, VehicleParameters

__all__ = [
    "PARAMETER_KEYS",
    "assignment",
    "cycle_csv_bytes",
    "mangle",
    "plausible_cycle_csv_bytes",
    "number",
    "number_text",
    "toml_bytes",
]

#: Every dotted parameter name, for --set and calibrate's --parameter.
PARAMETER_KEYS = ([f"vehicle.{k}" for k in VehicleParameters.keys()]
                  + [f"harvester.{k}" for k in HarvesterParameters.keys()])

# Values at the edges of float arithmetic and of the physics: zero of both signs, the
# smallest subnormal, overflow-prone magnitudes, the preset values' neighbourhood.
_EDGE_NUMBERS = [0.0, -0.0, 5e-324, 1e-300, 1e-12, 1e-6, 1.0, -1.0, 2.0, 1e6, 1e12,
                 1e200, 1e300, 1.7976931348623157e308, -1e300, math.nan, math.inf, -math.inf]

#: Any float, weighted towards the edges.
number = st.one_of(st.sampled_from(_EDGE_NUMBERS), st.floats(allow_nan=True, allow_infinity=True),
                   st.floats(min_value=1e-4, max_value=1e4))

_JUNK_TEXT = ["", " ", "abc", "1,5", "1.2.3", "0x10", "1_000", "1e400", "-1e400", "NaN",
              "Infinity", "-inf", "+5", " 7 ", "5m", "true", "None", "\x00", "é", "1e", "--1"]

#: A number as a user might type it, or text that is almost one.
number_text = st.one_of(number.map(repr), st.integers(-10**25, 10**25).map(str),
                        st.sampled_from(_JUNK_TEXT), st.text(max_size=6))


@st.composite
def assignment(draw) -> str:
    """A ``--set`` argument: a known or mistyped name, ``=``, a value as text."""
    name = draw(st.one_of(st.sampled_from(PARAMETER_KEYS), st.sampled_from(
        ["vehicle", "harvester.", ".x", "vehicle.body_mass", "Vehicle.body_mass_kg",
         "harvester.gear_ratio.x", "", "a.b"]), st.text(max_size=8)))
    sep = draw(st.sampled_from(["=", "=", "=", "==", " = ", ""]))
    return f"{name}{sep}{draw(number_text)}"


# TOML values of every type: numbers (TOML spells nan and inf), text, booleans, arrays,
# dates, inline tables, integers beyond 64 bits.
def _toml_number(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


_toml_value = st.one_of(
    number.map(_toml_number),
    st.integers(-2**70, 2**70).map(str),
    st.sampled_from(["9" * 400, "-" + "9" * 400, "[" * 1200 + "]" * 1200]),
    number_text.map(json.dumps),
    st.sampled_from(["true", "false", "1979-05-27", "07:32:00", "1979-05-27T07:32:00Z",
                     "[]", "[1, 2]", '["a"]', "{}", "{ x = 1 }", "'eq3'", '"EQ3"']),
)

_SECTIONS = ["vehicle", "harvester", "Vehicle", "vehicle.sub", "other", "[vehicle]"]


@st.composite
def toml_bytes(draw) -> bytes:
    """A TOML parameter file, mostly well-formed, with wrong names, types and values."""
    lines = []
    for _ in range(draw(st.integers(0, 3))):
        section = draw(st.sampled_from(_SECTIONS + [""]))
        if section:
            lines.append(f"[{section}]")
        keys = (VehicleParameters.keys() if section.startswith("vehicle")
                else HarvesterParameters.keys())
        for _ in range(draw(st.integers(0, 5))):
            key = draw(st.one_of(st.sampled_from(keys), st.text(min_size=1, max_size=8)
                                 .map(json.dumps)))
            lines.append(f"{key} = {draw(_toml_value)}")
        if draw(st.booleans()) and lines:
            lines.append(draw(st.sampled_from(lines)))  # a repeated key or table
    return draw(mangle("\n".join(lines) + "\n"))


@st.composite
def mangle(draw, text: str) -> bytes:
    """`text` as bytes, sometimes with a byte-order mark, CRLF or CR line ends, a cut,
    inserted binary junk, or replaced by junk altogether."""
    if draw(st.booleans()):
        text = text.replace("\n", draw(st.sampled_from(["\r\n", "\r"])))
    data = text.encode("utf-8")
    if draw(st.booleans()):
        data = b"\xef\xbb\xbf" + data
    how = draw(st.sampled_from(["none"] * 6 + ["cut", "junk", "binary", "utf16"]))
    if how == "cut" and data:
        data = data[:draw(st.integers(0, len(data)))]
    elif how == "junk":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.binary(min_size=1, max_size=8)) + data[at:]
    elif how == "binary":
        data = draw(st.binary(max_size=64))
    elif how == "utf16":
        data = text.encode("utf-16")
    return data


_COLUMNS = ["time_s", "speed_m_per_s", "speed_km_per_h"]
_OTHER_COLUMNS = ["speed", "t", "", " time_s ", "TIME_S", "speed_m_per_s ", "# time_s", '"time_s"']


@st.composite
def _header(draw) -> list[str]:
    if draw(st.integers(0, 3)):  # mostly a valid header, sometimes with extra columns
        columns = ["time_s", draw(st.sampled_from(_COLUMNS[1:]))]
        if draw(st.booleans()):
            columns.insert(draw(st.integers(0, 2)), draw(st.sampled_from(_COLUMNS + _OTHER_COLUMNS)))
        return columns
    return draw(st.lists(st.sampled_from(_COLUMNS + _OTHER_COLUMNS), max_size=4))


_cell = st.one_of(number.map(repr), st.sampled_from(_JUNK_TEXT),
                  st.floats(0, 50).map(lambda x: f"{x:.3f}"))


@st.composite
def cycle_csv_bytes(draw) -> bytes:
    """A cycle CSV file: a header, then rows that are mostly a plausible short trace
    (increasing times up to about a minute) with some cells, rows or lines broken."""
    header = draw(_header())
    rows = []
    t = draw(st.floats(0, 10))
    for _ in range(draw(st.integers(0, 12))):
        t += draw(st.sampled_from([1.0, 2.0, 3.0, 5.0, 0.5, 1e-3, 0.0, -1.0]))
        row = [f"{t:g}", f"{draw(st.floats(0, 40)):.2f}"]
        if len(header) > 2:
            row.append(draw(_cell))
        which = draw(st.integers(0, 39))
        if which == 0:
            row[draw(st.integers(0, len(row) - 1))] = draw(_cell)  # one bad cell
        elif which == 1:
            row = row[:draw(st.integers(0, len(row)))]  # a ragged, short row
        elif which == 2:
            row.append(draw(_cell))  # a ragged, long row
        rows.append(row)
    lines = [",".join(header)] + [",".join(row) for row in rows]
    if draw(st.integers(0, 9)) == 0:
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(
            ["", "# comment", ",,,", '"unterminated', "time_s,speed_m_per_s", "\t"])))
    return draw(mangle("\n".join(lines) + draw(st.sampled_from(["\n", "", "\n\n"]))))


@st.composite
def plausible_cycle_csv_bytes(draw) -> bytes:
    """A well-formed cycle CSV file in any of the accepted spellings (m/s or km/h, extra
    columns, quoted cells, blank lines, a byte-order mark, CRLF) whose values roam: a
    duration from seconds to years, speeds from a crawl to wrong units (1e5 km/h, 1e300)."""
    count = draw(st.integers(2, 12))
    # 1 and 10: runs of seconds to minutes; 1e6 and 1e8: beyond the sample limit, refused.
    scale = draw(st.sampled_from([1.0, 1.0, 1.0, 10.0, 1e6, 1e8]))
    steps = draw(st.lists(st.floats(0.1, 5.0), min_size=count - 1, max_size=count - 1))
    times = [draw(st.floats(0, 10))]
    for step in steps:
        times.append(times[-1] + step * scale)
    top = draw(st.sampled_from([40.0, 40.0, 150.0, 1e5, 1e300]))
    speeds = draw(st.lists(st.floats(0, top), min_size=count, max_size=count))
    unit = draw(st.sampled_from(["speed_m_per_s", "speed_km_per_h"]))
    extra = draw(st.booleans())
    quote = draw(st.sampled_from(["", '"']))
    lines = [",".join(f"{quote}{c}{quote}" for c in ["time_s", unit] + (["note"] if extra else []))]
    for t, v in zip(times, speeds):
        lines.append(",".join([repr(t), repr(v)] + (["x y"] if extra else [])))
        if draw(st.integers(0, 9)) == 0:
            lines.append("")
    text = "\n".join(lines) + "\n"
    if draw(st.booleans()):
        text = text.replace("\n", "\r\n")
    return (b"\xef\xbb\xbf" if draw(st.booleans()) else b"") + text.encode("utf-8")

"""Hand-written malformed files the generators rarely reach: huge, empty, binary, odd encodings.

Each goes through the CLI in-process with :func:`fuzz_cli.check_case` (a one-line refusal or
a valid result, time-boxed); files too big to keep in the repository are written here.
"""

from __future__ import annotations

import pytest

from fuzz_cli import check_case, write_input

CYCLE = ["cycle", "--model", "quarter", "--realizations", "2", "--quiet", "--cycle"]

FILES = {
    # 300 000 one-second rows: read quickly, then refused by the sample limit
    "huge-rows.csv": "time_s,speed_m_per_s\n" + "".join(f"{i},{i % 40}\n" for i in range(300_000)),
    "long-line.csv": "time_s,speed_m_per_s," + "x" * 2_000_000,
    "only-bom.csv": b"\xef\xbb\xbf",
    "only-crlf.csv": "\r\n\r\n\r\n",
    "nul-bytes.csv": b"time_s,speed_m_per_s\n0,0\x00\n1,\x001\n",
    "utf16.csv": "time_s,speed_m_per_s\n0,0\n10,5\n".encode("utf-16"),
    "cr-only.csv": "time_s,speed_m_per_s\r0,0\r5,1\r10,0\r",
    "header-only.csv": "time_s,speed_m_per_s\n",
    "semicolons.csv": "time_s;speed_m_per_s\n0;0\n10;5\n",
    "decimal-comma.csv": 'time_s,speed_m_per_s\n0,"0,5"\n10,"5,5"\n',
    "png.csv": b"\x89PNG\r\n\x1a\n" + bytes(range(256)),
}

TOML = {
    "huge-comment.toml": "[vehicle]\n" + "#" * 3_000_000 + "\nbody_mass_kg = 1300\n",
    "huge-number.toml": "[vehicle]\nbody_mass_kg = " + "9" * 5000 + "\n",
    "huge-string.toml": '[vehicle]\nbody_mass_kg = "' + "9" * 100_000 + '"\n',
    "deep-nesting.toml": "vehicle = " + "[" * 2000 + "]" * 2000 + "\n",
    "only-bom.toml": b"\xef\xbb\xbf",
    "utf16.toml": "[vehicle]\nbody_mass_kg = 1300\n".encode("utf-16"),
    "nul.toml": b"[vehicle]\nbody_mass_kg = 1300\x00\n",
    "date.toml": "[vehicle]\nbody_mass_kg = 1979-05-27\n",
    "array.toml": "[vehicle]\nbody_mass_kg = [1300]\n",
    "bool.toml": "[harvester]\ngear_ratio = true\n",
    "int-over-64-bits.toml": "[harvester]\ngear_ratio = 123456789012345678901234567890\n",
}


@pytest.mark.parametrize("name", sorted(FILES))
def test_cycle_file(tmp_path, name):
    check_case(CYCLE + [str(write_input(tmp_path, name, FILES[name]))])


@pytest.mark.parametrize("name", sorted(TOML))
@pytest.mark.parametrize("option", ["--vehicle", "--harvester"])
def test_parameter_file(tmp_path, name, option):
    check_case(["params", "--json", option, str(write_input(tmp_path, name, TOML[name]))])

"""Every fuzz case that once failed, replayed: the inputs are files in ``regressions/``.

``regressions/cases.json`` lists the cases: the command line (``{here}`` stands for the
``regressions`` folder, where the input files are), what was found, and for a bug not yet
fixed (in code another part of issue 9 owns) the reason of its strict xfail: when the bug
is fixed the xfail fails, and the entry loses its ``xfail``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fuzz_cli import check_case

HERE = Path(__file__).parent / "regressions"
CASES = json.loads((HERE / "cases.json").read_text(encoding="utf-8"))


def _param(case: dict):
    marks = [pytest.mark.xfail(strict=True, reason=case["xfail"])] if "xfail" in case else []
    return pytest.param(case, id=case["name"], marks=marks)


@pytest.mark.parametrize("case", [_param(case) for case in CASES])
def test_regression(case):
    argv = [arg.replace("{here}", str(HERE)) for arg in case["argv"]]
    check_case(argv)


def test_every_input_file_is_replayed():
    used = {Path(arg.replace("{here}/", "")).name for case in CASES for arg in case["argv"]
            if arg.startswith("{here}/")}
    files = {p.name for p in HERE.iterdir() if p.name != "cases.json"}
    assert files == used

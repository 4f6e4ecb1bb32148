"""docs/design.md and the README's design section state real numbers and runnable commands.

The optimum and the baseline the page prints are evaluated again at the stated parameters
(two expected-value evaluations of the full model; the optimizer is not rerun) and must agree
with every printed figure to its printed digits; the README's figures must be the page's.
Every ``regensus`` command shown must parse with the command line's own options, and its
``--vary``, ``--set``, ``--objective`` and ``--constraint`` values must be ones the tool
accepts, so a renamed option or figure of merit breaks this test rather than the page.
"""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

import regensus
from regensus.cli import cli

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "design.md"
README = ROOT / "README.md"

# The scenario of the page's question; the optimize command shown must be on it.
SCENARIO_ARGS = ("--model full", "--road-class C", "--speed 20")
# Programs the page may show beside regensus (reading its outputs, starting a cluster).
OTHER_PROGRAMS = {"jq", "grep", "python", "dask"}
TABLE_HEADER = re.compile(r"^\s*figure\s+best\s+baseline\s*$")
NUMBER = re.compile(r"-?(\d+)(?:\.(\d*))?(?:e([+-]?\d+))?")


def fenced_blocks(text: str) -> list[tuple[str, str, int]]:
    """``(language, body, offset)`` of every fenced block, indented ones (in lists) too."""
    pattern = re.compile(r"^([ \t]*)```(\w*)\n(.*?)^[ \t]*```[ \t]*$", flags=re.M | re.S)
    blocks = []
    for match in pattern.finditer(text):
        indent = len(match.group(1))
        body = "\n".join(line[indent:] if line[:indent].isspace() else line
                         for line in match.group(3).splitlines())
        blocks.append((match.group(2), body, match.start()))
    return blocks


def shown_commands(text: str) -> list[str]:
    """Every ``$ ...`` command line of the console blocks, continuation lines joined."""
    commands = []
    for language, body, _ in fenced_blocks(text):
        if language != "console":
            continue
        lines = body.splitlines()
        k = 0
        while k < len(lines):
            line = lines[k].strip()
            k += 1
            if not line.startswith("$ "):
                continue
            command = line[2:]
            while command.endswith("\\") and k < len(lines):
                command = command[:-1] + " " + lines[k].strip()
                k += 1
            commands.append(command)
    return commands


def argv_of(command: str) -> list[str]:
    """The words of one command without ``time`` and after the first pipe."""
    words = shlex.split(command)
    if words and words[0] == "time":
        words = words[1:]
    return words[:words.index("|")] if "|" in words else words


def optimum_block(text: str) -> tuple[str, dict, dict, dict]:
    """The optimize command, its printed figures (best and baseline, as printed text) and
    the best parameters of the ``json`` block that follows it."""
    blocks = fenced_blocks(text)
    for k, (language, body, _) in enumerate(blocks):
        lines = body.splitlines()
        header = [i for i, line in enumerate(lines) if TABLE_HEADER.match(line)]
        if language != "console" or not header or any(
                line.strip() == "..." for line in lines[header[0]:header[0] + 14]):
            continue
        best, baseline = {}, {}
        for line in lines[header[0] + 1:]:
            words = line.split()
            if len(words) != 3 or not NUMBER.fullmatch(words[1]):
                break
            best[words[0]], baseline[words[0]] = words[1], words[2]
        command = next(c for c in shown_commands(f"```console\n{body}\n```")
                       if "regensus optimize" in c)
        parameters = next(json.loads(b) for lang, b, _ in blocks[k + 1:] if lang == "json")
        return command, best, baseline, parameters
    raise AssertionError("docs/design.md shows no complete 'figure best baseline' table")


def agrees(value: float, printed: str) -> bool:
    """Whether `value` rounds to `printed` (to its last printed digit, with a rounding
    slack of 1e-9 of a unit there)."""
    match = NUMBER.fullmatch(printed)
    assert match, printed
    decimals = len(match.group(2) or "")
    unit = 10.0 ** (int(match.group(3) or 0) - decimals)
    return abs(value - float(printed)) <= 0.5 * unit * (1 + 1e-9)


@pytest.fixture(scope="module")
def doc() -> str:
    return DOC.read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def stated(doc):
    return optimum_block(doc)


@pytest.fixture(scope="module")
def evaluated(stated):
    """The 13 figures of the stated optimum and of the baseline, evaluated again."""
    _, _, _, parameters = stated
    scenario = regensus.Scenario("random", speed_m_per_s=20.0, road_class="C")
    design = regensus.ParameterSet().with_assignments(
        [f"{key}={value!r}" for key, value in parameters.items()])
    return (scenario.evaluate(design, "full"),
            scenario.evaluate(regensus.ParameterSet(), "full"), design)


def test_the_optimum_command_is_the_question(stated):
    command, best, _, parameters = stated
    for words in SCENARIO_ARGS:
        assert words in command
    assert "--objective max:harvested_power_w" in command
    for key in ("harvester.gear_ratio", "harvester.generator_constant_v_s_per_rad",
                "harvester.load_resistance_ohm", "vehicle.shock_damping_n_s_per_m"):
        assert f"--vary {key}=" in command and key in parameters
    from regensus.studies.design import FIGURE_NAMES

    assert list(best) == list(FIGURE_NAMES)  # every figure printed, in the tool's order


@pytest.mark.parametrize("column", ["best", "baseline"])
def test_printed_figures_are_what_the_model_gives(stated, evaluated, column):
    _, best, baseline, _ = stated
    printed = best if column == "best" else baseline
    figures = evaluated[0] if column == "best" else evaluated[1]
    wrong = {name: (text, figures[name]) for name, text in printed.items()
             if not agrees(figures[name], text)}
    assert not wrong, f"docs/design.md {column} column disagrees with the model: {wrong}"


def test_the_optimum_meets_its_constraints_and_harvests_far_more(evaluated):
    best, baseline, _ = evaluated
    for name in ("weighted_acceleration_rms_m_per_s2", "tyre_load_ratio_max"):
        assert best[name] <= baseline[name] * (1 + 1e-9), name
    # The page's point: the generator does the damping, so the harvest grows a hundredfold
    # while the road puts in the same power.
    assert best["harvested_power_w"] > 100 * baseline["harvested_power_w"]
    assert best["road_input_power_w"] == pytest.approx(baseline["road_input_power_w"], rel=1e-2)


def test_stated_electrical_damping_is_the_circuit_s(doc, evaluated):
    """kappa = k_e i / r and kappa^2 / (R + R_e), as the page's table states them."""
    h = evaluated[2].harvester
    kappa = h.generator_constant_v_s_per_rad * h.gear_ratio / h.equivalent_radius_m
    damping = kappa ** 2 / (h.coil_resistance_ohm + h.load_resistance_ohm)
    row = re.search(r"^\| kappa = k_e i / r \| [\d.]+ V s/m \| ([\d.]+) V s/m \|", doc, re.M)
    assert row and agrees(kappa, row.group(1))
    row = re.search(r"^\| electrical damping .*?\| [\d.]+ N s/m \| ([\d.]+) N s/m \|", doc, re.M)
    assert row and agrees(damping, row.group(1))


def test_readme_states_the_page_s_optimum(stated):
    _, best, baseline, parameters = stated
    section = README.read_text(encoding="utf-8").split("## Design exploration", 1)
    assert len(section) == 2, "README.md has no '## Design exploration' section"
    text = section[1].split("\n## ", 1)[0]
    assert "docs/design.md" in text
    rows = re.findall(r"^\| `(\w+)` \| ([-\d.e+]+) \| ([-\d.e+]+) \|", text, re.M)
    assert len(rows) >= 3
    for name, base_text, best_text in rows:
        assert (base_text, best_text) == (baseline[name], best[name]), name
    for key, value in parameters.items():
        assert f"`{key}`" in text and f"{value:.6g}" in text, key


def test_every_command_shown_parses(doc):
    from regensus.studies.objectives import Constraint, Objective
    from regensus.studies.variation import Variation

    commands = [argv_of(c) for c in shown_commands(doc)]
    ours = [argv for argv in commands if argv[0] == "regensus"]
    assert len(ours) >= 12, "the page's commands were not found"
    assert {argv[0] for argv in commands} <= {"regensus"} | OTHER_PROGRAMS
    for argv in ours:
        name, args = argv[1], argv[2:]
        command = cli.commands.get(name)
        assert command is not None, f"regensus {name}: no such command"
        ctx = command.make_context(name, list(args))  # unknown options, bad types: raise
        params = ctx.params
        regensus.ParameterSet().with_assignments(list(params.get("assignments", ())))
        for text in params.get("objectives", ()):
            Objective.from_text(text)
        for text in params.get("constraints", ()):
            Constraint.from_text(text)
        for text in params.get("variations", ()):
            if name == "sweep":
                Variation.from_text(text)
                continue
            match = re.fullmatch(r"([\w.]+)=([^:]+):([^:]+)(:log)?", text)
            assert match, f"optimize --vary {text}: not LOW:HIGH[:log]"
            key, low, high = match.group(1), float(match.group(2)), float(match.group(3))
            assert low < high, text
            regensus.ParameterSet().with_assignments([f"{key}={low!r}"])
            regensus.ParameterSet().with_assignments([f"{key}={high!r}"])


@pytest.mark.parametrize("page", [DOC, README], ids=["design.md", "README.md"])
def test_design_images_exist_and_stay_small(page):
    text = page.read_text(encoding="utf-8")
    images = re.findall(r"!\[[^\]]*\]\(([^)]*design_[^)]*\.png)\)", text)
    assert images or page == README and "## Design exploration" not in text
    for link in images:
        path = (page.parent / link).resolve()
        assert path.is_file(), link
        assert path.stat().st_size < 160_000, f"{link}: {path.stat().st_size} bytes"

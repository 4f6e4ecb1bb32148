"""The shape of the code: layers import one way, no private names cross modules, small units.

The layers, top to bottom, are listed in docs/architecture.md; a module may import from its
own layer and the layers above it, never from one below. These checks read the source with
:mod:`ast`, so they see every import, including those inside functions.
"""

from __future__ import annotations

import ast
import io
import tokenize
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "regensus"

#: Layer of each top-level module or package, top (0) to bottom.
LAYERS = {
    "errors": 0, "checks": 0, "limits": 0, "atomic": 0, "input_files": 0, "parameter_input": 0, "parameters": 0,
    "model": 1,
    "excitation": 2,
    "solvers": 3,
    "studies": 4,
    "output": 5,
    "cli": 6,
}

MAX_FUNCTION_LINES = 80
MAX_MODULE_LINES = 600
#: A docstring that says why a function is longer than the limit contains this phrase.
LONG_FUNCTION_REASON = "Long because"


def _modules():
    return sorted(p for p in SRC.rglob("*.py"))


def _dotted(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _layer(dotted: str) -> int | None:
    parts = dotted.split(".")
    if parts[0] != "regensus" or len(parts) == 1:
        return None
    return LAYERS.get(parts[1])  # None for a package attribute such as __version__


def _imports(path: Path):
    """(imported module, names, line) for every import of a regensus module in `path`."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = _dotted(path) if path.name == "__init__.py" else _dotted(path).rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if module.startswith("regensus"):
                yield module, [a.name for a in node.names], node.lineno
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("regensus"):
                    yield alias.name, [], node.lineno


MODULES = _modules()
IDS = [str(p.relative_to(SRC)) for p in MODULES]


def test_every_top_level_module_has_a_layer():
    names = {p.relative_to(SRC).parts[0].removesuffix(".py") for p in MODULES}
    names.discard("__init__")
    assert names <= set(LAYERS), names - set(LAYERS)


@pytest.mark.parametrize("path", MODULES, ids=IDS)
def test_imports_flow_one_way(path):
    own = _layer(_dotted(path))
    if own is None:
        return  # the package's __init__ re-exports the public API from every layer, lazily
    wrong = []
    for module, names, line in _imports(path):
        targets = [module] if module != "regensus" else [f"regensus.{n}" for n in names]
        for target in targets:
            layer = _layer(target)
            if layer is not None and layer > own:
                wrong.append(f"line {line}: imports {target} (a lower layer)")
    assert not wrong, "\n".join(wrong)


@pytest.mark.parametrize("path", MODULES, ids=IDS)
def test_no_private_name_crosses_modules(path):
    wrong = []
    for module, names, line in _imports(path):
        for name in names:
            if name.startswith("_") and not name.startswith("__"):
                wrong.append(f"line {line}: from {module} import {name}")
    assert not wrong, "\n".join(wrong)


def _code_lines(source: str) -> int:
    """Lines holding code: no blank lines, comments or docstrings."""
    lines = set()
    previous = None
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
                        tokenize.DEDENT, tokenize.ENDMARKER):
            continue
        is_docstring = tok.type == tokenize.STRING and (
            previous is None or previous.type in (tokenize.INDENT, tokenize.NEWLINE, tokenize.DEDENT)
            or (previous.type == tokenize.OP and previous.string == ":"))
        if not is_docstring:
            lines.update(range(tok.start[0], tok.end[0] + 1))
        previous = tok
    return len(lines)


@pytest.mark.parametrize("path", MODULES, ids=IDS)
def test_functions_are_short(path):
    source = path.read_text(encoding="utf-8")
    tree = ast.parse(source)
    lines = source.splitlines(keepends=True)
    long = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            body = "".join(lines[node.lineno - 1: node.end_lineno])
            # Re-indent so the function parses on its own.
            first = lines[node.lineno - 1]
            indent = len(first) - len(first.lstrip())
            body = "".join(line[indent:] if len(line) > indent else line.lstrip(" ") for line in
                           lines[node.lineno - 1: node.end_lineno])
            n = _code_lines(body)
            doc = ast.get_docstring(node) or ""
            if n > MAX_FUNCTION_LINES and LONG_FUNCTION_REASON not in doc:
                long.append(f"{node.name} (line {node.lineno}): {n} lines of code")
    assert not long, "\n".join(long)


@pytest.mark.parametrize("path", MODULES, ids=IDS)
def test_modules_are_small(path):
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_MODULE_LINES, f"{n} lines"

"""The public API: what ``import regensus`` gives, and that every argument is documented.

As python-control's docstring test does, every public function and method reachable from
``regensus.__all__`` and from each module's ``__all__`` must name each of its arguments in
the numpydoc ``Parameters`` section of its docstring (or of its class, for constructors).
Methods a class inherits from a regensus base class count as its own.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import regensus

ROOT = Path(__file__).resolve().parents[1]

#: The names issue 8 asks ``import regensus`` to expose.
REQUIRED = (
    "ParameterSet", "load_parameters", "build_model", "modal_analysis", "power_transmissibility",
    "calibrate_peak", "expected_power", "TimeDomainSimulator", "generate_road", "RoadSpectrum",
    "load_cycle", "sine_speed_study", "road_study", "cycle_study", "reproduce",
)


def test_required_names_are_exported_and_resolve():
    for name in REQUIRED:
        assert name in regensus.__all__, name
        assert getattr(regensus, name) is not None
    assert set(dir(regensus)) >= set(regensus.__all__)


def test_every_export_resolves_to_the_object_of_its_module():
    for name in regensus.__all__:
        value = getattr(regensus, name)
        module = getattr(value, "__module__", None)
        if inspect.isclass(value) or inspect.isfunction(value):
            assert module is not None and module.startswith("regensus."), (name, module)
            assert getattr(importlib.import_module(module), name) is value


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        regensus.no_such_name  # noqa: B018


def test_import_is_cheap():
    """``import regensus`` (and so the CLI's start) loads no plotting or solver modules."""
    code = ("import sys, regensus; "
            "print(' '.join(m for m in ('matplotlib', 'scipy', 'regensus.solvers') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_readme_python_example_uses_only_the_public_api_and_runs():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no Python example"
    for block in blocks:
        for line in block.splitlines():
            if re.match(r"\s*(from|import)\s+regensus", line):
                assert re.match(r"\s*(import regensus\s*$|from regensus import )", line), line
        exec(compile(block, "README.md", "exec"), {})  # noqa: S102 - the user's first run


# --------------------------------------------------------------------- argument documentation


def _public_modules():
    names = []
    for info in pkgutil.walk_packages(regensus.__path__, prefix="regensus."):
        if ".cli" in info.name:
            continue  # click commands document their options in --help and docs/cli.md
        names.append(info.name)
    return sorted(names)


def _documented_names(doc) -> set[str]:
    names = set()
    for section in ("Parameters", "Other Parameters"):
        for param in doc[section]:
            for name in param.name.split(","):
                names.add(name.strip().lstrip("*"))
    return names


def _arguments(func) -> list[str]:
    try:
        signature = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    return [p.name for p in signature.parameters.values() if p.name not in ("self", "cls")]


def _callables():
    """(qualified name, function, docstring parser) for every public function and method."""
    seen = set()
    for module_name in _public_modules():
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if id(obj) in seen or getattr(obj, "__module__", module_name) != module_name:
                continue
            seen.add(id(obj))
            if inspect.isfunction(obj):
                yield f"{module_name}.{name}", obj, FunctionDoc(obj)
            elif inspect.isclass(obj):
                yield from _class_callables(f"{module_name}.{name}", obj)


def _class_callables(qualname, cls):
    """Public methods of `cls`, its own and those it inherits from regensus classes."""
    if not (dataclasses.is_dataclass(cls) or issubclass(cls, Exception) or _is_protocol(cls)):
        init = cls.__dict__.get("__init__")
        if init is not None:
            yield f"{qualname}.__init__", init, ClassDoc(cls)
    seen = set()
    for klass in cls.__mro__:
        if not klass.__module__.startswith("regensus") or _is_protocol(klass):
            continue  # object, Exception, Protocol, Generic and other outside bases
        for attr, member in klass.__dict__.items():
            if attr.startswith("_") or attr in seen:
                continue
            seen.add(attr)  # the class nearest in the MRO defines what `cls.attr` is
            func = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
            if inspect.isfunction(func) and _arguments(func):
                yield f"{qualname}.{attr}", func, FunctionDoc(func)


def _is_protocol(cls) -> bool:
    return bool(getattr(cls, "_is_protocol", False))


def _undocumented():
    """``name: arguments`` for each public callable with arguments its docstring omits.

    Constructors are checked against their class docstring (see :func:`_class_callables`).
    """
    missing = []
    for qualname, func, doc in _callables():
        documented = _documented_names(doc)
        absent = [a for a in _arguments(func) if a not in documented]
        if absent:
            missing.append(f"{qualname}: {', '.join(absent)}")
    return missing


def test_every_public_argument_is_documented():
    missing = _undocumented()
    assert not missing, "arguments missing from the numpydoc Parameters section:\n" + "\n".join(missing)


def test_inherited_methods_are_checked():
    """Methods from a base class (here :class:`~regensus.parameter_input.ParameterSection`)
    are checked under the class a user calls them on; object's and Exception's are not."""
    names = {qualname for qualname, _, _ in _callables()}
    assert {"regensus.parameters.VehicleParameters.with_values",
            "regensus.parameters.HarvesterParameters.from_dict"} <= names
    assert not [n for n in names if n.endswith((".with_traceback", ".add_note"))]


def test_dataclass_fields_are_documented():
    """Frozen dataclasses (parameters, specs, results) document every field they take."""
    missing = []
    for module_name in _public_modules():
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isclass(obj) and dataclasses.is_dataclass(obj)):
                continue
            if obj.__module__ != module_name:
                continue
            doc = ClassDoc(obj)
            documented = _documented_names(doc) | {a.name for a in doc["Attributes"]}
            for part in list(documented):
                documented |= {p.strip() for p in part.split(",")}
            fields = [f.name for f in dataclasses.fields(obj) if f.init and not f.name.startswith("_")]
            absent = [f for f in fields if f not in documented]
            if absent:
                missing.append(f"{module_name}.{name}: {', '.join(absent)}")
    assert not missing, "dataclass fields missing from the docstring:\n" + "\n".join(missing)

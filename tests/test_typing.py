"""The package's typing: the committed stub of the compiled module matches the built module, the
``py.typed`` marker is installed, the public signatures are annotated, the constructors stated
for the type checker are the dataclasses', and the user's snippet that mypy checks runs.

The stub python/gpiftc/_core.pyi is generated from the built module; after a change to bindings/,
reinstall the package and regenerate it from the repository root with

    pybind11-stubgen gpiftc._core -o python

(pybind11-stubgen is a development tool, installed on its own: ``pip install pybind11-stubgen``).
"""

from __future__ import annotations

import ast
import inspect
import pathlib

import pytest

import gpiftc
from gpiftc import _core

STUB = pathlib.Path(__file__).resolve().parents[1] / "python" / "gpiftc" / "_core.pyi"


def _public(names):
    return {n for n in names if not n.startswith("_")}


def _defined(body):
    """The names a module or class body of the stub defines (imports aside)."""
    out = set()
    for node in body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            out.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.add(node.target.id)
        elif isinstance(node, ast.Assign):
            out.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return _public(out)


def _stub():
    return ast.parse(STUB.read_text(encoding="utf-8"), filename=str(STUB))


def _stub_classes():
    return {node.name: node for node in _stub().body if isinstance(node, ast.ClassDef)}


def _runtime_members(cls):
    """The public names a bound class defines itself (inherited ones are its bases' business)."""
    return _public(vars(cls))


def test_stub_names_equal_the_built_module():
    stub, built = _defined(_stub().body), _public(vars(_core))
    assert stub - built == set(), "names in _core.pyi the built module lacks: regenerate the stub"
    assert built - stub == set(), "names of the built module missing from _core.pyi: regenerate the stub"


@pytest.mark.parametrize("name", sorted(n for n, v in vars(_core).items() if isinstance(v, type) and n[0] != "_"))
def test_stub_class_members_equal_the_built_class(name):
    classes = _stub_classes()
    assert name in classes, f"class {name} is missing from _core.pyi: regenerate the stub"
    stub, built = _defined(classes[name].body), _runtime_members(getattr(_core, name))
    assert stub - built == set(), f"{name}: members in _core.pyi the built class lacks: regenerate the stub"
    assert built - stub == set(), f"{name}: members of the built class missing from _core.pyi: regenerate the stub"


def test_the_stub_and_the_marker_are_installed_in_the_package():
    package = pathlib.Path(gpiftc.__file__).parent
    assert (package / "py.typed").is_file()
    assert (package / "_core.pyi").read_bytes() == STUB.read_bytes()


@pytest.mark.parametrize(
    "function",
    [
        gpiftc.simulate,
        gpiftc.nominal_trajectory,
        gpiftc.tolerance_limit,
        gpiftc.search.fault_family,
        gpiftc.sweep.sweep,
        gpiftc.sweep.tolerance_limit_per_point,
        gpiftc.sweep.tolerated_magnitudes,
        gpiftc.sweep.load,
        gpiftc.Scenario.from_dict,
        gpiftc.Scenario.reference,
        gpiftc.Controller.__init__,
        gpiftc.Controller.step,
        gpiftc.Controller.reset,
        gpiftc.Result.plot,
        gpiftc.tune,
        gpiftc.TuneResult.plot,
        gpiftc.TuneResult.raise_if_infeasible,
        gpiftc.SearchSpace.logspace,
    ],
    ids=lambda f: f.__qualname__,
)
def test_public_signatures_are_annotated(function):
    sig = inspect.signature(function)
    missing = [p.name for p in sig.parameters.values() if p.name not in ("self", "cls") and p.annotation is p.empty]
    assert missing == []
    assert sig.return_annotation is not sig.empty


@pytest.mark.parametrize(
    "cls, field, choices",
    [
        (gpiftc.Scenario, "integrator", ("rk4", "semi_implicit_euler")),
        (gpiftc.Ftc, "injection", ("reference", "torque")),
        (gpiftc.Ftc, "observer_input", ("ftc_output", "applied_torque")),
        (gpiftc.Ftc, "discretization", ("zoh", "euler")),
        (gpiftc.Ftc, "detection", ("zhat1", "fault_estimate")),
        (gpiftc.GpiController, "observer_input", ("commanded", "applied")),
        (gpiftc.ActuatorFault, "shape", ("step", "ramp", "sinusoid")),
    ],
)
def test_the_string_choices_are_typed_as_the_values_the_field_accepts(cls, field, choices):
    """The Literal of a field lists exactly the strings its check accepts (and no other)."""
    import typing

    hint = typing.get_type_hints(cls)[field]  # in the namespace of the module that defines cls
    if typing.get_origin(hint) is typing.Union:  # Optional[Literal[...]]: None is the nominal's or plant's default
        hint, none = typing.get_args(hint)
        assert none is type(None)
    assert typing.get_origin(hint) is typing.Literal
    assert set(typing.get_args(hint)) == set(choices)
    for choice in choices:
        cls(**{field: choice})
    with pytest.raises(ValueError, match=field):
        cls(**{field: "not-a-choice"})


def _checker_inits():
    """{(module, class name): the parameters of the __init__ that the modules of gpiftc.config state
    under TYPE_CHECKING}."""
    import importlib

    import gpiftc.config

    out = {}
    for path in sorted(pathlib.Path(gpiftc.config.__file__).parent.glob("*.py")):
        module = importlib.import_module(f"gpiftc.config.{path.stem}" if path.stem != "__init__" else "gpiftc.config")
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for cls in (node for node in tree.body if isinstance(node, ast.ClassDef)):
            for block in cls.body:
                if isinstance(block, ast.If) and isinstance(block.test, ast.Name) and block.test.id == "TYPE_CHECKING":
                    for f in block.body:
                        if isinstance(f, ast.FunctionDef) and f.name == "__init__":
                            args = f.args.args[1:]
                            first_default = len(args) - len(f.args.defaults)
                            out[module, cls.name] = [(a.arg, i >= first_default) for i, a in enumerate(args)]
    return out


def test_the_checkers_constructors_are_the_dataclasses():
    """Each __init__ stated for the type checker (the input types of a normalised field) has the
    dataclass constructor's parameters: the same names in the same order, the same ones optional."""
    import dataclasses

    inits = _checker_inits()
    assert {"Ftc", "Scenario", "Sinusoid", "Limits", "Urdf", "ObserverDesign"} <= {name for _, name in inits}
    for (module, name), params in inits.items():
        fields = [f for f in dataclasses.fields(getattr(module, name)) if f.init]
        missing = dataclasses.MISSING
        expected = [(f.name, f.default is not missing or f.default_factory is not missing) for f in fields]
        assert params == expected, name


def test_the_type_checked_snippet_runs():
    """tests/typing_snippet.py (a user's code, type-checked by mypy in .ci/lint) runs, and its
    fields hold what their types say."""
    import importlib.util

    path = pathlib.Path(__file__).with_name("typing_snippet.py")
    spec = importlib.util.spec_from_file_location("typing_snippet", path)
    snippet = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(snippet)
    sc = snippet.arm_scenario()
    assert snippet.stored(sc) == ((150.0, 15.0, 0.5), (150.0, 15.0), 2)
    assert sc.ftc.threshold == (7.5, 0.75) and sc.nominal.kp == (100.0, 100.0) and sc.q0 == (0.0,)
    assert snippet.paper().ftc.observer.lambdas == ((20.0, 150.0, 500.0, 625.0),)

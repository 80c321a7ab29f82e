"""gpiftc.config is a package of one module per concern; every name it exported as a single module
(and the private ones other modules, tests and docs name) still imports from gpiftc.config, as
the object its own module defines; a pickle that names the single module's classes still loads;
each module imports only the modules above it in the layering."""

import ast
import dataclasses
import importlib
import pathlib
import pickle
import typing

import pytest

import gpiftc
import gpiftc.config as config

# The modules, in their layering: each imports (at run time) only modules before it.
LAYERS = ["_checks", "trajectories", "plants", "observer", "controllers", "ftc", "faults", "limits", "scenario"]

_NAMES = {
    "_checks": "Number VectorLike Vector Integrator NominalIntegrator Discretization NominalObserverInput "
    "Injection Detection FtcObserverInput FaultShape _FrozenMap _bool _default _fill _finite _integer "
    "_is_number _positive _string",
    "trajectories": "Reference Sinusoid RestToRest Constant TRAJECTORIES _reference_range",
    "plants": "PlantDefaults Pendulum PlanarArm Urdf PLANTS DETECTION_SHARE DETECTION_FALLBACK_NM parameter_names "
    "_plant_config",
    "observer": "ObserverDesign ObserverLike _observer",
    "controllers": "PdPlus GpiController ComputedTorque PythonController NOMINALS Nominal",
    "ftc": "Ftc",
    "faults": "ActuatorFault SensorFault ParameterFault Disturbance",
    "limits": "Limits Plausibility",
    "scenario": "Scenario MAX_STEPS",
}
# name → the module that defines it
HOME = {name: f"gpiftc.config.{module}" for module, names in _NAMES.items() for name in names.split()}


@pytest.mark.parametrize("name", sorted(HOME))
def test_every_name_still_imports_from_gpiftc_config(name):
    assert getattr(config, name) is getattr(importlib.import_module(HOME[name]), name)


def test_the_public_names_are_the_single_modules():
    assert set(config.__all__) == {n for n in HOME if not n.startswith("_")}
    assert all(hasattr(config, name) for name in config.__all__)
    assert {n for n in gpiftc.__all__ if hasattr(config, n)} <= set(config.__all__)
    for name in gpiftc.__all__:
        if name in config.__all__:
            assert getattr(gpiftc, name) is getattr(config, name)


def _classes():
    """Every class the package's modules define."""
    for module in LAYERS:
        mod = importlib.import_module(f"gpiftc.config.{module}")
        yield from (v for v in vars(mod).values() if isinstance(v, type) and v.__module__ == mod.__name__)


def test_a_pickle_naming_the_single_modules_classes_loads(monkeypatch):
    """A pickle written by the single module (Scenario in a sweep's executor, a stored config)
    names each class as gpiftc.config.<name>; it loads as the same objects."""
    objects = [
        gpiftc.Scenario(),
        gpiftc.Scenario(
            plant=gpiftc.PlanarArm(),
            nominal=gpiftc.GpiController(observer=gpiftc.ObserverDesign.bandwidth(50.0)),
            trajectory=gpiftc.RestToRest(start=0.1),
            actuator_fault=gpiftc.ActuatorFault(magnitude=(1.0, 2.0)),
            sensor_fault=gpiftc.SensorFault(bias=0.1),
            parameter_fault=gpiftc.ParameterFault(name="m2", delta=1.0),
        ),
        gpiftc.Scenario(nominal=gpiftc.ComputedTorque(), trajectory=gpiftc.Constant(0.3), ftc=None),
        config._FrozenMap([("a", 1.0)]),  # a Urdf's locked and parameters fields
        config.Pendulum.defaults(),
    ]
    with monkeypatch.context() as m:
        for cls in _classes():
            m.setattr(cls, "__module__", "gpiftc.config")
        data = pickle.dumps(objects)
    assert b"gpiftc.config" in data and b"gpiftc.config." not in data  # the single module's paths only
    loaded = pickle.loads(data)
    assert loaded == objects
    assert [type(x) for x in loaded] == [type(x) for x in objects]
    assert all(type(x).__module__.startswith("gpiftc.config.") for x in loaded)


def _runtime_imports(tree):
    """The package modules a module's top level imports outside ``if TYPE_CHECKING``."""
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            yield node.module.split(".")[0]


@pytest.mark.parametrize("module", LAYERS)
def test_each_module_imports_only_the_layers_above_it(module):
    path = pathlib.Path(config.__file__).with_name(f"{module}.py")
    imported = set(_runtime_imports(ast.parse(path.read_text(encoding="utf-8"))))
    assert imported <= set(LAYERS[: LAYERS.index(module)]), imported


def test_the_layering_covers_every_module():
    stems = {p.stem for p in pathlib.Path(config.__file__).parent.glob("*.py")} - {"__init__"}
    assert stems == set(LAYERS)


@pytest.mark.parametrize("cls", [c for c in _classes() if dataclasses.is_dataclass(c)], ids=lambda c: c.__name__)
def test_every_dataclass_field_type_resolves(cls):
    """typing.get_type_hints resolves each field's annotation in its module."""
    hints = typing.get_type_hints(cls)
    assert {f.name for f in dataclasses.fields(cls)} <= set(hints)

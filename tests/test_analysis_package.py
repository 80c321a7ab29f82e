"""gpiftc.analysis is a package of one module per concern; every public name its modules define
imports from gpiftc.analysis, as the object its own module defines."""

import importlib
import pkgutil
import types

import pytest

import gpiftc.analysis as analysis

MODULES = [f"gpiftc.analysis.{m.name}" for m in pkgutil.iter_modules(analysis.__path__)]


def _defined_in(module):
    """The public functions, classes and upper-case constants a module defines (not imports)."""
    mod = importlib.import_module(module)
    for name, obj in vars(mod).items():
        if name.startswith("_") or isinstance(obj, types.ModuleType):
            continue
        if isinstance(obj, (type, types.FunctionType)) and obj.__module__ == module:
            yield name, obj
        elif name.isupper() and not isinstance(obj, (type, types.FunctionType)):
            yield name, obj


@pytest.mark.parametrize("module", MODULES)
def test_every_public_name_of_a_module_imports_from_the_package(module):
    defined = dict(_defined_in(module))
    assert defined, f"{module} defines no public name"
    for name, obj in defined.items():
        assert name in analysis.__all__, f"{module}.{name} is not re-exported"
        assert getattr(analysis, name) is obj


def test_every_exported_name_resolves():
    assert len(set(analysis.__all__)) == len(analysis.__all__)
    for name in analysis.__all__:
        assert hasattr(analysis, name), name


def test_the_scenario_warnings_are_gpiftcs():
    import gpiftc

    for name in ("LoopInstabilityWarning", "SampledInstabilityWarning", "UnstableReadingWarning"):
        assert getattr(gpiftc, name) is getattr(analysis, name)

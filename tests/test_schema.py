"""The run configuration is stated once, in C++ (gpiftc/run_config.hpp), and bound one-to-one:
the Python defaults are the kernel's, the summary's fields are the kernel's, and the batch's
nominal-sharing key covers every field of NominalConfig."""

import dataclasses

import numpy as np
import pytest

import gpiftc
from gpiftc import _core
from gpiftc.simulate import Summary


def _leaves(config, prefix=""):
    """(path, value) of every leaf field of a bound configuration struct."""
    for name in type(config).fields:
        value = getattr(config, name)
        if hasattr(type(value), "fields"):
            yield from _leaves(value, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", value


def _set(config, path, value):
    *heads, last = path.split(".")
    for h in heads:
        config = getattr(config, h)
    setattr(config, last, value)


def _perturbed(value):
    """A different value of the same type that still makes a valid run."""
    if hasattr(type(value), "__members__"):
        members = list(type(value).__members__.values())
        return members[(members.index(value) + 1) % len(members)]
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value - 1
    if isinstance(value, float):
        return value * 0.5
    if isinstance(value, str):
        return value + "/other.urdf"
    if isinstance(value, list) and value and isinstance(value[0], str):
        return value + ["other"]
    if isinstance(value, list) and value and isinstance(value[0], list):
        return [[c * 1.01 for c in ch] for ch in value]
    if isinstance(value, list):
        return [v * 0.9 + 0.01 for v in value]
    if isinstance(value, _core.CallbackConfig):  # another controller's functions (their addresses key it)
        return _core.python_controller(lambda *args: np.zeros(1), None, None)
    raise AssertionError(f"no perturbation for {value!r}")


BASE = gpiftc.Scenario(duration=0.02, nominal=gpiftc.GpiController())


def _nominal_leaves():
    spec = BASE.to_spec()
    return [(p, v) for p, v in _leaves(spec.nominal) if p != "model.kind"]  # a kind change is a new dof


@pytest.mark.parametrize("path,value", _nominal_leaves(), ids=[p for p, _ in _nominal_leaves()])
def test_every_nominal_field_is_part_of_the_sharing_key(path, value):
    ref = BASE.reference()
    same = [BASE.to_spec(), BASE.to_spec()]
    assert _core.simulate_batch(same, [ref])["shared_nominals"] == 1
    other = BASE.to_spec()
    new = _perturbed(value)
    if path == "steps":
        new = value - 1
    if value == []:  # an empty list: one entry of the field's own type
        new = ["joint"] if path in ("model.urdf.joints", "model.urdf.locked_joints") else [0.5]
    _set(other, "nominal." + path, new)
    out = _core.simulate_batch([BASE.to_spec(), other], [ref], threads=1)
    assert out["shared_nominals"] == 0, f"runs differing in nominal.{path} shared one nominal trajectory"


def test_fields_outside_the_nominal_loop_do_not_split_the_sharing():
    ref = BASE.reference()
    specs = [BASE.to_spec() for _ in range(3)]
    specs[1].ftc.zeta = [5.0]
    specs[2].plant.actuator_fault.magnitude = [1.0]
    specs[2].plant.actuator_fault.shape = _core.FaultShape.step
    out = _core.simulate_batch(specs, [ref], threads=2)
    assert out["shared_nominals"] == 1
    single = [_core.simulate(s, *ref)["summary"]["max_error_deg"] for s in specs]
    assert list(out["summary"]["max_error_deg"]) == single


def test_python_defaults_are_the_kernels():
    assert gpiftc.PdPlus().kp == tuple(_core.PdPlusConfig().kp)
    assert gpiftc.PdPlus().kv == tuple(_core.PdPlusConfig().kv)
    ftc, kernel = gpiftc.Scenario().ftc, _core.FtcConfig()  # the paper's case: the Ftc's None fields filled
    for name in ("zeta", "omega_n", "threshold"):
        assert getattr(ftc, name) == tuple(getattr(kernel, name)), name
    for name in ("discretization", "injection", "detection"):
        assert getattr(ftc, name) == getattr(kernel, name).name, name
    assert ftc.observer.lambdas == tuple(tuple(ch) for ch in kernel.lambdas)
    assert kernel.observer_input == _core.ObserverInput.law_output and ftc.observer_input == "ftc_output"
    for name in ("prefilter_order", "prefilter_cutoff", "prefilter_damping"):
        assert getattr(ftc, name) == getattr(kernel, name), name
    assert ftc.observer.lambdas == tuple(tuple(c) for c in kernel.lambdas)  # the paper's (2, 10, 10)
    gpi = gpiftc.GpiController()
    assert _core.GpiConfig().observer_input == _core.ObserverInput.law_output and gpi.observer_input == "commanded"
    assert gpi.observer.lambdas == tuple(tuple(c) for c in _core.GpiConfig().lambdas)
    p = gpiftc.Plausibility()
    assert p.max_error == tuple(_core.PlausibilityConfig().max_error)


def test_the_summary_fields_are_the_kernels():
    assert {f.name for f in dataclasses.fields(Summary)} == set(_core.SUMMARY_FIELDS)


def test_to_spec_copies_every_field_of_a_scenario():
    sc = gpiftc.Scenario(
        duration=0.5,
        ftc=gpiftc.Ftc(zeta=3.0, injection="reference", prefilter_order=2),
        actuator_fault=gpiftc.ActuatorFault(magnitude=1.5, onset=0.2, shape="ramp"),
        sensor_fault=gpiftc.SensorFault(bias=0.01, onset=0.3),
        parameter_fault=gpiftc.ParameterFault(name="m", delta=0.1, onset=0.1),
        noise_std=1e-5,
        seed=7,
        integrator="semi_implicit_euler",
    )
    c = sc.to_spec()
    assert c.ftc.zeta == [3.0] and c.ftc.prefilter_order == 2 and c.ftc.enabled
    assert c.plant.actuator_fault.shape == _core.FaultShape.ramp and c.plant.actuator_fault.magnitude == [1.5]
    assert c.plant.sensor_fault.bias == [0.01] and c.plant.sensor_fault.onset == 0.3
    assert (c.plant.parameter_fault.name, c.plant.parameter_fault.delta) == ("m", 0.1)
    assert c.plant.noise_std == [1e-5] and c.plant.seed == 7
    assert c.nominal.integrator == _core.Integrator.semi_implicit_euler
    assert c.nominal.steps == sc.steps and c.nominal.model.parameters == sc.design_model.values()
    assert not gpiftc.Scenario(ftc=None).to_spec().ftc.enabled


@pytest.mark.parametrize(
    "path,bad",
    [
        ("nominal.dt", "0.1"),
        ("nominal.controller.kind", "gpi"),
        ("nominal.q0", "a"),
        ("ftc.enabled", 1.5),
        ("record.decimation", 0.5),
    ],
)
def test_the_bound_structs_refuse_a_wrong_type(path, bad):
    c = _core.RunConfig()
    with pytest.raises(TypeError):
        _set(c, path, bad)


def test_kernel_conversions_name_the_field():
    ref = BASE.reference()
    c = BASE.to_spec()
    c.ftc.threshold = [1.0, 2.0]
    with pytest.raises(ValueError, match="ftc.threshold must have 1 entry, got 2"):
        _core.simulate(c, *ref)
    c = BASE.to_spec()
    c.plant.parameter_fault.name = "mass"
    with pytest.raises(ValueError, match="parameter_fault.name: the model has no parameter 'mass'"):
        _core.simulate(c, *ref)
    c = BASE.to_spec()
    c.nominal.controller.gpi.lambdas = [[1.0, 2.0]]
    with pytest.raises(ValueError, match="nominal.lambdas: observer order p must be in 1..6, got 0"):
        _core.simulate(c, *ref)
    np.testing.assert_equal(_core.simulate(BASE.to_spec(), *ref)["summary"]["bounded"], True)


@pytest.mark.parametrize("plant", [gpiftc.Pendulum(), gpiftc.PlanarArm()], ids=["pendulum", "planar_arm"])
def test_plant_defaults_are_the_kernel_models(plant):
    kind = _core.PlantKind.__members__[plant.kind]
    assert plant.values() == list(_core.parameter_defaults(kind))
    assert [f.name for f in dataclasses.fields(plant)] == list(_core.parameter_names(kind))


def test_the_default_observer_is_the_kernels_paper_design():
    assert gpiftc.ObserverDesign().lambdas == gpiftc.ObserverDesign.paper().lambdas
    assert gpiftc.ObserverDesign().lambdas == (tuple(_core.paper_observer_coefficients(2.0, 10.0, 10.0)),)


def test_the_batch_shares_one_ftc_discretization_and_stays_bit_identical():
    ref = BASE.reference()
    specs = [BASE.to_spec() for _ in range(3)]
    specs[2].ftc.lambdas = [[40.0, 600.0, 4000.0, 1e4]]  # another design: its own discretization
    shared = _core.simulate_batch(specs, [ref], threads=2)
    assert shared["shared_discretizations"] == 1
    single = [_core.simulate(s, *ref)["summary"] for s in specs]
    for k in ("max_error_deg", "max_tau_commanded", "max_nominal_error_deg"):
        assert list(shared["summary"][k]) == [s[k] for s in single], k


def test_the_sweep_columns_are_the_kernels_scalar_summary_fields():
    from gpiftc.sweep.runner import _SUMMARY_FIELDS

    from gpiftc.simulate import simulate_batch

    batch = simulate_batch([gpiftc.Scenario(duration=0.01)])
    scalar = [n for n in _core.SUMMARY_FIELDS if np.ndim(batch[n]) == 1]  # one value per run
    added = {"error_limit_deg", "error_margin_deg", "torque_limit", "torque_margin"}
    assert [n for n, _ in _SUMMARY_FIELDS if n not in added] == scalar
    assert set(_core.SUMMARY_DTYPES) == set(scalar)
    for name in scalar:  # the bound dtype is the batch's own (first_violation: its code)
        assert np.dtype(_core.SUMMARY_DTYPES[name]).kind == np.asarray(batch[name]).dtype.kind, name


@pytest.mark.parametrize("plant", ["rk4", "semi_implicit_euler"])
@pytest.mark.parametrize("nominal", ["same_as_plant", "rk4", "semi_implicit_euler"])
def test_the_nominal_model_integrator_is_the_kernels_rule(plant, nominal):
    sc = gpiftc.Scenario(integrator=plant, nominal_integrator=nominal)
    assert sc.nominal_model_integrator == (plant if nominal == "same_as_plant" else nominal)
    assert sc.to_spec().nominal.integrator.name == plant

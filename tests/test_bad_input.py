"""Every bad input raises ValueError whose message names the field and the value; a diverging
simulation says so instead of returning silent NaN."""

import math
import re
import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import (
    ActuatorFault,
    Constant,
    Disturbance,
    Ftc,
    GpiController,
    Limits,
    ObserverDesign,
    ParameterFault,
    PdPlus,
    Pendulum,
    PlanarArm,
    RestToRest,
    Scenario,
    SensorFault,
    Sinusoid,
)

NAN, INF = float("nan"), float("inf")


def raises(fn, *fragments):
    """fn() raises ValueError and its message contains every fragment (field name, value)."""
    with pytest.raises(ValueError) as info:
        fn()
    msg = str(info.value)
    for f in fragments:
        assert f in msg, f"{f!r} not in {msg!r}"
    return msg


# ----------------------------------------------------------------------------- time step
@pytest.mark.parametrize("dt,shown", [(0.0, "0"), (-1e-3, "-0.001"), (NAN, "nan"), (INF, "inf")])
def test_bad_dt(dt, shown):
    raises(lambda: Scenario(dt=dt), "dt", shown)


def test_duration_shorter_than_dt():
    raises(lambda: Scenario(dt=1e-3, duration=1e-4), "duration", "0.0001", "0.001")
    raises(lambda: Scenario(duration=0.0), "duration", "0")
    raises(lambda: Scenario(duration=NAN), "duration", "nan")


# ----------------------------------------------------------------------------- plants
@pytest.mark.parametrize(
    "make,field,shown",
    [
        (lambda: Pendulum(J=-1), "pendulum.J", "-1"),
        (lambda: Pendulum(J=0), "pendulum.J", "0"),
        (lambda: Pendulum(N=0), "pendulum.N", "0"),
        (lambda: Pendulum(L=NAN), "pendulum.L", "nan"),
        (lambda: Pendulum(L=-0.2), "pendulum.L", "-0.2"),
        (lambda: Pendulum(M=-0.1), "pendulum.M", "-0.1"),
        (lambda: Pendulum(m=NAN), "pendulum.m", "nan"),
        (lambda: Pendulum(B=-0.01), "pendulum.B", "-0.01"),
        (lambda: Pendulum(Fc=INF), "pendulum.Fc", "inf"),
        (lambda: Pendulum(g=NAN), "pendulum.g", "nan"),
        (lambda: PlanarArm(m1=0), "planar_arm.m1", "0"),
        (lambda: PlanarArm(l1=-0.26), "planar_arm.l1", "-0.26"),
        (lambda: PlanarArm(I2=-1), "planar_arm.I2", "-1"),
        (lambda: PlanarArm(lc1=NAN), "planar_arm.lc1", "nan"),
        (lambda: PlanarArm(B2=-0.1), "planar_arm.B2", "-0.1"),
    ],
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_bad_plant_parameters(make, field, shown):
    raises(make, field, shown)


def test_kernel_rejects_bad_parameters_too():
    """The C++ models validate on their own (ConfigError is a ValueError)."""
    assert issubclass(gpiftc._core.ConfigError, ValueError)
    spec = Scenario(duration=0.01).to_spec()
    spec.nominal.model.parameters = [0.24, 0.0883, 0.05, 26.0, -1.0, 9.8, 0.0, 0.0]
    q = np.zeros((spec.nominal.steps, 1))
    raises(lambda: gpiftc._core.simulate(spec, q, q, q), "pendulum.J", "-1")


def test_parameter_fault_that_makes_a_parameter_invalid():
    # α₀ + Δα is checked when the Scenario is built, before anything runs
    raises(
        lambda: Scenario(duration=0.01, parameter_fault=ParameterFault("J", -1.0, onset=0.0)), "pendulum.J", "-0.9921"
    )


def test_an_observer_root_beyond_the_float_range_is_refused_by_name():
    with pytest.raises(ValueError, match=r"observer\.roots\[1\] must be finite"):
        gpiftc.ObserverDesign.from_roots([-1.0, 10**400, -2.0])


def test_parameter_fault_faulty_moves_only_its_parameter():
    plant = Pendulum()
    faulty = ParameterFault("m", 26.0).faulty(plant)
    assert faulty.m == plant.m + 26.0 and faulty.J == plant.J
    with pytest.raises(ValueError, match="pendulum.J"):
        ParameterFault("J", -1.0).faulty(plant)


# ----------------------------------------------------------------------------- observer gains
@pytest.mark.parametrize(
    "lam,shown",
    [
        ([1, -2, 3], "-2"),  # a negative coefficient
        ([3, 3, -1, 2, 1], "-1"),  # a sign change, p = 3
        ([1.0, 1.0, 1.0, 1.0], "1.0"),  # all positive but not Hurwitz (roots at ±j...)
        ([2.0, 0.0, 1.0], "0.0"),  # a zero coefficient
    ],
)
def test_non_hurwitz_lambdas(lam, shown):
    msg = raises(lambda: ObserverDesign(lam), "observer.lambdas", "Hurwitz", shown)
    assert str([float(x) for x in lam]) in msg


def test_non_hurwitz_lambdas_per_channel_and_in_blocks():
    raises(lambda: ObserverDesign(((3.0, 3.0, 1.0), (1.0, -2.0, 3.0))), "observer.lambdas[1]", "-2")
    raises(lambda: Ftc(observer=[1, -2, 3]), "observer.lambdas", "-2")
    raises(lambda: GpiController(observer={"lambdas": [1, -2, 3]}), "observer.lambdas", "-2")
    raises(lambda: ObserverDesign([1, NAN, 3]), "observer.lambdas[0][1]", "nan")
    raises(lambda: ObserverDesign([1, 2]), "observer.lambdas[0]", "2")


@pytest.mark.parametrize(
    "roots,index,shown",
    [
        ([-1.0, -2.0, 0.5], 2, "0.5"),
        ([-1.0, 0.1 + 1j, 0.1 - 1j], 1, "0.1+1j"),
        ([-1.0, -2.0, 0.0], 2, "0j"),
        ([-1.0, -2.0, NAN], 2, "nan"),
    ],
)
def test_roots_not_in_the_left_half_plane(roots, index, shown):
    raises(lambda: ObserverDesign.from_roots(roots), f"observer.roots[{index}]", shown)


def test_bad_bandwidth_and_paper_design():
    raises(lambda: ObserverDesign.bandwidth(-5.0), "observer.bandwidth", "-5")
    raises(lambda: ObserverDesign.bandwidth(10.0, order=0), "observer.order", "0")
    raises(lambda: ObserverDesign.bandwidth(10.0, order=7), "observer.order", "7")
    raises(lambda: ObserverDesign.paper(zeta_o=0.0), "observer.paper.zeta_o", "0")
    raises(lambda: ObserverDesign.paper(p_o=NAN), "observer.paper.p_o", "nan")


# ----------------------------------------------------------------------------- controllers
@pytest.mark.parametrize(
    "make,field,shown",
    [
        (lambda: PdPlus(kp=0), "nominal.kp", "0"),
        (lambda: PdPlus(kp=-100), "nominal.kp", "-100"),
        (lambda: PdPlus(kp=NAN), "nominal.kp", "nan"),
        (lambda: PdPlus(kp=[100, -1]), "nominal.kp[1]", "-1"),
        (lambda: PdPlus(kv=0), "nominal.kv", "0"),
        (lambda: PdPlus(kp="abc"), "nominal.kp", "'abc'"),
        (lambda: GpiController(zeta=0), "nominal.zeta", "0"),
        (lambda: GpiController(omega_n=NAN), "nominal.omega_n", "nan"),
        (lambda: Ftc(zeta=-1), "ftc.zeta", "-1"),
        (lambda: Ftc(omega_n=0), "ftc.omega_n", "0"),
        (lambda: Ftc(threshold=0), "ftc.threshold", "0"),
    ],
)
def test_bad_gains(make, field, shown):
    raises(make, field, shown)


# ----------------------------------------------------------------------------- dimensions
@pytest.mark.parametrize(
    "make,field,shown",
    [
        (lambda: Scenario(nominal=PdPlus(kp=[1, 2, 3])), "nominal.kp", "3 entries"),
        (lambda: Scenario(nominal=PdPlus(kv=[1, 2])), "nominal.kv", "2 entries"),
        (lambda: Scenario(actuator_fault=ActuatorFault(magnitude=[1, 2])), "actuator_fault.magnitude", "2 entries"),
        (
            lambda: Scenario(plant=PlanarArm(), actuator_fault=ActuatorFault(magnitude=[1, 2, 3])),
            "actuator_fault.magnitude",
            "3 entries",
        ),
        (lambda: Scenario(sensor_fault=SensorFault(bias=[0.1, 0.2])), "sensor_fault.bias", "2 entries"),
        (lambda: Scenario(disturbance=Disturbance(amplitude=[0.1, 0.2])), "disturbance.amplitude", "2 entries"),
        (lambda: Scenario(trajectory=Sinusoid(amplitude=[1, 2])), "trajectory.amplitude", "2 entries"),
        (lambda: Scenario(tau_max=[1, 2]), "tau_max", "2 entries"),
        (lambda: Scenario(q0=[0, 0]), "q0", "2 entries"),
        (lambda: Scenario(ftc=Ftc(threshold=[1, 1])), "ftc.threshold", "2 entries"),
        (lambda: Scenario(ftc=Ftc(observer=ObserverDesign(((5, 4, 3), (5, 4, 3))))), "ftc.observer", "2 entries"),
        (lambda: Scenario(model=PlanarArm()), "model", "PlanarArm"),
    ],
)
def test_wrong_dimensions(make, field, shown):
    raises(make, field, shown)


# ----------------------------------------------------------------------------- config dicts
def test_unknown_key_at_top_level():
    raises(lambda: Scenario.from_dict({"dtt": 1e-3}), "unknown key", "'dtt'")
    raises(lambda: Scenario.from_dict({"dt": 1e-3, "ftc_gain": 2}), "unknown key", "'ftc_gain'")


@pytest.mark.parametrize(
    "data,where,key",
    [
        ({"plant": {"kind": "pendulum", "JJ": 0.1}}, "plant", "'JJ'"),
        ({"plant": {"kind": "planar_arm", "m3": 1.0}}, "plant", "'m3'"),
        ({"nominal": {"kind": "pd_plus", "kd": 5.0}}, "nominal", "'kd'"),
        ({"ftc": {"zetta": 1.0}}, "ftc", "'zetta'"),
        ({"ftc": {"observer": {"bandwith": 100.0}}}, "ftc.observer", "'bandwith'"),
        ({"nominal": {"kind": "gpi", "observer": {"root": [-1, -2, -3]}}}, "nominal.observer", "'root'"),
        ({"trajectory": {"kind": "sinusoid", "amp": 1.0}}, "trajectory", "'amp'"),
        ({"actuator_fault": {"magnitud": 1.0}}, "actuator_fault", "'magnitud'"),
        ({"sensor_fault": {"offset": 0.1}}, "sensor_fault", "'offset'"),
        ({"parameter_fault": {"parameter": "m"}}, "parameter_fault", "'parameter'"),
        ({"disturbance": {"amplitud": 0.1}}, "disturbance", "'amplitud'"),
        ({"limits": {"error": 2.0}}, "limits", "'error'"),
        ({"model": {"kind": "pendulum", "mass": 1.0}}, "model", "'mass'"),
    ],
)
def test_unknown_key_nested(data, where, key):
    raises(lambda: Scenario.from_dict(data), where, "unknown key", key)


def test_unknown_kind_in_config_dict():
    raises(lambda: Scenario.from_dict({"plant": {"kind": "pendulm"}}), "plant.kind", "'pendulm'")
    raises(lambda: Scenario.from_dict({"nominal": {"kind": "pid"}}), "nominal.kind", "'pid'")
    raises(lambda: Scenario.from_dict({"trajectory": {"kind": "square"}}), "trajectory.kind", "'square'")


def test_valid_config_dict_round_trip():
    sc = Scenario.from_dict(
        {
            "dt": 1e-3,
            "plant": {"kind": "planar_arm", "m2": 2.5},
            "nominal": {"kind": "gpi"},
            "ftc": {"injection": "torque", "observer": {"bandwidth": 50.0, "order": 2}},
            "trajectory": {"kind": "constant", "value": [0.1, 0.2]},
            "actuator_fault": {"magnitude": [0.0, 1.0]},
            "tau_max": [50.0, 10.0],
        }
    )
    assert sc.plant == PlanarArm(m2=2.5) and isinstance(sc.nominal, GpiController)
    assert sc.ftc.observer == ObserverDesign.bandwidth(50.0, 2) and sc.ftc.injection == "torque"
    assert Scenario.from_dict({"ftc": False}).ftc is None


# ----------------------------------------------------------------------------- choices
@pytest.mark.parametrize(
    "make,field,shown",
    [
        (lambda: Scenario(integrator="rk5"), "integrator", "'rk5'"),
        (lambda: Ftc(injection="x"), "ftc.injection", "'x'"),
        (lambda: Ftc(observer_input="torque"), "ftc.observer_input", "'torque'"),
        (lambda: Ftc(discretization="tustin"), "ftc.discretization", "'tustin'"),
        (lambda: GpiController(discretization="bilinear"), "nominal.discretization", "'bilinear'"),
        (lambda: GpiController(observer_input="x"), "nominal.observer_input", "'x'"),
        (lambda: ActuatorFault(shape="square"), "actuator_fault.shape", "'square'"),
    ],
)
def test_unknown_choice_strings(make, field, shown):
    raises(make, field, shown)


def test_parameter_fault_on_a_parameter_the_plant_lacks():
    raises(lambda: Scenario(parameter_fault=ParameterFault("m1", 1.0)), "parameter_fault.name", "'m1'")
    raises(lambda: Scenario(plant=PlanarArm(), parameter_fault=ParameterFault("m", 1.0)), "parameter_fault.name", "'m'")
    raises(lambda: ParameterFault("", 1.0), "parameter_fault.name", "''")
    raises(lambda: ParameterFault("m", NAN), "parameter_fault.delta", "nan")


@pytest.mark.parametrize("tau_max,shown", [(0.0, "0"), (-4.48, "-4.48"), (NAN, "nan"), ([4.48, 0.0], "0")])
def test_bad_tau_max(tau_max, shown):
    plant = PlanarArm() if np.ndim(tau_max) else Pendulum()
    raises(lambda: Scenario(plant=plant, tau_max=tau_max), "tau_max", shown)


def test_tau_max_inf_disables_saturation():
    assert Scenario(tau_max=INF).tau_max == (INF,)


@pytest.mark.parametrize(
    "make,field,shown",
    [
        (lambda: Sinusoid(amplitude=NAN), "trajectory.amplitude", "nan"),
        (lambda: Sinusoid(amplitude=[0.1, NAN]), "trajectory.amplitude[1]", "nan"),
        (lambda: Sinusoid(frequency=0.0), "trajectory.frequency", "0"),
        (lambda: Sinusoid(offset=INF), "trajectory.offset", "inf"),
        (lambda: Constant(NAN), "trajectory.value", "nan"),
        (lambda: RestToRest(goal=NAN), "trajectory.goal", "nan"),
        (lambda: RestToRest(duration=0.0), "trajectory.duration", "0"),
        (lambda: ActuatorFault(magnitude=NAN), "actuator_fault.magnitude", "nan"),
        (lambda: ActuatorFault(onset=-1.0), "actuator_fault.onset", "-1"),
        (lambda: SensorFault(bias=NAN), "sensor_fault.bias", "nan"),
        (lambda: Disturbance(frequency=-1.0), "disturbance.frequency", "-1"),
        (lambda: Limits(error_deg=0.0), "limits.error_deg", "0"),
        (lambda: Scenario(noise_std=-0.1), "noise_std", "-0.1"),
        (lambda: Scenario(q0=NAN), "q0", "nan"),
        (lambda: Scenario(decimation=-1), "decimation", "-1"),
        (lambda: Scenario(divergence_bound=0.0), "divergence_bound", "0"),
    ],
)
def test_bad_trajectory_fault_and_misc_values(make, field, shown):
    raises(make, field, shown)


def test_simulate_rejects_non_scenarios():
    raises(lambda: gpiftc.simulate({"dt": 1e-3}), "scenario", "dict")


# ----------------------------------------------------------------------------- divergence
def _simulate_recording(sc):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = gpiftc.simulate(sc)
    return r, [w for w in caught if issubclass(w.category, gpiftc.DivergenceWarning)]


def test_diverging_state_is_reported():
    """The paper's K_v = 50 at dt = 1e-3 without saturation: the sampled loop is unstable."""
    sc = Scenario(dt=1e-3, duration=5.0, tau_max=INF, limits=Limits(torque=INF), decimation=1)
    r, div = _simulate_recording(sc)
    assert div, "no DivergenceWarning"
    s = r.summary
    assert not s.bounded and not s.tolerant and s.stopped_early
    assert s.diverged_time is not None and 0.0 < s.diverged_time < 5.0
    assert s.first_violation is not None
    assert re.search(r"diverged at t = [0-9.e+-]+ s", str(div[0].message))
    # the trace stops at the divergence; it holds no NaN
    assert len(r.t) == s.steps_run < sc.steps
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.tau_applied))


def test_non_finite_controller_output_is_reported():
    """A finite but absurd measurement (sensor bias 1e308, plausibility guard off) makes the torque
    overflow: the kernel holds the last torque and marks the run unbounded; simulate() must warn,
    not crash."""
    sc = Scenario(
        duration=2.0, sensor_fault=SensorFault(bias=1e308, onset=1.0), plausibility=gpiftc.Plausibility(max_error=INF)
    )
    r, div = _simulate_recording(sc)
    assert div, "no DivergenceWarning"
    assert not r.summary.bounded and r.summary.non_finite_ticks > 0
    assert np.all(np.isfinite(r.tau_applied))


# ------------------------------------------------------------- observer tables: every key honoured or refused
def test_observer_order_is_honoured_or_refused():
    ftc = lambda obs: Scenario.from_dict({"ftc": {"observer": obs}}).ftc.observer  # noqa: E731
    assert ftc({"bandwidth": 20.0, "order": 2}) == ObserverDesign.bandwidth(20.0, 2)
    assert ftc({"bandwidth": 20.0}).order == 3
    # order with another design: accepted when it agrees with it, refused by name when not
    assert ftc({"roots": [-1, -2, -3], "order": 1}) == ObserverDesign.from_roots([-1, -2, -3])
    assert ftc({"order": 3}) == ObserverDesign.paper()  # no design given: the paper's, p = 3
    raises(lambda: ftc({"order": 2}), "ftc.observer", "order = 2", "paper", "3")
    raises(lambda: ftc({"roots": [-1, -2, -3], "order": 3}), "ftc.observer", "order = 3", "roots", "1")
    raises(lambda: ftc({"lambdas": [3, 3, 1], "order": 2}), "ftc.observer", "order = 2", "lambdas")
    raises(lambda: ftc({"bandwidth": 20.0, "order": 2.5}), "ftc.observer.order", "2.5")
    raises(lambda: ftc({"bandwidth": 20.0, "order": True}), "ftc.observer.order", "True")


@pytest.mark.parametrize(
    "obs,first,second",
    [
        ({"roots": [-1, -2, -3], "bandwidth": 5.0}, "roots", "bandwidth"),
        ({"lambdas": [3, 3, 1], "roots": [-1, -2, -3]}, "lambdas", "roots"),
        ({"lambdas": [3, 3, 1], "paper": {}}, "lambdas", "paper"),
        ({"paper": {"omega_o": 5.0}, "bandwidth": 5.0}, "paper", "bandwidth"),
    ],
)
def test_conflicting_observer_keys_are_refused_by_name(obs, first, second):
    msg = raises(lambda: Scenario.from_dict({"ftc": {"observer": obs}}), "ftc.observer")
    assert msg == f"ftc.observer: {first!r} and {second!r} conflict; give one"
    raises(lambda: GpiController(observer=obs), "nominal.observer", "conflict")


@pytest.mark.parametrize(
    "obs,field,shown",
    [
        ({"lambdas": 5}, "ftc.observer.lambdas", "5"),
        ({"lambdas": []}, "ftc.observer.lambdas", "[]"),
        ({"lambdas": ["a", 1, 2]}, "ftc.observer.lambdas[0][0]", "'a'"),
        ({"roots": "abc"}, "ftc.observer.roots", "'abc'"),
        ({"roots": ["a", -1, -2]}, "ftc.observer.roots[0]", "'a'"),
        ({"roots": [-1, -1 + 1j, -2]}, "ftc.observer.roots", "conjugate pairs"),
        ({"paper": {"bad": 1}}, "ftc.observer.paper", "'bad'"),
        ({"paper": 5}, "ftc.observer.paper", "5"),
        ({"paper": {"omega_o": "10"}}, "ftc.observer.paper.omega_o", "'10'"),
        ({"bandwidth": "20"}, "ftc.observer.bandwidth", "'20'"),
        ({"bandwidth": 1e200}, "ftc.observer.bandwidth", "overflow"),
    ],
)
def test_bad_observer_tables_name_the_key(obs, field, shown):
    raises(lambda: Scenario.from_dict({"ftc": {"observer": obs}}), field, shown)


# ----------------------------------------------------------------------------- faults after the end of the run
@pytest.mark.parametrize(
    "name,fault",
    [
        ("actuator_fault", ActuatorFault(1.0, onset=5.0)),
        ("sensor_fault", SensorFault(bias=0.1, onset=5.0)),
        ("parameter_fault", ParameterFault("m", 1.0, onset=5.0)),
    ],
)
@pytest.mark.parametrize("duration", [5.0, 4.0])
def test_fault_after_the_end_of_the_run_is_refused(name, fault, duration):
    raises(lambda: Scenario(duration=duration, **{name: fault}), f"{name}.onset", "5 s", f"duration = {duration:g} s")
    assert getattr(Scenario(duration=5.1, **{name: fault}), name).onset == 5.0  # acts from 5 s to the end


# ----------------------------------------------------------------------------- wrong types are refused, not coerced
@pytest.mark.parametrize(
    "data,field,shown",
    [
        ({"nominal": {"kp": "5"}}, "nominal.kp", "'5'"),
        ({"nominal": {"kp": [100, "5"]}}, "nominal.kp[1]", "'5'"),
        ({"nominal": {"kv": True}}, "nominal.kv", "True"),
        ({"ftc": {"prefilter_order": True}}, "ftc.prefilter_order", "True"),
        ({"ftc": {"prefilter_order": 1.5}}, "ftc.prefilter_order", "1.5"),
        ({"ftc": {"threshold": [[1.0]]}}, "ftc.threshold[0]", "[1.0]"),
        ({"decimation": True}, "decimation", "True"),
        ({"decimation": 2.5}, "decimation", "2.5"),
        ({"duration": "12"}, "duration", "'12'"),
        ({"dt": True}, "dt", "True"),
        ({"noise_std": b"1"}, "noise_std", "b'1'"),
        ({"seed": 1.5}, "seed", "1.5"),
        ({"seed": True}, "seed", "True"),
        ({"seed": -1}, "seed", "-1"),
        ({"seed": 2**64}, "seed", str(2**64)),
        ({"tau_max": "4.48"}, "tau_max", "'4.48'"),
        ({"q0": [[0.1]]}, "q0[0]", "[0.1]"),
        ({"plant": {"L": "0.24"}}, "pendulum.L", "'0.24'"),
        ({"plant": {"J": 10**400}}, "pendulum.J", "finite"),
        ({"integrator": 5}, "integrator", "5"),
        ({"actuator_fault": {"shape": ["step"]}}, "actuator_fault.shape", "['step']"),
        ({"parameter_fault": {"name": 5}}, "parameter_fault.name", "5"),
        ({"trajectory": {"kind": ["sinusoid"]}}, "trajectory.kind", "['sinusoid']"),
    ],
)
def test_wrong_types_are_refused_not_coerced(data, field, shown):
    raises(lambda: Scenario.from_dict(data), field, shown)


def test_integral_and_numpy_numbers_are_accepted():
    sc = Scenario(seed=np.int64(3), decimation=5.0, duration=np.float32(1.5), nominal=PdPlus(kp=np.float64(80.0)))
    assert (sc.seed, sc.decimation) == (3, 5) and type(sc.seed) is int and type(sc.decimation) is int
    assert sc.duration == 1.5 and sc.nominal.kp == (80.0,)
    assert Ftc(prefilter_order=2.0).prefilter_order == 2
    assert Scenario(q0=np.array([0.1])).q0 == (0.1,)


@pytest.mark.parametrize(
    "kw,field",
    [
        ({"trajectory": "sinusoid"}, "trajectory"),
        ({"disturbance": "x"}, "disturbance"),
        ({"actuator_fault": 3.0}, "actuator_fault"),
        ({"sensor_fault": {"bias": 1.0}}, "sensor_fault"),
        ({"parameter_fault": "m"}, "parameter_fault"),
        ({"ftc": True}, "ftc"),
        ({"nominal": "pd_plus"}, "nominal"),
        ({"limits": 2.0}, "limits"),
        ({"plant": 5}, "plant"),
        ({"model": "pendulum"}, "model"),
    ],
)
def test_every_scenario_field_is_type_checked_at_construction(kw, field):
    raises(lambda: Scenario(**kw), field, repr(next(iter(kw.values()))))


@pytest.mark.parametrize(
    "data,field",
    [
        ({"trajectory": "sinusoid"}, "trajectory"),
        ({"trajectory": False}, "trajectory"),
        ({"limits": False}, "limits"),
        ({"plant": 5}, "plant"),
        ({"model": False}, "model"),
        ({"ftc": 0}, "ftc"),
        ({"actuator_fault": 0}, "actuator_fault"),
        ({"seed": NAN}, "seed"),
        ({"seed": INF}, "seed"),
        ({"decimation": INF}, "decimation"),
    ],
)
def test_tables_and_scalars_from_a_config_file_name_the_key(data, field):
    raises(lambda: Scenario.from_dict(data), field)


def test_step_count_is_bounded():
    raises(lambda: Scenario(dt=1e-300), "duration / dt", "1e-300", "20", "steps")
    raises(lambda: Scenario(dt=1e-9, duration=1000.0), "duration / dt", "1e+12")
    assert Scenario(dt=1e-4, duration=1e4).steps == 10**8  # 10⁴ s at 1e-4 s is still a run


def test_reference_overflow_is_refused_at_construction():
    raises(lambda: Sinusoid(amplitude=1e300, frequency=1e10), "trajectory.amplitude", "overflows")
    raises(lambda: RestToRest(goal=1e300, duration=1e-10), "trajectory.goal", "overflows")


# ----------------------------------------------------------------------------- sweep definitions
from gpiftc import sweep as sweep_module  # noqa: E402

SHORT = Scenario(duration=0.01, dt=1e-3, actuator_fault=ActuatorFault(0.0, onset=0.005))


def sweep_config(**sweep_table):
    return {"scenario": {"duration": 0.01, "dt": 1e-3}, "sweep": sweep_table}


@pytest.mark.parametrize(
    "table,fragments",
    [
        ({"grid": {"plant.B": [0.0]}, "stop_on_violation": "false"}, ("[sweep] stop_on_violation", "'false'")),
        ({"grid": {"plant.B": [0.0]}, "out": ""}, ("[sweep] out", "''")),
        ({"grid": {"plant.B": [0.0]}, "out": 5}, ("[sweep] out", "5")),
        ({"grid": {"plant.B": [0.0]}, "threads": 1.5}, ("[sweep] threads", "1.5")),
        ({"grid": {"plant.B": [0.0]}, "chunk_size": True}, ("[sweep] chunk_size", "True")),
        ({"grid": {"plant.B": [0.0]}, "samples": 2000000000}, ("[sweep] samples", "2000000000")),
        ({"grid": 5}, ("[sweep] grid", "5")),
        ({"random": [1, 2]}, ("[sweep] random", "[1, 2]")),
        ({"plot": 5}, ("[sweep] plot", "5")),
        (
            {"grid": {"plant.B": [0.0]}, "plot": {"map": {"limit": "a"}}},
            ("[sweep.plot.map] limit must be a finite number", "'a'"),
        ),
        ({"grid": {"plant.B": [0.0]}, "plot": {"map": {"x": 5}}}, ("[sweep.plot.map] x", "5")),
        (
            {"grid": {"plant.B": [0.0]}, "plot": {"map": {"value": "first_violation"}}},
            ("[sweep.plot.map] value = 'first_violation'", "not a numeric column"),
        ),
        ({"grid": {"plant.B": [0.0]}, "plot": {"map": {"limit": math.inf}}}, ("[sweep.plot.map] limit", "finite")),
        ({"grid": {"plant.B": [0.0]}, "plot": {"histogram": {"bins": 0}}}, ("[sweep.plot.histogram] bins", "0")),
    ],
)
def test_sweep_config_values_are_checked_by_name(table, fragments):
    raises(lambda: sweep_module.from_config(sweep_config(**table), where="s.toml"), "s.toml", *fragments)


@pytest.mark.parametrize(
    "grid,fragments",
    [
        ({"plant.B": {"start": 0.0, "stop": INF, "step": 1.0}}, ("grid 'plant.B'", "stop", "inf")),
        ({"plant.B": {"stop": INF, "step": 1.0}}, ("grid 'plant.B'", "'start'")),
        ({"plant.B": {"start": 0.0, "stop": 1.0, "step": 1e-9}}, ("grid 'plant.B'", "values", "at most")),
        ({"plant.B": {"start": 0.0, "stop": 1.0, "num": 3, "step": 0.5}}, ("grid 'plant.B'", "num or step")),
        ({"plant.B": {"start": 0.0, "stop": 1.0, "num": 2.5}}, ("grid 'plant.B'", "num", "2.5")),
        ({"plant.B": {"start": "0", "stop": 1.0, "num": 2}}, ("grid 'plant.B'", "start", "'0'")),
        ({"plant.B": [True, False]}, ("grid 'plant.B'", "True")),
        ({"plant.B": [0.0, 10**400]}, ("grid 'plant.B'[1]", "finite")),
        ({"plant.B": [[0.0, 1.0]]}, ("grid 'plant.B'", "[[0.0, 1.0]]")),
        ({"seed": [1.5]}, ("seed = 1.5", "seed must be an integer")),
        ({"plant.B": [0.0] * 5000, "plant.Fc": [0.0] * 5000}, ("2.5e+07 runs", "at most")),
    ],
)
def test_sweep_grids_are_checked_by_name(grid, fragments):
    raises(lambda: sweep_module.sweep(SHORT, grid=grid, progress=False), *fragments)


def test_sweep_random_and_output_checks():
    raises(
        lambda: sweep_module.sweep(SHORT, random={"plant.B": sweep_module.Uniform(-1e308, 1e308)}, samples=2),
        "Uniform",
        "wider than the largest float",
    )
    raises(lambda: sweep_module.Normal(True, 1.0), "Normal: mean", "True")
    raises(lambda: sweep_module.sweep(SHORT, grid={"plant.B": [0.0]}, out=""), "out", "''")
    raises(
        lambda: sweep_module.sweep(SHORT, grid={"plant.B": [0.0]}, stop_on_violation="false"),
        "stop_on_violation",
        "'false'",
    )
    raises(lambda: sweep_module.sweep(SHORT, grid={"plant.B": [0.0]}, samples=2.5), "samples", "2.5")


def test_swept_seed_is_the_seed_that_runs():
    sc = sweep_module.apply_point(SHORT, {"seed": np.float64(2.0)})
    assert sc.seed == 2 and type(sc.seed) is int
    raises(lambda: sweep_module.apply_point(SHORT, {"seed": 1.5}), "seed", "1.5")


def test_swept_initial_velocity_keeps_the_other_joints_reference():
    """q̇(0) left at None is q̇_d(0) on every joint; sweeping one joint keeps the others there."""
    arm = Scenario(plant=PlanarArm(), duration=0.01, dt=1e-3)
    qd_d0 = arm.trajectory.sample(np.array([0.0]), 2)[1][0]
    assert qd_d0[1] != 0.0
    sc = sweep_module.apply_point(arm, {"dq0[0]": 0.5})
    assert sc.dq0 == (0.5, qd_d0[1])
    q_d0 = arm.trajectory.sample(np.array([0.0]), 2)[0][0]
    assert sweep_module.apply_point(arm, {"q0[1]": 0.3}).q0 == (q_d0[0], 0.3)


def test_grid_values_are_checked_with_the_other_axes():
    """A grid value is checked with the other axes at their first value: a magnitude axis next to
    an onset axis on a short run is valid, an onset axis past the end of the run is not."""
    base = Scenario(duration=0.01, dt=1e-3)
    rows = sweep_module.sweep(
        base,
        grid={"actuator_fault.magnitude": [0.0, 1.0], "actuator_fault.onset": [0.002]},
        progress=False,
        as_frame=False,
    )
    assert len(rows) == 2
    raises(
        lambda: sweep_module.sweep(base, grid={"actuator_fault.magnitude": [1.0]}, progress=False),
        "actuator_fault.onset = 10 s",
        "duration = 0.01 s",
    )
    raises(
        lambda: sweep_module.sweep(base, grid={"actuator_fault.onset": [0.002, 0.02]}, progress=False),
        "actuator_fault.onset = 0.02",
        "duration = 0.01 s",
    )

"""Every bad input raises ValueError whose message names the field and the value; a diverging
simulation says so instead of returning silent NaN."""
import re
import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import (ActuatorFault, Constant, Disturbance, Ftc, GpiController, Limits, ObserverDesign, ParameterFault,
                    PdPlus, Pendulum, PlanarArm, RestToRest, Scenario, SensorFault, Sinusoid)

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
@pytest.mark.parametrize("make,field,shown", [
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
], ids=lambda v: v if isinstance(v, str) else None)
def test_bad_plant_parameters(make, field, shown):
    raises(make, field, shown)


def test_kernel_rejects_bad_parameters_too():
    """The C++ models validate on their own (ConfigError is a ValueError)."""
    assert issubclass(gpiftc._core.ConfigError, ValueError)
    spec = Scenario(duration=0.01).to_spec()
    spec.plant_parameters = [0.24, 0.0883, 0.05, 26.0, -1.0, 9.8, 0.0, 0.0]
    q = np.zeros((spec.steps, 1))
    raises(lambda: gpiftc._core.simulate(spec, q, q, q), "pendulum.J", "-1")


def test_parameter_fault_that_makes_a_parameter_invalid():
    # α₀ + Δα is checked when the Scenario is built, before anything runs
    raises(lambda: Scenario(duration=0.01, parameter_fault=ParameterFault("J", -1.0, onset=0.0)),
           "pendulum.J", "-0.9921")


# ----------------------------------------------------------------------------- observer gains
@pytest.mark.parametrize("lam,shown", [
    ([1, -2, 3], "-2"),                  # a negative coefficient
    ([3, 3, -1, 2, 1], "-1"),            # a sign change, p = 3
    ([1.0, 1.0, 1.0, 1.0], "1.0"),       # all positive but not Hurwitz (roots at ±j...)
    ([2.0, 0.0, 1.0], "0.0"),            # a zero coefficient
])
def test_non_hurwitz_lambdas(lam, shown):
    msg = raises(lambda: ObserverDesign(lam), "observer.lambdas", "Hurwitz", shown)
    assert str([float(x) for x in lam]) in msg


def test_non_hurwitz_lambdas_per_channel_and_in_blocks():
    raises(lambda: ObserverDesign(((3.0, 3.0, 1.0), (1.0, -2.0, 3.0))), "observer.lambdas[1]", "-2")
    raises(lambda: Ftc(observer=[1, -2, 3]), "observer.lambdas", "-2")
    raises(lambda: GpiController(observer={"lambdas": [1, -2, 3]}), "observer.lambdas", "-2")
    raises(lambda: ObserverDesign([1, NAN, 3]), "observer.lambdas[0][1]", "nan")
    raises(lambda: ObserverDesign([1, 2]), "observer.lambdas[0]", "2")


@pytest.mark.parametrize("roots,index,shown", [
    ([-1.0, -2.0, 0.5], 2, "0.5"),
    ([-1.0, 0.1 + 1j, 0.1 - 1j], 1, "0.1+1j"),
    ([-1.0, -2.0, 0.0], 2, "0j"),
    ([-1.0, -2.0, NAN], 2, "nan"),
])
def test_roots_not_in_the_left_half_plane(roots, index, shown):
    raises(lambda: ObserverDesign.from_roots(roots), f"observer.roots[{index}]", shown)


def test_bad_bandwidth_and_paper_design():
    raises(lambda: ObserverDesign.bandwidth(-5.0), "observer.omega_o", "-5")
    raises(lambda: ObserverDesign.bandwidth(10.0, order=0), "observer.order", "0")
    raises(lambda: ObserverDesign.bandwidth(10.0, order=7), "observer.order", "7")
    raises(lambda: ObserverDesign.paper(zeta_o=0.0), "observer.zeta_o", "0")
    raises(lambda: ObserverDesign.paper(p_o=NAN), "observer.p_o", "nan")


# ----------------------------------------------------------------------------- controllers
@pytest.mark.parametrize("make,field,shown", [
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
])
def test_bad_gains(make, field, shown):
    raises(make, field, shown)


# ----------------------------------------------------------------------------- dimensions
@pytest.mark.parametrize("make,field,shown", [
    (lambda: Scenario(nominal=PdPlus(kp=[1, 2, 3])), "nominal.kp", "3 entries"),
    (lambda: Scenario(nominal=PdPlus(kv=[1, 2])), "nominal.kv", "2 entries"),
    (lambda: Scenario(actuator_fault=ActuatorFault(magnitude=[1, 2])), "actuator_fault.magnitude", "2 entries"),
    (lambda: Scenario(plant=PlanarArm(), actuator_fault=ActuatorFault(magnitude=[1, 2, 3])),
     "actuator_fault.magnitude", "3 entries"),
    (lambda: Scenario(sensor_fault=SensorFault(bias=[0.1, 0.2])), "sensor_fault.bias", "2 entries"),
    (lambda: Scenario(disturbance=Disturbance(amplitude=[0.1, 0.2])), "disturbance.amplitude", "2 entries"),
    (lambda: Scenario(trajectory=Sinusoid(amplitude=[1, 2])), "trajectory.amplitude", "2 entries"),
    (lambda: Scenario(tau_max=[1, 2]), "tau_max", "2 entries"),
    (lambda: Scenario(q0=[0, 0]), "q0", "2 entries"),
    (lambda: Scenario(ftc=Ftc(threshold=[1, 1])), "ftc.threshold", "2 entries"),
    (lambda: Scenario(ftc=Ftc(observer=ObserverDesign(((5, 4, 3), (5, 4, 3))))), "ftc.observer", "2 entries"),
    (lambda: Scenario(model=PlanarArm()), "model", "PlanarArm"),
])
def test_wrong_dimensions(make, field, shown):
    raises(make, field, shown)


# ----------------------------------------------------------------------------- config dicts
def test_unknown_key_at_top_level():
    raises(lambda: Scenario.from_dict({"dtt": 1e-3}), "unknown key", "'dtt'")
    raises(lambda: Scenario.from_dict({"dt": 1e-3, "ftc_gain": 2}), "unknown key", "'ftc_gain'")


@pytest.mark.parametrize("data,where,key", [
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
])
def test_unknown_key_nested(data, where, key):
    raises(lambda: Scenario.from_dict(data), where, "unknown key", key)


def test_unknown_kind_in_config_dict():
    raises(lambda: Scenario.from_dict({"plant": {"kind": "pendulm"}}), "plant.kind", "'pendulm'")
    raises(lambda: Scenario.from_dict({"nominal": {"kind": "pid"}}), "nominal.kind", "'pid'")
    raises(lambda: Scenario.from_dict({"trajectory": {"kind": "square"}}), "trajectory.kind", "'square'")


def test_valid_config_dict_round_trip():
    sc = Scenario.from_dict({"dt": 1e-3, "plant": {"kind": "planar_arm", "m2": 2.5}, "nominal": {"kind": "gpi"},
                             "ftc": {"injection": "torque", "observer": {"bandwidth": 50.0, "order": 2}},
                             "trajectory": {"kind": "constant", "value": [0.1, 0.2]},
                             "actuator_fault": {"magnitude": [0.0, 1.0]}, "tau_max": [50.0, 10.0]})
    assert sc.plant == PlanarArm(m2=2.5) and isinstance(sc.nominal, GpiController)
    assert sc.ftc.observer == ObserverDesign.bandwidth(50.0, 2) and sc.ftc.injection == "torque"
    assert Scenario.from_dict({"ftc": False}).ftc is None


# ----------------------------------------------------------------------------- choices
@pytest.mark.parametrize("make,field,shown", [
    (lambda: Scenario(integrator="rk5"), "integrator", "'rk5'"),
    (lambda: Ftc(injection="x"), "ftc.injection", "'x'"),
    (lambda: Ftc(observer_input="torque"), "ftc.observer_input", "'torque'"),
    (lambda: Ftc(discretization="tustin"), "ftc.discretization", "'tustin'"),
    (lambda: GpiController(discretization="bilinear"), "nominal.discretization", "'bilinear'"),
    (lambda: GpiController(observer_input="x"), "nominal.observer_input", "'x'"),
    (lambda: ActuatorFault(shape="square"), "actuator_fault.shape", "'square'"),
])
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


@pytest.mark.parametrize("make,field,shown", [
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
])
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
    sc = Scenario(duration=2.0, sensor_fault=SensorFault(bias=1e308, onset=1.0),
                  plausibility=gpiftc.Plausibility(max_error=INF))
    r, div = _simulate_recording(sc)
    assert div, "no DivergenceWarning"
    assert not r.summary.bounded and r.summary.non_finite_ticks > 0
    assert np.all(np.isfinite(r.tau_applied))

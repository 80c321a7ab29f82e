"""Property-based input validation: whatever a user writes (in Python or in a TOML file), the
config classes and the TOML loaders either build a valid object or raise a one-line ValueError
that names a field it was given. Never another exception, and a valid scenario runs: simulate()
on it raises nothing (a diverging run warns and says so, which is an answer)."""
import math
import re
import tempfile
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gpiftc
from gpiftc import (ActuatorFault, Constant, Disturbance, Ftc, GpiController, Limits, ObserverDesign, ParameterFault,
                    PdPlus, Pendulum, PlanarArm, RestToRest, Scenario, SensorFault, Sinusoid)
from gpiftc import sweep as sweep_mod

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# ----------------------------------------------------------------------------- values
SPECIAL = st.sampled_from([0, 0.0, -1, -0.0, 1e-300, 1e300, 10**400, math.inf, -math.inf, math.nan, 2**64, 2**63])
JUNK = st.one_of(st.none(), st.booleans(), st.text(max_size=4), st.binary(max_size=2), SPECIAL,
                 st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**20, 10**20),
                 st.lists(st.one_of(st.booleans(), st.text(max_size=2), st.floats()), max_size=3),
                 st.dictionaries(st.sampled_from(["zz_a", "zz_b"]), st.integers(), max_size=2))


def either(good):
    """Mostly a plausible value, sometimes junk (deferred: keeps the strategy's repr short)."""
    return st.deferred(lambda: st.one_of(good, good, good, JUNK))


def num(lo, hi):
    if math.ceil(lo) > math.floor(hi):
        return st.floats(lo, hi)
    return st.one_of(st.floats(lo, hi), st.integers(math.ceil(lo), math.floor(hi)))


def vec(lo, hi):
    return st.one_of(num(lo, hi), st.lists(num(lo, hi), min_size=1, max_size=3))


def table(fields, extra=None):
    """A dict with some of the fields (each plausible or junk), rarely an unknown key."""
    optional = {k: either(v) for k, v in fields.items()}
    plain = st.fixed_dictionaries(extra or {}, optional=optional)
    typo = st.fixed_dictionaries({**(extra or {}), "zz_typo": JUNK}, optional=optional)
    return st.deferred(lambda: st.one_of(plain, plain, plain, plain, typo))


T_END = 0.03  # the scenarios drawn here are short, so that each valid one is simulated
PENDULUM = {"L": num(0.05, 1.0), "M": num(0.0, 1.0), "m": num(0.0, 1.0), "N": num(1.0, 50.0), "J": num(1e-3, 0.1),
            "g": num(-10.0, 10.0), "B": num(0.0, 0.1), "Fc": num(0.0, 0.1)}
ARM = {"m1": num(1.0, 10.0), "m2": num(0.5, 5.0), "l1": num(0.1, 0.5), "lc1": num(0.0, 0.2), "lc2": num(0.0, 0.1),
       "I1": num(0.0, 0.3), "I2": num(0.005, 0.05), "g": num(0.0, 10.0), "B1": num(0.0, 0.3), "B2": num(0.0, 0.3),
       "Fc1": num(0.0, 0.1), "Fc2": num(0.0, 0.1)}
PLANT = st.one_of(table(PENDULUM, {"kind": st.just("pendulum")}), table(ARM, {"kind": st.just("planar_arm")}),
                  table(PENDULUM), table({"kind": JUNK}), JUNK)
ROOTS = st.lists(num(-40.0, -1.0), min_size=1, max_size=9)
OBSERVER = st.one_of(
    table({"bandwidth": num(1.0, 50.0), "order": st.integers(0, 7)}),
    table({"roots": ROOTS, "order": st.integers(1, 6)}),
    table({"lambdas": st.lists(num(0.0, 100.0), min_size=1, max_size=9), "order": st.integers(1, 6)}),
    table({"paper": table({"zeta_o": num(0.5, 3.0), "omega_o": num(1.0, 20.0), "p_o": num(1.0, 20.0)}),
           "order": st.integers(1, 6)}),
    table({"roots": ROOTS, "bandwidth": num(1.0, 50.0), "lambdas": st.just([3, 3, 1]), "paper": st.just({})}),
    st.lists(num(0.0, 100.0), min_size=1, max_size=9), JUNK)
GAINS = {"zeta": vec(0.5, 10.0), "omega_n": vec(5.0, 60.0), "observer": OBSERVER,
         "discretization": st.sampled_from(["zoh", "euler"])}
NOMINAL = st.one_of(table({"kp": vec(10.0, 200.0), "kv": vec(5.0, 50.0)}, {"kind": st.just("pd_plus")}),
                    table({**GAINS, "observer_input": st.sampled_from(["commanded", "applied"])},
                          {"kind": st.just("gpi")}),
                    table({"kind": JUNK}))
FTC = st.one_of(table({**GAINS, "injection": st.sampled_from(["reference", "torque"]),
                       "observer_input": st.sampled_from(["ftc_output", "applied_torque"]),
                       "threshold": vec(0.1, 10.0), "prefilter_order": st.integers(0, 2),
                       "prefilter_cutoff": num(10.0, 1000.0), "prefilter_damping": num(0.3, 2.0)}),
                st.just(False))
TRAJECTORY = st.one_of(
    table({"amplitude": vec(-2.0, 2.0), "frequency": num(0.05, 5.0), "offset": vec(-1.0, 1.0),
           "phase": num(-3.0, 3.0)}, {"kind": st.just("sinusoid")}),
    table({"start": vec(-1.0, 1.0), "goal": vec(-1.0, 1.0), "duration": num(0.01, 5.0), "t0": num(0.0, 1.0)},
          {"kind": st.just("rest_to_rest")}),
    table({"value": vec(-1.0, 1.0)}, {"kind": st.just("constant")}),
    table({"kind": JUNK}), JUNK)
ONSET = num(0.0, 2 * T_END)
FAULTS = {
    "actuator_fault": st.one_of(table({"magnitude": vec(-5.0, 5.0), "onset": ONSET,
                                       "shape": st.sampled_from(["step", "ramp", "sinusoid"]),
                                       "frequency": num(0.1, 10.0)}), st.just(False)),
    "sensor_fault": st.one_of(table({"bias": vec(-0.1, 0.1), "drift": vec(-0.1, 0.1), "onset": ONSET}), st.just(False)),
    "parameter_fault": st.one_of(table({"name": st.sampled_from(["m", "B", "m2", "J"]), "delta": num(-0.01, 5.0),
                                        "onset": ONSET}), st.just(False)),
    "disturbance": st.one_of(table({"offset": vec(-0.1, 0.1), "amplitude": vec(0.0, 0.1),
                                    "frequency": num(0.1, 10.0), "phase": num(-3.0, 3.0)}), st.just(False)),
}
SCENARIO = st.fixed_dictionaries({"duration": either(num(1e-3, T_END))}).flatmap(lambda d: table({
    "plant": PLANT, "model": PLANT, "nominal": NOMINAL, "ftc": FTC, "trajectory": TRAJECTORY, **FAULTS,
    "limits": table({"error_deg": num(0.1, 10.0), "torque": vec(1.0, 200.0)}),
    "tau_max": vec(1.0, 200.0), "dt": st.sampled_from([1e-3, 5e-4, 2e-4, 1e-4]),
    "integrator": st.sampled_from(["rk4", "semi_implicit_euler"]), "q0": vec(-1.0, 1.0), "qd0": vec(-1.0, 1.0),
    "noise_std": vec(0.0, 1e-3), "seed": st.integers(0, 2**64 - 1), "decimation": st.integers(0, 20),
    "divergence_bound": num(10.0, 1e6),
}).map(lambda t: {**d, **t}))


# ----------------------------------------------------------------------------- checks
def keys_in(data):
    """Every key of a nested dict (the names a message may name)."""
    out = set()
    if isinstance(data, dict):
        for k, v in data.items():
            out.add(str(k))
            out |= keys_in(v)
    return out


def refused_by_name(error: ValueError, names):
    """A one-line message that names one of `names` (as a word: 'm' in 'pendulum.m', not in 'must')."""
    msg = str(error)
    assert "\n" not in msg, msg
    assert any(re.search(rf"(?<![A-Za-z0-9_]){re.escape(n)}(?![A-Za-z0-9_])", msg) for n in names), \
        f"{msg!r} names none of {sorted(names)}"


def runs(sc: Scenario):
    """A valid scenario simulates without raising (the short ones: a junk duration may be long)."""
    if sc.steps > T_END / 1e-4 + 1:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = gpiftc.simulate(sc)
    assert r.summary.steps_run >= 1


@SETTINGS
@given(SCENARIO)
def test_scenario_from_dict_builds_or_names_the_field(data):
    try:
        sc = Scenario.from_dict(data)
    except ValueError as e:
        refused_by_name(e, keys_in(data) | {"scenario"})
        return
    runs(sc)


# Python-side: each Scenario field given any object
OBJECTS = {
    "plant": st.sampled_from([Pendulum(), PlanarArm(), Pendulum(B=0.0)]),
    "nominal": st.sampled_from([PdPlus(), GpiController(), PdPlus(kp=[100.0, 150.0])]),
    "ftc": st.sampled_from([Ftc(), None, Ftc(injection="torque"), Ftc(observer=ObserverDesign.bandwidth(20.0, 2))]),
    "trajectory": st.sampled_from([None, Sinusoid(), Constant(0.3), RestToRest(0.0, 1.0, 0.01)]),
    "actuator_fault": st.sampled_from([None, ActuatorFault(1.0, onset=0.01), ActuatorFault(onset=5.0)]),
    "sensor_fault": st.sampled_from([None, SensorFault(bias=0.01, onset=0.0)]),
    "parameter_fault": st.sampled_from([None, ParameterFault("m", 1.0, onset=0.005), ParameterFault("m2", 1.0, 0.0)]),
    "disturbance": st.sampled_from([None, Disturbance(amplitude=0.02)]),
    "model": st.sampled_from([None, Pendulum(), PlanarArm()]),
    "limits": st.sampled_from([None, Limits(), Limits(error_deg=1.0), Limits(torque=[10.0, 5.0])]),
    "tau_max": vec(1.0, 200.0), "dt": st.sampled_from([1e-3, 1e-4]), "duration": num(1e-3, T_END),
    "integrator": st.sampled_from(["rk4", "semi_implicit_euler"]), "q0": vec(-1.0, 1.0), "qd0": vec(-1.0, 1.0),
    "noise_std": vec(0.0, 1e-3), "seed": st.integers(0, 2**64 - 1), "decimation": st.integers(0, 20),
    "divergence_bound": num(10.0, 1e6),
}


@SETTINGS
@given(st.fixed_dictionaries({"duration": num(1e-3, T_END)},
                             optional={k: either(v) for k, v in OBJECTS.items() if k != "duration"}))
def test_scenario_fields_are_type_checked_at_construction(kw):
    try:
        sc = Scenario(**kw)
    except ValueError as e:
        refused_by_name(e, set(kw))
        return
    runs(sc)


CLASSES = [
    (Pendulum, "pendulum", PENDULUM), (PlanarArm, "planar_arm", ARM),
    (PdPlus, "nominal", {"kp": vec(10.0, 200.0), "kv": vec(5.0, 50.0)}),
    (GpiController, "nominal", {**GAINS, "observer_input": st.sampled_from(["commanded", "applied"])}),
    (Ftc, "ftc", {**GAINS, "threshold": vec(0.1, 10.0), "prefilter_order": st.integers(0, 2),
                  "prefilter_cutoff": num(10.0, 1000.0), "injection": st.sampled_from(["reference", "torque"])}),
    (ActuatorFault, "actuator_fault", {"magnitude": vec(-5.0, 5.0), "onset": ONSET, "frequency": num(0.1, 10.0),
                                       "shape": st.sampled_from(["step", "ramp"])}),
    (SensorFault, "sensor_fault", {"bias": vec(-0.1, 0.1), "drift": vec(-0.1, 0.1), "onset": ONSET}),
    (ParameterFault, "parameter_fault", {"name": st.just("m"), "delta": num(-1.0, 5.0), "onset": ONSET}),
    (Disturbance, "disturbance", {"offset": vec(-1.0, 1.0), "amplitude": vec(0.0, 1.0), "frequency": num(0.1, 5.0),
                                  "phase": num(-3.0, 3.0)}),
    (Sinusoid, "trajectory", {"amplitude": vec(-2.0, 2.0), "frequency": num(0.05, 5.0), "offset": vec(-1.0, 1.0),
                              "phase": num(-3.0, 3.0)}),
    (RestToRest, "trajectory", {"start": vec(-1.0, 1.0), "goal": vec(-1.0, 1.0), "duration": num(0.01, 5.0),
                                "t0": num(0.0, 1.0)}),
    (Constant, "trajectory", {"value": vec(-1.0, 1.0)}),
    (Limits, "limits", {"error_deg": num(0.1, 10.0), "torque": vec(1.0, 200.0)}),
]


@SETTINGS
@given(st.sampled_from(CLASSES).flatmap(
    lambda c: st.tuples(st.just(c), st.fixed_dictionaries({}, optional={k: either(v) for k, v in c[2].items()}))))
def test_every_config_class_builds_or_names_the_field(case):
    (cls, prefix, _), kw = case
    try:
        cls(**kw)
    except ValueError as e:
        refused_by_name(e, {f"{prefix}.{k}" for k in kw} | {f"observer.{k}" for k in ("lambdas", "roots")})


@SETTINGS
@given(st.one_of(st.tuples(st.just("lambdas"), st.one_of(JUNK, st.lists(either(num(0.0, 100.0)), max_size=9),
                                                         st.lists(st.lists(num(0.0, 50.0), max_size=6), max_size=3))),
                 st.tuples(st.just("roots"), st.one_of(JUNK, st.lists(either(num(-50.0, 1.0)), max_size=9))),
                 st.tuples(st.just("bandwidth"), st.tuples(either(num(0.1, 1e3)), either(st.integers(0, 7)))),
                 st.tuples(st.just("paper"), st.tuples(either(num(0.1, 5.0)), either(num(0.1, 50.0)),
                                                       either(num(0.1, 50.0))))))
def test_observer_designs_build_or_name_the_input(case):
    how, value = case
    build = {"lambdas": lambda: ObserverDesign(value), "roots": lambda: ObserverDesign.from_roots(value),
             "bandwidth": lambda: ObserverDesign.bandwidth(*value), "paper": lambda: ObserverDesign.paper(*value)}[how]
    try:
        design = build()
    except ValueError as e:
        refused_by_name(e, {f"observer.{how}", "observer.order", "observer.lambdas", "observer.paper"})
        return
    assert 1 <= design.order <= 6 and all(map(math.isfinite, np.ravel(design.lambdas)))


# ----------------------------------------------------------------------------- sweep TOML
PATHS = st.sampled_from(["actuator_fault.magnitude", "actuator_fault.onset", "plant.B", "nominal.kp", "seed",
                         "ftc.observer.order", "qd0[0]", "q0[1]", "tau_max", "integrator", "plant.Bx", "dt"])
AXIS = st.one_of(st.lists(either(num(0.0, 0.02)), max_size=3),
                 table({"start": num(0.0, 0.01), "stop": num(0.0, 0.02), "num": st.integers(1, 3)}),
                 table({"start": num(0.0, 0.01), "stop": num(0.0, 0.02), "step": num(0.005, 0.02)}),
                 st.just(["rk4", "semi_implicit_euler"]), JUNK)
DIST = st.one_of(table({"uniform": st.lists(num(0.0, 0.02), min_size=2, max_size=2)}),
                 table({"normal": st.lists(num(0.001, 0.01), min_size=2, max_size=2), "low": num(0.0, 0.001)}),
                 table({"loguniform": st.lists(num(0.001, 0.02), min_size=2, max_size=2)}), JUNK)
SWEEP = st.fixed_dictionaries({"scenario": st.one_of(
    st.just({"duration": 0.003, "dt": 1e-3}),
    st.just({"duration": 0.003, "dt": 1e-3, "plant": {"kind": "planar_arm"}, "actuator_fault": {"onset": 0.001}}),
    st.just({"duration": 0.003, "dt": 1e-3, "actuator_fault": {"onset": 0.0}}), JUNK)},
    optional={"sweep": table({
        "grid": either(st.dictionaries(PATHS, AXIS, max_size=2)),
        "random": either(st.dictionaries(PATHS, DIST, max_size=2)),
        "samples": st.integers(1, 3), "seed": st.integers(0, 5), "chunk_size": st.integers(1, 4),
        "out": st.text(min_size=1, max_size=4), "stop_on_violation": st.booleans(), "threads": st.integers(0, 2),
        "plot": table({"map": table({"x": PATHS, "y": PATHS, "value": st.sampled_from(["max_error_deg", "x"]),
                                     "limit": num(0.1, 5.0), "file": st.just("m.png")}),
                       "histogram": table({"magnitude": PATHS, "bins": st.integers(1, 30)})}),
    })})


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SWEEP)
def test_sweep_toml_loads_or_names_the_key(data):
    try:
        base, kw = sweep_mod.from_config(data, where="CFG")
        kw.pop("plot")
        kw.pop("out", None)
        with warnings.catch_warnings(), tempfile.TemporaryDirectory() as out:
            warnings.simplefilter("ignore")
            res = sweep_mod.sweep(base, out=out, progress=False, as_frame=False, **kw)
    except ValueError as e:
        refused_by_name(e, keys_in(data) - {"sweep"} | {"[sweep]", "[sweep.plot]", "grid", "random"})
        return
    assert len(res) >= 1

"""Property-based input validation: whatever a user writes (in Python or in a TOML file), the
config classes and the TOML loaders either build a valid object or raise a one-line ValueError
that names a field it was given. Never another exception, and a valid scenario runs: simulate()
on it raises nothing (a diverging run warns and says so, which is an answer)."""

import math
import re
import tempfile
import warnings

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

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
from gpiftc import sweep as sweep_mod

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# ----------------------------------------------------------------------------- values
SPECIAL = st.sampled_from([0, 0.0, -1, -0.0, 1e-300, 1e300, 10**400, math.inf, -math.inf, math.nan, 2**64, 2**63])
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=4),
    st.binary(max_size=2),
    SPECIAL,
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**20), 10**20),
    st.lists(st.one_of(st.booleans(), st.text(max_size=2), st.floats()), max_size=3),
    st.dictionaries(st.sampled_from(["zz_a", "zz_b"]), st.integers(), max_size=2),
)


def num(lo, hi):
    if math.ceil(lo) > math.floor(hi):
        return st.floats(lo, hi)
    return st.one_of(st.floats(lo, hi), st.integers(math.ceil(lo), math.floor(hi)))


T_END = 0.03  # the scenarios drawn here are short, so that each valid one is simulated


class Inputs:
    """The input strategies, plausible only (bad=False: mostly valid objects, to be run) or
    plausible mixed with junk values, unknown keys and conflicting keys (bad=True)."""

    def __init__(self, bad: bool):
        self.bad = bad

    def either(self, good):
        """A plausible value, or sometimes junk (deferred: keeps the strategy's repr short)."""
        return st.deferred(lambda: st.one_of(good, good, good, JUNK)) if self.bad else good

    def vec(self, lo, hi):
        return st.one_of(num(lo, hi), st.lists(num(lo, hi), min_size=1, max_size=3 if self.bad else 1))

    def table(self, fields, extra=None, junk=()):
        """A dict with some of the fields; when bad, rarely an unknown key, or one of `junk`."""
        optional = {k: self.either(v) for k, v in fields.items()}
        plain = st.fixed_dictionaries(extra or {}, optional=optional)
        if not self.bad:
            return plain
        typo = st.fixed_dictionaries({**(extra or {}), "zz_typo": JUNK}, optional=optional)
        return st.deferred(lambda: st.one_of(plain, plain, plain, plain, typo, *junk))

    def kinded(self, kinds, junk_kind=True):
        """A table per kind ({kind: fields}); when bad, also a junk kind or a junk value."""
        tables = [self.table(f, {"kind": st.just(k)}) for k, f in kinds.items()]
        return st.one_of(*tables, *([self.table({"kind": JUNK}), JUNK] if self.bad and junk_kind else []))

    def plant_fields(self):
        n = num
        pendulum = {
            "L": n(0.05, 1.0),
            "M": n(0.0, 1.0),
            "m": n(0.0, 1.0),
            "N": n(1.0, 50.0),
            "J": n(1e-3, 0.1),
            "g": n(-10.0, 10.0),
            "B": n(0.0, 0.1),
            "Fc": n(0.0, 0.1),
        }
        arm = {
            "m1": n(1.0, 10.0),
            "m2": n(0.5, 5.0),
            "l1": n(0.1, 0.5),
            "lc1": n(0.0, 0.2),
            "lc2": n(0.0, 0.1),
            "I1": n(0.0, 0.3),
            "I2": n(0.005, 0.05),
            "g": n(0.0, 10.0),
            "B1": n(0.0, 0.3),
            "B2": n(0.0, 0.3),
            "Fc1": n(0.0, 0.1),
            "Fc2": n(0.0, 0.1),
        }
        return pendulum, arm

    def observer(self):
        roots = st.lists(num(-40.0, -1.0), min_size=3 if not self.bad else 1, max_size=8 if not self.bad else 9)
        lambdas = (
            st.lists(num(0.0, 100.0), min_size=1, max_size=9)
            if self.bad
            else st.sampled_from([[3.0, 3.0, 1.0], [40.0, 600.0, 4000.0, 1e4], [20.0, 100.0]])
        )
        order = st.integers(0, 7) if self.bad else st.integers(1, 6)
        paper = self.table({"zeta_o": num(0.5, 3.0), "omega_o": num(1.0, 20.0), "p_o": num(1.0, 20.0)})
        designs = [
            self.table({"bandwidth": num(1.0, 50.0), "order": order}),
            self.table({"roots": roots}),
            self.table({"lambdas": lambdas}),
            self.table({"paper": paper}),
        ]
        if self.bad:
            designs += [
                self.table({"roots": roots, "order": order}),
                self.table({"paper": paper, "order": order}),
                self.table(
                    {"roots": roots, "bandwidth": num(1.0, 50.0), "lambdas": st.just([3, 3, 1]), "paper": st.just({})}
                ),
                st.lists(num(0.0, 100.0), min_size=1, max_size=9),
                JUNK,
            ]
        return st.one_of(*designs)

    def gains(self):
        return {
            "zeta": self.vec(0.5, 10.0),
            "omega_n": self.vec(5.0, 60.0),
            "observer": self.observer(),
            "discretization": st.sampled_from(["zoh", "euler"]),
        }

    def scenario(self):
        pendulum, arm = self.plant_fields()
        plant = self.kinded({"pendulum": pendulum, "planar_arm": arm})
        nominal = self.kinded(
            {
                "pd_plus": {"kp": self.vec(10.0, 200.0), "kv": self.vec(5.0, 50.0)},
                "gpi": {**self.gains(), "observer_input": st.sampled_from(["commanded", "applied"])},
                "computed_torque": {
                    "kp": self.vec(10.0, 400.0),
                    "kv": self.vec(5.0, 40.0),
                    "compensate_friction": st.booleans(),
                },
            }
        )
        ftc = st.one_of(
            self.table(
                {
                    **self.gains(),
                    "injection": st.sampled_from(["reference", "torque"]),
                    "observer_input": st.sampled_from(["ftc_output", "applied_torque"]),
                    "threshold": self.vec(0.1, 10.0),
                    "prefilter_order": st.integers(0, 2),
                    "prefilter_cutoff": num(10.0, 1000.0),
                    "prefilter_damping": num(0.3, 2.0),
                }
            ),
            st.just(False),
        )
        v = self.vec
        trajectory = self.kinded(
            {
                "sinusoid": {
                    "amplitude": v(-2.0, 2.0),
                    "frequency": num(0.05, 5.0),
                    "offset": v(-1.0, 1.0),
                    "phase": num(-3.0, 3.0),
                },
                "rest_to_rest": {
                    "start": v(-1.0, 1.0),
                    "goal": v(-1.0, 1.0),
                    "duration": num(0.01, 5.0),
                    "t0": num(0.0, 1.0),
                },
                "constant": {"value": v(-1.0, 1.0)},
            }
        )
        onset = num(0.0, 2 * T_END) if self.bad else num(0.0, 1e-3)
        faults = {
            "actuator_fault": st.one_of(
                self.table(
                    {
                        "magnitude": v(-5.0, 5.0),
                        "onset": onset,
                        "shape": st.sampled_from(["step", "ramp", "sinusoid"]),
                        "frequency": num(0.1, 10.0),
                    }
                ),
                st.just(False),
            ),
            "sensor_fault": st.one_of(
                self.table({"bias": v(-0.1, 0.1), "drift": v(-0.1, 0.1), "onset": onset}), st.just(False)
            ),
            "parameter_fault": st.one_of(
                self.table(
                    {"name": st.sampled_from(["m", "B", "m2", "J", "B1"]), "delta": num(-0.001, 5.0), "onset": onset}
                ),
                st.just(False),
            ),
            "disturbance": st.one_of(
                self.table(
                    {
                        "offset": v(-0.1, 0.1),
                        "amplitude": v(0.0, 0.1),
                        "frequency": num(0.1, 10.0),
                        "phase": num(-3.0, 3.0),
                    }
                ),
                st.just(False),
            ),
        }
        fields = self.table(
            {
                "plant": plant,
                "model": plant,
                "nominal": nominal,
                "ftc": ftc,
                "trajectory": trajectory,
                **faults,
                "limits": self.table({"error_deg": num(0.1, 10.0), "torque": v(1.0, 200.0)}),
                "tau_max": v(1.0, 200.0),
                "dt": st.sampled_from([1e-3, 5e-4, 2e-4, 1e-4]),
                "integrator": st.sampled_from(["rk4", "semi_implicit_euler"]),
                "q0": v(-1.0, 1.0),
                "dq0": v(-1.0, 1.0),
                "noise_std": v(0.0, 1e-3),
                "seed": st.integers(0, 2**64 - 1),
                "decimation": st.integers(0, 20),
                "divergence_bound": num(10.0, 1e6),
            }
        )
        duration = st.fixed_dictionaries({"duration": self.either(num(2e-3, T_END))})
        return st.tuples(duration, fields).map(lambda dt: {**dt[0], **dt[1]})


GOOD, BAD = Inputs(bad=False), Inputs(bad=True)
SCENARIO = st.one_of(GOOD.scenario(), BAD.scenario())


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
    event("refused")
    msg = str(error)
    assert "\n" not in msg, msg
    word = r"(?![A-Za-z0-9_])"
    assert any(
        re.search(rf"(?<![A-Za-z0-9_]){re.escape(n)}" + (word if re.match(r"\w", n[-1:]) else ""), msg) for n in names
    ), f"{msg!r} names none of {sorted(names)}"


def runs(sc: Scenario):
    """A valid scenario simulates without raising (the short ones: a junk duration may be long)."""
    if sc.steps > T_END / 1e-4 + 1:
        event("valid, long: not run")
        return
    event("valid: simulated")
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
    "actuator_fault": st.sampled_from([None, ActuatorFault(1.0, onset=0.001), ActuatorFault(onset=5.0)]),
    "sensor_fault": st.sampled_from([None, SensorFault(bias=0.01, onset=0.0)]),
    "parameter_fault": st.sampled_from([None, ParameterFault("m", 1.0, onset=0.001), ParameterFault("m2", 1.0, 0.0)]),
    "disturbance": st.sampled_from([None, Disturbance(amplitude=0.02)]),
    "model": st.sampled_from([None, Pendulum(), PlanarArm()]),
    "limits": st.sampled_from([None, Limits(), Limits(error_deg=1.0), Limits(torque=[10.0, 5.0])]),
    "tau_max": BAD.vec(1.0, 200.0),
    "dt": st.sampled_from([1e-3, 1e-4]),
    "integrator": st.sampled_from(["rk4", "semi_implicit_euler"]),
    "q0": BAD.vec(-1.0, 1.0),
    "dq0": BAD.vec(-1.0, 1.0),
    "noise_std": BAD.vec(0.0, 1e-3),
    "seed": st.integers(0, 2**64 - 1),
    "decimation": st.integers(0, 20),
    "divergence_bound": num(10.0, 1e6),
}


@SETTINGS
@given(
    st.one_of(
        *(
            st.fixed_dictionaries(
                {"duration": num(2e-3, T_END)}, optional={k: inputs.either(v) for k, v in OBJECTS.items()}
            )
            for inputs in (GOOD, BAD)
        )
    )
)
def test_scenario_fields_are_type_checked_at_construction(kw):
    try:
        sc = Scenario(**kw)
    except ValueError as e:
        refused_by_name(e, set(kw))
        return
    runs(sc)


def _classes(inputs):
    v, pendulum, arm = inputs.vec, *inputs.plant_fields()
    onset = num(0.0, 1.0)
    return [
        (Pendulum, "pendulum", pendulum),
        (PlanarArm, "planar_arm", arm),
        (PdPlus, "nominal", {"kp": v(10.0, 200.0), "kv": v(5.0, 50.0)}),
        (GpiController, "nominal", {**inputs.gains(), "observer_input": st.sampled_from(["commanded", "applied"])}),
        (
            Ftc,
            "ftc",
            {
                **inputs.gains(),
                "threshold": v(0.1, 10.0),
                "prefilter_order": st.integers(0, 2),
                "prefilter_cutoff": num(10.0, 1000.0),
                "injection": st.sampled_from(["reference", "torque"]),
            },
        ),
        (
            ActuatorFault,
            "actuator_fault",
            {
                "magnitude": v(-5.0, 5.0),
                "onset": onset,
                "frequency": num(0.1, 10.0),
                "shape": st.sampled_from(["step", "ramp"]),
            },
        ),
        (SensorFault, "sensor_fault", {"bias": v(-0.1, 0.1), "drift": v(-0.1, 0.1), "onset": onset}),
        (ParameterFault, "parameter_fault", {"name": st.just("m"), "delta": num(-1.0, 5.0), "onset": onset}),
        (
            Disturbance,
            "disturbance",
            {"offset": v(-1.0, 1.0), "amplitude": v(0.0, 1.0), "frequency": num(0.1, 5.0), "phase": num(-3.0, 3.0)},
        ),
        (
            Sinusoid,
            "trajectory",
            {"amplitude": v(-2.0, 2.0), "frequency": num(0.05, 5.0), "offset": v(-1.0, 1.0), "phase": num(-3.0, 3.0)},
        ),
        (
            RestToRest,
            "trajectory",
            {"start": v(-1.0, 1.0), "goal": v(-1.0, 1.0), "duration": num(0.01, 5.0), "t0": num(0.0, 1.0)},
        ),
        (Constant, "trajectory", {"value": v(-1.0, 1.0)}),
        (Limits, "limits", {"error_deg": num(0.1, 10.0), "torque": v(1.0, 200.0)}),
    ]


@SETTINGS
@given(
    st.sampled_from(_classes(BAD)).flatmap(
        lambda c: st.tuples(st.just(c), st.fixed_dictionaries({}, optional={k: BAD.either(v) for k, v in c[2].items()}))
    )
)
def test_every_config_class_builds_or_names_the_field(case):
    (cls, prefix, _), kw = case
    try:
        obj = cls(**kw)
    except ValueError as e:
        refused_by_name(e, {f"{prefix}.{k}" for k in kw} | {f"{prefix}.observer"} | {f"{k}=" for k in kw})
        return
    event("valid")
    assert obj == cls(**kw)  # built the same way twice: plain values, nothing left to coerce later


GOOD_LAMBDAS = st.sampled_from(
    [[3.0, 3.0, 1.0], [40.0, 600.0, 4000.0, 1e4], (20.0, 100.0, 5.0), [[3.0, 3.0, 1.0], [6.0, 12.0, 8.0]]]
)


@SETTINGS
@given(
    st.one_of(
        st.tuples(st.just("lambdas"), GOOD_LAMBDAS),
        st.tuples(st.just("roots"), st.lists(num(-40.0, -0.5), min_size=3, max_size=8)),
        st.tuples(st.just("bandwidth"), st.tuples(num(0.5, 100.0), st.integers(1, 6))),
        st.tuples(st.just("paper"), st.tuples(num(0.5, 3.0), num(1.0, 30.0), num(1.0, 30.0))),
        st.tuples(
            st.just("lambdas"),
            st.one_of(
                JUNK,
                st.lists(BAD.either(num(0.0, 100.0)), max_size=9),
                st.lists(st.lists(num(0.0, 50.0), max_size=6), max_size=3),
            ),
        ),
        st.tuples(st.just("roots"), st.one_of(JUNK, st.lists(BAD.either(num(-50.0, 1.0)), max_size=9))),
        st.tuples(st.just("bandwidth"), st.tuples(BAD.either(num(0.1, 1e3)), BAD.either(st.integers(0, 7)))),
        st.tuples(
            st.just("paper"),
            st.tuples(BAD.either(num(0.1, 5.0)), BAD.either(num(0.1, 50.0)), BAD.either(num(0.1, 50.0))),
        ),
    )
)
def test_observer_designs_build_or_name_the_input(case):
    """Every way to give an observer: valid designs are Hurwitz of order 1..6, the rest refused."""
    how, value = case
    build = {
        "lambdas": lambda: ObserverDesign(value),
        "roots": lambda: ObserverDesign.from_roots(value),
        "bandwidth": lambda: ObserverDesign.bandwidth(*value),
        "paper": lambda: ObserverDesign.paper(*value),
    }[how]
    try:
        design = build()
    except ValueError as e:
        refused_by_name(e, {f"observer.{how}", "observer.order", "observer.lambdas", "observer.paper"})
        return
    event("valid")
    assert 1 <= design.order <= 6 and all(map(math.isfinite, np.ravel(design.lambdas)))


# ----------------------------------------------------------------------------- sweep TOML
def _sweep_tables(inputs):
    t, good = inputs.table, not inputs.bad
    paths = st.sampled_from(
        [
            "actuator_fault.magnitude",
            "plant.g",
            "nominal.kp",
            "seed",
            "ftc.observer.order",
            "dq0[0]",
            "tau_max",
            "integrator",
        ]
        + ([] if good else ["plant.B", "q0[1]", "dt"])
    )
    values = {
        "actuator_fault.magnitude": num(0.0, 5.0),
        "plant.g": num(0.0, 10.0),
        "nominal.kp": num(50.0, 150.0),
        "seed": st.integers(0, 9),
        "ftc.observer.order": st.integers(1, 6),
        "dq0[0]": num(-1.0, 1.0),
        "tau_max": num(1.0, 10.0),
        "integrator": st.sampled_from(["rk4", "semi_implicit_euler"]),
    }
    axis = (
        (lambda p: st.lists(values[p], min_size=1, max_size=2))
        if good
        else (
            lambda p: st.one_of(
                st.lists(inputs.either(num(0.0, 0.02)), max_size=3),
                t({"start": num(0.0, 0.01), "stop": num(0.0, 0.02), "num": st.integers(1, 3)}),
                t({"start": num(0.0, 0.01), "stop": num(0.0, 0.02), "step": num(0.005, 0.02)}),
                st.just(["rk4", "semi_implicit_euler"]),
                JUNK,
            )
        )
    )
    grid = paths.flatmap(lambda p: st.fixed_dictionaries({p: axis(p)}))
    dist = st.one_of(
        st.fixed_dictionaries({"uniform": st.lists(num(0.0, 0.02), min_size=2, max_size=2, unique=True).map(sorted)}),
        st.fixed_dictionaries({"normal": st.tuples(num(0.0, 0.01), num(0.001, 0.01)).map(list)}),
    )
    random = (
        st.fixed_dictionaries({"disturbance.offset": dist})
        if good
        else st.dictionaries(
            st.one_of(paths, st.just("disturbance.offset")), st.one_of(dist, t({"low": JUNK}), JUNK), max_size=2
        )
    )
    sweep_table = st.one_of(
        st.fixed_dictionaries(
            {"grid": grid},
            optional={
                "seed": st.integers(0, 5),
                "chunk_size": st.integers(1, 4),
                "stop_on_violation": st.booleans(),
                "threads": st.integers(0, 2),
            },
        ),
        st.fixed_dictionaries({"random": random, "samples": st.integers(1, 3)}, optional={"grid": grid}),
    )
    if inputs.bad:
        sweep_table = t(
            {
                "grid": inputs.either(grid),
                "random": inputs.either(random),
                "samples": st.integers(1, 3),
                "seed": st.integers(0, 5),
                "chunk_size": st.integers(1, 4),
                "out": st.text(max_size=4),
                "stop_on_violation": st.booleans(),
                "threads": st.integers(0, 2),
                "plot": t(
                    {
                        "map": t(
                            {
                                "x": paths,
                                "y": paths,
                                "value": st.sampled_from(["max_error_deg", "x"]),
                                "limit": num(0.1, 5.0),
                                "file": st.just("m.png"),
                            }
                        ),
                        "histogram": t({"magnitude": paths, "bins": st.integers(1, 30)}),
                    }
                ),
            }
        )
    scenario = st.sampled_from(
        [
            {"duration": 0.003, "dt": 1e-3, "actuator_fault": {"onset": 0.0}},
            {"duration": 0.003, "dt": 1e-3, "plant": {"kind": "planar_arm"}, "actuator_fault": {"onset": 0.001}},
        ]
    )
    if inputs.bad:
        scenario = st.one_of(scenario, st.just({"duration": 0.003, "dt": 1e-3}), JUNK)
    return st.fixed_dictionaries({"scenario": scenario, "sweep": sweep_table})


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(_sweep_tables(GOOD), _sweep_tables(BAD)))
def test_sweep_toml_loads_or_names_the_key(data):
    try:
        base, kw = sweep_mod.from_config(data, where="CFG")
        kw.pop("plot")
        kw.pop("out", None)
        definition = sweep_mod.SweepDefinition.build(
            base, kw.get("grid"), kw.get("random"), kw.get("samples"), validate=False
        )
        if definition.runs > 64:  # a valid sweep too large to run here (a junk step of 1e-9 s over 0.02 s, say)
            event("valid: too large to run")
            return
        with warnings.catch_warnings(), tempfile.TemporaryDirectory() as out:
            warnings.simplefilter("ignore")
            res = sweep_mod.sweep(base, out=out, progress=False, as_frame=False, **kw)
    except ValueError as e:
        refused_by_name(e, keys_in(data) - {"sweep"} | {"[sweep]", "[sweep.plot]", "grid", "random"})
        return
    event("valid: swept")
    assert len(res) >= 1

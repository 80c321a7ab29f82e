"""The tolerance search acts where the scenario's fault acts (its onset and joint), refuses a
fault that never acts, and says "no limit found up to X" instead of reporting X as a limit.
Checked against the closed form of PD+ under a constant actuator fault (e = f/K_p at steady
state, so the largest tolerated f is K_p · 2°) and against single kernel runs."""

import math
import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import ActuatorFault, Constant, Limits, ParameterFault, PdPlus, Pendulum, PlanarArm, Scenario, SensorFault
from gpiftc.search import fault_family, tolerance_limit
from gpiftc.sweep import Uniform, tolerance_limit_per_point

KP = 100.0
EXACT = KP * math.radians(2.0)  # largest tolerated constant actuator fault, N·m


def _pd(**kw):
    """PD+ (critically damped for the pendulum) on a constant reference: e → f/K_p, no overshoot."""
    base = dict(
        plant=Pendulum(B=0.0, Fc=0.0),
        nominal=PdPlus(kp=KP, kv=20.0),
        ftc=None,
        trajectory=Constant(0.5),
        disturbance=None,
        tau_max=math.inf,
        limits=Limits(error_deg=2.0, torque=1e6),
    )
    return Scenario(**{**base, **kw})


def _tolerant(sc):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gpiftc.simulate(sc, record=False).summary.tolerant


def test_the_search_acts_at_the_scenarios_own_onset():
    """A 5 s run with its fault at 1 s: the search must put the fault at 1 s (the old default
    onset, 10 s, never acted and gave 'magnitude 8192, limited_by None')."""
    sc = _pd(duration=5.0, actuator_fault=ActuatorFault(magnitude=1.0, onset=1.0))
    r = tolerance_limit(sc, "actuator", tol=1e-3)
    assert r.onset == 1.0 and r.joint == 0 and r.unit == "N·m"
    assert r.limit_found and r.limited_by == "error"
    assert abs(r.magnitude - EXACT) <= 1e-3 + 1e-6, (r.magnitude, EXACT)
    assert r.largest_tolerated == r.magnitude
    fault = lambda f: sc.replace(actuator_fault=ActuatorFault(magnitude=f, onset=1.0))
    assert _tolerant(fault(r.magnitude)) and not _tolerant(fault(r.first_failing))


def test_an_explicit_onset_overrides_the_scenarios():
    sc = _pd(duration=5.0, actuator_fault=ActuatorFault(magnitude=1.0, onset=4.0))
    r = tolerance_limit(sc, "actuator", tol=1e-3, onset=0.5)
    assert r.onset == 0.5 and abs(r.magnitude - EXACT) <= 1e-3 + 1e-6


def test_an_overdamped_loop_brackets_the_closed_form():
    """PD+ with K_v = 50 (overdamped): the reported magnitude is tolerated (at most K_p · 2°), the
    first failing one is not."""
    r = tolerance_limit(_pd(nominal=PdPlus(kp=KP, kv=50.0), duration=20.0), "actuator", tol=1e-3, onset=5.0)
    assert r.limited_by == "error"
    assert abs(r.magnitude - EXACT) <= 1e-3 + 1e-6, (r.magnitude, EXACT)
    assert r.magnitude <= EXACT + 1e-9  # the search reports a tolerated magnitude
    assert r.first_failing > EXACT - 1e-6


def test_a_tight_torque_limit_binds():
    """With a tight torque limit the torque binds: the controller must cancel f, so f* ≈ limit."""
    sc = _pd(nominal=PdPlus(), trajectory=Constant(0.0), duration=10.0, limits=Limits(error_deg=10.0, torque=1.0))
    r = tolerance_limit(sc, "actuator", tol=1e-4, onset=5.0)
    assert r.limited_by == "torque"
    # |τ| = f plus a small discrete-time overshoot of the overdamped PD+ loop: f* just below 1.
    assert 0.99 < r.magnitude <= 1.0 + 1e-4


@pytest.mark.parametrize(
    "kw, needle",
    [
        (
            dict(scenario=dict(duration=5.0)),
            "actuator_fault.onset = 10 s is at or after the end of the run (duration = 5 s)",
        ),
        (
            dict(scenario=dict(duration=5.0, actuator_fault=ActuatorFault(onset=6.0))),
            "actuator_fault.onset = 6 s is at or after the end of the run",
        ),
        (dict(scenario=dict(duration=5.0), onset=5.0), "onset = 5 s is at or after the end of the run"),
        (dict(scenario=dict(duration=5.0), family="mass", onset=7.0), "onset = 7 s"),
        (
            dict(scenario=dict(duration=5.0), family="sensor_bias"),
            "sensor_fault.onset = 10 s is at or after the end of the run",
        ),
        (dict(scenario=dict(duration=5.0), onset=-1.0), "actuator_fault.onset must be >= 0"),
    ],
)
def test_a_fault_that_never_acts_is_refused(kw, needle):
    with pytest.raises(ValueError) as e:  # by the Scenario itself, or by the search
        tolerance_limit(_pd(**kw.pop("scenario")), kw.pop("family", "actuator"), **kw)
    assert needle in str(e.value)


def test_no_limit_found_is_said_as_such():
    sc = _pd(duration=5.0, actuator_fault=ActuatorFault(magnitude=1.0, onset=1.0))
    r = tolerance_limit(sc, "actuator", tol=1e-3, max_magnitude=3.0)  # brackets 1, 2, 3: all below K_p·2°
    assert not r.limit_found
    assert r.magnitude is None and r.limited_by is None and r.first_failing is None
    assert r.searched_up_to == 3.0 and r.largest_tolerated == 3.0
    assert r.as_dict()["limit_found"] is False and r.as_dict()["searched_up_to"] == 3.0
    assert "no limit found up to 3 N·m" in r.describe()
    assert _tolerant(sc.replace(actuator_fault=ActuatorFault(magnitude=3.0, onset=1.0)))
    assert r.at_limit.tolerant and r.at_limit.max_error_deg < 2.0


def test_the_search_tries_max_magnitude_itself():
    """The bracket ends at max_magnitude (not at the last power of two below it)."""
    sc = _pd(duration=5.0, actuator_fault=ActuatorFault(magnitude=1.0, onset=1.0))
    r = tolerance_limit(sc, "actuator", tol=1e-3, max_magnitude=3.6)
    assert r.limit_found and abs(r.magnitude - EXACT) <= 1e-3 + 1e-6 and r.searched_up_to == 3.6


def _arm(**kw):
    base = dict(
        plant=PlanarArm(B1=0.0, B2=0.0),
        nominal=PdPlus(kp=KP, kv=20.0),
        ftc=None,
        trajectory=Constant([0.3, 0.5]),
        disturbance=None,
        duration=5.0,
        tau_max=math.inf,
        limits=Limits(error_deg=2.0, torque=1e6),
    )
    return Scenario(**{**base, **kw})


def test_the_joint_comes_from_the_scenarios_fault_or_is_given():
    sc = _arm(actuator_fault=ActuatorFault(magnitude=[0.0, 1.0], onset=1.0))
    own = tolerance_limit(sc, "actuator", tol=1e-3)
    assert own.joint == 1 and own.onset == 1.0
    assert abs(own.magnitude - EXACT) <= 2e-3, own.magnitude
    on_joint = lambda f: sc.replace(actuator_fault=ActuatorFault(magnitude=[0.0, f], onset=1.0))
    assert _tolerant(on_joint(own.magnitude)) and not _tolerant(on_joint(own.first_failing))
    assert tolerance_limit(sc, "actuator", tol=1e-3, joint=0).joint == 0
    with pytest.raises(ValueError, match="joint must be an integer in 0..1, got 2"):
        tolerance_limit(sc, "actuator", joint=2)


@pytest.mark.parametrize("magnitude", [[1.0, 1.0], 1.0])
def test_a_fault_on_several_joints_needs_a_joint(magnitude):
    sc = _arm(actuator_fault=ActuatorFault(magnitude=magnitude, onset=1.0))
    with pytest.raises(ValueError, match=r"acts on joints \[0, 1\]: give joint="):
        tolerance_limit(sc, "actuator")


def test_units_and_the_scenarios_other_fault_fields_are_kept():
    sc = _pd(duration=5.0)
    assert fault_family(sc, "actuator", onset=1.0).unit == "N·m"
    ramp = fault_family(sc.replace(actuator_fault=ActuatorFault(shape="ramp", onset=1.0)), "actuator")
    assert ramp.unit == "N·m/s" and ramp(2.0).actuator_fault.shape == "ramp"
    assert ramp(2.0).actuator_fault.magnitude == (2.0,)
    assert fault_family(sc, "mass", onset=1.0).unit == "kg"
    assert fault_family(sc, "parameter:J", onset=1.0).unit == "kg·m²"
    drift = fault_family(sc.replace(sensor_fault=SensorFault(drift=0.01, onset=2.0)), "sensor_bias")
    assert drift.unit == "rad" and drift.onset == 2.0 and drift(0.1).sensor_fault.drift == (0.01,)
    own = fault_family(sc.replace(parameter_fault=ParameterFault("m", 1.0, 3.0)), "mass")
    assert own.onset == 3.0 and own(2.0).parameter_fault.delta == 2.0
    with pytest.raises(ValueError, match="parameter_fault is on 'L'"):
        fault_family(sc.replace(parameter_fault=ParameterFault("L", 0.1, 1.0)), "mass")


def test_the_lockstep_search_refuses_a_fault_that_never_acts():
    base = Scenario(duration=1.5, dt=2e-4)  # no actuator fault: its default onset (10 s) is after the run
    with pytest.raises(
        ValueError,
        match=r"actuator_fault.onset = 10 s is at or after the end of the run "
        r"\(duration = 1.5 s\)",
    ):
        tolerance_limit_per_point(base, random={"plant.B": Uniform(0.0, 0.05)}, samples=2, high=8.0, tol=1e-1)
    with pytest.raises(ValueError, match=r"actuator_fault.onset = 2 s is at or after the end of the run"):
        tolerance_limit_per_point(
            base.replace(actuator_fault=ActuatorFault(onset=0.5)),
            grid={"actuator_fault.onset": [0.5, 2.0]},
            high=8.0,
            tol=1e-1,
        )


def test_the_lockstep_search_says_where_no_limit_was_found():
    base = _pd(duration=5.0, dt=2e-4, actuator_fault=ActuatorFault(onset=1.0))
    r = tolerance_limit_per_point(base, grid={"nominal.kp": [50.0, 200.0]}, high=2.0, tol=1e-2, as_frame=False)
    # K_p·2° = 1.75 N·m (limit found below 2) and 6.98 N·m (none up to 2)
    assert list(r["limit_found"]) == [True, False]
    assert abs(r["tolerated"][0] - 50.0 * math.radians(2.0)) <= 1e-2 + 1e-6
    assert r["tolerated"][1] == 2.0 and r["limited_by"][1] == "" and np.isnan(r["first_failing"][1])


def test_the_lockstep_search_builds_its_runs_in_batches(monkeypatch):
    import gpiftc.sweep.tolerance as sw

    base = Scenario(duration=1.0, dt=2e-4, actuator_fault=ActuatorFault(onset=0.3))
    kw = dict(random={"plant.B": Uniform(0.0, 0.05)}, samples=5, seed=2, high=8.0, tol=5e-2, as_frame=False)
    whole = tolerance_limit_per_point(base, **kw)
    monkeypatch.setattr(sw, "_TOLERANCE_BATCH", 2)
    sizes = []
    batch = sw._batch
    monkeypatch.setattr(sw, "_batch", lambda scs, *a: sizes.append(len(scs)) or batch(scs, *a))
    batched = tolerance_limit_per_point(base, **kw)
    assert max(sizes) == 2 and sizes[:3] == [2, 2, 1]
    for name in whole.dtype.names:
        np.testing.assert_array_equal(whole[name], batched[name], err_msg=name)

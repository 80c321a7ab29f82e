"""A nominal controller written in Python (gpiftc.PythonController): the same trajectory as the
built-in controller it restates, in simulate and in Controller loops; its failures raised as
Python exceptions naming the tick; bad input refused with a ValueError."""

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gpiftc
from gpiftc import ActuatorFault, Controller, Ftc, PdPlus, Pendulum, PlanarArm, PythonController, Scenario, simulate
from gpiftc.dynamics import gravity, inertia


def pd_plus_in_python(model, kp=100.0, kv=50.0):
    """Eqs. (20)-(21) on a one-joint design model (C = 0), from gpiftc.dynamics: the kernel's
    PdPlus restated in Python."""

    def output(q, dq, q_d, dq_d, ddq_d):
        return kp * (q_d - q) + kv * (dq_d - dq) + inertia(model, q) @ ddq_d + gravity(model, q)

    return output


def _fault():
    return ActuatorFault(shape="step", magnitude=0.5, onset=0.1)


# One FTC reading for both controllers compared (left at None, the Ftc's reading follows the
# nominal controller: the paper's around PdPlus, the ADRC arrangement around a PythonController).
PAPER_READING = Ftc(observer=gpiftc.ObserverDesign.paper(), injection="reference", observer_input="ftc_output")


def _scenario(nominal, ftc=True, **kw):
    sc = Scenario(
        plant=Pendulum(), nominal=nominal, ftc=PAPER_READING, duration=0.3, decimation=1, actuator_fault=_fault(), **kw
    )
    return sc if ftc else sc.replace(ftc=None)


@pytest.mark.parametrize("ftc", [True, False])
def test_python_pd_plus_gives_the_kernels_pd_plus_trajectory_in_simulate(ftc):
    sc = _scenario(PdPlus(), ftc)
    mine = simulate(sc.replace(nominal=PythonController(pd_plus_in_python(sc.design_model))))
    theirs = simulate(sc)
    for name in ("q", "dq", "q_n", "tau_cmd", "tau_ftc", "zhat1"):
        np.testing.assert_allclose(getattr(mine, name), getattr(theirs, name), rtol=0, atol=1e-12, err_msg=name)
    assert mine.summary.max_error_deg == pytest.approx(theirs.summary.max_error_deg, abs=1e-10)
    assert theirs.summary.max_error_deg > 0.01  # the fault moved the plant: the comparison means something


@pytest.mark.parametrize("ftc", [True, False])
def test_python_pd_plus_gives_the_kernels_pd_plus_torque_in_controller_loops(ftc):
    sc = _scenario(PdPlus(), ftc)
    python = sc.replace(nominal=PythonController(pd_plus_in_python(sc.design_model)))
    ours, theirs = Controller(python), Controller(sc)
    rng = np.random.default_rng(1)
    for k in range(300):
        q, dq = rng.normal(scale=0.1, size=2)
        ref = (math.sin(k * 1e-3), math.cos(k * 1e-3), -math.sin(k * 1e-3))
        a, b = ours.step(q, dq, *ref), theirs.step(q, dq, *ref)
        for key in ("tau", "tau_ftc", "q_nominal", "zhat1"):
            np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-12, err_msg=f"{key} at tick {k}")
        assert a["status"] == b["status"]


def test_update_and_reset_are_called_with_the_applied_torque():
    calls = {"update": [], "reset": 0}

    def reset():
        calls["reset"] += 1

    sc = _scenario(PdPlus(), tau_max=1.0)
    nominal = PythonController(pd_plus_in_python(sc.design_model), update=calls["update"].append, reset=reset)
    c = Controller(sc.replace(nominal=nominal))
    assert calls["reset"] >= 2  # both copies (plant loop, nominal model loop) start from time 0
    calls["update"].clear()
    out = c.step(0.5, 0.0, 0.0, 0.0, 0.0)  # far off: saturated
    assert len(calls["update"]) == 2  # the nominal model's loop, then the plant's
    np.testing.assert_array_equal(calls["update"][1], out["tau"])
    assert abs(out["tau"][0]) == 1.0 and "saturated" in out["flags"]


def _raising_at(k, exc=None):
    """PD+ that raises when called for tick k (counted in calls: two per tick)."""
    exc = exc if exc is not None else ZeroDivisionError("boom")
    state = {"calls": 0}
    inner = pd_plus_in_python(Scenario().design_model)

    def output(*args):
        if state["calls"] // 2 == k:
            raise exc
        state["calls"] += 1
        return inner(*args)

    return output


def test_an_exception_in_simulate_is_raised_with_its_type_and_tick():
    sc = _scenario(PdPlus()).replace(nominal=PythonController(_raising_at(1234)))
    with pytest.raises(ZeroDivisionError, match=r"at tick 1234 \(t = 0\.1234 s\): ZeroDivisionError: boom") as info:
        simulate(sc)
    assert isinstance(info.value.__cause__, ZeroDivisionError) and str(info.value.__cause__) == "boom"
    assert info.value.__cause__.__traceback__ is not None  # where it was raised is kept


def test_an_exception_in_a_controller_loop_is_raised_at_its_tick_and_again_until_reset():
    sc = _scenario(PdPlus()).replace(nominal=PythonController(_raising_at(7, KeyError("gain"))))
    c = Controller(sc)
    for _ in range(7):
        c.step(0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(KeyError, match="at tick 7"):
        c.step(0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(KeyError, match="at tick 7"):  # not called again: the first failure stands
        c.torque(0.0, 0.0, 0.0, 0.0, 0.0)


def test_an_exception_type_that_takes_no_message_is_raised_as_runtime_error():
    class Picky(Exception):
        def __init__(self, a, b):
            super().__init__(a, b)

    sc = _scenario(PdPlus()).replace(nominal=PythonController(_raising_at(3, Picky(1, 2))))
    with pytest.raises(RuntimeError, match=r"at tick 3 .*Picky") as info:
        simulate(sc)
    assert isinstance(info.value.__cause__, Picky)


def test_a_failing_update_or_reset_is_raised_too():
    sc = _scenario(PdPlus())
    out = pd_plus_in_python(sc.design_model)

    def update(tau):
        raise ValueError("update broke")

    with pytest.raises(ValueError, match=r"at tick 0 .*update broke"):
        simulate(sc.replace(nominal=PythonController(out, update=update)))

    def reset():
        raise OSError("reset broke")

    with pytest.raises(OSError, match="reset broke"):
        Controller(sc.replace(nominal=PythonController(out, reset=reset)))


@pytest.mark.parametrize(
    "value, shown",
    [
        (np.zeros(2), r"shape \(2,\), expected \(1,\)"),
        (np.zeros((1, 1)), r"shape \(1, 1\), expected \(1,\)"),
        (np.float64(0.0), r"shape \(\), expected \(1,\)"),
        ("torque", r"returned 'torque', not an array of 1 floats"),
        (None, r"returned None, not an array of 1 floats"),
        (np.array([True]), "not an array of 1 floats"),
    ],
)
def test_a_wrong_return_value_is_a_value_error_naming_it_and_the_tick(value, shown):
    sc = _scenario(PdPlus()).replace(nominal=PythonController(lambda *a: value))
    with pytest.raises(ValueError, match=r"^nominal controller at tick 0 \(t = 0 s\): output returned ") as info:
        simulate(sc)
    assert re.search(shown, str(info.value)), str(info.value)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(0, 3), min_size=0, max_size=3).filter(lambda s: s != [2]))
def test_any_shape_but_n_is_refused_on_the_arm(shape):
    sc = Scenario(plant=PlanarArm(), duration=0.01, nominal=PythonController(lambda *a: np.zeros(shape)))
    with pytest.raises(ValueError, match=r"output returned .*expected \(2,\)"):
        simulate(sc, record=False)


@pytest.mark.filterwarnings("ignore::gpiftc.DivergenceWarning")
def test_a_nan_torque_is_held_like_a_built_in_controllers():
    sc = _scenario(PdPlus()).replace(nominal=PythonController(lambda *a: np.array([math.nan])))
    out = Controller(sc).step(0.0, 0.0, 0.0, 0.0, 0.0)
    assert out["tau"][0] == 0.0 and {"diverged", "non_finite_state"} & set(out["flags"])
    result = simulate(sc, record=False)  # no exception: a NaN torque is the cascade's business
    assert result.summary.non_finite_ticks == sc.steps


@pytest.mark.parametrize("field", ["output", "update", "reset"])
@pytest.mark.parametrize("value", [1.0, "f", [print]])
def test_a_non_callable_is_refused_naming_the_field(field, value):
    kw = {"output": print, field: value}
    with pytest.raises(ValueError, match=rf"nominal\.{field} must be callable"):
        PythonController(**kw)


def test_a_file_cannot_name_a_python_controller():
    with pytest.raises(ValueError, match="nominal.kind = 'python' cannot come from a file"):
        Scenario.from_dict({"nominal": {"kind": "python", "output": "my.module:f"}})


def test_the_stability_check_is_skipped_and_a_batch_runs_on_one_thread():
    from gpiftc.analysis.stability import _analysable
    from gpiftc.simulate import simulate_batch

    sc = _scenario(PdPlus())
    python = sc.replace(nominal=PythonController(pd_plus_in_python(sc.design_model)))
    assert _analysable(python) is None and _analysable(sc) is not None
    faults = [0.2, 0.5, 1.0]
    mine = simulate_batch([python.replace(actuator_fault=ActuatorFault(magnitude=m, onset=0.1)) for m in faults])
    theirs = simulate_batch([sc.replace(actuator_fault=ActuatorFault(magnitude=m, onset=0.1)) for m in faults])
    np.testing.assert_allclose(mine["max_error_deg"], theirs["max_error_deg"], rtol=0, atol=1e-10)


def test_a_failure_in_a_batch_names_the_run():
    from gpiftc.simulate import simulate_batch

    sc = _scenario(PdPlus())
    good = sc.replace(nominal=PythonController(pd_plus_in_python(sc.design_model)))
    bad = sc.replace(nominal=PythonController(_raising_at(5)))
    with pytest.raises(ZeroDivisionError, match=r"run 1: nominal controller raised at tick 5"):
        simulate_batch([good, bad], threads=2)


def test_exported():
    assert gpiftc.PythonController is PythonController
    assert gpiftc.config.NOMINALS["python"] is PythonController
    assert PythonController(print).ftc_defaults["injection"] == "torque"
    around = Scenario(nominal=PythonController(print)).ftc
    assert around.injection == "torque" and around.observer_input == "applied_torque"
    assert around.detection == "fault_estimate"
    assert isinstance(Ftc(), Ftc)


def test_the_example_prints_what_the_robot_page_says():
    """examples/python_controller.py: the Python PD+ and the built-in one give the same run."""
    import os
    import subprocess
    import sys

    root = os.path.join(os.path.dirname(__file__), os.pardir)
    p = subprocess.run(
        [sys.executable, os.path.join(root, "examples", "python_controller.py")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    page = open(os.path.join(root, "docs", "your-robot.md"), encoding="utf-8").read()
    printed = re.findall(r"It prints \(`tests/test_python_controller.py` runs it\):\n```\n(.*?)```", page, re.S)
    assert printed and p.stdout.strip() == printed[0].strip()
    assert "max |q - q_builtin| = 0.0e+00 rad" in p.stdout

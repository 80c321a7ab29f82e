"""gpiftc.analysis.linearize: the whole sampled loop of a Scenario, linearized, predicts what the
kernel (gpiftc.simulate, the independent reference) does: stability on both sides of each loop's
stability boundary in dt, the response to a small step actuator fault on the pendulum, the arm and
the Panda, and the edges of the admissible model-inertia mismatch."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gpiftc import (
    ActuatorFault,
    ComputedTorque,
    Ftc,
    GpiController,
    ParameterFault,
    PdPlus,
    Pendulum,
    PlanarArm,
    PythonController,
    Scenario,
    Sinusoid,
    simulate,
)
from gpiftc import analysis
from gpiftc.analysis import Linearization, largest_stable_dt, linearize
from gpiftc.dynamics import gravity
from rest_probe import envelope_rate, rest_probe

PENDULUM = Pendulum(Fc=0.0)  # no Coulomb friction: the linear regime (viscous friction stays)
ARM = PlanarArm(Fc1=0.0, Fc2=0.0)


def _quiet(build, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build(*args, **kwargs)


def _probe(dt, plant=PENDULUM, at=0.3, offset=0.01, **kw):
    """At rest at q* = at (a constant reference) but for q(0) = q* + offset; no disturbance, no
    saturation. A GPI inner loop must first learn g(q*): those loops run at q* = 0."""
    return rest_probe(dt, plant, at, offset, **kw)


def _simulated_growth(sc, rho):
    """The kernel run's growth per tick of q − q_d and q − q_n (inf if it diverged), over enough
    ticks for the slowest mode to change by e^20 (at least 40, at most 4e5)."""
    steps = int(min(4e5, max(40, 20 / abs(math.log(rho)))))
    r = _quiet(simulate, _quiet(sc.replace, duration=steps * sc.dt))
    if not r.summary.bounded:
        return math.inf
    return max(envelope_rate(r.q - r.q_d), envelope_rate(r.q - r.q_n))


# ============================================================================ stability around the boundary
LOOPS = {
    "PD+ alone": dict(ftc=None),
    "GPI alone": dict(ftc=None, nominal=GpiController(), at=0.0),
    "computed torque alone": dict(ftc=None, nominal=ComputedTorque()),
    "FTC(PD+), reference × ftc_output (literal)": dict(ftc=Ftc()),
    "FTC(PD+), reference × applied_torque": dict(ftc=Ftc(observer_input="applied_torque")),
    "FTC(PD+), torque × applied_torque": dict(ftc=Ftc(injection="torque", observer_input="applied_torque")),
    "FTC(GPI), literal": dict(ftc=Ftc(), nominal=GpiController(), at=0.0),
    "FTC(computed torque), its defaults (torque × applied_torque)": dict(ftc=Ftc(), nominal=ComputedTorque()),
}


@pytest.mark.parametrize("loop", list(LOOPS))
def test_radius_decides_stability_as_the_kernel_does_around_the_boundary(loop):
    """The largest stable dt of the linear model (bisection on its verdict), then at 0.9, 1.1 and
    2 times it: the kernel run decays where the spectral radius is below 1 and grows where it is
    above."""
    kw = LOOPS[loop]
    boundary = largest_stable_dt(lambda dt: linearize(_probe(dt, **kw)).stable, 0.05, lowest=1e-7)
    assert boundary is not None and boundary < 0.05
    for factor in (0.9, 1.1, 2.0):
        sc = _probe(boundary * factor, **kw)
        lin = linearize(sc)
        assert lin.neutral_modes == 0 and lin.stable == (lin.spectral_radius < 1.0)
        assert lin.stable == (factor < 1.0), (loop, factor, lin.spectral_radius)
        growth = _simulated_growth(sc, lin.spectral_radius)
        assert (growth < 0.0) == lin.stable, (loop, boundary * factor, lin.spectral_radius, growth)


def test_torque_injection_with_the_literal_observer_input_is_unstable_at_every_dt():
    """τ_FTC as a torque, observer told H⁻¹τ_FTC: unstable in continuous time (a pole at
    +0.253 ± 0.633j rad/s), so at every dt; the kernel's error grows at that rate."""
    for dt in (2e-5, 1e-4):
        sc = _probe(dt, ftc=Ftc(injection="torque"))
        lin = linearize(sc)
        slow = lin.continuous_poles[np.argmax(lin.continuous_poles.real)]
        assert not lin.stable and lin.spectral_radius > 1.0
        assert slow.real == pytest.approx(0.2526, rel=2e-3) and abs(slow.imag) == pytest.approx(0.633, rel=2e-3)
        assert _simulated_growth(sc, lin.spectral_radius) > 0.0


def test_radius_and_poles_are_the_scenario_analysis():
    """linearize at the worst point agrees with sampled_stability (the warnings' check), and the
    continuous poles are log(eig A)/dt."""
    sc = _quiet(Scenario, duration=2.0)
    lin = linearize(sc)
    assert lin.spectral_radius == pytest.approx(analysis.sampled_stability(sc).radius, rel=1e-12)
    z = np.linalg.eigvals(lin.A)
    np.testing.assert_allclose(
        np.sort_complex(lin.continuous_poles), np.sort_complex(np.log(z) / lin.dt), rtol=1e-6, atol=1e-6
    )
    assert lin.spectral_radius == pytest.approx(np.abs(z).max(), rel=1e-12)


# ============================================================================ the response to a step fault
def _peak_errors(sc, magnitude, duration):
    """The predicted and the simulated max |q − q_d| after a step fault from t = 0, and the
    largest difference of τ_p (about the torque that holds the plant at q*) over the run."""
    sc = _quiet(sc.replace, actuator_fault=ActuatorFault(magnitude=magnitude, onset=0.0), duration=duration, q0=None)
    lin = linearize(sc)
    _, y = lin.step_response(magnitude, duration)
    r = _quiet(simulate, sc)
    n = sc.plant.dof
    tau_star = gravity(sc.plant, lin.q)
    tau_gap = np.abs(y[:, n:] - (r.tau_plant - tau_star)).max() / np.abs(y[:, n:]).max()
    return np.abs(y[:, :n]).max(), np.abs(r.tracking_error).max(), tau_gap


def _panda():
    from gpiftc import Urdf
    from gpiftc.robots import EXAMPLE_ROBOTS, RobotsExtraMissing, example_robot_urdf, robots_module

    try:  # gpiftc._robots is built always, and loads only where the robots extra put Pinocchio
        robots_module()
        path = example_robot_urdf("panda")
    except RobotsExtraMissing as e:
        pytest.skip(f"the robots extra is not installed ({e})")
    return Urdf(path, joints=EXAMPLE_ROBOTS["panda"][1])


PANDA_AT = (0.0, 0.3, 0.0, -1.5, 0.0, 1.8, 0.0)
STEPS = {
    "pendulum, FTC(PD+)": (lambda: _probe(1e-4), 0.01, 3.0),
    "pendulum, FTC(GPI)": (lambda: _probe(1e-4, nominal=GpiController(), at=0.0), 0.01, 3.0),
    "pendulum, FTC(computed torque)": (lambda: _probe(1e-4, nominal=ComputedTorque()), 0.01, 2.0),
    "pendulum, PD+ alone": (lambda: _probe(1e-4, ftc=None), 0.01, 2.0),
    "arm, FTC(PD+)": (lambda: _probe(1e-4, plant=ARM, at=(0.3, 0.6)), (0.1, -0.05), 2.0),
    "Panda, FTC(PD+)": (lambda: _probe(1e-4, plant=_panda(), at=PANDA_AT), (0, 0, 0, 0.5, 0, 0, 0), 1.0),
    "Panda, FTC(computed torque)": (
        lambda: _probe(1e-4, plant=_panda(), at=PANDA_AT, nominal=ComputedTorque()),
        (0.2, 0, 0, 0, 0, 0, 0.1),
        1.0,
    ),
}


@pytest.mark.parametrize("case", list(STEPS))
def test_predicted_peak_error_of_a_step_fault_matches_the_kernel(case):
    """A small step actuator fault on a loop resting at a constant reference: the linear model's
    peak error is the kernel's within 5 % (to a few ppm in fact), and so is its τ_p."""
    build, magnitude, duration = STEPS[case]
    predicted, simulated, tau_gap = _peak_errors(build(), magnitude, duration)
    assert predicted == pytest.approx(simulated, rel=0.05), (case, predicted, simulated)
    assert predicted == pytest.approx(simulated, rel=1e-3)
    assert tau_gap < 1e-2


# ============================================================================ the model-inertia mismatch
def _mismatched(k, dt=1e-4, **kw):
    """The design model's inertia k times the plant's (J scaled: J is 99.9 % of H)."""
    model = PENDULUM.without_friction().with_parameter("J", PENDULUM.J * k)
    return _probe(dt, model=model, **kw)


MISMATCH = {
    "FTC(PD+), literal": (dict(ftc=Ftc()), (0.1, 1.0), (1.0, 1000.0)),
    "FTC(computed torque)": (dict(ftc=Ftc(), nominal=ComputedTorque()), (0.1, 1.0), (1.0, 1000.0)),
}


@pytest.mark.parametrize("loop", list(MISMATCH))
def test_admissible_inertia_mismatch_matches_the_kernel_at_its_edges(loop):
    """The range of k = H_model/H_plant in which the linear model is stable, found by bisection
    on its verdict; 5 % inside each edge the kernel run decays, 5 % outside it grows."""
    kw, low, high = MISMATCH[loop]
    edges = [(_edge(kw, *low), +1)]
    if high is not None:
        edges.append((_edge(kw, *high), -1))
    for k, inside in edges:
        for factor, stable in ((1 + 0.05 * inside, True), (1 - 0.05 * inside, False)):
            sc = _mismatched(k * factor, **kw)
            lin = linearize(sc)
            assert lin.stable == stable, (loop, k * factor, lin.spectral_radius)
            growth = _simulated_growth(sc, lin.spectral_radius)
            assert (growth < 0.0) == stable, (loop, k * factor, lin.spectral_radius, growth)


def _edge(kw, a, b, rel=1e-3):
    """The k between a and b where the linear model's verdict changes (bisection)."""
    stable_a = linearize(_mismatched(a, **kw)).stable
    assert stable_a != linearize(_mismatched(b, **kw)).stable
    while b / a > 1 + rel:
        mid = math.sqrt(a * b)
        a, b = (mid, b) if linearize(_mismatched(mid, **kw)).stable == stable_a else (a, mid)
    return math.sqrt(a * b)


# ============================================================================ the operating point
def test_at_picks_the_reference_and_none_picks_the_worst_point():
    """On the arm the loop at rest depends on q (H(q₂), the gravity stiffness): at=None is the
    largest spectral radius of the 9 points t = 0, T/8, …, T, the earliest on a tie."""
    sc = _quiet(Scenario, plant=ARM, trajectory=Sinusoid(amplitude=(1.0, 1.5), offset=(0.3, 0.2)), duration=5.0)
    points = [linearize(sc, at=t) for t in np.linspace(0.0, 5.0, analysis.REST_POINTS)]
    radii = [p.spectral_radius for p in points]
    assert max(radii) - min(radii) > 1e-6  # the points differ
    worst = linearize(sc)
    assert worst.spectral_radius == max(radii) and worst.at == points[int(np.argmax(radii))].at
    np.testing.assert_array_equal(worst.A, linearize(sc, at=worst.at).A)
    q_d = sc.trajectory.sample(np.array([1.3]), 2)[0][0]
    np.testing.assert_allclose(linearize(sc, at=1.3).q, q_d, rtol=0, atol=0)


def test_a_parameter_fault_is_in_the_plant_from_its_onset():
    """26 kg more (f₂, §4.4) from 1 s: at 0.5 s the healthy plant, at 1.5 s the faulty one; the
    worst point is taken over both."""
    sc = _quiet(Scenario, parameter_fault=ParameterFault("m", 26.0, onset=1.0), duration=2.0)
    healthy = sc.replace(parameter_fault=None)
    before, after = linearize(sc, at=0.5), linearize(sc, at=1.5)
    np.testing.assert_array_equal(before.A, linearize(healthy, at=0.5).A)
    assert not np.allclose(after.A, linearize(healthy, at=1.5).A)
    assert linearize(sc).spectral_radius >= max(after.spectral_radius, linearize(healthy).spectral_radius)


# ============================================================================ shapes, names, python-control
@pytest.mark.parametrize("plant", ["pendulum", "arm", "panda"])
def test_shapes_and_names(plant):
    p = {"pendulum": lambda: PENDULUM, "arm": lambda: ARM, "panda": _panda}[plant]()
    n = p.dof
    lin = linearize(_quiet(Scenario, plant=p, duration=1.0), at=0.0)
    size = 2 * n + 2 * n + 5 * n  # plant, nominal model, FTC observer (p = 3: 5 states per joint)
    assert lin.A.shape == (size, size) and lin.B.shape == (size, n)
    assert lin.C.shape == (2 * n, size) and lin.D.shape == (2 * n, n)
    assert len(lin.state_names) == size == len(set(lin.state_names))
    if n == 1:
        assert lin.input_names == ("f_a",) and lin.output_names == ("e", "tau_plant")
        assert lin.state_names[:4] == ("q", "dq", "q_n", "dq_n")
    else:
        assert lin.input_names == tuple(f"f_a[{i}]" for i in range(n))
        assert lin.output_names == tuple(f"{y}[{i}]" for y in ("e", "tau_plant") for i in range(n))
        assert lin.state_names[:2] == ("q[0]", "q[1]") and "ftc_obs[1].z3" in lin.state_names
    np.testing.assert_array_equal(lin.D[n:], np.eye(n))  # τ_p = τ + f
    np.testing.assert_array_equal(lin.D[:n], 0.0)


def test_every_block_is_named():
    sc = _quiet(Scenario, nominal=GpiController(), ftc=Ftc(prefilter_order=2), duration=1.0)
    names = linearize(sc, at=0.0).state_names
    assert names[:2] == ("q", "dq")
    assert names[2:7] == tuple(f"inner_obs.{c}" for c in ("e1", "e2", "z1", "z2", "z3"))
    assert "nominal_obs.z1" in names and names[-2:] == ("prefilter.y", "prefilter.dy")


def test_to_control_gives_a_sampled_state_space():
    control = pytest.importorskip("control")
    lin = linearize(_probe(1e-4, plant=ARM, at=(0.3, 0.6)))
    sys = lin.to_control()
    assert sys.dt == 1e-4 and sys.ninputs == 2 and sys.noutputs == 4
    assert list(sys.input_labels) == list(lin.input_names) and list(sys.output_labels) == list(lin.output_names)
    resp = control.step_response(sys, T=np.arange(2000) * 1e-4)
    t, y = lin.step_response((1.0, 0.0), 0.2)
    np.testing.assert_allclose(resp.outputs[:, 0, :].T, y, rtol=1e-9, atol=1e-12)
    bode = control.frequency_response(sys[0, 0], np.logspace(-1, 2, 20))  # the data of control.bode_plot
    assert np.all(np.isfinite(bode.magnitude)) and np.all(bode.magnitude > 0)
    gain_margin, phase_margin, *_ = _quiet(control.stability_margins, sys[0, 0])  # 'frd' fallback: a warning
    assert np.isfinite(gain_margin) and np.isfinite(phase_margin)


def test_to_control_names_the_package_when_it_is_missing(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_control(name, *args, **kwargs):
        if name == "control":
            raise ImportError("No module named 'control'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_control)
    with pytest.raises(ImportError, match="python-control"):
        linearize(_probe(1e-4)).to_control()


def test_repr_is_short():
    text = repr(linearize(_probe(1e-4)))
    assert text.startswith("Linearization(states=9,") and "spectral_radius=0.99992" in text and len(text) < 200


# ============================================================================ bad input
def test_a_python_controller_has_no_linear_model():
    sc = _quiet(Scenario, nominal=PythonController(lambda q, dq, q_d, dq_d, ddq_d: np.zeros(1)), duration=1.0)
    with pytest.raises(ValueError, match="nominal.*PythonController"):
        linearize(sc)


@pytest.mark.parametrize("scenario", [None, 1.0, "scenario.toml", {"dt": 1e-4}, PdPlus()])
def test_not_a_scenario(scenario):
    with pytest.raises(ValueError, match="scenario must be a gpiftc.Scenario"):
        linearize(scenario)


SCENARIO = _quiet(Scenario, duration=2.0)


@settings(max_examples=60, deadline=None)
@given(
    st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).filter(lambda t: not 0.0 <= t <= 2.0),
        st.sampled_from([math.nan, math.inf, -math.inf, True, "1.0", [1.0], 2.0 + 1e-9, -1e-300]),
    )
)
def test_at_outside_the_run_is_refused_naming_it(at):
    with pytest.raises(ValueError, match=r"^at must be") as info:
        linearize(SCENARIO, at=at)
    assert repr(at) in str(info.value)


@settings(max_examples=30, deadline=None)
@given(st.one_of(st.floats(0.0, 2.0), st.integers(0, 2)))
def test_any_time_in_the_run_is_accepted(at):
    lin = linearize(SCENARIO, at=at)
    assert isinstance(lin, Linearization) and lin.at == float(at) and lin.stable


def test_step_response_refuses_a_bad_magnitude_or_duration():
    lin = linearize(_probe(1e-4))
    for magnitude in (math.nan, (1.0, 2.0), "a", None):
        with pytest.raises(ValueError, match="^magnitude must"):
            lin.step_response(magnitude, 0.1)
    with pytest.raises(ValueError, match="duration"):
        lin.step_response(1.0, -1.0)

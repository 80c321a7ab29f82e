"""The computed-torque nominal controller, τ = H(q)(q̈_d + K_v ė + K_p e) + C(q, q̇) q̇ + g(q):
on the exact model its error obeys ë + K_v ė + K_p e = 0, so it tracks to the sampling's precision
from a matched start; a constant torque f leaves q − q_d = H(q)⁻¹ f / K_p; the FTC loop around it
removes that; bad gains are refused by name."""

import math
import os
import sys
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gpiftc
from cli_run import assert_one_line_error, run_cli
from gpiftc import ActuatorFault, ComputedTorque, Constant, PdPlus, Pendulum, PlanarArm, Scenario, _core

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_impl as ref  # noqa: E402

FRICTIONLESS = {"pendulum": Pendulum(B=0.0, Fc=0.0), "planar_arm": PlanarArm(B1=0.0, B2=0.0)}


def _exact(plant, **kw):
    """The nominal loop alone on the exact model: no disturbance, no noise, started on q_d(0)."""
    return Scenario(plant=plant, model=plant, ftc=None, disturbance=None, decimation=1, **kw)


def _run(sc):
    with warnings.catch_warnings():
        warnings.simplefilter("error", gpiftc.DivergenceWarning)
        r = gpiftc.simulate(sc)
    assert r.summary.bounded and r.summary.steps_run == sc.steps
    return r


def _params(plant):
    return dict(zip(gpiftc.config.parameter_names(plant.kind), plant.values()))


def _zoh_bound(sc, kp):
    """The sampled loop's error bound, per joint. With τ held over a step the exact model gives
    ë + K_v ė + K_p e = δ(t), δ = H⁻¹ τ̇_d (t − t_k) to first order (τ_d: the inverse dynamics of
    the reference); for K_v² ≥ 4 K_p the impulse response is ≥ 0 with integral 1/K_p, so
    |e| ≤ dt max|H⁻¹ τ̇_d| / K_p. τ_d from the independent plain-Python model (reference_impl)."""
    p, kind = _params(sc.plant), sc.plant.kind
    q, dq, ddq = sc.reference()
    tau = np.array([np.array(ref._matvec(ref.inertia(kind, p, a), c)) +
                    np.array(ref._matvec(ref.coriolis(kind, p, a, b), b)) + np.array(ref.gravity(kind, p, a))
                    for a, b, c in zip(q, dq, ddq)])  # fmt: skip
    dtau = np.gradient(tau, sc.dt, axis=0)
    rho = np.array([np.linalg.solve(np.array(ref.inertia(kind, p, a)), d) for a, d in zip(q, dtau)])
    return sc.dt * np.max(np.abs(rho), axis=0) / np.asarray(kp)


@pytest.mark.parametrize("kind", ["pendulum", "planar_arm"])
def test_exact_model_tracks_to_the_sampling_precision(kind):
    plant = FRICTIONLESS[kind]
    ct = ComputedTorque()
    assert ct.kv[0] ** 2 >= 4 * ct.kp[0]  # the default is critically damped
    errors = {}
    for dt in (1e-4, 5e-5):
        sc = _exact(plant, nominal=ct, dt=dt, duration=5.0)
        e = np.max(np.abs(_run(sc).tracking_error), axis=0)
        bound = _zoh_bound(sc, np.broadcast_to(ct.kp, (plant.dof,)))
        print(f"{kind} dt={dt:g}: max|q - q_d| = {e} rad, bound dt·max|H⁻¹τ̇_d|/K_p = {bound}")
        assert np.all(e <= 1.05 * bound)  # 5 %: the second-order terms of δ
        errors[dt] = e
    # first order in dt: the zero-order hold, not a model error (RK4's own error is O(dt⁴))
    ratio = errors[1e-4] / errors[5e-5]
    assert np.all((ratio > 1.8) & (ratio < 2.2)), ratio


def test_friction_compensation_is_an_option_off_by_default():
    """The true plant has friction and the model is exact: compensating it tracks to the sampling's
    precision (plus the Coulomb sign flips inside a step); not compensating it leaves the friction
    torque over H K_p, as the default (and PD+, which never compensates friction) does."""
    plant = Pendulum()  # B = 0.01 N m s/rad, Fc = 0.01 N m
    assert ComputedTorque().compensate_friction is False
    assert _core.ComputedTorqueConfig().compensate_friction is False
    kp = ComputedTorque().kp[0]
    H, omega = plant.inertia, math.sqrt(kp)
    runs = {
        name: _run(_exact(plant, nominal=nominal, duration=10.0))
        for name, nominal in (
            ("compensated", ComputedTorque(compensate_friction=True)),
            ("default", ComputedTorque()),
            ("pd_plus", PdPlus()),
        )
    }
    err = {k: float(np.max(np.abs(r.tracking_error))) for k, r in runs.items()}
    sc = _exact(plant.without_friction(), nominal=ComputedTorque(), duration=10.0)
    # smooth part as above, plus a 2 Fc jump of the friction torque inside one step at each velocity
    # reversal: an impulse 2 Fc dt / H into t e^{-ωt}, whose peak is 1 / (e ω)
    bound = _zoh_bound(sc, [kp])[0] + 2 * plant.Fc * sc.dt / H / (math.e * omega)
    print(f"max|q - q_d|: {err}; compensated bound {bound:.3g}")
    assert err["compensated"] <= bound
    # not compensated: q − q_d follows H⁻¹ (B q̇ + Fc sign q̇) / K_p (critically damped: no overshoot)
    dq_max = float(np.max(np.abs(sc.reference()[1])))
    assert 0.95 * plant.Fc / (H * kp) <= err["default"] <= 1.05 * (plant.Fc + plant.B * dq_max) / (H * kp)
    assert err["default"] > 100 * err["compensated"]
    assert err["pd_plus"] > 10 * err["compensated"]  # PD+ never compensates friction


def test_constant_fault_leaves_the_inverse_inertia_over_kp_on_the_pendulum():
    """ë + K_v ė + K_p e = −H⁻¹ f: e_ss = f / (H K_p) (PD+: f / K_p). The pendulum's H is constant,
    so this holds along the sinusoid too; tolerance: the sampling bound above (the transient has
    decayed to e^{-3ω}(1 + 3ω) ~ 1e-12 of e_ss by the window)."""
    plant, f = FRICTIONLESS["pendulum"], 0.05
    ct = ComputedTorque()
    sc = _exact(plant, nominal=ct, duration=5.0, actuator_fault=ActuatorFault(f, onset=1.0))
    r = _run(sc)
    late = r.t >= 4.0
    e_ss = f / (plant.inertia * ct.kp[0])
    np.testing.assert_allclose(r.tracking_error[late, 0], e_ss, rtol=0, atol=_zoh_bound(sc, ct.kp)[0])
    assert np.max(np.abs(r.tracking_error[r.t < 1.0])) <= _zoh_bound(sc, ct.kp)[0]
    pd = _run(sc.replace(nominal=PdPlus()))  # the same fault on PD+: f / K_p, its slow pole
    # −K_p/K_v = −2 rad/s leaving e^{-6} = 0.25 % of it 3 s after the onset
    np.testing.assert_allclose(pd.tracking_error[late, 0], f / PdPlus().kp[0], rtol=5e-3)


def test_constant_fault_on_the_arm_at_rest_solves_kp_e_equals_inverse_inertia_f():
    """At rest the fixed point is K_p (q − q_d) = H(q)⁻¹ f with H at the final q: solved here by
    iteration on the plain-Python model (reference_impl), compared to 1e-6 of |e|."""
    plant, f, q_d = FRICTIONLESS["planar_arm"], np.array([1.0, -0.4]), np.array([0.4, -0.7])
    ct = ComputedTorque(kp=[100.0, 400.0], kv=[20.0, 40.0])
    fault = ActuatorFault(list(f), onset=0.0)
    sc = _exact(plant, nominal=ct, duration=4.0, trajectory=Constant(list(q_d)), actuator_fault=fault)
    e = _run(sc).tracking_error[-1]
    p, expected = _params(plant), np.zeros(2)
    for _ in range(50):
        expected = np.linalg.solve(np.array(ref.inertia("planar_arm", p, list(q_d + expected))), f) / ct.kp
    np.testing.assert_allclose(e, expected, rtol=1e-6)
    assert not np.allclose(expected, f / np.array(ct.kp), rtol=0.5)  # not PD+'s f / K_p


def test_ftc_around_computed_torque_removes_the_fault_and_alarms_after_it():
    t_f, f = 4.0, 1.0  # above the pendulum's 0.79 N m threshold on |f̂| (K_p H: what ±1 on ẑ₁ stands for)
    sc = Scenario(nominal=ComputedTorque(), duration=10.0, actuator_fault=ActuatorFault(f, onset=t_f))
    ftc, alone = _run(sc), _run(sc.replace(ftc=None))

    def late(r):
        return float(np.max(np.abs(r.tracking_error[r.t >= t_f + 2.0])))

    print(f"post-fault max|q - q_d|: FTC {late(ftc):.3g} rad, computed torque alone {late(alone):.3g} rad")
    assert late(ftc) <= 0.5 * late(alone)
    assert late(alone) >= 0.5 * f / (sc.plant.inertia * ComputedTorque().kp[0])  # the fault does act
    s = ftc.summary
    assert s.fault_onset == t_f and s.first_alarm_time is not None and s.first_alarm_time > t_f
    assert not s.false_alarm and not ftc.alarm[ftc.t < t_f].any() and ftc.alarm[ftc.t >= t_f].any()
    quiet = _run(sc.replace(actuator_fault=None))
    assert quiet.summary.first_alarm_time is None and not quiet.alarm.any()


def test_controller_from_python_equals_simulate():
    sc = Scenario(nominal=ComputedTorque(compensate_friction=True), duration=0.2, decimation=1)
    r = gpiftc.simulate(sc)
    c = gpiftc.Controller(sc)
    q_d, dq_d, ddq_d = sc.reference()
    for k in range(0, sc.steps, 97):
        if k == 0:
            c.reset(r.q[0], r.dq[0])
        out = None
        while round(c.time / sc.dt) <= k:
            i = int(round(c.time / sc.dt))
            out = c.step(r.q[i], r.dq[i], q_d[i], dq_d[i], ddq_d[i])
        np.testing.assert_allclose(out["tau"], r.tau_applied[k], rtol=0, atol=1e-12)


def test_the_kind_is_read_from_a_table_and_from_the_cli(tmp_path):
    table = {"nominal": {"kind": "computed_torque", "kp": 400.0, "kv": 40.0, "compensate_friction": True}}
    sc = Scenario.from_dict(table)
    assert sc.nominal == ComputedTorque(400.0, 40.0, True)
    spec = sc.to_spec()
    assert spec.nominal.controller.kind == _core.NominalKind.computed_torque
    ct = spec.nominal.controller.computed_torque
    assert ct.kp == [400.0] and ct.kv == [40.0]
    assert spec.nominal.controller.computed_torque.compensate_friction is True
    cfg = tmp_path / "ct.toml"
    cfg.write_text('duration = 0.5\n[nominal]\nkind = "computed_torque"\nkp = 400.0\nkv = 40.0\n')
    p = run_cli("simulate", cfg)
    assert p.returncode == 0, p.stderr
    assert '"bounded": true' in p.stdout
    cfg.write_text('duration = 0.5\n[nominal]\nkind = "computed_torque"\nkp = -4.0\n')
    assert_one_line_error(run_cli("simulate", cfg), "computed_torque.kp", "-4")
    cfg.write_text('duration = 0.5\n[nominal]\nkind = "computed_torque"\ncompensate_friction = "yes"\n')
    assert_one_line_error(run_cli("simulate", cfg), "computed_torque.compensate_friction", "'yes'")
    cfg.write_text('duration = 0.5\n[nominal]\nkind = "computed_torque"\nzeta = 1.0\n')
    assert_one_line_error(run_cli("simulate", cfg), "unknown key 'zeta'")


# ----------------------------------------------------------------------------- bad input
BAD_GAIN = st.one_of(
    st.floats(max_value=0.0),
    st.sampled_from([math.inf, -math.inf, math.nan, 0, -1]),
    st.integers(max_value=0),
)
NOT_A_NUMBER = st.one_of(st.booleans(), st.text(max_size=3), st.none(), st.dictionaries(st.text(max_size=1), st.none()))


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(["kp", "kv"]), bad=BAD_GAIN, index=st.integers(0, 1))
def test_a_non_positive_or_non_finite_gain_is_refused_by_name(field, bad, index):
    gains = [100.0, 100.0]
    gains[index] = bad
    with pytest.raises(ValueError) as e:
        ComputedTorque(**{field: gains})
    assert f"computed_torque.{field}[{index}]" in str(e.value) and repr(float(bad)) in str(e.value)
    with pytest.raises(ValueError) as e:
        ComputedTorque(**{field: bad})
    assert f"computed_torque.{field}" in str(e.value) and repr(float(bad)) in str(e.value)


@settings(max_examples=60, deadline=None)
@given(field=st.sampled_from(["kp", "kv"]), bad=NOT_A_NUMBER)
def test_a_gain_that_is_not_a_number_is_refused_not_coerced(field, bad):
    with pytest.raises(ValueError, match=f"computed_torque.{field}"):
        ComputedTorque(**{field: bad})
    with pytest.raises(ValueError, match=f"computed_torque.{field}"):
        ComputedTorque(**{field: [1.0, bad]})


@settings(max_examples=40, deadline=None)
@given(bad=st.one_of(st.integers(), st.floats(), st.text(max_size=3), st.none()))
def test_compensate_friction_takes_only_a_bool(bad):
    with pytest.raises(ValueError, match="computed_torque.compensate_friction must be true or false"):
        ComputedTorque(compensate_friction=bad)


@pytest.mark.parametrize("n", [2, 3])
def test_a_gain_of_the_wrong_length_is_refused(n):
    with pytest.raises(ValueError, match=f"computed_torque.kp has {n} entries, the plant has 1 degrees of freedom"):
        Scenario(nominal=ComputedTorque(kp=[100.0] * n))
    c = Scenario(nominal=ComputedTorque(), duration=0.01).to_spec()  # the kernel refuses it too
    c.nominal.controller.computed_torque.kv = [20.0] * n
    with pytest.raises(ValueError, match=f"computed_torque.kv must have 1 entry, got {n}"):
        _core.simulate(c, *Scenario(duration=0.01).reference())
    c.nominal.controller.computed_torque.kv = [-2.0]
    with pytest.raises(ValueError, match="computed_torque.kv must be positive and finite, got -2.0"):
        _core.simulate(c, *Scenario(duration=0.01).reference())

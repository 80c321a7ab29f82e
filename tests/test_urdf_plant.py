"""A URDF robot as a plant (gpiftc.Urdf, the robots extra): the dynamics the simulator integrates,
the closed loop, energy, and what bad input gets.

References: the planar arm written as a URDF against gpiftc.PlanarArm (its closed form, and the
closed loop of the fixed-size kernel), the Panda against Pinocchio's own Python API, and energy
conservation of the free robot."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

pinocchio = pytest.importorskip("pinocchio")

import gpiftc  # noqa: E402
from gpiftc import dynamics, robots  # noqa: E402
from robot_files import planar_arm_urdf  # noqa: E402

PANDA_ARM = robots.EXAMPLE_ROBOTS["panda"][1]


@pytest.fixture(scope="module")
def panda_path():
    return str(robots.example_robot_urdf("panda"))


def arm_as_urdf(tmp_path, arm: gpiftc.PlanarArm, joint_type: str = "revolute") -> gpiftc.Urdf:
    path = tmp_path / f"arm_{joint_type}.urdf"
    path.write_text(planar_arm_urdf(arm, joint_type), encoding="utf-8")
    friction = {"shoulder.damping": arm.B1, "elbow.damping": arm.B2}
    friction.update({"shoulder.friction": arm.Fc1, "elbow.friction": arm.Fc2})
    return gpiftc.Urdf(str(path), gravity=(0.0, 0.0, -arm.g), parameters=friction)


@pytest.mark.parametrize("joint_type", ["revolute", "continuous"])
def test_the_arm_as_a_urdf_has_the_arms_dynamics(tmp_path, joint_type):
    arm = gpiftc.PlanarArm()
    urdf = arm_as_urdf(tmp_path, arm, joint_type)
    assert urdf.dof == 2 and urdf.joint_names == ("shoulder", "elbow")
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, dq, tau = rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2), rng.uniform(-5, 5, 2)
        np.testing.assert_allclose(dynamics.inertia(urdf, q), dynamics.inertia(arm, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(dynamics.bias(urdf, q, dq), dynamics.bias(arm, q, dq), rtol=0, atol=1e-12)
        np.testing.assert_allclose(dynamics.gravity(urdf, q), dynamics.gravity(arm, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(dynamics.friction(urdf, dq), dynamics.friction(arm, dq), rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            dynamics.forward_dynamics(urdf, q, dq, tau),
            dynamics.forward_dynamics(arm, q, dq, tau),
            rtol=1e-10,
            atol=1e-10,
        )


def _arm_scenario(plant, **kw):
    return gpiftc.Scenario(
        plant=plant,
        trajectory=gpiftc.Sinusoid(amplitude=(math.pi / 4, math.pi / 4), frequency=0.2),
        tau_max=(150.0, 15.0),
        limits=gpiftc.Limits(error_deg=2.0, torque=(150.0, 15.0)),
        duration=4.0,
        actuator_fault=gpiftc.ActuatorFault(magnitude=(2.0, 0.5), onset=2.0),
        ftc=gpiftc.Ftc(threshold=(1.0, 0.3)),  # the same detector (the file's effort limits are not the arm's)
        **kw,
    )


@pytest.mark.parametrize("joint_type", ["revolute", "continuous"])
@pytest.mark.parametrize("nominal", [gpiftc.PdPlus(), gpiftc.GpiController(zeta=2.0, omega_n=20.0)])
def test_the_arm_as_a_urdf_gives_the_arms_closed_loop(tmp_path, joint_type, nominal):
    arm = gpiftc.PlanarArm()
    urdf = arm_as_urdf(tmp_path, arm, joint_type)
    a = gpiftc.simulate(_arm_scenario(arm, nominal=nominal))
    b = gpiftc.simulate(_arm_scenario(urdf, nominal=nominal))
    for name in ("q", "dq"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-9, err_msg=name)
    # The torques are the states' rounding differences times the loop's gains (K_p = 100 and the
    # observer's λ₀ = 2·10⁵): relative agreement.
    for name in ("tau_applied", "zhat1"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-7, atol=1e-9, err_msg=name)
    assert a.summary.first_alarm_time == b.summary.first_alarm_time


def test_the_panda_dynamics_are_pinocchios(panda_path):
    urdf = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    full = pinocchio.buildModelFromUrdf(panda_path)
    data = full.createData()
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, dq = rng.uniform(-1.5, 1.5, 7), rng.uniform(-2, 2, 7)
        qf, vf = np.concatenate([q, [0.0, 0.0]]), np.concatenate([dq, [0.0, 0.0]])
        M = pinocchio.crba(full, data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(dynamics.inertia(urdf, q), M[:7, :7], rtol=0, atol=1e-10)
        np.testing.assert_allclose(
            dynamics.bias(urdf, q, dq), pinocchio.nonLinearEffects(full, data, qf, vf)[:7], rtol=0, atol=1e-10
        )


def test_a_free_robot_conserves_energy_under_rk4(panda_path):
    urdf = gpiftc.Urdf(panda_path, joints=PANDA_ARM).without_friction()
    kernel = robots.robots_module()
    steps, dt = 100_000, 1e-4  # 10 s
    q0, dq0 = [0.3, -0.5, 0.2, -1.8, 0.1, 1.6, 0.4], [0.5, -0.3, 0.4, 0.2, -0.6, 0.3, 0.8]
    q, dq = kernel.integrate_plant(urdf._plant_config(), gpiftc._core.Integrator.rk4, dt, q0, dq0, np.zeros((steps, 7)))
    model = pinocchio.buildModelFromUrdf(panda_path)
    data = model.createData()

    def energy(k):
        qf, vf = np.concatenate([q[k], [0.0, 0.0]]), np.concatenate([dq[k], [0.0, 0.0]])
        return pinocchio.computeKineticEnergy(model, data, qf, vf) + pinocchio.computePotentialEnergy(model, data, qf)

    e0 = energy(0)
    drift = max(abs(energy(k) - e0) for k in range(0, steps + 1, 5000))
    kinetic = pinocchio.computeKineticEnergy(model, data, np.concatenate([q0, [0, 0]]), np.concatenate([dq0, [0, 0]]))
    assert drift <= 1e-6 * kinetic, (drift, kinetic)


@pytest.mark.parametrize("nominal", [gpiftc.PdPlus(), gpiftc.ComputedTorque()], ids=["pd_plus", "computed_torque"])
def test_the_ftc_on_the_panda_halves_the_error_and_alarms_after_the_fault(panda_path, nominal):
    """A 5 N m step on joint 4 at t_f = 1 s, with the Panda's defaults (detection on |f̂| above 5 %
    of the effort limits: 4.35 N m on joint 4): the FTC at least halves the post-fault error of
    the nominal loop alone, alarms after t_f and not before, and f̂ settles on the fault."""
    plant = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    fault = gpiftc.ActuatorFault(magnitude=(0, 0, 0, 5.0, 0, 0, 0), onset=1.0)
    base = gpiftc.Scenario(plant=plant, nominal=nominal, duration=2.0, actuator_fault=fault)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no stability warning with the defaults
        with_ftc = gpiftc.simulate(base)
    without = gpiftc.simulate(base.replace(ftc=None))
    assert with_ftc.summary.bounded and without.summary.bounded
    after = with_ftc.t >= 1.0
    e_ftc = np.abs(with_ftc.tracking_error[after]).max()
    e_nom = np.abs(without.tracking_error[after]).max()
    assert e_ftc <= 0.5 * e_nom, (e_ftc, e_nom)
    s = with_ftc.summary
    assert s.first_alarm_time is not None and 1.0 <= s.first_alarm_time < 1.5 and not s.false_alarm
    assert not with_ftc.alarm[with_ftc.t < 1.0].any()
    assert s.max_fault_estimate_before_onset < base.ftc.threshold[3]
    assert s.fault_estimate[3] == pytest.approx(5.0, rel=0.05)
    healthy = gpiftc.simulate(base.replace(actuator_fault=None), record=False).summary
    assert healthy.first_alarm_time is None
    controller = gpiftc.Controller(base)
    assert controller.dof == 7


def test_the_step_controller_and_the_simulator_agree_on_a_robot(panda_path):
    sc = gpiftc.Scenario(plant=gpiftc.Urdf(panda_path, joints=PANDA_ARM), duration=0.05)
    result = gpiftc.simulate(sc)
    controller = gpiftc.Controller(sc)
    q_d, dq_d, ddq_d = sc.reference()
    out = controller.step(result.q[0], result.dq[0], q_d[0], dq_d[0], ddq_d[0])
    np.testing.assert_allclose(out["tau"], result.tau_applied[0], rtol=0, atol=1e-12)


def test_parameters_are_named_and_faults_refuse_unphysical_values(panda_path):
    plant = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    names = plant.parameter_names()
    assert "panda_link7.mass" in names and "payload.mass" in names and "panda_joint4.damping" in names
    assert plant.parameter("payload.mass") == 0.0
    heavier = plant.with_parameter("payload.mass", 2.0)
    q = np.zeros(7)
    assert not np.allclose(dynamics.gravity(heavier, q + 0.3), dynamics.gravity(plant, q + 0.3))
    with pytest.raises(ValueError, match=r"panda_link7\.mass must be positive"):
        plant.with_parameter("panda_link7.mass", -1.0)
    with pytest.raises(ValueError, match="has no parameter 'nope.mass'"):
        gpiftc.Scenario(plant=plant, parameter_fault=gpiftc.ParameterFault(name="nope.mass", delta=1.0))


def test_bad_urdf_input_is_refused_by_name(tmp_path, panda_path):
    with pytest.raises(ValueError, match="urdf.path: no such file"):
        gpiftc.Urdf(str(tmp_path / "missing.urdf"))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>", encoding="utf-8")
    with pytest.raises(ValueError, match="urdf.path"):
        gpiftc.Urdf(str(bad))
    with pytest.raises(ValueError, match="urdf.joints: .*no joint 'panda_joint9'"):
        gpiftc.Urdf(panda_path, joints=["panda_joint1", "panda_joint9"])
    with pytest.raises(ValueError, match="urdf.parameters: the robot has no parameter"):
        gpiftc.Urdf(panda_path, joints=PANDA_ARM, parameters={"panda_finger_joint1.damping": 1.0})
    with pytest.raises(ValueError, match="urdf.gravity must have 3 entries"):
        gpiftc.Urdf(panda_path, gravity=(0.0, -9.81))
    with pytest.raises(ValueError, match=r"q must be a vector of 7 entries"):
        dynamics.inertia(gpiftc.Urdf(panda_path, joints=PANDA_ARM), np.zeros(6))


def test_without_the_robots_extra_urdf_names_it(monkeypatch, panda_path):
    def missing():
        raise robots.RobotsExtraMissing(robots.EXTRA_HINT)

    monkeypatch.setattr(robots, "robots_module", missing)
    with pytest.raises(ImportError, match=r"pip install 'gpiftc\[robots\]'"):
        gpiftc.Urdf(panda_path)


def test_the_core_module_refuses_a_urdf_run_naming_the_extra():
    c = gpiftc._core.RunConfig()
    c.nominal.model.kind = gpiftc._core.PlantKind.urdf
    with pytest.raises(ValueError, match=r"gpiftc\[robots\]"):
        gpiftc._core.check_plant(c.nominal.model)


def test_a_toml_urdf_path_is_taken_from_the_toml_files_directory(tmp_path):
    arm = gpiftc.PlanarArm()
    sub = tmp_path / "robots"
    sub.mkdir()
    (sub / "arm.urdf").write_text(planar_arm_urdf(arm), encoding="utf-8")
    data = {"plant": {"kind": "urdf", "path": "robots/arm.urdf", "gravity": [0.0, 0.0, -arm.g]}, "duration": 0.01}
    sc = gpiftc.Scenario.from_dict(data, directory=str(tmp_path))
    assert sc.plant.path == str(sub / "arm.urdf") and sc.plant.dof == 2
    with pytest.raises(ValueError, match="urdf.path: no such file"):
        gpiftc.Scenario.from_dict(data, directory=str(sub))
    toml = tmp_path / "run.toml"
    toml.write_text('duration = 0.01\n[plant]\nkind = "urdf"\npath = "robots/arm.urdf"\n', encoding="utf-8")
    from cli_run import assert_one_line_error, run_cli

    p = run_cli("simulate", toml, "--csv", tmp_path / "trace.csv", cwd="/")
    assert p.returncode == 0, p.stderr
    (tmp_path / "bad.toml").write_text('[plant]\nkind = "urdf"\npath = "nowhere.urdf"\n', encoding="utf-8")
    assert_one_line_error(run_cli("simulate", tmp_path / "bad.toml", cwd="/"), "urdf.path: no such file")


def test_the_readme_robot_example_prints_what_the_readme_says(tmp_path, monkeypatch, capsys):
    from test_readme import _example

    block, printed = _example("Example: your robot (URDF)")
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip() == printed.strip()


def test_a_reference_outside_the_joint_limits_is_refused_by_joint(panda_path):
    plant = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    lower, upper = plant.info["lower"], plant.info["upper"]
    lo, hi = gpiftc.config.trajectories._reference_range(plant.defaults().trajectory, 7)
    assert np.all(lo >= lower) and np.all(hi <= upper)  # the default motion stays inside
    with pytest.raises(ValueError, match=r"trajectory: joint panda_joint4 \(index 3\) goes over .* outside its URDF"):
        gpiftc.Scenario(plant=plant, trajectory=gpiftc.Constant(value=(0, 0, 0, 0.5, 0, 1.0, 0)))
    with pytest.raises(ValueError, match="joint panda_joint1"):
        gpiftc.Scenario(plant=plant, trajectory=gpiftc.RestToRest(start=0.0, goal=(3.5, 0, 0, -1, 0, 1, 0)))


def test_a_link_mass_parameter_is_the_urdf_with_that_mass(tmp_path, panda_path):
    """panda_link7.mass = 3 kg (its rotational inertia scaled with it) gives the H(q), C q̇ + g of
    the Panda's URDF rewritten with that <mass> and <inertia>, loaded from the file."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(panda_path)
    inertial = next(link for link in tree.getroot().iter("link") if link.get("name") == "panda_link7").find("inertial")
    old = float(inertial.find("mass").get("value"))
    new = 3.0
    inertial.find("mass").set("value", repr(new))
    tensor = inertial.find("inertia")
    for k, v in tensor.attrib.items():
        tensor.set(k, repr(float(v) * new / old))
    rewritten = tmp_path / "panda_heavy_link7.urdf"
    tree.write(rewritten)
    by_parameter = gpiftc.Urdf(panda_path, joints=PANDA_ARM).with_parameter("panda_link7.mass", new)
    by_file = gpiftc.Urdf(str(rewritten), joints=PANDA_ARM)
    assert by_file.parameter("panda_link7.mass") == pytest.approx(new)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, dq = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        h_par, h_file = dynamics.inertia(by_parameter, q), dynamics.inertia(by_file, q)
        np.testing.assert_allclose(h_par, h_file, rtol=0, atol=1e-12)
        b_par, b_file = dynamics.bias(by_parameter, q, dq), dynamics.bias(by_file, q, dq)
        np.testing.assert_allclose(b_par, b_file, rtol=0, atol=1e-11)
    assert not np.allclose(h_par, dynamics.inertia(gpiftc.Urdf(panda_path, joints=PANDA_ARM), q))


def _rewritten_link7(tmp_path, panda_path, mass=None, com=None):
    """The Panda's URDF with panda_link7's <mass> (its <inertia> scaled with it) and/or its
    <inertial><origin xyz> replaced, written to tmp_path."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(panda_path)
    inertial = next(link for link in tree.getroot().iter("link") if link.get("name") == "panda_link7").find("inertial")
    if mass is not None:
        old = float(inertial.find("mass").get("value"))
        inertial.find("mass").set("value", repr(mass))
        tensor = inertial.find("inertia")
        for k, v in tensor.attrib.items():
            tensor.set(k, repr(float(v) * mass / old))
    if com is not None:
        inertial.find("origin").set("xyz", " ".join(repr(float(c)) for c in com))
    rewritten = tmp_path / "panda_rewritten_link7.urdf"
    tree.write(rewritten)
    return str(rewritten)


def _same_dynamics(a, b, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(5):
        q, dq = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        np.testing.assert_allclose(dynamics.inertia(a, q), dynamics.inertia(b, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(dynamics.bias(a, q, dq), dynamics.bias(b, q, dq), rtol=0, atol=1e-11)


def test_a_link_com_parameter_is_the_urdf_with_that_centre_of_mass(tmp_path, panda_path):
    """panda_link7.com.{x,y,z} are the URDF's <inertial><origin xyz>; moving them, alone and
    together with the link's mass, gives the H(q), C q̇ + g of the URDF rewritten that way."""
    import xml.etree.ElementTree as ET

    base = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    inertial = next(link for link in ET.parse(panda_path).getroot().iter("link") if link.get("name") == "panda_link7")
    urdf_com = [float(c) for c in inertial.find("inertial").find("origin").get("xyz").split()]
    assert [base.parameter(f"panda_link7.com.{a}") for a in "xyz"] == pytest.approx(urdf_com, abs=1e-15)
    com = (urdf_com[0] + 0.05, urdf_com[1] - 0.02, urdf_com[2] + 0.1)
    moved = base
    for axis, value in zip("xyz", com):
        moved = moved.with_parameter(f"panda_link7.com.{axis}", value)
    _same_dynamics(moved, gpiftc.Urdf(_rewritten_link7(tmp_path, panda_path, com=com), joints=PANDA_ARM))
    heavier_and_moved = moved.with_parameter("panda_link7.mass", 2.5)
    by_file = gpiftc.Urdf(_rewritten_link7(tmp_path, panda_path, mass=2.5, com=com), joints=PANDA_ARM)
    _same_dynamics(heavier_and_moved, by_file, seed=4)
    q = np.full(7, 0.3)
    assert not np.allclose(dynamics.gravity(moved, q), dynamics.gravity(base, q))
    with pytest.raises(ValueError, match=r"panda_link7\.com\.y must be finite"):
        base.with_parameter("panda_link7.com.y", float("inf"))


def test_a_com_fault_runs_and_moves_the_gravity_load(panda_path):
    """ParameterFault on a centre of mass: the true plant switches at the onset, the run stays
    finite, and the tracking error grows after the onset only."""
    plant = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    fault = gpiftc.ParameterFault(name="panda_link5.com.y", delta=0.1, onset=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = gpiftc.simulate(gpiftc.Scenario(plant=plant, duration=1.0, parameter_fault=fault, ftc=None))
    t = r.t
    err = np.max(np.abs(r.tracking_error), axis=1)
    assert np.all(np.isfinite(err))
    assert err[t > 0.6].max() > 2 * err[(t > 0.2) & (t < 0.5)].max()


def test_the_tolerance_search_on_the_panda_payload_finds_its_limit(panda_path):
    """The largest tolerated payload (Definition 1 with the Panda's defaults, FTC around PD+): a
    finite mass in kg with its binding limit; the runs on either side agree with the verdict."""
    panda = gpiftc.Urdf(panda_path, joints=PANDA_ARM)
    sc = gpiftc.Scenario(
        plant=panda, duration=2.0, parameter_fault=gpiftc.ParameterFault(name="payload.mass", delta=1.0, onset=1.0)
    )
    r = gpiftc.search.tolerance_limit(sc, "parameter:payload.mass", tol=0.05, initial=4.0, max_magnitude=256.0)
    print(r.describe())
    assert r.limit_found and r.unit == "kg" and math.isfinite(r.magnitude) and r.magnitude > 0
    assert r.limited_by in ("error", "torque", "divergence")
    assert r.first_failing - r.magnitude <= 0.05

    def run(mass):
        fault = gpiftc.ParameterFault("payload.mass", mass, 1.0)
        return gpiftc.simulate(sc.replace(parameter_fault=fault), record=False)

    at, over = run(r.magnitude), run(r.first_failing)
    assert at.summary.tolerant and not over.summary.tolerant
    assert over.summary.first_violation == r.limited_by


def test_a_batch_of_robots_with_other_joints_shares_no_ftc_discretization(tmp_path):
    """The same URDF with two and with one actuated joint, at the same dt and observer: the FTC
    discretization's key holds the robot, so each keeps its own channel count (a shared one was
    refused: 'the precomputed matrices have 2 channels, the design 1')."""
    from gpiftc.simulate import simulate_batch

    arm = gpiftc.PlanarArm()
    two = arm_as_urdf(tmp_path, arm)
    one = gpiftc.Urdf(two.path, joints=["shoulder"], gravity=two.gravity)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenarios = [gpiftc.Scenario(plant=p, duration=0.01) for p in (two, two, one, one)]
        batch = simulate_batch(scenarios)
        alone = [gpiftc.simulate(sc, record=False).summary.max_error_deg for sc in scenarios]
    assert np.array_equal(batch["max_error_deg"], alone)

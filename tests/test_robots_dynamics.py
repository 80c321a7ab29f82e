"""URDF robots (gpiftc.robots, the robots extra): the loader and Pinocchio-evaluated dynamics.

The Panda and the UR5 (example-robot-data) are checked against Pinocchio's own Python API on the
full model (the Panda's fingers locked at 0 by hand); a URDF of the planar arm written from
PlanarArm's default parameters is checked against the closed form of tests/reference_impl.py.
"""

from __future__ import annotations

import math
import re
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pinocchio = pytest.importorskip("pinocchio")

import reference_impl as ref  # noqa: E402
from robot_files import planar_arm_urdf  # noqa: E402

import gpiftc  # noqa: E402
from gpiftc import robots  # noqa: E402

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

STATES = 20


def _random_states(robot, seed):
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -math.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, math.pi)
    for _ in range(STATES):
        yield rng.uniform(lo, hi), rng.uniform(-2.0, 2.0, robot.dof)


def _check_against_pinocchio(robot, full_model, to_full, seed):
    """robot's dynamics against the full model's at its locked configuration (to_full), whose
    first robot.dof velocities are the actuated ones: at zero locked velocity and acceleration."""
    data, n = full_model.createData(), robot.dof
    for q, dq in _random_states(robot, seed):
        qf, vf = to_full(q, dq)
        M = pinocchio.crba(full_model, data, qf)
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(robot.inertia(q), M[:n, :n], rtol=0, atol=1e-10)
        nle = pinocchio.nonLinearEffects(full_model, data, qf, vf)[:n]
        np.testing.assert_allclose(robot.bias(q, dq), nle, rtol=0, atol=1e-10)
        g = pinocchio.computeGeneralizedGravity(full_model, data, qf)[:n]
        np.testing.assert_allclose(robot.gravity(q), g, rtol=0, atol=1e-10)
        np.testing.assert_allclose(robot.coriolis(q, dq) @ dq, robot.bias(q, dq) - robot.gravity(q), atol=1e-10)
        # forward dynamics (the kernel's CRBA, bias pass and sparse Cholesky) against the full
        # model's H and bias, the locked joints held (their rows and columns left out)
        tau = np.linspace(-5.0, 5.0, n)
        ddq = np.linalg.solve(M[:n, :n], tau - nle)
        assert np.max(np.abs(robot.forward_dynamics(q, dq, tau) - ddq)) <= 1e-10 * np.max(np.abs(ddq))
        if full_model.nv == n:  # nothing locked: Pinocchio's ABA itself
            aba = pinocchio.aba(full_model, data, qf, vf, tau)
            assert np.max(np.abs(robot.forward_dynamics(q, dq, tau) - aba)) <= 1e-12 * np.max(np.abs(aba))


def _check_bilinear_rnea_against_pinocchio(robot, full_model, to_full, seed):
    """C(q, dq) v and H(q) a + C(q, dq) v + g(q) in one pass (coriolis_product, feedforward: the
    kernel's bilinear RNEA) against the full model's computeCoriolisMatrix(q, dq) @ v, crba and
    computeGeneralizedGravity, at v != dq; to 1e-12 of |C v| + |g| (+ |H a|)."""
    data, n = full_model.createData(), robot.dof
    rng = np.random.default_rng(seed + 100)
    worst = 0.0
    for q, dq in _random_states(robot, seed):
        v, a = rng.uniform(-2.0, 2.0, n), rng.uniform(-2.0, 2.0, n)
        qf, vf = to_full(q, dq)
        Cv = pinocchio.computeCoriolisMatrix(full_model, data, qf, vf)[:n, :n] @ v
        g = pinocchio.computeGeneralizedGravity(full_model, data, qf)[:n]
        M = pinocchio.crba(full_model, data, qf)
        Ha = (np.triu(M) + np.triu(M, 1).T)[:n, :n] @ a
        scale = np.linalg.norm(Cv) + np.linalg.norm(g)
        dev = np.max(np.abs(robot.coriolis_product(q, dq, v) - Cv)) / scale
        dev_ff = np.max(np.abs(robot.feedforward(q, dq, v, a) - (Ha + Cv + g))) / (scale + np.linalg.norm(Ha))
        worst = max(worst, dev, dev_ff)
    assert worst < 1e-12


# -- the Panda and the UR5 against Pinocchio's Python API ------------------------------------------


def test_panda_arm_matches_pinocchio_with_the_fingers_locked():
    path = robots.example_robot_urdf("panda")
    joints = robots.EXAMPLE_ROBOTS["panda"][1]
    robot = robots.load_robot(path, joints)
    assert robot.dof == 7 and robot.joint_names == list(joints)
    assert robot.joint_kinds == ["revolute"] * 7
    full = pinocchio.buildModelFromUrdf(str(path))
    assert full.nv == 9  # the two finger joints, locked at 0 in robot

    def to_full(q, dq):
        return np.concatenate([q, [0.0, 0.0]]), np.concatenate([dq, [0.0, 0.0]])

    _check_against_pinocchio(robot, full, to_full, seed=1)
    _check_bilinear_rnea_against_pinocchio(robot, full, to_full, seed=1)
    # The URDF's limits and <dynamics>, as Pinocchio parses them.
    np.testing.assert_array_equal(robot.lower, full.lowerPositionLimit[:7])
    np.testing.assert_array_equal(robot.upper, full.upperPositionLimit[:7])
    np.testing.assert_array_equal(robot.effort, [87.0] * 4 + [12.0] * 3)
    np.testing.assert_array_equal(robot.velocity, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_array_equal(robot.damping, [0.003] * 7)
    np.testing.assert_array_equal(robot.friction, [0.0] * 7)
    # Each link's own <inertial> mass, as the XML states it; the fingers move with panda_joint7.
    urdf_masses = {
        link.get("name"): float(link.find("inertial/mass").get("value")) if link.find("inertial") is not None else 0.0
        for link in ET.parse(path).getroot().iter("link")
    }
    assert robot.masses == urdf_masses
    assert robot.link_names[0] == "panda_link0" and set(robot.link_names) == set(urdf_masses)
    assert robot.link_joints["panda_leftfinger"] == "panda_joint7"
    assert robot.link_joints["panda_link0"] == "universe"
    assert set(robot.link_joints.values()) == {"universe", *joints}


def test_panda_locked_fingers_change_the_dynamics():
    path = robots.example_robot_urdf("panda")
    joints = robots.EXAMPLE_ROBOTS["panda"][1]
    closed = robots.load_robot(path, joints)
    opened = robots.load_robot(path, joints, locked={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04})
    full = pinocchio.buildModelFromUrdf(str(path))
    q = np.array([0.1, -0.3, 0.2, -1.5, 0.3, 1.2, 0.4])
    qf = np.concatenate([q, [0.04, 0.04]])
    np.testing.assert_allclose(opened.gravity(q), pinocchio.computeGeneralizedGravity(full, full.createData(), qf)[:7])
    assert not np.allclose(opened.inertia(q), closed.inertia(q), rtol=0, atol=1e-12)


def test_ur5_matches_pinocchio():
    path = robots.example_robot_urdf("ur5")
    robot = robots.load_robot(path)
    full = pinocchio.buildModelFromUrdf(str(path))
    assert robot.dof == full.nv == 6
    assert full.nq == 6  # no continuous joints in this description
    assert robot.joint_kinds == ["revolute"] * 6
    _check_against_pinocchio(robot, full, lambda q, dq: (q, dq), seed=2)
    _check_bilinear_rnea_against_pinocchio(robot, full, lambda q, dq: (q, dq), seed=2)


def test_forward_dynamics_is_the_inverse_of_the_rigid_body_equation():
    robot = robots.load_robot(robots.example_robot_urdf("ur5"))
    for q, dq in _random_states(robot, seed=3):
        tau = np.linspace(-5.0, 5.0, robot.dof)
        ddq = robot.forward_dynamics(q, dq, tau)
        np.testing.assert_allclose(robot.inertia(q) @ ddq + robot.bias(q, dq), tau, atol=1e-9)


# -- the planar arm: a URDF written from PlanarArm's parameters vs the closed form -------------------


@pytest.fixture(scope="module")
def arm_params():
    return gpiftc.PlanarArm()


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("joint_type", ["revolute", "continuous"])
def test_planar_arm_urdf_matches_the_closed_form(tmp_path, arm_params, joint_type):
    p = arm_params
    robot = robots.load_robot(_write(tmp_path, "arm.urdf", planar_arm_urdf(p, joint_type)), gravity=(0.0, 0.0, -p.g))
    assert robot.joint_names == ["shoulder", "elbow"]
    assert robot.joint_kinds == [joint_type] * 2
    np.testing.assert_array_equal(robot.damping, [p.B1, p.B2])
    np.testing.assert_array_equal(robot.friction, [p.Fc1, p.Fc2])
    assert robot.masses == {"base": 0.0, "link1": p.m1, "link2": p.m2}
    if joint_type == "continuous":
        assert np.all(np.isneginf(robot.lower)) and np.all(np.isposinf(robot.upper))
    pd = {k: getattr(p, k) for k in ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "g")}
    rng = np.random.default_rng(4)
    for _ in range(STATES):
        q, dq = rng.uniform(-3.0, 3.0, 2), rng.uniform(-3.0, 3.0, 2)
        H = np.array(ref.inertia("arm", pd, list(q)))
        Cdq = np.array(ref.coriolis("arm", pd, list(q), list(dq))) @ dq
        g = np.array(ref.gravity("arm", pd, list(q)))
        np.testing.assert_allclose(robot.inertia(q), H, rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.gravity(q), g, rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.bias(q, dq) - robot.gravity(q), Cdq, rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.coriolis(q, dq) @ dq, Cdq, rtol=0, atol=1e-12)
        v, a = rng.uniform(-3.0, 3.0, 2), rng.uniform(-3.0, 3.0, 2)
        Cv = np.array(ref.coriolis("arm", pd, list(q), list(dq))) @ v
        np.testing.assert_allclose(robot.coriolis_product(q, dq, v), Cv, rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.feedforward(q, dq, v, a), H @ a + Cv + g, rtol=0, atol=1e-12)
        tau = rng.uniform(-10.0, 10.0, 2)
        np.testing.assert_allclose(robot.forward_dynamics(q, dq, tau), np.linalg.solve(H, tau - Cdq - g), atol=1e-10)


def test_planar_arm_with_the_elbow_locked_is_one_rigid_link(tmp_path, arm_params):
    p = arm_params
    path = _write(tmp_path, "arm.urdf", planar_arm_urdf(p))
    robot = robots.load_robot(path, ["shoulder"], locked={"elbow": 0.5}, gravity=(0.0, 0.0, -p.g))
    pd = {k: getattr(p, k) for k in ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "g")}
    q1 = 0.7
    assert robot.inertia([q1])[0, 0] == pytest.approx(ref.inertia("arm", pd, [q1, 0.5])[0][0], abs=1e-12)
    assert robot.gravity([q1])[0] == pytest.approx(ref.gravity("arm", pd, [q1, 0.5])[0], abs=1e-12)
    assert robot.link_joints == {"base": "universe", "link1": "shoulder", "link2": "shoulder"}


# -- bad input: ValueError naming the field and the value ------------------------------------------


def test_missing_urdf_names_the_path(tmp_path):
    missing = tmp_path / "nothing.urdf"
    with pytest.raises(ValueError, match=r"urdf\.path: no such file '.*nothing\.urdf'"):
        robots.load_robot(missing)


@pytest.mark.parametrize(
    "text, reason",
    [
        ("<robot name='x'><link name='a'/>", "not a valid URDF"),  # not well-formed XML
        ("<notarobot/>", "robot"),  # no <robot> element
        (
            "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
            "<child link='b'/><axis xyz='0 0 1'/><limit effort='1' velocity='1'/></joint></robot>",
            "child link",
        ),  # a joint to a missing link
    ],
)
def test_malformed_urdf_names_the_path_and_the_parser_message(tmp_path, text, reason):
    path = _write(tmp_path, "bad.urdf", text)
    with pytest.raises(ValueError, match=r"urdf\.path: '.*bad\.urdf' is not a valid URDF: .+") as e:
        robots.load_robot(path)
    assert reason in str(e.value)


@pytest.fixture()
def arm_path(tmp_path, arm_params):
    return _write(tmp_path, "arm.urdf", planar_arm_urdf(arm_params))


def test_unknown_joint_lists_the_valid_names(arm_path):
    with pytest.raises(
        ValueError, match=r"urdf\.joints: .* has no joint 'wrist'; its movable joints are: shoulder, elbow"
    ):
        robots.load_robot(arm_path, ["shoulder", "wrist"])


def test_joint_listed_twice(arm_path):
    with pytest.raises(ValueError, match=r"urdf\.joints: joint 'shoulder' is listed twice"):
        robots.load_robot(arm_path, ["shoulder", "shoulder"])


def test_joints_out_of_model_order(arm_path):
    with pytest.raises(
        ValueError, match=r"urdf\.joints: list the joints in the model's order .*: shoulder, elbow; got elbow, shoulder"
    ):
        robots.load_robot(arm_path, ["elbow", "shoulder"])


def test_fixed_joint_cannot_be_actuated():
    path = robots.example_robot_urdf("panda")
    with pytest.raises(ValueError, match=r"urdf\.joints: joint 'panda_hand_joint' is fixed and cannot be actuated"):
        robots.load_robot(path, ["panda_joint1", "panda_hand_joint"])


def test_mimic_joint_cannot_be_actuated():
    path = robots.example_robot_urdf("panda")
    with pytest.raises(ValueError, match=r"urdf\.joints: joint 'panda_finger_joint2' mimics 'panda_finger_joint1'"):
        robots.load_robot(path)


def test_locked_value_for_an_unknown_or_actuated_joint(arm_path):
    with pytest.raises(
        ValueError, match=r"urdf\.locked: .* has no lockable joint 'wrist'; the joints not actuated are: elbow"
    ):
        robots.load_robot(arm_path, ["shoulder"], locked={"wrist": 0.1})
    with pytest.raises(ValueError, match=r"urdf\.locked: joint 'shoulder' is actuated"):
        robots.load_robot(arm_path, ["shoulder"], locked={"shoulder": 0.1})


def test_locked_value_outside_the_limits_or_not_finite(arm_path):
    with pytest.raises(ValueError, match=r"urdf\.locked\.elbow = 4 is outside the joint's limits \[-3\.5, 3\.5\]"):
        robots.load_robot(arm_path, ["shoulder"], locked={"elbow": 4.0})
    with pytest.raises(ValueError, match=r"urdf\.locked\.elbow must be finite, got nan"):
        robots.load_robot(arm_path, ["shoulder"], locked={"elbow": math.nan})


def test_unlisted_locked_joint_outside_its_limits_at_zero():
    # panda_joint4's limits are [-3.0718, -0.0698]: it cannot be locked at 0 unless given a value.
    path = robots.example_robot_urdf("panda")
    arm = ["panda_joint1", "panda_joint2", "panda_joint3", "panda_joint5", "panda_joint6", "panda_joint7"]
    with pytest.raises(
        ValueError, match=r"urdf\.locked\.panda_joint4 = 0 is outside .* unlisted locked joint is locked at 0"
    ):
        robots.load_robot(path, arm)
    assert robots.load_robot(path, arm, locked={"panda_joint4": -1.5}).dof == 6


def test_gravity_must_be_finite(arm_path):
    with pytest.raises(ValueError, match=r"urdf\.gravity\[2\] must be finite, got inf"):
        robots.load_robot(arm_path, gravity=(0.0, 0.0, math.inf))


def test_config_error_is_the_kernels(arm_path):
    with pytest.raises(gpiftc._core.ConfigError):
        robots.load_robot(arm_path, ["wrist"])


@pytest.fixture(scope="module")
def arm_robot(tmp_path_factory, arm_params):
    path = tmp_path_factory.mktemp("arm") / "arm.urdf"
    path.write_text(planar_arm_urdf(arm_params), encoding="utf-8")
    return robots.load_robot(path)


_shapes = st.lists(st.integers(0, 3), min_size=0, max_size=3).filter(lambda s: s != [2])


@settings(max_examples=60, deadline=None)
@given(shape=_shapes, which=st.sampled_from(["q", "dq", "tau"]))
def test_wrong_shape_names_the_argument_and_the_shape(arm_robot, shape, which):
    args = {"q": np.zeros(2), "dq": np.zeros(2), "tau": np.zeros(2)}
    args[which] = np.zeros(shape)
    shown = "(" + ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
    with pytest.raises(ValueError, match=rf"^{which} must have shape \(2,\), got {re.escape(shown)}$"):
        arm_robot.forward_dynamics(args["q"], args["dq"], args["tau"])


@settings(max_examples=60, deadline=None)
@given(
    bad=st.sampled_from([math.nan, math.inf, -math.inf]),
    index=st.integers(0, 1),
    method=st.sampled_from(["inertia", "gravity", "bias", "coriolis"]),
)
def test_non_finite_state_names_the_entry(arm_robot, bad, index, method):
    q = np.zeros(2)
    q[index] = bad
    args = (q,) if method in ("inertia", "gravity") else (q, np.zeros(2))
    with pytest.raises(ValueError, match=rf"^q\[{index}\] must be finite, got {re.escape(repr(bad))}$"):
        getattr(arm_robot, method)(*args)


def test_non_numeric_input_is_refused(arm_robot):
    with pytest.raises((ValueError, TypeError)):
        arm_robot.inertia(["a", "b"])


# -- without the robots extra ------------------------------------------------------------------------


def test_missing_pinocchio_names_the_extra(monkeypatch):
    monkeypatch.delitem(sys.modules, "gpiftc._robots", raising=False)
    monkeypatch.setitem(sys.modules, "gpiftc._robots", None)  # import of it raises ImportError
    with pytest.raises(ImportError, match=r"the robots extra is needed: pip install 'gpiftc\[robots\]'") as e:
        robots.load_robot("any.urdf")
    assert isinstance(e.value, robots.RobotsExtraMissing)
    assert "gpiftc._robots" in str(e.value)


def test_missing_example_robot_data_names_the_extra(monkeypatch):
    def not_installed(name):
        raise robots.importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(robots.importlib.metadata, "distribution", not_installed)
    with pytest.raises(robots.RobotsExtraMissing, match=r"robots extra is needed.*example-robot-data is not installed"):
        robots.example_robot_urdf("panda")


def test_unknown_example_robot():
    with pytest.raises(ValueError, match=r"robot: no example robot 'pr2'; the known ones are panda, ur5"):
        robots.example_robot_urdf("pr2")

"""bench/robot_peer.py (the Panda's FTC(PD+) loop with Pinocchio's Python API and numpy) follows
gpiftc.simulate()'s trajectory of the same Scenario: an independent implementation of the same
equations on an independently built Pinocchio model. No timing is checked."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("scipy")
robots = pytest.importorskip("gpiftc.robots")

BENCH = Path(__file__).resolve().parents[1] / "bench"


@pytest.fixture(scope="module")
def bench_modules():
    try:
        robots.robots_module()
        robots.example_robot_urdf("panda")
    except robots.RobotsExtraMissing as e:
        pytest.skip(str(e))
    sys.path.insert(0, str(BENCH))
    try:
        import robot_peer
        import run

        yield run, robot_peer
    finally:
        sys.path.remove(str(BENCH))


def _peer_and_gpiftc(bench_modules, sc, steps):
    import gpiftc

    run, robot_peer = bench_modules
    q = robot_peer.pinocchio_loop(robot_peer.problem_from_scenario(sc, steps=steps))
    ref = gpiftc.simulate(sc.replace(duration=steps * sc.dt, decimation=1, actuator_fault=None)).q
    return q, ref


def test_robot_peer_follows_gpiftc_on_the_panda(bench_modules):
    run, _ = bench_modules
    sc = run.robot_scenario("panda")
    q, ref = _peer_and_gpiftc(bench_modules, sc, steps=300)
    assert q.shape == ref.shape == (300, 7)
    assert np.max(np.abs(q - ref)) < 1e-9
    assert np.max(np.abs(ref - ref[0])) > 1e-4  # the robot moved: the check compares motion


def test_robot_peer_sees_the_plant_friction(bench_modules):
    # the peer's friction terms matter: with the URDF's damping doubled in the true plant only,
    # gpiftc's trajectory moves away from the peer's (which reads the Scenario's parameters)
    run, robot_peer = bench_modules
    sc = run.robot_scenario("panda")
    joint = sc.plant.joint_names[1]
    name = f"{joint}.damping"
    base = sc.plant.parameter(name)
    prob = robot_peer.problem_from_scenario(sc, steps=300)
    prob.damping[1] = 2.0 * base + 1.0
    q = robot_peer.pinocchio_loop(prob)
    _, ref = _peer_and_gpiftc(bench_modules, sc, steps=300)
    assert np.max(np.abs(q - ref)) > 1e-9


def test_robot_peer_follows_gpiftc_with_the_nominal_model_on_semi_implicit_euler(bench_modules):
    # the peer's own semi-implicit Euler nominal step (one pinocchio.aba) against the kernel's
    # nominal_integrator = semi_implicit_euler: an independent reference of the option on the Panda
    run, robot_peer = bench_modules
    sc = run.robot_scenario("panda").replace(nominal_integrator="semi_implicit_euler")
    q, ref = _peer_and_gpiftc(bench_modules, sc, steps=300)
    assert np.max(np.abs(q - ref)) < 1e-9
    rk4 = robot_peer.pinocchio_loop(robot_peer.problem_from_scenario(run.robot_scenario("panda"), steps=300))
    assert np.max(np.abs(rk4 - q)) > 1e-12  # the option changed the run

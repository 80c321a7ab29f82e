"""examples/mujoco_plant.py: MuJoCo as the plant of gpiftc.Controller, against gpiftc.simulate.
Skipped when mujoco is not installed (pip install mujoco, or the robots extra)."""

import importlib.util
import os
import re

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import gpiftc  # noqa: E402
from gpiftc import ActuatorFault, Pendulum, Scenario  # noqa: E402
from example_run import ROOT, run_example  # noqa: E402

EXAMPLE = os.path.join(ROOT, "examples", "mujoco_plant.py")
README = os.path.join(ROOT, "README.md")


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("mujoco_plant", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(*args):
    return run_example("mujoco_plant.py", *args)


def _readme_output():
    """The printed block of the README's section on this example."""
    text = open(README, encoding="utf-8").read()
    section = re.search(r"^## Example: MuJoCo as the plant\n(.*?)(?=^## )", text, re.S | re.M).group(1)
    return re.search(r"```\n(.*?)```", section, re.S).group(1)


def test_example_agrees_with_simulate_and_prints_what_the_readme_says():
    out = _run()  # the whole 20 s scenario
    assert out.returncode == 0, out.stdout + out.stderr
    text = out.stdout
    assert "agreement within 1e-10 rad: yes" in text
    on, off = map(float, re.search(r"over the run: (\S+) rad \(FTC on\), (\S+) rad \(FTC off\)", text).groups())
    assert on <= 1e-10 and off <= 1e-10
    # MuJoCo's frictionloss is a different Coulomb model: the tolerance tells it apart
    assert float(re.search(r"frictionloss for F_c instead: (\S+) rad", text).group(1)) > 1e-8
    assert "ticks whose alarm differs: 0" in text
    row = re.search(r"\| max \\\|e\\\| after t_f \[deg\] \| (.*) \|", text).group(1).split(" | ")
    mj, gp, diff, _, mj_off = (float(v) for v in row)
    assert mj == pytest.approx(gp, abs=1e-9) and abs(diff) <= 1e-9
    assert mj < 0.5 < 1.5 < mj_off  # the FTC keeps the error down; the nominal loop alone does not
    alarm = re.search(r"\| first alarm \[s\] \| (.*) \|", text).group(1).split(" | ")
    assert 10.0 < float(alarm[0]) == float(alarm[1]) < 10.2 and alarm[4] == "none"
    printed = [line for line in text.strip().splitlines() if not line.startswith("MuJoCo loop:")]
    _assert_same_text(printed, _readme_output().strip().splitlines())


_NUMBER = re.compile(r"-?\d+(?:\.\d*)?(?:e[-+]?\d+)?")


def _assert_same_text(printed, documented):
    """Line by line the same words, and the same numbers up to rounding: the differences of the
    order of 1e-16 that the table prints depend on the floating-point order of operations."""
    assert len(printed) == len(documented)
    for got, want in zip(printed, documented):
        assert _NUMBER.sub("#", got) == _NUMBER.sub("#", want), (got, want)
        for a, b in zip(_NUMBER.findall(got), _NUMBER.findall(want)):
            assert float(a) == pytest.approx(float(b), rel=1e-8, abs=1e-12), (got, want)


@pytest.mark.parametrize("plant", [Pendulum(), Pendulum(L=0.5, M=0.3, m=0.2, N=5.0, J=0.002, g=9.81)])
def test_mjcf_has_the_pendulum_inertia_and_gravity(example, plant):
    model = mujoco.MjModel.from_xml_string(example.pendulum_mjcf(Scenario(plant=plant)))
    inertia, gravity = example.model_constants(model)
    # eq. (19)'s closed forms, independent of gpiftc.Pendulum's properties
    p = plant
    assert inertia == pytest.approx(p.J + p.L**2 / p.N**2 * (p.M / 3 + p.m), rel=1e-13)
    assert gravity == pytest.approx((p.M / 2 + p.m) * p.g * p.L / p.N, rel=1e-13)
    assert model.nu == 3 and model.dof_damping[0] == p.B and model.opt.timestep == 1e-4


def test_mujoco_loop_matches_simulate_for_other_parameters(example):
    """Heavier friction, a sinusoidal fault the saturation cuts short, velocity reversals: still
    the same run as the kernel's."""
    sc = Scenario(
        plant=Pendulum(B=0.05, Fc=0.2),
        actuator_fault=ActuatorFault(magnitude=1.5, onset=0.2, shape="sinusoid", frequency=2.0),
        tau_max=1.0,
        duration=1.5,
    )
    mj = example.run_mujoco(sc)
    r = gpiftc.simulate(sc.replace(decimation=1))
    assert np.any(np.abs(r.tau_cmd) > 1.0)  # the saturation is exercised
    assert np.any(np.diff(np.sign(r.dq[:, 0])) != 0)  # and sign(q̇) changes
    np.testing.assert_allclose(mj["q"], r.q[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(mj["alarm"], r.alarm)
    fl = example.run_mujoco(sc, coulomb="frictionloss")
    assert np.max(np.abs(fl["q"] - r.q[:, 0])) > 1e-8  # the comparison can tell the Coulomb models apart


@pytest.mark.parametrize(
    "duration, message",
    [("-1", "duration must be positive and finite, got -1.0"), ("nan", "duration must be positive and finite")],
)
def test_bad_duration_is_refused_in_one_line(duration, message):
    out = _run("--duration", duration)
    assert out.returncode == 2 and out.stdout == ""
    assert message in out.stderr and "Traceback" not in out.stderr


def test_refuses_other_plants_and_coulomb_models(example):
    with pytest.raises(ValueError, match="scenario.plant must be a gpiftc.Pendulum"):
        example.pendulum_mjcf(Scenario(plant=gpiftc.PlanarArm()))
    with pytest.raises(ValueError, match="coulomb must be one of 'passive', 'frictionloss', got 'none'"):
        example.pendulum_mjcf(Scenario(), coulomb="none")

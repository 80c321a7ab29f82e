"""Bad TOML files end the CLI with exit code 2 and a one-line message that names the key: never a
traceback, never a run on a silently changed value."""

import os
import re
import subprocess
import sys

import pytest

from gpiftc import cli

# (bad scenario TOML, a fragment the message must contain: the key it names)
BAD_SCENARIOS = [
    ("seed = inf", "seed"),
    ("seed = nan", "seed"),
    ("seed = 1.5", "seed"),
    ("seed = -1", "seed"),
    ("decimation = inf", "decimation"),
    ("decimation = true", "decimation"),
    ("limits = false", "limits"),
    ("plant = 5", "plant"),
    ("model = 3", "model"),
    ("ftc = 1", "ftc"),
    ("trajectory = false", "trajectory"),
    ('trajectory = "sinusoid"', "trajectory"),
    ("dt = 1e-300", "dt"),
    ('duration = "12"', "duration"),
    ('noise_std = "1"', "noise_std"),
    ("integrator = 4", "integrator"),
    ("q0 = [[0.1]]", "q0[0]"),
    ("dtt = 1e-3", "'dtt'"),
    ("dt = ", "invalid TOML"),
    ("[ftc.observer]\nlambdas = 5", "ftc.observer.lambdas"),
    ("[ftc.observer.paper]\nbad = 1", "ftc.observer.paper"),
    ('[ftc.observer]\nroots = "abc"', "ftc.observer.roots"),
    ("[ftc.observer]\norder = 2", "ftc.observer"),
    ("[ftc.observer]\nroots = [-1.0, -2.0, -3.0]\nbandwidth = 5.0", "'roots' and 'bandwidth' conflict"),
    ("[ftc.observer]\nbandwidth = 5.0\norder = 1.5", "ftc.observer.order"),
    ('[nominal]\nkp = "5"', "nominal.kp"),
    ('[nominal]\nkind = "gpi"\n[nominal.observer]\nlambdas = [3.0, 3.0, 1.0]\npaper = {}', "nominal.observer"),
    ("[ftc]\nprefilter_order = true", "ftc.prefilter_order"),
    ("[ftc]\nthreshold = []", "ftc.threshold"),
    ("[actuator_fault]\nonset = 30.0", "actuator_fault.onset"),
    ("[sensor_fault]\nbias = 0.1\nonset = 25.0", "sensor_fault.onset"),
    ('[parameter_fault]\nname = "m"\ndelta = 1.0\nonset = 20.0', "parameter_fault.onset"),
    ('[plant]\nkind = ["pendulum"]', "plant.kind"),
    ('[plant]\nL = "0.24"', "pendulum.L"),
    ("[plant]\nJ = 1e400", "pendulum.J"),
    ('[trajectory]\nkind = "square"', "trajectory.kind"),
    ("[trajectory]\namplitude = 1e300\nfrequency = 1e10", "trajectory.amplitude"),
    ("[limits]\ntorque = [1.0, 2.0, 3.0]", "limits.torque"),
    ('[limits]\nerror_deg = "2"', "limits.error_deg"),
]

SWEEP_OK = '[sweep]\ngrid."plant.B" = [0.0, 0.01]\n'
BAD_SWEEPS = [
    ('[sweep]\ngrid."plant.B" = [0.0]\nstop_on_violation = "false"', "stop_on_violation"),
    ("[sweep]\ngrid = 5", "grid"),
    ("[sweep]\nrandom = [1, 2]", "random"),
    ('[sweep]\ngrid."plant.B" = [0.0]\nout = 5', "out"),
    ('[sweep]\ngrid."plant.B" = [0.0]\nout = ""', "out"),
    ('[sweep]\ngrid."plant.B" = {stop = inf, step = 1}', "'start'"),
    ('[sweep]\ngrid."plant.B" = {start = 0.0, stop = inf, step = 1}', "stop"),
    ('[sweep]\ngrid."plant.B" = {start = 0.0, stop = 1.0, num = 2.5}', "num"),
    ('[sweep]\ngrid."plant.B" = [true]', "plant.B"),
    ('[sweep]\nrandom."plant.B" = {uniform = [0.0, 0.1]}\nsamples = 2000000000', "samples"),
    ('[sweep]\nrandom."plant.B" = {uniform = [0.0, "a"]}\nsamples = 2', "high"),
    ('[sweep]\ngrid."plant.B" = [0.0, 0.01]\nplot.map = {limit = "a"}', "limit"),
    ('[sweep]\ngrid."plant.B" = [0.0, 0.01]\nplot.histogram = {bins = 0}', "bins"),
    ("[sweep]\ngrid.seed = [1.5]", "seed"),
    ('[sweep]\ngrid."plant.B" = [0.0]\nthreads = -1', "threads"),
    ('[sweep]\ngrid."plant.B" = [0.0]\nchunk_size = 0', "chunk_size"),
    ('[scenario]\nduration = 5.0\n[sweep]\ngrid."actuator_fault.magnitude" = [1.0]', "actuator_fault.onset = 10 s"),
    ('[sweep]\ngrid."dq0[3]" = [0.0]', "dq0[3]"),
    ("scenario = 5\n" + SWEEP_OK, "[scenario]"),
    ("[scenario]\nseed = 1.5\n" + SWEEP_OK, "seed"),
    ("[scenario]\n[scenario.ftc.observer]\norder = 2\n" + SWEEP_OK, "ftc.observer"),
    ('[scenario]\nplant = {kind = "planar_arm"}\n[sweep]\ngrid."plant.B" = [0.0]', "'plant.B'"),
]


def _run(tmp_path, capsys, command, text):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    args = [command, str(path)] + (["--out", str(tmp_path / "out"), "--no-progress"] if command == "sweep" else [])
    rc = cli.main(args)
    captured = capsys.readouterr()
    return rc, captured.err


def _refused(rc, err, command, fragment):
    assert rc == 2, err
    assert "Traceback" not in err
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)  # one line
    assert err.startswith(f"gpiftc {command}: error: ")
    assert fragment in err, err


@pytest.mark.parametrize("command", ["simulate", "tolerance"])
@pytest.mark.parametrize("text,fragment", BAD_SCENARIOS, ids=[t for t, _ in BAD_SCENARIOS])
def test_bad_scenario_toml_exits_2_with_one_line(tmp_path, capsys, command, text, fragment):
    rc, err = _run(tmp_path, capsys, command, text)
    _refused(rc, err, command, fragment)


def _in_sweep(scenario_toml: str) -> str:
    """A bad scenario TOML as the [scenario] of a sweep TOML."""
    return "[scenario]\n" + re.sub(r"^\[", "[scenario.", scenario_toml, flags=re.M) + "\n" + SWEEP_OK


SWEEP_CASES = [(_in_sweep(t), f) for t, f in BAD_SCENARIOS if "invalid TOML" not in f] + BAD_SWEEPS


@pytest.mark.parametrize("text,fragment", SWEEP_CASES, ids=[t for t, _ in SWEEP_CASES])
def test_bad_sweep_toml_exits_2_with_one_line(tmp_path, capsys, text, fragment):
    rc, err = _run(tmp_path, capsys, "sweep", text)
    _refused(rc, err, "sweep", fragment)
    assert not (tmp_path / "out" / "results.npz").exists()


def test_bad_toml_through_the_installed_command(tmp_path):
    """The same in a real process: exit status 2, one line on stderr, nothing on stdout."""
    for command, text in (
        ("simulate", "seed = inf"),
        ("tolerance", "[ftc.observer]\norder = 2"),
        ("sweep", '[sweep]\ngrid."plant.B" = [0.0]\nstop_on_violation = "false"'),
    ):
        path = tmp_path / "bad.toml"
        path.write_text(text, encoding="utf-8")
        p = subprocess.run(
            [sys.executable, "-m", "gpiftc.cli", command, str(path)],
            capture_output=True,
            text=True,
            timeout=120,
            cwd=tmp_path,
            env={**os.environ, "MPLBACKEND": "Agg"},
        )
        _refused(p.returncode, p.stderr, command, "error")
        assert p.stdout == ""

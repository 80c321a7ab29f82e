"""The command line: the tolerance search's options and honest output, every output path checked
before anything runs, a closed pipe and Ctrl-C handled without a traceback, --version, TOML on
any supported Python, and the sweep TOML that docs/sweeps.md shows."""

import json
import math
import os
import signal
import subprocess
import sys

import pytest

import gpiftc
from gpiftc import cli

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_run import assert_one_line_error, run_cli  # noqa: E402


_cli, _one_line_error = run_cli, assert_one_line_error


# ----------------------------------------------------------------------------- gpiftc tolerance
# PD+ on a constant reference, no FTC: e settles to f/K_p under a constant actuator fault f.
PD_TOML = """
duration = {duration}
tau_max = inf
disturbance = false
ftc = false
[plant]
{plant}
[nominal]
kind = "pd_plus"
kp = 100.0
kv = 20.0
[trajectory]
kind = "constant"
value = {value}
[limits]
error_deg = 2.0
torque = 1e6
"""
PD = PD_TOML.format(duration=5.0, plant="B = 0.0\nFc = 0.0", value=0.5)
ARM = PD_TOML.format(duration=3.0, plant='kind = "planar_arm"\nB1 = 0.0\nB2 = 0.0', value=[0.3, 0.5])
EXACT = 100.0 * math.radians(2.0)  # K_p · 2°: PD+'s largest tolerated constant actuator fault [N·m]


def _toml(tmp_path, text, name="s.toml"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_tolerance_uses_the_scenarios_fault_onset(tmp_path):
    cfg = _toml(tmp_path, PD + "[actuator_fault]\nmagnitude = 1.0\nonset = 1.0\n")
    p = _cli("tolerance", cfg, "--tol", "1e-3")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["onset"] == 1.0 and r["joint"] == 0 and r["unit"] == "N·m" and r["limit_found"] is True
    assert abs(r["magnitude"] - EXACT) <= 1e-3 + 1e-6 and r["limited_by"] == "error"
    assert r["verdict"].startswith("actuator: largest tolerated magnitude 3.49") and "N·m" in r["verdict"]


def test_tolerance_onset_and_joint_options_search_a_joint_2_fault(tmp_path):
    cfg = _toml(tmp_path, ARM)
    p = _cli("tolerance", cfg, "--joint", 1, "--onset", 1.0, "--tol", "1e-3")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["joint"] == 1 and r["onset"] == 1.0 and r["unit"] == "N·m"
    assert abs(r["magnitude"] - EXACT) <= 2e-3
    assert "on joint 1" in r["verdict"]
    _one_line_error(_cli("tolerance", cfg, "--joint", 2, "--onset", 1.0), "joint must be an integer in 0..1, got 2")


def test_tolerance_says_no_limit_found_up_to_x_with_the_unit(tmp_path):
    cfg = _toml(tmp_path, PD)
    p = _cli("tolerance", cfg, "--onset", 1.0, "--max-magnitude", 2.5)
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["limit_found"] is False and r["magnitude"] is None and r["searched_up_to"] == 2.5
    assert "no limit found up to 2.5 N·m" in r["verdict"]
    r = json.loads(_cli("tolerance", cfg, "--onset", 1.0, "--family", "mass", "--max-magnitude", 1).stdout)
    assert r["unit"] == "kg" and "no limit found up to 1 kg" in r["verdict"]
    r = json.loads(_cli("tolerance", cfg, "--onset", 1.0, "--family", "sensor_bias", "--tol", "1e-3").stdout)
    assert r["unit"] == "rad" and r["limit_found"] and abs(r["magnitude"] - math.radians(2.0)) <= 1e-3
    r = json.loads(_cli("tolerance", cfg, "--onset", 1.0, "--family", "parameter:L", "--max-magnitude", 0.1).stdout)
    assert r["unit"] == "m"


def test_tolerance_refuses_a_fault_after_the_end(tmp_path):
    cfg = _toml(tmp_path, PD)
    _one_line_error(
        _cli("tolerance", cfg), "actuator_fault.onset = 10 s is at or after the end of the run (duration = 5 s)"
    )
    _one_line_error(_cli("tolerance", cfg, "--onset", 5), "onset = 5 s")


# ----------------------------------------------------------------------------- a closed pipe
def test_a_closed_stdout_ends_quietly():
    """`gpiftc tolerance | head -5`: the reader is gone when the result is printed."""
    p = subprocess.Popen(
        [sys.executable, "-m", "gpiftc.cli", "tolerance", "--tol", "0.1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    p.stdout.close()  # no reader: the print fails with EPIPE
    err = p.stderr.read()
    assert p.wait(timeout=300) == 141
    assert err == "", err


# ----------------------------------------------------------------------------- output paths, checked first
def test_simulate_plot_path_is_checked_before_the_run(tmp_path):
    cfg = _toml(tmp_path, "duration = 0.5\n")
    p = _cli("simulate", cfg, "--plot", tmp_path / "nodir" / "x.png")
    _one_line_error(p, "--plot", f"the directory {str(tmp_path / 'nodir')!r} does not exist")
    assert p.stdout == ""  # nothing ran (the summary is printed before the plot is written)
    _one_line_error(_cli("simulate", cfg, "--plot", tmp_path / "x.xyz"), "--plot", "cannot write .xyz files")
    _one_line_error(_cli("simulate", cfg, "--plot", tmp_path), "--plot", "is a directory")
    p = _cli("simulate", cfg, "--plot", tmp_path / "x.svg")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "x.svg").stat().st_size > 1000


@pytest.mark.parametrize("command", [["reproduce"], ["sensitivity"]])
def test_an_unwritable_out_is_refused_before_the_run(tmp_path, command):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    p = _cli(*command, "--out", blocker / "sub")
    _one_line_error(p, f"--out {str(blocker / 'sub')!r} is not a writable directory")
    _one_line_error(_cli(*command, "--out", blocker), f"--out {str(blocker)!r} is not a directory")


def test_sweep_out_is_checked_before_the_sweep_runs(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    cfg = _toml(tmp_path, '[scenario]\nduration = 0.3\n[sweep]\n[sweep.grid]\n"plant.B" = [0.0, 0.01]\n')
    _one_line_error(_cli("sweep", cfg, "--out", blocker / "sub"), f"--out {str(blocker / 'sub')!r} is not a writable")
    _one_line_error(_cli("sweep", cfg, "--out", blocker), f"--out {str(blocker)!r} is not a directory")


# ----------------------------------------------------------------------------- Ctrl-C
def _start(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "gpiftc.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _lines_after_progress(err):
    return [line for line in err.splitlines() if not line.startswith("[")]


@pytest.mark.parametrize("second", ["none", "at_once", "after_the_message"])
def test_ctrl_c_on_reproduce_exits_130_with_one_true_line(tmp_path, second):
    p = _start("reproduce", "--out", tmp_path / "r", "--no-figures")
    first = p.stderr.readline()  # the first progress line: the tables are being computed
    assert "Table 1" in first, first
    p.send_signal(signal.SIGINT)
    if second == "at_once":
        p.send_signal(signal.SIGINT)
    line = p.stderr.readline()
    while line.startswith("["):
        line = p.stderr.readline()
    if second == "after_the_message":
        p.send_signal(signal.SIGINT)
    rest = p.stderr.read()
    assert p.wait(timeout=120) == 130
    assert (
        line.strip() == "gpiftc reproduce: interrupted; tables.json was not written (figures may be partial): "
        "rerun to start again"
    )
    assert _lines_after_progress(rest) == [] and "Traceback" not in rest
    assert not (tmp_path / "r" / "tables.json").exists()


def test_ctrl_c_on_sweep_keeps_the_finished_chunks_and_a_rerun_resumes(tmp_path):
    cfg = _toml(
        tmp_path,
        "[scenario]\nduration = 0.5\ndt = 1e-4\n[scenario.actuator_fault]\nonset = 0.1\n"
        "[sweep]\nchunk_size = 1\n[sweep.grid]\n"
        '"actuator_fault.magnitude" = {start = 0.0, stop = 6.0, num = 200}\n',
        "sweep.toml",
    )
    out = tmp_path / "out"
    p = _start("sweep", cfg, "--out", out, "--no-progress", "--threads", 1)
    chunks = out / "chunks"
    while p.poll() is None and not (chunks.exists() and any(f.endswith(".npz") for f in os.listdir(chunks))):
        os.sched_yield()
    p.send_signal(signal.SIGINT)
    err = p.stderr.read()
    assert p.wait(timeout=300) == 130, err
    assert (
        err.strip() == "gpiftc sweep: interrupted; the finished chunks are kept in the output directory: "
        "rerun the same command to resume"
    )
    kept = len(os.listdir(chunks))
    assert 1 <= kept < 200
    again = _cli("sweep", cfg, "--out", out, "--no-progress")
    assert again.returncode == 0, again.stderr
    fresh = _cli("sweep", cfg, "--out", tmp_path / "fresh", "--no-progress")
    assert fresh.returncode == 0, fresh.stderr
    assert (out / "results.csv").read_bytes() == (tmp_path / "fresh" / "results.csv").read_bytes()


# ----------------------------------------------------------------------------- --version, TOML
def test_version():
    from importlib.metadata import version

    p = _cli("--version")
    assert p.returncode == 0
    assert p.stdout.strip() == f"gpiftc {version('gpiftc')}" == f"gpiftc {gpiftc.__version__}"


def test_toml_falls_back_to_tomli_without_tomllib(tmp_path, monkeypatch):
    pytest.importorskip("tomli")
    monkeypatch.setitem(sys.modules, "tomllib", None)  # as on Python 3.9 / 3.10
    assert cli._toml().__name__ == "tomli"
    cfg = _toml(tmp_path, "duration = 2.0\n[actuator_fault]\nonset = 1.0\n")
    assert cli._load_scenario(str(cfg)).actuator_fault.onset == 1.0
    bad = _toml(tmp_path, "duration = \n", "bad.toml")
    with pytest.raises(ValueError, match="bad.toml: invalid TOML"):
        cli._load_toml(str(bad))


def test_tomli_is_a_dependency_where_tomllib_is_missing():
    tomllib = cli._toml()
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        project = tomllib.load(f)["project"]
    assert project["requires-python"] == ">=3.9"
    assert "tomli>=1.1; python_version < '3.11'" in project["dependencies"]

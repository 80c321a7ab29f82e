"""`python -m gpiftc` is the command-line interface: the same help, the same refusals."""

import subprocess
import sys

from cli_run import assert_one_line_error


def _run(*args):
    return subprocess.run([sys.executable, "-m", "gpiftc", *args], capture_output=True, text=True, timeout=300)


def test_python_m_gpiftc_prints_the_clis_help():
    p = _run("--help")
    assert p.returncode == 0, p.stderr
    assert "reproduce" in p.stdout and p.stdout.startswith("usage: gpiftc")


def test_python_m_gpiftc_refuses_like_the_cli():
    assert_one_line_error(_run("simulate", "/nonexistent/scenario.toml"), "/nonexistent/scenario.toml")

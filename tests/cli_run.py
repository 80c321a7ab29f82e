"""Running `gpiftc` as a user does (a subprocess) and checking a refusal: exit 2, one line on
stderr naming what was wrong, no traceback."""

import subprocess
import sys


def run_cli(*args, timeout=300, **kw):
    return subprocess.run(
        [sys.executable, "-m", "gpiftc.cli", *map(str, args)], capture_output=True, text=True, timeout=timeout, **kw
    )


def assert_one_line_error(p, *needles):
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    for n in needles:
        assert n in p.stderr, p.stderr

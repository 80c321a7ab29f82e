"""examples/tuning.py prints the numbers docs/tuning.md shows. CI runs its --quick case (the
paper's pendulum at σ = 1e-5 rad, the issue's headline case): every line it prints but the wall
time is on the page, in the block `python examples/tuning.py` printed."""

import os
import re
import subprocess
import sys

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
EXAMPLE = os.path.join(ROOT, "examples", "tuning.py")
DOC = os.path.join(ROOT, "docs", "tuning.md")


def test_the_quick_case_prints_what_the_page_says():
    p = subprocess.run(
        [sys.executable, EXAMPLE, "--quick", "--no-figures"], capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr
    page = open(DOC, encoding="utf-8").read()
    printed = re.search(r"It prints:\n```\n(.*?)```", page, re.S).group(1).splitlines()
    lines = [line for line in p.stdout.splitlines() if not line.startswith("wall time")]
    assert len(lines) == 7
    for line in lines:
        assert line in printed, line

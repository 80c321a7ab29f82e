"""examples/your_robot.py: the Panda with an actuator and a payload fault; it prints the numbers
docs/your-robot.md shows and writes its per-joint figures. Skipped without the robots extra."""

import os
import re
import subprocess
import sys

import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("example_robot_data")

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
EXAMPLE = os.path.join(ROOT, "examples", "your_robot.py")
DOC = os.path.join(ROOT, "docs", "your-robot.md")


def test_the_example_prints_what_the_page_says_and_draws_every_joint(tmp_path):
    p = subprocess.run(
        [sys.executable, EXAMPLE, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert p.returncode == 0, p.stderr
    page = open(DOC, encoding="utf-8").read()
    printed = re.search(r"It prints:\n```\n(.*?)```", page, re.S).group(1)
    assert p.stdout.strip() == printed.strip()
    for name in ("actuator", "payload"):
        assert (tmp_path / f"your_robot_{name}.png").stat().st_size > 10_000

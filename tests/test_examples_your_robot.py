"""examples/your_robot.py: the Panda with an actuator and a payload fault; it prints the numbers
docs/your-robot.md shows and writes its per-joint figures. Skipped without the robots extra."""

import os

import pytest

from example_run import documented_output, run_example

pytest.importorskip("pinocchio")
pytest.importorskip("example_robot_data")


def test_the_example_prints_what_the_page_says_and_draws_every_joint(tmp_path):
    p = run_example("your_robot.py", "--out", str(tmp_path), env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == documented_output("your-robot.md").strip()
    for name in ("actuator", "payload"):
        assert (tmp_path / f"your_robot_{name}.png").stat().st_size > 10_000

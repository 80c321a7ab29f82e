"""examples/nominal_integrator.py prints the table docs/reproduction.md shows ("The nominal
model's integrator")."""

import pytest

from example_run import documented_output, run_example


def test_the_example_prints_what_the_page_says():
    p = run_example("nominal_integrator.py")
    assert p.returncode == 0, p.stderr
    if "Panda rows skipped" in p.stdout:
        pytest.skip("the Panda rows need the robots extra")
    shown = documented_output(
        "reproduction.md", r"<!-- examples/nominal_integrator.py prints: -->\n(.*?)<!-- end of output -->"
    )
    assert p.stdout.strip() == shown.strip()


def test_quick_runs():
    p = run_example("nominal_integrator.py", "--quick")
    assert p.returncode == 0, p.stderr
    assert "semi-implicit Euler" in p.stdout

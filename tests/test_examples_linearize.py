"""examples/linearize.py prints the numbers docs/analysis.md shows ("Linearizing a scenario")."""

from example_run import documented_output, run_example


def test_the_example_prints_what_the_page_says():
    p = run_example("linearize.py", timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == documented_output("analysis.md").strip()

"""examples/tuning.py prints the numbers docs/tuning.md shows. CI runs its --quick case (the
paper's pendulum at σ = 1e-5 rad, the issue's headline case): every line it prints but the wall
time is on the page, in the block `python examples/tuning.py` printed."""

from example_run import documented_output, run_example


def test_the_quick_case_prints_what_the_page_says():
    p = run_example("tuning.py", "--quick", "--no-figures", timeout=300)
    assert p.returncode == 0, p.stderr
    printed = documented_output("tuning.md").splitlines()
    lines = [line for line in p.stdout.splitlines() if not line.startswith("wall time")]
    assert len(lines) == 7
    for line in lines:
        assert line in printed, line

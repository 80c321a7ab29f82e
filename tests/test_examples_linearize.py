"""examples/linearize.py prints the numbers docs/analysis.md shows ("Linearizing a scenario")."""

import os
import re
import subprocess
import sys

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
EXAMPLE = os.path.join(ROOT, "examples", "linearize.py")
DOC = os.path.join(ROOT, "docs", "analysis.md")


def test_the_example_prints_what_the_page_says():
    p = subprocess.run([sys.executable, EXAMPLE], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    page = open(DOC, encoding="utf-8").read()
    printed = re.search(r"It prints:\n```\n(.*?)```", page, re.S).group(1)
    assert p.stdout.strip() == printed.strip()

"""examples/nominal_integrator.py prints the table docs/reproduction.md shows ("The nominal
model's integrator")."""

import os
import re
import subprocess
import sys

import pytest

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
EXAMPLE = os.path.join(ROOT, "examples", "nominal_integrator.py")
DOC = os.path.join(ROOT, "docs", "reproduction.md")


def test_the_example_prints_what_the_page_says():
    p = subprocess.run([sys.executable, EXAMPLE], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    if "Panda rows skipped" in p.stdout:
        pytest.skip("the Panda rows need the robots extra")
    page = open(DOC, encoding="utf-8").read()
    shown = re.search(r"<!-- examples/nominal_integrator.py prints: -->\n(.*?)<!-- end of output -->", page, re.S)
    assert p.stdout.strip() == shown.group(1).strip()


def test_quick_runs():
    p = subprocess.run([sys.executable, EXAMPLE, "--quick"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "semi-implicit Euler" in p.stdout

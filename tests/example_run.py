"""Running an example of examples/ and reading what its docs page shows it prints."""

import os
import re
import subprocess
import sys

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)


def run_example(name, *args, timeout=600, **kw):
    """python examples/<name> <args>, its output captured as text."""
    path = os.path.join(ROOT, "examples", name)
    return subprocess.run([sys.executable, path, *args], capture_output=True, text=True, timeout=timeout, **kw)


def documented_output(page, pattern=r"It prints:\n```\n(.*?)```"):
    """The block of docs/<page> that `pattern`'s group matches (by default the first `It prints:` block)."""
    text = open(os.path.join(ROOT, "docs", page), encoding="utf-8").read()
    return re.search(pattern, text, re.S).group(1)

"""The README's example runs as written."""
import os
import re

import matplotlib

matplotlib.use("Agg")

README = os.path.join(os.path.dirname(__file__), os.pardir, "README.md")


def test_readme_example_runs(tmp_path, monkeypatch, capsys):
    text = open(README, encoding="utf-8").read()
    block = re.search(r"## Example\n```python\n(.*?)```", text, re.S).group(1)
    assert len(block.strip().splitlines()) <= 22
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert (tmp_path / "ftc_actuator_fault.png").stat().st_size > 1000
    # the printed numbers in the README are the ones the block prints
    printed = re.search(r"It prints.*?\n```\n(.*?)```", text, re.S).group(1)
    assert out.strip() == printed.strip()

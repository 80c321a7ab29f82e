"""The README's examples run as written and print what the README says they print."""

import os
import re

import matplotlib

matplotlib.use("Agg")

README = os.path.join(os.path.dirname(__file__), os.pardir, "README.md")


def _example(heading: str):
    """(code, printed text) of the README section `heading`: its python block and the block after 'It prints'."""
    text = open(README, encoding="utf-8").read()
    section = re.search(rf"^## {re.escape(heading)}\n(.*?)(?=^## )", text, re.S | re.M).group(1)
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    printed = re.search(r"It prints.*?\n```\n(.*?)```", section, re.S).group(1)
    return code, printed


def test_readme_example_runs(tmp_path, monkeypatch, capsys):
    block, printed = _example("Example")
    assert len(block.strip().splitlines()) <= 22
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert (tmp_path / "ftc_actuator_fault.png").stat().st_size > 1000
    # the printed numbers in the README are the ones the block prints
    assert out.strip() == printed.strip()


def test_readme_arm_example_runs(tmp_path, monkeypatch, capsys):
    block, printed = _example("Example: the 2-link arm")
    assert len(block.strip().splitlines()) <= 22
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip() == printed.strip()

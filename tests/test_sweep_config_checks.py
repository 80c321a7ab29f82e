"""Sweep configurations are checked whole before the sweep runs: the output directory, every
[sweep.plot] table (a map needs 2 values of each axis, known columns, numbers, writable files),
and the sweep TOML that docs/sweeps.md shows is valid and runs."""

import os
import re
import sys

import pytest

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

ROOT = os.path.join(os.path.dirname(__file__), os.pardir)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_run import assert_one_line_error, run_cli  # noqa: E402


_cli, _one_line_error = run_cli, assert_one_line_error


SWEEP = """
[scenario]
duration = 0.3
dt = 1e-3
[scenario.actuator_fault]
onset = 0.1
[sweep]
chunk_size = 2
[sweep.grid]
"actuator_fault.magnitude" = [0.0, 2.0, 5.0]
"actuator_fault.onset" = {onsets}
[sweep.plot]
map = {{x = "actuator_fault.onset", y = "actuator_fault.magnitude", file = "{file}"{extra}}}
"""


def _sweep(tmp_path, onsets="[0.05, 0.1]", file="map.png", extra="", *args):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(SWEEP.format(onsets=onsets, file=file, extra=extra))
    return _cli("sweep", cfg, "--out", tmp_path / "out", "--no-progress", *args)


@pytest.mark.parametrize(
    "kw, needles",
    [
        (dict(file="nodir/map.png"), ["[sweep.plot.map] file", "does not exist"]),
        (dict(file="map.xyz"), ["[sweep.plot.map] file", "cannot write .xyz files"]),
        (
            dict(onsets="[0.1]"),
            ["[sweep.plot.map] x = 'actuator_fault.onset': a tolerance map needs at least 2 values"],
        ),
        (dict(extra=', value = "max_errr_deg"'), ["[sweep.plot.map] value = 'max_errr_deg' is not a numeric column"]),
        (dict(extra=', value = "first_violation"'), ["value = 'first_violation' is not a numeric column"]),
        (dict(extra=', limit = "a"'), ["[sweep.plot.map] limit must be a finite number, got 'a'"]),
    ],
)
def test_sweep_plots_are_checked_before_the_sweep_runs(tmp_path, kw, needles):
    p = _sweep(tmp_path, **kw)
    _one_line_error(p, *needles)
    assert not (tmp_path / "out" / "results.npz").exists() and not (tmp_path / "out" / "chunks").exists()


def test_sweep_out_in_the_toml_is_checked_before_the_sweep_runs(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(
        SWEEP.format(onsets="[0.05, 0.1]", file="map.png", extra="").replace(
            "chunk_size = 2", f"chunk_size = 2\nout = {str(blocker)!r}"
        )
    )
    _one_line_error(_cli("sweep", cfg), "[sweep] out", "is not a directory")
    p = _sweep(tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "out" / "map.png").stat().st_size > 1000


# ----------------------------------------------------------------------------- docs/sweeps.md
def _doc_tomls():
    with open(os.path.join(ROOT, "docs", "sweeps.md"), encoding="utf-8") as f:
        return re.findall(r"```toml\n(.*?)```", f.read(), re.S)


def _tiny(data, where):
    """The same sweep, small: 2 Monte Carlo samples and the first 2 values of each grid axis."""
    from gpiftc.sweep import _axis, from_config

    _, kw = from_config(data, where)  # grid and random with their paths flattened
    sweep = {k: v for k, v in data["sweep"].items() if k != "out"}
    sweep["grid"] = {p: [float(x) for x in _axis(p, v)[:2]] for p, v in kw["grid"].items()}
    sweep["random"] = kw["random"]
    if "samples" in sweep:
        sweep["samples"] = 2
    return {**data, "sweep": sweep}


def test_the_sweep_tomls_in_the_docs_are_valid_as_written(tmp_path):
    from gpiftc.sweep import _check_plots, from_config

    blocks = _doc_tomls()
    assert blocks, "docs/sweeps.md shows no TOML"
    for i, text in enumerate(blocks):
        base, kw = from_config(tomllib.loads(text), f"docs/sweeps.md TOML {i}")
        kw["out"] = str(tmp_path)
        _check_plots(base, kw, kw.pop("plot"), f"docs/sweeps.md TOML {i}")


def test_the_sweep_tomls_in_the_docs_run_small(tmp_path):
    from gpiftc.sweep import run_config

    for i, text in enumerate(_doc_tomls()):
        where = f"docs/sweeps.md TOML {i}"
        report = run_config(_tiny(tomllib.loads(text), where), where, out=str(tmp_path / f"b{i}"), progress=False)
        assert report["runs"] >= 8
        for f in report["files"]:
            assert os.path.getsize(f) > 0, f


@pytest.mark.parametrize("name", ["sweep", "tune"])
@pytest.mark.parametrize(
    "data, message",
    [
        ({"{name}": 3}, "config: {name} must be a table, got 3"),
        ({"{name}": {}, "scenari": {}}, "config: unknown top-level key 'scenari' (known: scenario, {name})"),
        ({"{name}": {"seeed": 1}}, "config: [{name}] unknown key 'seeed' (known: "),
        ({"{name}": {}, "scenario": {"duraton": 1.0}}, "config: [scenario] scenario: unknown key 'duraton'"),
    ],
)
def test_a_sweep_and_a_tune_file_check_their_tables_alike(name, data, message):
    """The [scenario] and the [sweep] or [tune] table of a file: the same checks, named alike."""
    from gpiftc.cli_config import from_config, tune_config

    read = from_config if name == "sweep" else tune_config
    with pytest.raises(ValueError) as e:
        read({k.format(name=name): v for k, v in data.items()})
    assert str(e.value).startswith(message.format(name=name))


def test_a_sweep_file_without_a_sweep_table_is_refused():
    from gpiftc.cli_config import from_config

    with pytest.raises(ValueError, match=re.escape("config: a [sweep] table is required")):
        from_config({"scenario": {}})

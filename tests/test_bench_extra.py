"""The benchmark's dependencies: every third-party module that bench/*.py imports, and the Eigen
headers its C++ programs compile against, come with `pip install '.[bench]'`."""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

tomllib = pytest.importorskip("tomllib")

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
# import name -> distribution name on PyPI
DISTRIBUTION = {
    "numpy": "numpy",
    "scipy": "scipy",
    "control": "control",
    "matplotlib": "matplotlib",
    "pinocchio": "pin",
}
# the URDF robot rows' imports: in the robots extra (without it, bench/run.py skips those rows)
ROBOTS_ONLY = {"pinocchio"}
LOCAL = {"gpiftc"} | {p.stem for p in BENCH.glob("*.py")}  # gpiftc itself and bench/ modules


def _name(requirement: str) -> str:
    return re.split(r"[\s<>=!~\[;]", requirement, maxsplit=1)[0].lower()


def _third_party_imports() -> dict[str, set[str]]:
    found: dict[str, set[str]] = {}
    for path in sorted(BENCH.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods = [node.module]
            else:
                continue
            for m in mods:
                top = m.split(".")[0]
                if top not in sys.stdlib_module_names and top not in LOCAL and top != "__future__":
                    found.setdefault(top, set()).add(path.name)
    return found


def test_bench_extra_covers_every_import_and_eigen():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    provided = {_name(r) for r in project["dependencies"]}
    bench = {_name(r) for r in project["optional-dependencies"]["bench"]}
    robots = {_name(r) for r in project["optional-dependencies"]["robots"]}
    imports = _third_party_imports()
    assert {"scipy", "control"} <= set(imports), imports  # the peers (a check on this test's scan)
    for module, files in imports.items():
        assert module in DISTRIBUTION, (
            f"{module} (imported by {sorted(files)}): add its distribution here and to [bench]"
        )
        extra = robots if module in ROBOTS_ONLY else bench
        assert DISTRIBUTION[module] in provided | extra, f"{module} (imported by {sorted(files)}) is not in its extra"
    assert "cmeel-eigen" in bench  # bench/run.py compiles bench/*.cpp against Eigen from the venv
    # ... and bench/robot_tick_bench.cpp against Pinocchio, whose CMake config wants urdfdom's headers
    assert "cmeel-urdfdom-headers" in bench

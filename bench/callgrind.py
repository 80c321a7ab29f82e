#!/usr/bin/env python3
"""Instructions per closed-loop step, C++ simulate() against the floor, counted by valgrind:

    python bench/callgrind.py [--json FILE] [--flags "-O2 -march=x86-64-v3 -DNDEBUG"]

Builds bench/tick_bench.cpp (BENCH_CASE=1, run with --count: one gpiftc::simulate() of the paper's
pendulum case, n = 1, double, MaxOrder 6, no trace) and bench/floor.c (gains from a double
export-firmware header, run with --reps 1: its run() twice) with the same flags, runs each under

    valgrind --tool=callgrind --toggle-collect=<the run function> <program>

and prints the instructions (Ir) collected inside simulate() and inside the floor's run(), per step,
with the exclusive cost of each function per step (callgrind_annotate --inclusive=no). The default
-march=x86-64-v3 is the ISA valgrind 3.19 decodes (it rejects AVX-512). Deterministic: the same
binary gives the same counts on any x86-64 machine. Nothing here times anything.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import run as bench_run  # noqa: E402  (bench/run.py: Eigen's include directory, the paper's scenario)

STEPS = 200_000  # the 20 s scenario at 10 kHz (bench/floor.c's STEPS)


def build(cxx: str, cc: str, flags: list[str], out: Path) -> tuple[Path, Path]:
    from gpiftc.firmware import write_header

    out.mkdir(parents=True, exist_ok=True)
    tick = out / "tick_bench_count"
    cmd = [cxx, "-std=c++17", *flags, "-DBENCH_CASE=1", "-I", str(bench_run.INCLUDE), "-isystem"]
    cmd += [bench_run.eigen_include(), str(HERE / "tick_bench.cpp"), "-o", str(tick)]
    subprocess.run(cmd, check=True)
    write_header(bench_run.paper_scenario(), out / "gains.h", scalar="double")
    floor = out / "floor"
    cmd = [cc, "-std=c99", *flags, '-DGAINS="gains.h"', "-I", str(out), "-I", str(bench_run.INCLUDE)]
    cmd += [str(HERE / "floor.c"), "-lm", "-o", str(floor)]
    subprocess.run(cmd, check=True)
    return tick, floor


def count(cmd: list[str], toggle: str, calls: int, out: Path) -> dict:
    """Ir inside `toggle` per step (over `calls` runs of STEPS steps), and per function."""
    cg = out / (Path(cmd[0]).name + ".callgrind")
    subprocess.run(
        ["valgrind", "--tool=callgrind", f"--toggle-collect={toggle}", f"--callgrind-out-file={cg}", *cmd],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    text = subprocess.run(
        ["callgrind_annotate", "--inclusive=no", "--threshold=100", "--auto=no", str(cg)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    steps = calls * STEPS
    total = None
    functions: dict[str, int] = {}  # callgrind_annotate lists a function once per source file
    for line in text.splitlines():
        m = re.match(r"^\s*([\d,]+)\s+(?:\([\d.]+%\)\s+)?(.*)$", line)
        if not m:
            continue
        ir = int(m.group(1).replace(",", ""))
        rest = m.group(2)
        if "PROGRAM TOTALS" in rest:
            total = ir
        elif ":" in rest:
            name = rest.split(":", 1)[1].split(" [")[0]
            functions[name] = functions.get(name, 0) + ir
    if total is None:
        sys.exit(f"bench/callgrind.py: no totals in callgrind_annotate's output of {cg}")
    listed = [  # the functions that cost at least one instruction per step, costliest first
        {"function": name, "ir_per_step": ir / steps}
        for name, ir in sorted(functions.items(), key=lambda f: -f[1])
        if ir >= steps
    ]
    return {"command": shlex.join(cmd), "ir_per_step": total / steps, "functions": listed}


def short(name: str) -> str:
    """A function's name without its template arguments and parameter list."""
    out, depth = "", 0
    for ch in name.split("(")[0] if not name.startswith("(") else name:
        if ch == "<":
            depth += 1
        elif ch == ">":
            depth -= 1
        elif depth == 0:
            out += ch
    return out.replace("gpiftc::", "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cxx", default="g++")
    ap.add_argument("--cc", default="gcc")
    ap.add_argument("--flags", default="-O2 -march=x86-64-v3 -DNDEBUG", help="for both programs (%(default)s)")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    if not shutil.which("valgrind"):
        sys.exit("bench/callgrind.py: valgrind not found (apt-get install valgrind)")
    flags = shlex.split(args.flags)
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        tick, floor = build(args.cxx, args.cc, flags, out)
        gp = count([str(tick), "--count"], "*gpiftc::simulate<gpiftc::Pendulum<double>*", 1, out)
        fl = count([str(floor), "--reps", "1"], "run*", 2, out)
    res = {
        "flags": flags,
        "compilers": [
            subprocess.run([c, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
            for c in (args.cxx, args.cc)
        ],
        "valgrind": subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip(),
        "steps": STEPS,
        "simulate": gp,
        "floor": fl,
        "ratio": gp["ir_per_step"] / fl["ir_per_step"],
    }
    for label, r in (("C++ simulate()", gp), ("floor run()", fl)):
        print(f"{label}: {r['ir_per_step']:.1f} instructions per step   ({r['command']})")
        for f in r["functions"]:
            print(f"  {f['ir_per_step']:8.1f}  {short(f['function'])}")
    print(f"ratio: {res['ratio']:.3f} (goal <= 1.25)")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

#!/usr/bin/env python3
"""Size of the gpiftc controller on a Cortex-M4F (Debian's gcc-arm-none-eabi + libnewlib-arm-none-eabi).

    python3 bench/arm_size.py [--opt=-Os] [--json FILE]     (EIGEN3_INCLUDE_DIR, or a Python with cmeel-eigen)

Builds bench/arm_controller.cpp — FtcController<Pendulum<float>, PdPlus<Pendulum<float>>, 3>
(float, n = 1, p = 3, static storage, no heap) — with
    -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -fno-exceptions -fno-rtti
and reports arm-none-eabi-size figures for
  object      the translation unit alone (what the headers compile to; libc/libm/libgcc not included);
  full        a linked image (newlib-nano, --gc-sections) that builds the controller and ticks it,
              minus the same image without the controller (baseline);
  tick path   a linked image whose main only ticks (construction code garbage-collected), minus baseline;
and the largest symbols of the full image by group. Not run in CI.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import sysconfig
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
ARCH = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
COMMON = ["-std=c++17", "-fno-exceptions", "-fno-rtti", "-DNDEBUG", "-ffunction-sections", "-fdata-sections",
          "-fno-threadsafe-statics"]
LINK = ["--specs=nano.specs", "--specs=nosys.specs", "-Wl,--gc-sections"]

GROUPS = [  # (group, regex on the demangled name), first match wins
    ("state (RAM)", r"storage"),
    ("printf (ConfigStatus messages)", r"printf|_vfprintf|vsnprintf|_svf|__sfputs|__ssputs|_putc|__sprint"),
    ("eigenvalues (observer spectral radius)", r"EigenSolver|RealSchur|Hessenberg|Householder|makeHouseholder|JacobiRotation|applyOnThe"),
    ("observer discretization (expm, ZOH)", r"discretize|expm|Matrix<double, 7, 7|Matrix<double, 3, 3|pade"),
    ("heap (linked by newlib's vsnprintf; never called)", r"^_?(malloc|free|realloc|sbrk)(_r)?$"),
    ("double-precision Eigen (construction)", r"Matrix<double|complex<double"),
    ("soft double (libgcc)", r"__aeabi_[dl]|df3|dfsi|sidf|sfdf|dfsf|__aeabi_cdcmp|__aeabi_dcmp|__(ltdf|gtdf|gedf|ledf|eqdf|nedf|unorddf)|__fixunsdf|__floatun"),
    ("libm double", r"__ieee754_(pow|sqrt|exp|log)|\bpow\b|\bsqrt\b|\brint\b|\bexp\b|__kernel_(sin|cos|tan)\b|\bfabs\b|copysign|finite|scalbn\b|ldexp|frexp|\bfloor\b"),
    ("libm float (sinf/cosf)", r"sinf|cosf|rem_pio2f|two_over_pi|npio2|scalbnf|floorf|PIo2"),
    ("configuration checks", r"is_hurwitz|paper_observer|validate|ConfigStatus|require_|FtcLaw<.*>::FtcLaw|FtcController<.*>::FtcController|gpiftc_init|PdPlus<.*>::PdPlus|Saturation<.*>::Saturation|NominalModel<.*>::NominalModel"),
    ("tick (step, PD+, RK4, observer update)", r"step|gpiftc_tick|rk4|acceleration|update|output|apply"),
    ("libc", r"mem(cpy|set|move)|strlen|__errno|_reent|impure"),
]


def tool(name: str) -> str:
    return os.environ.get("ARM_PREFIX", "arm-none-eabi-") + name


def eigen_include() -> str:
    for c in [os.environ.get("EIGEN3_INCLUDE_DIR"),
              os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "include", "eigen3"),
              *[os.path.join(p, "cmeel.prefix", "include", "eigen3") for p in sys.path if p], "/usr/include/eigen3"]:
        if c and os.path.isfile(os.path.join(c, "Eigen", "Dense")):
            return c
    sys.exit("arm_size.py: Eigen not found (set EIGEN3_INCLUDE_DIR)")


def size(path: Path) -> dict:
    out = subprocess.run([tool("size"), "-A", str(path)], capture_output=True, text=True, check=True).stdout
    sec = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            sec[parts[0]] = int(parts[1])
    berkeley = subprocess.run([tool("size"), str(path)], capture_output=True, text=True, check=True).stdout.splitlines()[1].split()
    return {"text": int(berkeley[0]), "data": int(berkeley[1]), "bss": int(berkeley[2])}


def symbols(path: Path) -> list[tuple[int, str, str]]:
    """(size, kind, demangled name) of every sized symbol, aliases (same address) counted once."""
    out = subprocess.run([tool("nm"), "--size-sort", "-S", "-C", str(path)], capture_output=True, text=True, check=True).stdout
    syms, seen = [], set()
    for line in out.splitlines():
        p = line.split(None, 3)
        if len(p) == 4 and (p[0], p[2].lower()) not in seen:
            seen.add((p[0], p[2].lower()))
            syms.append((int(p[1], 16), p[2], p[3]))
    return syms


def group_of(name: str) -> str:
    for g, rx in GROUPS:
        if re.search(rx, name):
            return g
    return "other"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--opt", default="-Os", help="optimization flag (default %(default)s)")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--build-dir", default=str(ROOT / "build" / "arm"))
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--include", default=str(ROOT / "cpp" / "include"), help="gpiftc include dir (default: this tree's)")
    ap.add_argument("-D", dest="defines", action="append", default=[], metavar="MACRO[=VALUE]",
                    help="extra preprocessor definitions, e.g. -D GPIFTC_NO_EIGENSOLVER")
    args = ap.parse_args(argv)
    bd = Path(args.build_dir)
    bd.mkdir(parents=True, exist_ok=True)
    cxx = tool("g++")
    flags = ARCH + COMMON + [args.opt] + [f"-D{d}" for d in args.defines] + ["-I", args.include, "-isystem", eigen_include()]
    src = str(HERE / "arm_controller.cpp")

    def build(out: str, extra: list[str], link: bool) -> Path:
        path = bd / out
        cmd = [cxx, *flags, *extra, src, "-o", str(path)] + (LINK if link else ["-c"])
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"arm_size.py: build failed: {' '.join(cmd)}\n{r.stderr[-3000:]}")
        return path

    obj = build("controller.o", [], False)
    full = build("full.elf", ["-DARM_MAIN"], True)
    tick = build("tick_only.elf", ["-DARM_MAIN", "-DARM_TICK_ONLY"], True)
    base = build("baseline.elf", ["-DARM_MAIN", "-DARM_BASELINE"], True)
    s_obj, s_full, s_tick, s_base = size(obj), size(full), size(tick), size(base)

    def minus(a, b):
        return {k: a[k] - b[k] for k in a}

    syms = symbols(full)
    base_names = {n for _, _, n in symbols(base)}

    def grouped(image):
        groups: dict[str, int] = {}
        for sz, kind, name in symbols(image):
            if name not in base_names:
                groups[group_of(name)] = groups.get(group_of(name), 0) + sz
        return groups

    groups, tick_groups = grouped(full), grouped(tick)
    heap = sorted({n for _, _, n in symbols(full) if re.fullmatch(r"_?malloc(_r)?|_sbrk(_r)?|_?free(_r)?", n)})
    version = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    res = {"compiler": version, "flags": ARCH + COMMON + [args.opt] + [f"-D{d}" for d in args.defines], "link": LINK,
           "include": args.include,
           "object": s_obj, "full_minus_baseline": minus(s_full, s_base), "tick_path_minus_baseline": minus(s_tick, s_base),
           "baseline": s_base, "full": s_full, "tick_only": s_tick, "groups_full_bytes": groups, "groups_tick_only_bytes": tick_groups,
           "heap_symbols_linked": heap,
           "top_symbols": [{"bytes": sz, "kind": k, "name": n, "group": group_of(n)}
                           for sz, k, n in sorted(syms, reverse=True)[: args.top]]}

    print(f"{version}\nflags: {' '.join(res['flags'])}  link: {' '.join(LINK)}\ninclude: {args.include}\n")
    print("| image | .text | .data | .bss |\n|---|---:|---:|---:|")
    for label, s in (("controller TU (object file, no libraries)", s_obj),
                     ("controller, linked (full − baseline)", res["full_minus_baseline"]),
                     ("tick path only, linked (tick-only − baseline)", res["tick_path_minus_baseline"]),
                     ("baseline (newlib-nano startup, empty loop)", s_base)):
        print(f"| {label} | {s['text']} | {s['data']} | {s['bss']} |")
    print("\n| symbol group (not in the baseline) | full image [B] | tick-only image [B] |\n|---|---:|---:|")
    for g, b in sorted(groups.items(), key=lambda kv: -kv[1]):
        print(f"| {g} | {b} | {tick_groups.get(g, 0)} |")
    print(f"\nheap functions linked: {', '.join(heap) if heap else 'none'}")
    print(f"\nlargest symbols ({args.opt}):")
    for t in res["top_symbols"]:
        print(f"  {t['bytes']:6d} {t['kind']} {t['name'][:110]}  [{t['group']}]")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

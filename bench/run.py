#!/usr/bin/env python3
"""gpiftc benchmarks, one command:

    python bench/run.py [--quick] [--json FILE] [--md FILE]

1. Compiles bench/tick_bench.cpp (three programs: pendulum double/float, planar arm, 7-link chain;
   in parallel; cached by a hash of the sources, the headers and the flags) and runs them:
   per-tick latency of FtcController::step (p50/p99/p99.9/max), closed-loop ns per simulation step.
2. From Python: one Controller step() call, the wall time of the paper's 20 s scenario through
   gpiftc.simulate().
3. The floor: the same closed loop as plain folded scalar C (bench/floor.c, same flags), checked
   against gpiftc's trajectory; floor_ratio = C++ simulate() ns/step / floor ns/step.
4. Peers, the same closed loop by the same equations (bench/peers.py): plain Python, numpy,
   scipy solve_ivp, python-control input_output_response; each checked against gpiftc's trajectory
   and timed per step. ratio = peer time per step / gpiftc time per step (gpiftc.simulate from
   Python, same scenario, same run); ratio_vs_kernel uses the C++ simulate() figure instead.

5. URDF robots (with the robots extra; skipped with the reason otherwise, or with --no-robots): the
   Franka Panda (n = 7, fingers locked) and the UR5 (n = 6) of example-robot-data, FTC around PD+
   and around computed torque, 2 s with a 5 N m step on the 4th joint at 1 s, each with the nominal
   model on the plant's RK4 (the default) and on semi-implicit Euler (nominal_integrator, rows
   *_nominal_sie), in the same run. bench/robot_tick_bench.cpp, built through bench/CMakeLists.txt
   against Pinocchio from the venv's cmeel.prefix, times FtcController::step (p50/p99/p99.9/max)
   and C++ simulate(); its trajectory is checked against gpiftc.simulate() of the same Scenario.
   The peer bench/robot_peer.py runs the Panda's FTC(PD+) loop with Pinocchio's Python API and
   numpy, with the same nominal-model integrator each time, checked against gpiftc's trajectory;
   ratio_vs_kernel = its time per step / C++ simulate()'s of the same integrator choice.

--quick: fewer repetitions, the peers over 0.5 s instead of 20 s (the robot peer over 0.5 s
instead of 2 s), scaled per step.
Numbers are medians/percentiles of many samples; nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import datetime
import hashlib
import json
import os
import platform
import shlex
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
INCLUDE = ROOT / "cpp" / "include"
CASES = (1, 2, 7)


# ----------------------------------------------------------------------------- C++
def eigen_include() -> str:
    env = os.environ.get("EIGEN3_INCLUDE_DIR")
    candidates = [env] if env else []
    for key in ("purelib", "platlib"):
        candidates.append(os.path.join(sysconfig.get_paths()[key], "cmeel.prefix", "include", "eigen3"))
    for p in sys.path:
        if p:
            candidates.append(os.path.join(p, "cmeel.prefix", "include", "eigen3"))
    candidates.append("/usr/include/eigen3")
    for c in candidates:
        if c and os.path.isfile(os.path.join(c, "Eigen", "Dense")):
            return c
    sys.exit(
        "bench/run.py: Eigen not found (pip install '.[bench]', apt install libeigen3-dev, or set EIGEN3_INCLUDE_DIR)"
    )


def compile_benches(cxx: str, flags: list[str], build_dir: Path) -> dict[int, Path]:
    eigen = eigen_include()
    h = hashlib.sha256()
    for f in sorted([HERE / "tick_bench.cpp", HERE / "bench_timing.hpp", *INCLUDE.rglob("*.hpp")]):
        h.update(f.read_bytes())
    version = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout
    h.update((version + " ".join(flags) + eigen).encode())
    tag = h.hexdigest()[:12]
    build_dir.mkdir(parents=True, exist_ok=True)

    def build(case: int) -> Path:
        exe = build_dir / f"tick_bench_{case}_{tag}"
        if exe.exists():
            return exe
        cmd = [
            cxx,
            *flags,
            f"-DBENCH_CASE={case}",
            "-I",
            str(INCLUDE),
            "-isystem",
            eigen,
            str(HERE / "tick_bench.cpp"),
            "-o",
            str(exe) + ".tmp",
        ]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"bench/run.py: compiling failed:\n{shlex.join(cmd)}\n{r.stderr[-4000:]}")
        os.replace(str(exe) + ".tmp", exe)
        return exe

    t0 = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=min(len(CASES), os.cpu_count() or 1)) as ex:
        exes = dict(zip(CASES, ex.map(build, CASES)))
    print(f"[bench] C++ bench programs ready in {time.perf_counter() - t0:.1f} s ({build_dir})", file=sys.stderr)
    return exes


def run_cpp(exes: dict[int, Path], quick: bool) -> dict:
    merged: dict = {"tick_ns": {}, "sim": {}}
    for case, exe in exes.items():
        args = [str(exe)] + (["--quick"] if quick else [])
        print(f"[bench] {' '.join(args)}", file=sys.stderr)
        out = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
        merged["tick_ns"].update(out["tick_ns"])
        merged["sim"].update(out["sim"])
        merged.setdefault("timer_overhead_ns", {})[f"case{case}"] = out["timer_overhead_ns"]
        for k in ("timer", "stamps_per_ns", "cpu", "reps", "steps"):
            merged.setdefault("harness", {})[k] = out[k]
    return merged


# ----------------------------------------------------------------------------- Python side
def paper_scenario(duration: float = 20.0):
    import gpiftc

    # FTC(C_n PD+) of the paper's case 2 at the magnitude of Figs. 10-11: f1 = 3.4 N m at t_f = 10 s.
    return gpiftc.Scenario(actuator_fault=gpiftc.ActuatorFault(3.4), duration=duration)


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def python_step(quick: bool) -> dict:
    import gpiftc
    import numpy as np

    calls = 50_000 if quick else 200_000
    reps = 5 if quick else 9
    out = {}
    c = gpiftc.Controller(gpiftc.Scenario())
    q, qd, r, rd, rdd = 0.1, 0.0, 0.1, 0.0, 0.0
    qa, qda, ra, rda, rdda = (np.array([x]) for x in (q, qd, r, rd, rdd))

    def timed(fn, args):
        per = []
        for _ in range(reps):
            t0 = time.perf_counter_ns()
            for _ in range(calls):
                fn(*args)
            per.append((time.perf_counter_ns() - t0) / calls)
        return median(per)

    def nothing(*args):
        return 0.0

    out["torque_scalar_ns"] = timed(c.torque_scalar, (q, qd, r, rd, rdd))
    out["torque_ndarray_ns"] = timed(c.torque, (qa, qda, ra, rda, rdda))
    out["step_dict_ns"] = timed(c.step, (qa, qda, ra, rda, rdda))
    out["empty_python_function_ns"] = timed(nothing, (q, qd, r, rd, rdd))
    out["calls_per_rep"] = calls
    out["reps"] = reps
    return out


def scenario_wall(quick: bool) -> dict:
    import gpiftc

    sc = paper_scenario()
    walls = []
    for _ in range(3 if quick else 7):
        t0 = time.perf_counter()
        res = gpiftc.simulate(sc)
        walls.append(time.perf_counter() - t0)
    return {
        "wall_s": median(walls),
        "steps": sc.steps,
        "ns_per_step": median(walls) / sc.steps * 1e9,
        "max_error_deg": res.summary.max_error_deg,
        "tolerant": res.summary.tolerant,
        "runs": len(walls),
        "decimation": sc.decimation,
    }


def run_peers(quick: bool, horizon: float | None, only: list[str] | None) -> dict:
    import gpiftc
    import numpy as np

    sys.path.insert(0, str(HERE))
    import peers as P  # noqa: E402

    if horizon is None:
        horizon = 0.5 if quick else 20.0
    sc = paper_scenario()
    # a horizon that ends before the fault's onset checks the fault-free stretch (a fault that would
    # never act is refused)
    fault = sc.actuator_fault if horizon > sc.actuator_fault.onset else None
    check = gpiftc.simulate(sc.replace(duration=horizon, decimation=1, actuator_fault=fault))
    q_ref = check.q[:, 0]
    prob = P.problem_from_scenario(sc, steps=int(round(horizon / sc.dt)))
    out = {}
    for name, fn in P.PEERS.items():
        if only and name not in only:
            continue
        print(f"[bench] peer {name} over {horizon:g} s", file=sys.stderr)
        t0 = time.perf_counter()
        try:
            q = fn(prob)
        except ImportError as e:  # a peer's package is not installed: say so, keep the others
            print(f"[bench] peer {name} skipped: {e} (pip install '.[bench]')", file=sys.stderr)
            out[name] = {"ns_per_step": None, "ratio": None, "skipped": str(e)}
            continue
        wall = time.perf_counter() - t0
        out[name] = {
            "ns_per_step": wall / prob.steps * 1e9,
            "horizon_s": horizon,
            "steps": prob.steps,
            "wall_s": wall,
            "max_abs_dev_from_gpiftc_rad": float(np.max(np.abs(q - q_ref))),
        }
    return out


def run_floor(cc: str, cxx_flags: list[str], build_dir: Path, quick: bool) -> dict:
    """bench/floor.c, the same closed loop as plain folded scalar C, with the gains of the paper's
    scenario exported in double; its trajectory checked against gpiftc.simulate()."""
    import gpiftc
    import numpy as np
    from gpiftc.firmware import write_header

    sc = paper_scenario()
    gains_dir = build_dir / "floor"
    gains_dir.mkdir(parents=True, exist_ok=True)
    write_header(sc, gains_dir / "gains.h", scalar="double")
    flags = [f for f in cxx_flags if not f.startswith("-std=")] + ["-std=c99"]
    exe = gains_dir / "floor"
    cmd = [
        cc,
        *flags,
        '-DGAINS="gains.h"',
        "-I",
        str(gains_dir),
        "-I",
        str(INCLUDE),
        str(HERE / "floor.c"),
        "-lm",
        "-o",
        str(exe),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"bench/run.py: compiling the floor failed:\n{shlex.join(cmd)}\n{r.stderr[-4000:]}")
    trajectory = gains_dir / "q.bin"
    print(f"[bench] floor {exe}", file=sys.stderr)
    out = json.loads(
        subprocess.run(
            [str(exe), "--reps", "3" if quick else "7", "--trajectory", str(trajectory)],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    )
    q_ref = gpiftc.simulate(sc.replace(decimation=1)).q[:, 0]
    out["max_abs_dev_from_gpiftc_rad"] = float(np.max(np.abs(np.fromfile(trajectory) - q_ref)))
    out["flags"] = flags
    return out


# ----------------------------------------------------------------------------- URDF robots
ROBOTS = ("panda", "ur5")
ROBOT_DURATION = 2.0  # [s]: the README example's run, a 5 N m step on the 4th joint at 1 s
ROBOT_PEER = "panda"


def robot_scenario(name: str, nominal=None):
    """The robot's FTC scenario: its URDF defaults (effort limits, reference about the middle of
    each joint's range), the default gains, dt = 1e-4 s, RK4 plant, 5 N m on the 4th joint at 1 s."""
    import gpiftc
    from gpiftc.robots import EXAMPLE_ROBOTS, example_robot_urdf

    plant = gpiftc.Urdf(example_robot_urdf(name), joints=EXAMPLE_ROBOTS[name][1] or None)
    magnitude = [0.0] * plant.dof
    magnitude[3] = 5.0
    return gpiftc.Scenario(
        plant=plant,
        nominal=nominal if nominal is not None else gpiftc.PdPlus(),
        duration=ROBOT_DURATION,
        actuator_fault=gpiftc.ActuatorFault(magnitude=tuple(magnitude), onset=1.0),
    )


def robots_missing() -> str | None:
    """Why the robot rows cannot run here (None: they can)."""
    try:
        from gpiftc.robots import example_robot_urdf, robots_module

        robots_module()
        for name in ROBOTS:
            example_robot_urdf(name)
        import pinocchio  # noqa: F401  (the peer)
    except ImportError as e:
        return str(e)
    return None


def cmeel_prefix() -> str | None:
    for key in ("purelib", "platlib"):
        p = os.path.join(sysconfig.get_paths()[key], "cmeel.prefix")
        if os.path.isdir(os.path.join(p, "lib", "cmake", "pinocchio")):
            return p
    return None


def compile_robot_bench(flags: list[str], build_dir: Path) -> tuple[Path | None, str]:
    """bench/robot_tick_bench.cpp through bench/CMakeLists.txt, against Pinocchio from the venv's
    cmeel.prefix: (the program, "") or (None, why not)."""
    prefix = cmeel_prefix()
    if prefix is None:
        return None, "no Pinocchio CMake config under site-packages/cmeel.prefix (pip install '.[robots,bench]')"
    out = build_dir / "robots"
    # No -march/-mtune: libpinocchio was compiled for the baseline ISA, and Eigen's alignment
    # (EIGEN_MAX_ALIGN_BYTES, 32 with AVX, 16 without) is part of Pinocchio's ABI: a Model built
    # with AVX and copied by the library's code crashes.
    cxx_flags = [f for f in flags if not f.startswith(("-std=", "-march", "-mtune"))]
    configure = [
        "cmake",
        "-S",
        str(HERE),
        "-B",
        str(out),
        f"-DCMAKE_PREFIX_PATH={prefix}",
        "-DCMAKE_BUILD_TYPE=",
        f"-DBENCH_CXX_FLAGS={' '.join(cxx_flags)}",
    ]
    t0 = time.perf_counter()
    for cmd in (configure, ["cmake", "--build", str(out)]):
        try:
            r = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as e:
            return None, f"{shlex.join(cmd)}: {e}"
        if r.returncode != 0:
            return None, f"{shlex.join(cmd)} failed:\n{(r.stdout + r.stderr)[-3000:]}"
    print(f"[bench] robot bench program ready in {time.perf_counter() - t0:.1f} s ({out})", file=sys.stderr)
    return out / "robot_tick_bench", ""


def spec_lines(sc, ct, reference: Path) -> str:
    """The fields of Scenario.to_spec() that robot_tick_bench reads (PD+ from sc, computed torque's
    gains from ct, the same scenario otherwise)."""
    import gpiftc._core as core

    spec, ct_spec = sc.to_spec(), ct.to_spec()
    n, u, p = spec.nominal, spec.nominal.model.urdf, spec.plant
    # the fields the program leaves at the kernel's defaults must be the defaults here
    default = core.RunConfig()
    assert list(spec.ftc.lambdas) == list(default.ftc.lambdas) and spec.ftc.enabled
    assert not any(spec.plant.noise_std) and not spec.plant.parameter_fault.name

    def line(key, values):
        values = values if isinstance(values, (list, tuple)) else [values]
        return " ".join([key, *(v if isinstance(v, str) else repr(float(v)) for v in values)])

    c = ct_spec.nominal.controller.computed_torque
    rows = [
        line("urdf.path", u.path),
        line("urdf.joints", list(u.joints)),
        line("urdf.locked_joints", list(u.locked_joints)),
        line("urdf.locked_values", list(u.locked_values)),
        line("urdf.gravity", list(u.gravity)),
        line("nominal.model.parameters", list(n.model.parameters)),
        line("pd_plus.kp", list(n.controller.pd_plus.kp)),
        line("pd_plus.kv", list(n.controller.pd_plus.kv)),
        line("computed_torque.kp", list(c.kp)),
        line("computed_torque.kv", list(c.kv)),
        line("nominal.tau_max", list(n.tau_max)),
        line("nominal.dt", n.dt),
        line("nominal.steps", n.steps),
        line("nominal.q0", list(n.q0)),
        line("nominal.dq0", list(n.dq0)),
        line("ftc.zeta", list(spec.ftc.zeta)),
        line("ftc.omega_n", list(spec.ftc.omega_n)),
        line("ftc.threshold", list(spec.ftc.threshold)),
        line("plant.parameters", list(p.parameters)),
        line("plant.actuator_fault.shape", int(p.actuator_fault.shape)),
        line("plant.actuator_fault.magnitude", list(p.actuator_fault.magnitude)),
        line("plant.actuator_fault.onset", p.actuator_fault.onset),
        line("plant.disturbance.offset", list(p.disturbance.offset)),
        line("plant.disturbance.amplitude", list(p.disturbance.amplitude)),
        line("plant.disturbance.frequency", p.disturbance.frequency),
        line("plant.disturbance.phase", p.disturbance.phase),
        line("monitor.error_limit_deg", spec.monitor.error_limit_deg),
        line("monitor.torque_limit", list(spec.monitor.torque_limit)),
        line("reference", str(reference)),
    ]
    assert " " not in u.path and " " not in str(reference), "robot_tick_bench reads paths without spaces"
    return "\n".join(rows) + "\n"


def run_robots(exe: Path, build_dir: Path, quick: bool) -> dict:
    """Each robot: robot_tick_bench's tick and simulate() figures, its PD+ trajectory checked
    against gpiftc.simulate() of the same Scenario, and gpiftc.simulate()'s own time per step."""
    import warnings

    import gpiftc
    import numpy as np

    out = {}
    for name in ROBOTS:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sc = robot_scenario(name)
            ct = robot_scenario(name, gpiftc.ComputedTorque())
        d = build_dir / "robots" / name
        d.mkdir(parents=True, exist_ok=True)
        reference = d / "reference.bin"
        np.concatenate([np.ravel(a) for a in sc.reference()]).tofile(reference)
        (d / "spec.txt").write_text(spec_lines(sc, ct, reference))
        trajectory = d / "q.bin"
        args = [str(exe), "--spec", str(d / "spec.txt"), "--trajectory", str(trajectory)]
        args += ["--quick"] if quick else []
        print(f"[bench] {' '.join(args)}", file=sys.stderr)
        r = subprocess.run(args, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"bench/run.py: {shlex.join(args)} failed: {r.stderr.strip()}")
        res = json.loads(r.stdout)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            check = gpiftc.simulate(sc.replace(decimation=1))
            walls = []
            for _ in range(3 if quick else 5):
                t0 = time.perf_counter()
                gpiftc.simulate(sc)
                walls.append(time.perf_counter() - t0)
        q = np.fromfile(trajectory).reshape(check.q.shape)
        res["dof"] = sc.plant.dof
        res["joints"] = list(sc.plant.joint_names)
        res["duration_s"] = sc.duration
        res["max_abs_dev_from_gpiftc_rad"] = float(np.max(np.abs(q - check.q)))
        res["gpiftc_python_ns_per_step"] = median(walls) / sc.steps * 1e9
        res["warnings"] = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
        out[name] = res
    return out


ROBOT_PEER_NOMINAL = {"rk4": "pd_plus", "semi_implicit_euler": "pd_plus_nominal_sie"}  # → robot_tick_bench row


def run_robot_peer(robots: dict, quick: bool, horizon: float | None, nominal_integrator: str = "rk4") -> dict:
    """bench/robot_peer.py on the Panda's PD+ scenario with the nominal model on
    `nominal_integrator`, checked against gpiftc.simulate() of the same scenario."""
    import gpiftc
    import numpy as np

    sys.path.insert(0, str(HERE))
    import robot_peer  # noqa: E402

    if horizon is None:
        horizon = 0.5 if quick else ROBOT_DURATION
    sc = robot_scenario(ROBOT_PEER).replace(nominal_integrator=nominal_integrator)
    fault = sc.actuator_fault if horizon > sc.actuator_fault.onset else None
    check = gpiftc.simulate(sc.replace(duration=horizon, decimation=1, actuator_fault=fault))
    prob = robot_peer.problem_from_scenario(sc, steps=int(round(horizon / sc.dt)))
    print(
        f"[bench] robot peer pinocchio_loop ({ROBOT_PEER}, nominal model on {nominal_integrator}) over {horizon:g} s",
        file=sys.stderr,
    )
    t0 = time.perf_counter()
    q = robot_peer.pinocchio_loop(prob)
    wall = time.perf_counter() - t0
    g = robots[ROBOT_PEER]
    ns = wall / prob.steps * 1e9
    row = ROBOT_PEER_NOMINAL[nominal_integrator]
    out = {
        "robot": ROBOT_PEER,
        "nominal_integrator": nominal_integrator,
        "ns_per_step": ns,
        "horizon_s": horizon,
        "steps": prob.steps,
        "wall_s": wall,
        "max_abs_dev_from_gpiftc_rad": float(np.max(np.abs(q - check.q))),
        "ratio_vs_kernel": ns / g["tick_ns"][row]["sim_ns_per_step"],
    }
    if nominal_integrator == "rk4":  # gpiftc.simulate() from Python is timed on the default scenario
        out["ratio"] = ns / g["gpiftc_python_ns_per_step"]
    return out


def versions() -> dict:
    v = {"python": platform.python_version()}
    for mod in ("numpy", "scipy", "control", "pinocchio", "gpiftc"):
        try:
            v[mod] = __import__(mod).__version__
        except Exception:  # noqa: BLE001
            v[mod] = None
    return v


def machine() -> dict:
    cpu = platform.processor()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform(), "loadavg_start": os.getloadavg()}


# ----------------------------------------------------------------------------- report
def table(res: dict) -> str:
    t = res["tick_ns"]
    rows = ["| measurement | p50 | p99 | p99.9 | max | target |", "|---|---:|---:|---:|---:|---|"]
    targets = {
        "n1_double": "p50 ≤ 100 ns, p99.9 ≤ 1 µs",
        "n1_float": "p50 ≤ 100 ns, p99.9 ≤ 1 µs",
        "n7_double": "p50 ≤ 1 µs",
    }
    for key in (
        "n1_double",
        "n1_float",
        "n1_double_maxorder3",
        "n1_float_maxorder3",
        "n2_double",
        "n7_double",
        "n7_double_maxorder3",
    ):
        if key in t:
            s = t[key]
            rows.append(
                f"| tick {key} [ns] | {s['p50']:.0f} | {s['p99']:.0f} | {s['p999']:.0f} | {s['max']:.0f} | "
                f"{targets.get(key, '')} |"
            )
    ov = res["timer_overhead_ns"]
    rows.append(f"| (timer overhead, included above) [ns] | {median([o['p50'] for o in ov.values()]):.0f} | | | | |")
    lines = ["\n".join(rows), ""]
    rows = ["| measurement | value | target |", "|---|---:|---|"]
    sim = res["sim"]
    for key in ("n1_double", "n1_float", "n2_double", "n7_double"):
        if key in sim:
            rows.append(
                f"| closed-loop simulate() {key} [ns/step] | {sim[key]['ns_per_step']:.0f} | "
                f"{'≤ 200 ns' if key == 'n1_double' else ''} |"
            )
    if res.get("floor"):
        f = res["floor"]
        rows.append(f"| plain folded scalar C, same loop (bench/floor.c) [ns/step] | {f['ns_per_step']:.0f} | |")
        rows.append(f"| closed-loop simulate() n1_double / floor | {res['floor_ratio']:.2f} | ≤ 1.25 |")
    rows.append(f"| paper's 20 s scenario, C++ simulate() [s] | {res['scenario_wall_s_cpp']:.4f} | |")
    rows.append(f"| paper's 20 s scenario, gpiftc.simulate() from Python [s] | {res['scenario_wall_s']:.4f} | |")
    ps = res["python"]
    rows.append(f"| Controller.torque_scalar() from Python [ns/call] | {ps['torque_scalar_ns']:.0f} | ≤ 1 µs |")
    rows.append(f"| Controller.torque() (numpy arrays) [ns/call] | {ps['torque_ndarray_ns']:.0f} | |")
    rows.append(f"| Controller.step() (dict) [ns/call] | {ps['step_dict_ns']:.0f} | |")
    rows.append(f"| (an empty Python function, same loop) [ns/call] | {ps['empty_python_function_ns']:.0f} | |")
    lines += ["\n".join(rows), ""]
    rows = [
        "| peer (same scenario, same equations) | µs/step | horizon | ratio to gpiftc.simulate | ratio to C++ simulate() | max dev [rad] |",  # noqa: E501
        "|---|---:|---:|---:|---:|---:|",
    ]
    g = res["gpiftc_python_ns_per_step"]
    rows.append(f"| gpiftc.simulate() | {g / 1e3:.3f} | 20 s | 1 | {g / res['sim_ns_per_step']:.2f} | 0 |")
    if res.get("floor"):
        f = res["floor"]
        rows.append(
            f"| plain folded scalar C (bench/floor.c) | {f['ns_per_step'] / 1e3:.3f} | 20 s | {f['ns_per_step'] / g:.2f} | "  # noqa: E501
            f"{f['ns_per_step'] / res['sim_ns_per_step']:.2f} | {f['max_abs_dev_from_gpiftc_rad']:.1e} |"
        )
    for name, p in res["peers"].items():
        if p["ns_per_step"] is None:
            rows.append(f"| {name} | skipped: {p['skipped']} | | | | |")
            continue
        rows.append(
            f"| {name} | {p['ns_per_step'] / 1e3:.1f} | {p['horizon_s']:g} s | {p['ratio']:.0f} | "
            f"{p['ratio_vs_kernel']:.0f} | {p['max_abs_dev_from_gpiftc_rad']:.1e} |"
        )
    lines.append("\n".join(rows))
    if res.get("robots"):
        lines += ["", robot_table(res)]
    return "\n".join(lines)


PANDA_TICK_P50_GOAL_NS = 5000.0  # FtcController::step around PD+ on the Panda, p50
ROBOT_PEER_RATIO_GOAL = 20.0  # the Pinocchio-Python peer's time per step / C++ simulate()'s


def verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


def robot_table(res: dict) -> str:
    robots = res["robots"]
    if "skipped" in robots:
        return f"URDF robots skipped: {robots['skipped']}"
    rows = [
        "| robot (URDF, Pinocchio), FtcController::step | p50 | p99 | p99.9 | max | closed-loop simulate() [ns/step] | target |",  # noqa: E501
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for name, r in robots.items():
        for row, s in r["tick_ns"].items():
            inner, _, option = row.partition("_nominal_")
            target = ""
            if name == "panda" and inner == "pd_plus":
                target = f"p50 ≤ 5 µs: {verdict(s['p50'] <= PANDA_TICK_P50_GOAL_NS)}"
            label = f"around {inner}" + (", nominal model on semi-implicit Euler" if option else "")
            rows.append(
                f"| tick {name} (n = {r['dof']}) {label} [ns] | {s['p50']:.0f} | {s['p99']:.0f} | "
                f"{s['p999']:.0f} | {s['max']:.0f} | {s['sim_ns_per_step']:.0f} | {target} |"
            )
    lines = ["\n".join(rows), ""]
    for name, r in robots.items():
        lines.append(
            f"{name}: C++ tick loop's trajectory around PD+ against gpiftc.simulate(): max |dq| "
            f"{r['max_abs_dev_from_gpiftc_rad']:.1e} rad over {r['duration_s']:g} s; gpiftc.simulate() from Python "
            f"{r['gpiftc_python_ns_per_step']:.0f} ns/step"
        )
        for w in r["warnings"]:
            lines.append(f"{name}: {w}")
    peers = [p for p in (res.get("robot_peer"), res.get("robot_peer_nominal_sie")) if p]
    if peers:
        rows = [
            "| peer (same loop on the Panda, FTC around PD+) | nominal model | µs/step | horizon | ratio to gpiftc.simulate | ratio to C++ simulate() | max dev [rad] | target |",  # noqa: E501
            "|---|---|---:|---:|---:|---:|---:|---|",
        ]
        for peer in peers:
            ratio = f"{peer['ratio']:.1f}" if "ratio" in peer else ""
            rows.append(
                f"| Pinocchio Python API + numpy (bench/robot_peer.py) | {peer.get('nominal_integrator', 'rk4')} | "
                f"{peer['ns_per_step'] / 1e3:.1f} | {peer['horizon_s']:g} s | {ratio} | "
                f"{peer['ratio_vs_kernel']:.1f} | "
                f"{peer['max_abs_dev_from_gpiftc_rad']:.1e} | ≥ 20× faster: "
                f"{verdict(peer['ratio_vs_kernel'] >= ROBOT_PEER_RATIO_GOAL)} |"
            )
        lines += ["", "\n".join(rows)]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="a run of under a minute (once compiled)")
    ap.add_argument("--json", metavar="FILE", help="write the results as JSON")
    ap.add_argument("--md", metavar="FILE", help="write the tables as Markdown")
    ap.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    ap.add_argument("--cc", default=os.environ.get("CC", "gcc"), help="C compiler for the floor (bench/floor.c)")
    ap.add_argument(
        "--flags",
        default="-std=c++17 -O2 -march=native -DNDEBUG",
        help="compiler flags for the C++ bench (default: %(default)s)",
    )
    ap.add_argument("--build-dir", default=str(ROOT / "build" / "bench"))
    ap.add_argument("--peer-horizon", type=float, default=None, help="seconds simulated by each peer")
    ap.add_argument("--peers", default=None, help="comma-separated subset of peers")
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--no-robots", action="store_true", help="skip the URDF robots (Panda, UR5)")
    ap.add_argument("--robot-peer-horizon", type=float, default=None, help="seconds simulated by the robot peer")
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    flags = shlex.split(args.flags)
    res: dict = {
        "command": "python bench/run.py " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:])),
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "quick": args.quick,
        "machine": machine(),
        "versions": versions(),
        "cxx": {
            "compiler": args.cxx,
            "version": subprocess.run([args.cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0],
            "flags": flags,
            "eigen_include": eigen_include(),
        },
    }
    exes = compile_benches(args.cxx, flags, Path(args.build_dir))
    cpp = run_cpp(exes, args.quick)
    res["tick_ns"] = cpp["tick_ns"]
    res["timer_overhead_ns"] = cpp["timer_overhead_ns"]
    res["harness"] = cpp["harness"]
    res["sim"] = cpp["sim"]
    res["sim_ns_per_step"] = cpp["sim"]["n1_double"]["ns_per_step"]
    res["scenario_wall_s_cpp"] = cpp["sim"]["n1_double"]["wall_traced_s"]

    res["floor"] = run_floor(args.cc, flags, Path(args.build_dir), args.quick)
    res["floor_ratio"] = res["sim_ns_per_step"] / res["floor"]["ns_per_step"]

    print("[bench] Python: Controller step() calls, gpiftc.simulate()", file=sys.stderr)
    res["python"] = python_step(args.quick)
    res["python_step_ns"] = res["python"]["torque_scalar_ns"]
    wall = scenario_wall(args.quick)
    res["scenario"] = wall
    res["scenario_wall_s"] = wall["wall_s"]
    res["gpiftc_python_ns_per_step"] = wall["ns_per_step"]

    res["peers"] = {}
    if not args.no_peers:
        only = args.peers.split(",") if args.peers else None
        res["peers"] = run_peers(args.quick, args.peer_horizon, only)
        for p in res["peers"].values():
            if p["ns_per_step"] is None:
                continue
            p["ratio"] = p["ns_per_step"] / res["gpiftc_python_ns_per_step"]
            p["ratio_vs_kernel"] = p["ns_per_step"] / res["sim_ns_per_step"]
    res["robots"] = {}
    if not args.no_robots:
        why = robots_missing()
        exe = None
        if why is None:
            exe, why = compile_robot_bench(flags, Path(args.build_dir))
        if exe is None:
            print(f"[bench] URDF robots skipped: {why}", file=sys.stderr)
            res["robots"] = {"skipped": why.splitlines()[0]}
        else:
            res["robots"] = run_robots(exe, Path(args.build_dir), args.quick)
            if not args.no_peers:
                res["robot_peer"] = run_robot_peer(res["robots"], args.quick, args.robot_peer_horizon)
                res["robot_peer_nominal_sie"] = run_robot_peer(
                    res["robots"], args.quick, args.robot_peer_horizon, "semi_implicit_euler"
                )
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["bench_wall_s"] = time.perf_counter() - t_start

    md = table(res)
    print(md)
    print(
        f"\n[bench] load average at start {res['machine']['loadavg_start']}, at end {res['machine']['loadavg_end']}; "
        f"{res['bench_wall_s']:.0f} s in all",
        file=sys.stderr,
    )
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    if args.md:
        Path(args.md).write_text(f"Command: `{res['command']}`\n\n{md}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Throughput of _core.simulate_batch: simulated steps per second for summary-only pendulum
batches, on 1 … N threads, with and without the shared nominal trajectory.

    python bench/batch.py [--runs 64] [--duration 2.0] [--dt 1e-4] [--repeat 3] [--threads 1,2]

A "step" is one closed-loop tick (controller + RK4 plant step). Prints one line per
configuration (best of --repeat): wall-clock throughput, and CPU time per step summed over the
threads (insensitive to other load on the machine), then the 1 → N thread scaling.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from gpiftc import ActuatorFault, GpiController, Scenario, _core


def batch(nominal: str, runs: int, duration: float, dt: float):
    base = Scenario(
        duration=duration, dt=dt, decimation=0, nominal=GpiController() if nominal == "gpi" else Scenario().nominal
    )
    mags = np.linspace(0.0, 3.0, runs)
    specs = [base.replace(actuator_fault=ActuatorFault(magnitude=m, onset=duration / 2)).to_spec() for m in mags]
    return specs, base.reference()


def measure(specs, ref, threads: int, share: bool, repeat: int):
    """(steps per wall second, CPU ns per step), best of `repeat`. CPU time (all threads) does not
    depend on other load on the machine; wall time does."""
    best, best_cpu = float("inf"), float("inf")
    steps = 0
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = _core.simulate_batch(specs, [ref], threads=threads, share_nominal=share)
        best = min(best, time.perf_counter() - t)
        best_cpu = min(best_cpu, time.process_time() - c)
        steps = int(np.sum(out["summary"]["steps_run"]))
    return steps / best, 1e9 * best_cpu / steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=64)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", default=f"1,{os.cpu_count() or 1}")
    args = ap.parse_args(argv)
    threads = sorted({int(t) for t in args.threads.split(",")})
    print(f"# load average before: {os.getloadavg()[0]:.2f} (other processes share these CPUs: compare CPU ns/step)")
    print(
        f"# {args.runs} pendulum runs x {int(round(args.duration / args.dt))} steps (dt={args.dt:g}), "
        f"summary only, {os.cpu_count()} logical CPUs, load avg {os.getloadavg()[0]:.2f}"
    )
    print(
        f"{'nominal':8s} {'shared q_n':10s} {'threads':>7s} {'Msteps/s':>9s} {'wall ns/step*thr':>17s} "
        f"{'CPU ns/step':>12s}"
    )
    for nominal in ("pd_plus", "gpi"):
        specs, ref = batch(nominal, args.runs, args.duration, args.dt)
        for share in (True, False):
            rates = {}
            for t in threads:
                rates[t], cpu = measure(specs, ref, t, share, args.repeat)
                print(
                    f"{nominal:8s} {str(share):10s} {t:7d} {rates[t] / 1e6:9.2f} {1e9 * t / rates[t]:17.1f} {cpu:12.1f}"
                )
            if len(threads) > 1:
                lo, hi = threads[0], threads[-1]
                print(f"{'':8s} {'':10s} scaling {lo}->{hi} threads: x{rates[hi] / rates[lo]:.2f}")
    print(f"# load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

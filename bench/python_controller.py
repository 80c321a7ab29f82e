"""Cost per tick of a nominal controller written in Python (gpiftc.PythonController) against the
built-in PD+, in gpiftc.simulate (one C++ call; each tick calls the Python controller twice: the
nominal model's loop and the plant's).

    python bench/python_controller.py [--steps 20000] [--repeat 5]

Prints, best of --repeat, the wall time per simulated step of: the built-in PdPlus; a Python PD+
(eqs. 20-21 on the pendulum, numpy); the cheapest callable (returns a constant array); and the
Python controllers' extra cost per step and per call over the built-in.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import gpiftc


def per_step(sc: gpiftc.Scenario, repeat: int) -> float:
    best = float("inf")
    ref = sc.reference()
    for _ in range(repeat):
        t = time.perf_counter()
        gpiftc.simulate(sc, reference=ref, record=False)
        best = min(best, time.perf_counter() - t)
    return best / sc.steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    base = gpiftc.Scenario(duration=a.steps * 1e-4, dt=1e-4, decimation=0)
    H, G = base.design_model.inertia, base.design_model.gravity_gain

    def pd_plus(q, dq, q_d, dq_d, ddq_d):
        return 100 * (q_d - q) + 50 * (dq_d - dq) + H * ddq_d + G * np.sin(q)

    zero = np.zeros(1)
    rows = {
        "built-in PdPlus": base,
        "PythonController, PD+ in numpy": base.replace(nominal=gpiftc.PythonController(pd_plus)),
        "PythonController, returns a constant": base.replace(nominal=gpiftc.PythonController(lambda *x: zero)),
    }
    times = {name: per_step(sc, a.repeat) for name, sc in rows.items()}
    builtin = times["built-in PdPlus"]
    print(f"{a.steps} steps of the pendulum, FTC on, best of {a.repeat}:")
    for name, t in times.items():
        more = (t - builtin) * 1e9
        extra = "" if t is builtin else f"  (+{more:,.0f} ns/step, {more / 2:,.0f} ns/call, x{t / builtin:.0f})"
        print(f"  {name:38s} {t * 1e9:9,.0f} ns/step{extra}")


if __name__ == "__main__":
    main()

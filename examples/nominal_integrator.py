"""What the nominal model's integrator changes: Scenario.nominal_integrator = "semi_implicit_euler"
(one forward-dynamics call per tick) against the default, the plant's RK4 (four), on the paper's
pendulum and on the Panda. The numbers of docs/reproduction.md, "The nominal model's integrator".

    python examples/nominal_integrator.py [--quick]

For each case: the largest gap between the two nominal trajectories q_n, and the FTC run's
Definition 1 figures with each (max τ: the largest |τ| commanded; max e: the largest |q − q_d|
over the run and after the fault's onset; the first alarm; Definition 1's verdict). The plant
stays on RK4 throughout. --quick: shorter runs (for the tests). The Panda rows need the robots
extra (pip install 'gpiftc[robots]') and are skipped without it.
"""

from __future__ import annotations

import argparse
import math
import warnings

import numpy as np

import gpiftc

CHOICES = ("same_as_plant", "semi_implicit_euler")
LABEL = {"same_as_plant": "RK4 (default)", "semi_implicit_euler": "semi-implicit Euler"}


def pendulum_cases(quick: bool) -> dict:
    """The paper's three cases (§4.4), FTC around PD+: nominal, f₁ = 3.4 N m and f₂ = 26 kg at 10 s."""
    base = gpiftc.Scenario(duration=12.0 if quick else 20.0)
    return {
        "pendulum, nominal": base,
        "pendulum, f1 = 3.4 N m": base.replace(actuator_fault=gpiftc.ActuatorFault(magnitude=3.4, onset=10.0)),
        "pendulum, f2 = 26 kg": base.replace(parameter_fault=gpiftc.ParameterFault(name="m", delta=26.0, onset=10.0)),
    }


def panda_cases(quick: bool) -> dict:
    """The Panda of bench/run.py: 5 N m more on joint 4 at 1 s, FTC around PD+ and computed torque."""
    try:
        from gpiftc.robots import EXAMPLE_ROBOTS, example_robot_urdf, robots_module

        robots_module()
        panda = gpiftc.Urdf(example_robot_urdf("panda"), joints=EXAMPLE_ROBOTS["panda"][1])
    except ImportError as e:
        print(f"(Panda rows skipped: {e})")
        return {}
    onset = 0.2 if quick else 1.0
    fault = gpiftc.ActuatorFault(magnitude=(0, 0, 0, 5.0, 0, 0, 0), onset=onset)
    duration = 0.4 if quick else 2.0
    return {
        "Panda, PD+, 5 N m on joint 4": gpiftc.Scenario(plant=panda, duration=duration, actuator_fault=fault),
        "Panda, computed torque, 5 N m on joint 4": gpiftc.Scenario(
            plant=panda, nominal=gpiftc.ComputedTorque(), duration=duration, actuator_fault=fault
        ),
    }


def onset_of(sc: gpiftc.Scenario) -> float:
    for fault in (sc.actuator_fault, sc.parameter_fault):
        if fault is not None:
            return fault.onset
    return math.inf


def rows(cases: dict) -> list:
    out = []
    for name, base in cases.items():
        runs = {c: base.replace(nominal_integrator=c, decimation=1) for c in CHOICES}
        q_n = {c: gpiftc.nominal_trajectory(sc)[0] for c, sc in runs.items()}
        gap = float(np.max(np.abs(q_n["semi_implicit_euler"] - q_n["same_as_plant"])))
        for c, sc in runs.items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = gpiftc.simulate(sc)
            s = r.summary
            late = r.t >= onset_of(sc)
            after = float(np.degrees(np.max(np.abs(r.tracking_error[late])))) if late.any() else math.nan
            out.append(
                {
                    "case": name,
                    "nominal model": LABEL[c],
                    "q_n gap [rad]": gap if c != "same_as_plant" else 0.0,
                    "max τ [N m]": s.max_tau_commanded,
                    "max e [deg]": s.max_error_deg,
                    "max e after onset [deg]": after,
                    "first alarm [s]": s.first_alarm_time,
                    "tolerant": s.tolerant,
                }
            )
    return out


def markdown(table: list) -> str:
    keys = list(table[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in table:
        cells = []
        for k in keys:
            v = row[k]
            if isinstance(v, bool) or isinstance(v, str):
                cells.append(str(v))
            elif k == "q_n gap [rad]":
                cells.append("0" if v == 0 else f"{v:.2e}")
            elif v is None or (isinstance(v, float) and math.isnan(v)):
                cells.append("—")
            else:
                cells.append(f"{v:.4f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    args = ap.parse_args(argv)
    table = rows({**pendulum_cases(args.quick), **panda_cases(args.quick)})
    print(markdown(table))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

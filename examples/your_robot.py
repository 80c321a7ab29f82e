"""Your robot: the Franka Panda (example-robot-data, fingers locked) with an actuator fault and a
payload fault, FTC around PD+ against PD+ alone, per-joint plots and the numbers of
docs/your-robot.md.

    python examples/your_robot.py [--out DIR] [--no-figures]

Needs the robots extra (pip install 'gpiftc[robots]'). Writes DIR/your_robot_actuator.png and
DIR/your_robot_payload.png (default DIR: docs/figures).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import gpiftc
from gpiftc.robots import EXAMPLE_ROBOTS, example_robot_urdf

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, os.pardir, "docs", "figures")
ONSET = 1.0  # t_f [s]


def scenarios() -> dict:
    """The two faulty runs: 5 N m more on joint 4 from t_f, and a 3 kg payload at the flange."""
    panda = gpiftc.Urdf(example_robot_urdf("panda"), joints=EXAMPLE_ROBOTS["panda"][1])
    base = gpiftc.Scenario(plant=panda, duration=3.0, decimation=10)
    return {
        "actuator": base.replace(actuator_fault=gpiftc.ActuatorFault(magnitude=(0, 0, 0, 5.0, 0, 0, 0), onset=ONSET)),
        "payload": base.replace(parameter_fault=gpiftc.ParameterFault(name="payload.mass", delta=3.0, onset=ONSET)),
    }


def report(name: str, with_ftc: gpiftc.Result, alone: gpiftc.Result) -> None:
    late = with_ftc.t >= ONSET
    e_alone = np.degrees(np.abs(alone.tracking_error[late]).max(axis=0))
    e_ftc = np.degrees(np.abs(with_ftc.tracking_error[late]).max(axis=0))
    s = with_ftc.summary
    alarm = "none" if s.first_alarm_time is None else f"{s.first_alarm_time:.4f} s"
    print(f"{name}: max |q - q_d| after t_f per joint [deg]")
    print("  PD+ alone: " + " ".join(f"{e:6.3f}" for e in e_alone))
    print("  FTC(PD+):  " + " ".join(f"{e:6.3f}" for e in e_ftc))
    print("  fault estimate f_hat at the end [N m]: " + " ".join(f"{f:6.3f}" for f in s.fault_estimate))
    print(f"  alarm {alarm}; max |f_hat| before t_f {s.max_fault_estimate_before_onset:.3g} N m")


def plot(name: str, with_ftc: gpiftc.Result, alone: gpiftc.Result, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sc = with_ftc.scenario
    n = with_ftc.q.shape[1]
    fig, axes = plt.subplots(n, 2, figsize=(12, 1.6 * n + 1), sharex=True, constrained_layout=True)
    for i in range(n):
        ax = axes[i, 0]
        ax.plot(alone.t, np.degrees(alone.tracking_error[:, i]), lw=1, label="PD+ alone")
        ax.plot(with_ftc.t, np.degrees(with_ftc.tracking_error[:, i]), lw=1, label="FTC(PD+)")
        ax.set_ylabel(f"joint {i + 1}\nq − q_d [°]")
        ax = axes[i, 1]
        ax.plot(with_ftc.t, with_ftc.fault_estimate[:, i], lw=1, color="tab:green", label=r"$\hat{f}$ (FTC)")
        th = sc.ftc.threshold[i] if len(sc.ftc.threshold) > 1 else sc.ftc.threshold[0]
        for sign in (1, -1):
            ax.axhline(sign * th, color="tab:red", ls="--", lw=0.8, label="threshold" if sign > 0 else None)
        ax.set_ylabel(r"$\hat{f}$ [N·m]")
        for a in axes[i]:
            a.axvline(ONSET, color="gray", ls=":", lw=1.2)
            if with_ftc.summary.first_alarm_time is not None:
                a.axvline(with_ftc.summary.first_alarm_time, color="tab:red", ls=":", lw=1.2)
            a.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper left", fontsize=8)
    axes[0, 1].legend(loc="upper left", fontsize=8)
    for a in axes[-1]:
        a.set_xlabel("time [s]")
    fig.suptitle(f"Franka Panda, {name} fault at t_f = {ONSET:g} s (dotted: t_f and the alarm)")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=DEFAULT_OUT, help="directory of the figures (default: docs/figures)")
    ap.add_argument("--no-figures", action="store_true", help="print the numbers only")
    args = ap.parse_args(argv)
    for name, sc in scenarios().items():
        with_ftc, alone = gpiftc.simulate(sc), gpiftc.simulate(sc.replace(ftc=None))
        report(name, with_ftc, alone)
        if not args.no_figures:
            os.makedirs(args.out, exist_ok=True)
            plot(name, with_ftc, alone, os.path.join(args.out, f"your_robot_{name}.png"))


if __name__ == "__main__":
    main()

"""Measurement noise against observer bandwidth, with and without a prefilter (docs/noise.md).

Run: python examples/noise_tradeoff.py [--quick]
For each design it prints the tracking error with a 3.4 N m actuator fault at t_f = 10 s and the
torque noise: the RMS of τ minus the τ of the same run without noise.
"""

import argparse
import warnings

import numpy as np

from gpiftc import ActuatorFault, Ftc, ObserverDesign, Scenario, simulate


def main(quick: bool = False):
    base = Scenario(
        actuator_fault=ActuatorFault(3.4, onset=5.0 if quick else 10.0), duration=10.0 if quick else 20.0, decimation=1
    )
    bandwidths = (10.0, 40.0) if quick else (5.0, 10.0, 20.0, 40.0)
    noises = (0.0, 1e-4, 1e-3) if not quick else (0.0, 1e-3)
    filters = ((0, None), (1, 100.0), (2, 100.0)) if not quick else ((0, None), (1, 100.0))
    print("| observer ωₒ = pₒ [rad/s] | prefilter | noise σ [rad] | max \\|e\\| [°] | τ noise RMS [N m] |")
    print("|---|---|---|---|---|")
    rows = []
    for w in bandwidths:
        for order, cutoff in filters:
            ftc = Ftc(observer=ObserverDesign.paper(2.0, w, w), prefilter_order=order, prefilter_cutoff=cutoff or 100.0)
            clean = None
            for sigma in noises:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    r = simulate(base.replace(ftc=ftc, noise_std=sigma, seed=1))
                if sigma == 0.0:
                    clean = r
                ripple = float(np.sqrt(np.mean((r.tau_cmd - clean.tau_cmd) ** 2)))
                err = r.summary.max_error_deg if r.summary.bounded else float("inf")
                label = "none" if order == 0 else f"order {order}, {cutoff:g} rad/s"
                print(f"| {w:g} | {label} | {sigma:g} | {err:.3f} | {ripple:.4f} |")
                rows.append((w, order, sigma, err, ripple))
    return rows


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    main(ap.parse_args().quick)

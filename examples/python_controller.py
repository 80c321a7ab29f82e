"""Your own nominal controller in Python (gpiftc.PythonController): PD+ of eqs. (20)-(21)
restated in Python, around which the cascade runs as around the built-in gpiftc.PdPlus.

Run: python examples/python_controller.py
It prints the largest difference between the two runs' trajectories and each run's tracking error
with a 3 N m actuator fault at t = 10 s, with the FTC and without it.
"""

import numpy as np

import gpiftc


def main():
    sc = gpiftc.Scenario(actuator_fault=gpiftc.ActuatorFault(3.0, onset=10.0))
    H, G = sc.design_model.inertia, sc.design_model.gravity_gain  # eq. (19)

    def pd_plus(q, dq, q_d, dq_d, ddq_d):  # eqs. (20)-(21), C = 0 on one joint
        return 100 * (q_d - q) + 50 * (dq_d - dq) + H * ddq_d + G * np.sin(q)

    for ftc in (sc.ftc, None):
        mine, builtin = (
            gpiftc.simulate(sc.replace(nominal=n, ftc=ftc)) for n in (gpiftc.PythonController(pd_plus), gpiftc.PdPlus())
        )
        loop = "FTC(PD+)" if ftc else "PD+ alone"
        print(
            f"{loop}: max |q - q_builtin| = {np.abs(mine.q - builtin.q).max():.1e} rad, "
            f"max |e| {mine.summary.max_error_deg:.4f} deg (built-in {builtin.summary.max_error_deg:.4f} deg)"
        )


if __name__ == "__main__":
    main()

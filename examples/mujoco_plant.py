"""MuJoCo as the plant, gpiftc.Controller as the controller, against gpiftc.simulate.

Run: python examples/mujoco_plant.py [--duration S]   (needs `pip install mujoco`, or gpiftc[robots])

The paper's pendulum, eq. (19), H θ̈ + G sin θ + B θ̇ + F_c sign(θ̇) = τ, is written as MJCF from
gpiftc.Pendulum's parameters: one hinge whose inertia about the axis is H (the motor-side J as the
joint's armature, the reflected link L²/N² (M/3 + m) as an equivalent body), whose body gives the
gravity torque G sin θ = (M/2 + m) g L / N sin θ, and whose joint damping is B. The Coulomb term
is computed in Python at every evaluation of the dynamics (mjcb_passive: each of RK4's four
stages), as gpiftc's plant does; MuJoCo's own `frictionloss` is a soft constraint that differs
near q̇ = 0 and is shown for comparison. The motor is a torque actuator (gear 1) clamped at the
paper's 4.48 N m; the actuator fault f_a and the disturbance Δd are two further, unlimited torque
actuators on the same joint, so that the joint receives sat(τ) + f_a + Δd as in gpiftc.

Every 1e-4 s the loop reads (q, q̇) from MuJoCo, calls Controller.step with the reference of that
tick, writes the torques to data.ctrl and calls mj_step (RK4, the same dt). The same Scenario goes
through gpiftc.simulate, and the two runs are compared; the script exits non-zero if they differ
by more than TOLERANCE_RAD.
"""

import argparse
import math
import sys
import time

import numpy as np

import gpiftc
from gpiftc import ActuatorFault, Controller, Scenario

try:
    import mujoco
except ImportError:
    print("examples/mujoco_plant.py needs MuJoCo: pip install mujoco (or gpiftc[robots])", file=sys.stderr)
    sys.exit(2)

# MuJoCo integrates the same ODE with the same RK4 tableau and the same held inputs; what differs
# is the order of floating-point operations (H from armature + body inertia, G sin q from the
# body's world-frame COM). One ulp of q (2.2e-16 rad for |q| <= π/2) lost in each of the 2·10⁵
# steps of 20 s, with no decay at all, adds up to 4.4e-11 rad: the tolerance is above that, and
# below what a different reading of the Coulomb term gives (2e-8 rad when sign(q̇) is held over
# the step, 3e-6 rad with MuJoCo's frictionloss).
TOLERANCE_RAD = 1e-10
COULOMB = ("passive", "frictionloss")  # F_c sign(q̇) at every RK4 stage, or MuJoCo's constraint

MJCF = """
<mujoco model="gpiftc pendulum, eq. (19)">
  <option timestep="{dt!r}" integrator="RK4" gravity="0 0 -{g!r}"/>
  <worldbody>
    <body name="link">
      <!-- θ = 0 hanging down; the hinge's axis is y. Equivalent body: mass·d·g = G, I_yy + mass·d² = H − J. -->
      <joint name="theta" type="hinge" axis="0 1 0" armature="{J!r}" damping="{B!r}" frictionloss="{frictionloss!r}"/>
      <inertial pos="0 0 -{d!r}" mass="{mass!r}" diaginertia="{I_c!r} {I_c!r} {I_c!r}"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor" joint="theta" gear="1" ctrllimited="{limited}" ctrlrange="-{tau_max!r} {tau_max!r}"/>
    <motor name="actuator_fault" joint="theta" gear="1" ctrllimited="false"/>
    <motor name="disturbance" joint="theta" gear="1" ctrllimited="false"/>
  </actuator>
</mujoco>
"""


def pendulum_mjcf(sc: Scenario, coulomb: str = "passive") -> str:
    """MJCF of sc.plant (a gpiftc.Pendulum) with sc.dt and sc.tau_max. coulomb: 'passive' (F_c
    sign(q̇) added by :func:`coulomb_callback`, frictionloss 0) or 'frictionloss' (MuJoCo's)."""
    if not isinstance(sc.plant, gpiftc.Pendulum):
        raise ValueError(f"scenario.plant must be a gpiftc.Pendulum, got {sc.plant!r}")
    if coulomb not in COULOMB:
        raise ValueError(f"coulomb must be one of {', '.join(map(repr, COULOMB))}, got {coulomb!r}")
    p = sc.plant
    reflected = p.inertia - p.J  # L²/N² (M/3 + m)
    gravity_arm = p.gravity_gain / p.g  # mass · d [kg m]
    d = 0.5 * reflected / gravity_arm  # then mass · d² = reflected / 2 and I_c = reflected / 2 > 0
    mass = gravity_arm / d
    tau_max = float(sc.tau_max[0])
    return MJCF.format(
        dt=sc.dt,
        g=p.g,
        J=p.J,
        B=p.B,
        frictionloss=p.Fc if coulomb == "frictionloss" else 0.0,
        d=d,
        mass=mass,
        I_c=reflected - mass * d * d,
        limited="true" if math.isfinite(tau_max) else "false",
        tau_max=tau_max if math.isfinite(tau_max) else 0.0,
    )


def model_constants(model) -> tuple:
    """(H, G) as MuJoCo computes them: H = 1 / q̈ for a unit motor torque at rest at θ = 0, and
    G = −H q̈ unforced at rest at θ = π/2."""
    data = mujoco.MjData(model)
    data.ctrl[0] = 1.0
    mujoco.mj_forward(model, data)
    inertia = 1.0 / data.qacc[0]
    data.ctrl[0], data.qpos[0] = 0.0, math.pi / 2
    mujoco.mj_forward(model, data)
    return float(inertia), float(-inertia * data.qacc[0])


def coulomb_callback(fc: float):
    """mjcb_passive adding −F_c sign(q̇) (sign(0) = 0, as gpiftc) at every dynamics evaluation."""

    def passive(model, data):
        v = float(data.qvel[0])
        data.qfrc_passive[0] -= fc * ((v > 0) - (v < 0))

    return passive


def actuator_fault(f, t: float) -> float:
    """f_a(t) of gpiftc.ActuatorFault (cpp/include/gpiftc/faults.hpp), joint 0."""
    if f is None or t < f.onset:
        return 0.0
    a, s = f.magnitude[0], t - f.onset
    return {"step": a, "ramp": a * s, "sinusoid": a * math.sin(2 * math.pi * f.frequency * s)}[f.shape]


def disturbance(d, t: float) -> float:
    """Δd(t) of gpiftc.Disturbance, joint 0."""
    return 0.0 if d is None else d.offset[0] + d.amplitude[0] * math.sin(2 * math.pi * d.frequency * t + d.phase)


def run_mujoco(sc: Scenario, coulomb: str = "passive") -> dict:
    """The closed loop with MuJoCo as the plant; q, tracking error and alarm at every tick."""
    model = mujoco.MjModel.from_xml_string(pendulum_mjcf(sc, coulomb))
    data = mujoco.MjData(model)
    (q0,), (dq0,) = sc.initial_state()
    data.qpos[0], data.qvel[0] = q0, dq0
    q_d, dq_d, ddq_d = (a[:, 0] for a in sc.reference())
    controller = Controller(sc)
    steps = sc.steps
    q, e, alarm = np.empty(steps), np.empty(steps), np.zeros(steps, bool)
    if coulomb == "passive":
        mujoco.set_mjcb_passive(coulomb_callback(sc.plant.Fc))
    try:
        for k in range(steps):
            t = k * sc.dt  # the kernel's tick time
            q[k] = data.qpos[0]
            out = controller.step(q[k], data.qvel[0], q_d[k], dq_d[k], ddq_d[k])
            e[k], alarm[k] = q[k] - q_d[k], out["alarm"]
            data.ctrl[:] = (out["tau"][0], actuator_fault(sc.actuator_fault, t), disturbance(sc.disturbance, t))
            mujoco.mj_step(model, data)
    finally:
        mujoco.set_mjcb_passive(None)
    return dict(t=np.arange(steps) * sc.dt, q=q, e=e, alarm=alarm)


def run_gpiftc(sc: Scenario) -> dict:
    r = gpiftc.simulate(sc.replace(decimation=1))
    return dict(t=r.t, q=r.q[:, 0], e=r.tracking_error[:, 0], alarm=r.alarm)


def figures(run: dict, onset: float) -> dict:
    after = run["t"] >= onset
    alarms = np.flatnonzero(run["alarm"])
    return {
        "max \\|e\\| after t_f [deg]": math.degrees(np.max(np.abs(run["e"][after]))) if after.any() else math.nan,
        "RMS e [deg]": math.degrees(math.sqrt(np.mean(run["e"] ** 2))),
        "first alarm [s]": float(run["t"][alarms[0]]) if alarms.size else math.nan,
        "final q [rad]": float(run["q"][-1]),
    }


def table(columns: dict) -> None:
    """A markdown table: one row per figure, one column per run."""
    cell = lambda v: "none" if math.isnan(v) else f"{v:.9g}"
    names = list(columns)
    print("| | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 1) + "|")
    for row in next(iter(columns.values())):
        print(f"| {row} | " + " | ".join(cell(columns[n][row]) for n in names) + " |")


def scenario(duration: float) -> Scenario:
    """The README's case: PD+ with the paper's FTC, f_a = 3.4 N m from t_f = 10 s as in
    gpiftc.reproduce (mid-run for a run shorter than 20 s), the default disturbance and reference."""
    onset = min(10.0, duration / 2) if duration > 0 else 0.0
    return Scenario(actuator_fault=ActuatorFault(magnitude=3.4, onset=onset), duration=duration)


def main(sc: Scenario) -> int:
    onset = sc.actuator_fault.onset
    print(f"pendulum, PD+ with FTC, f_a = 3.4 N m from t_f = {onset:g} s, {sc.duration:g} s at dt = {sc.dt:g} s (RK4)")
    h, g = model_constants(mujoco.MjModel.from_xml_string(pendulum_mjcf(sc)))
    print(f"MuJoCo: H = {h!r} kg m², G = {g!r} N m; gpiftc.Pendulum: {sc.plant.inertia!r}, {sc.plant.gravity_gain!r}")
    start = time.perf_counter()
    mj = run_mujoco(sc)
    elapsed = time.perf_counter() - start
    gp = run_gpiftc(sc)
    mj_fl = run_mujoco(sc, coulomb="frictionloss")
    mj_off = run_mujoco(sc.replace(ftc=None))
    gp_off = run_gpiftc(sc.replace(ftc=None))
    f_mj, f_gp = figures(mj, onset), figures(gp, onset)
    table(
        {
            "MuJoCo": f_mj,
            "gpiftc.simulate": f_gp,
            "difference": {k: f_mj[k] - f_gp[k] for k in f_mj},
            "MuJoCo frictionloss": figures(mj_fl, onset),
            "MuJoCo, FTC off": figures(mj_off, onset),
        }
    )
    dq = float(np.max(np.abs(mj["q"] - gp["q"])))
    dq_off = float(np.max(np.abs(mj_off["q"] - gp_off["q"])))
    dq_fl = float(np.max(np.abs(mj_fl["q"] - gp["q"])))
    alarms_differ = int(np.count_nonzero(mj["alarm"] != gp["alarm"]))
    print(f"max |q_MuJoCo - q_gpiftc| over the run: {dq:.3g} rad (FTC on), {dq_off:.3g} rad (FTC off)")
    print(f"  with MuJoCo's frictionloss for F_c instead: {dq_fl:.3g} rad")
    print(f"ticks whose alarm differs: {alarms_differ}")
    ok = dq <= TOLERANCE_RAD and dq_off <= TOLERANCE_RAD and alarms_differ == 0
    print(f"agreement within {TOLERANCE_RAD:g} rad: {'yes' if ok else 'NO'}")
    print(f"MuJoCo loop: {sc.steps} ticks in {elapsed:.1f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="run length [s] (default: 20, Scenario's)")
    try:
        sc = scenario(parser.parse_args().duration)
    except ValueError as e:
        parser.error(str(e))  # exit code 2, one line
    sys.exit(main(sc))

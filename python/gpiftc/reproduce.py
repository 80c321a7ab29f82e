"""`gpiftc reproduce`: the paper's Tables 1–3 and Figs. 8–13 (§4.4), with tolerance searches.

Controls: C_n GPI, C_n PD+, FTC(C_n PD+) (the paper's rows) and FTC(C_n GPI) (an extra row).
Case 1: nominal operation with disturbances. Case 2: actuator fault f₁ (the actuator delivers
f₁ N m more than commanded from t_f = 10 s). Case 3: mass increase f₂ (Δm kg on the extra mass
from t_f = 10 s). For cases 2–3 the reported magnitude is the largest tolerated one (Definition 1,
by bisection) and the torque/error columns are those of the run at that magnitude.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time
from typing import Callable, Dict, List, Optional

from .config import ActuatorFault, Ftc, GpiController, ParameterFault, PdPlus, Scenario
from .search import NotToleratedError, tolerance_limit
from .simulate import simulate

CONTROLS = ("Cn GPI", "Cn PD+", "FTC(Cn PD+)", "FTC(Cn GPI)")

# The paper's Tables 1–3 (max |T| [N m], max |e| [°], tolerated |f|); FTC(Cn GPI) is not in the paper.
PAPER = {
    1: {"Cn GPI": (0.082, 0.912, None), "Cn PD+": (0.059, 0.031, None), "FTC(Cn PD+)": (0.060, 0.005, None)},
    2: {"Cn GPI": (4.480, 0.911, 4.412), "Cn PD+": (3.496, 2.000, 3.436), "FTC(Cn PD+)": (4.480, 0.005, 4.419)},
    3: {"Cn GPI": (0.332, 2.000, 3.339), "Cn PD+": (3.879, 2.000, 26.220), "FTC(Cn PD+)": (4.480, 0.247, 49.230)},
}
TITLES = {1: "Nominal system with disturbances", 2: "System with an actuator fault (f1)",
          3: "System with a fault due to a mass increase (f2)"}
FAMILY = {2: "actuator", 3: "mass"}
ILLUSTRATION = {2: 3.4, 3: 26.0}  # the magnitudes of the paper's Figs. 10–13


def control_scenario(base: Scenario, control: str) -> Scenario:
    if control not in CONTROLS:
        raise ValueError(f"unknown control {control!r} (known: {', '.join(CONTROLS)})")
    nominal = GpiController() if "GPI" in control else PdPlus()
    return base.replace(nominal=nominal, ftc=base.ftc or Ftc() if control.startswith("FTC") else None)


def assumptions(base: Scenario) -> dict:
    """Every value the paper does not give, as used."""
    p, d, tr = base.plant, base.disturbance, base.trajectory
    return {
        "viscous_friction_B": p.B, "coulomb_friction_Fc": p.Fc,
        "nominal_model": "plant without friction (eq. 21 compensates none)",
        "trajectory": {"kind": type(tr).__name__, **dataclasses.asdict(tr)},
        "disturbance": None if d is None else dataclasses.asdict(d),
        "initial_state": "on the reference: q(0) = q_d(0), q'(0) = q_d'(0)",
        "horizon_s": base.duration, "dt_s": base.dt, "integrator": base.integrator,
        "observer_discretization": (base.ftc or Ftc()).discretization,
        "ftc_injection": (base.ftc or Ftc()).injection, "ftc_observer_input": (base.ftc or Ftc()).observer_input,
        "gpi_observer_input": "commanded", "actuator_saturation_N_m": list(base.tau_max),
        "fault_onset_s": 10.0, "tolerance_search": "bisection to 1e-3 in the fault's unit",
        "f1_shape": "step (actuator delivers f1 more than commanded)",
        "f2_parameter": "m (the extra mass) += f2",
    }


def _row(table: int, control: str, summary, magnitude, limited_by) -> dict:
    paper = PAPER[table].get(control)
    return {
        "table": table, "control": control,
        "max_torque": summary.max_tau_commanded, "max_error_deg": summary.max_error_deg,
        "fault_magnitude": magnitude, "limited_by": limited_by, "alarm_time": summary.first_alarm_time,
        "paper": {"max_torque": paper[0] if paper else None, "max_error_deg": paper[1] if paper else None,
                  "fault_magnitude": paper[2] if paper else None},
    }


def compute_tables(base: Scenario, tol: float = 1e-3, progress: Callable[[str], None] = lambda s: None) -> List[dict]:
    rows = []
    for control in CONTROLS:
        progress(f"Table 1: {control}")
        s = simulate(control_scenario(base, control), record=False).summary
        rows.append(_row(1, control, s, None, None))
    for table in (2, 3):
        for control in CONTROLS:
            progress(f"Table {table}: {control}: searching the largest tolerated {FAMILY[table]} fault")
            sc = control_scenario(base, control)
            try:
                r = tolerance_limit(sc, FAMILY[table], tol=tol)
                rows.append(_row(table, control, r.at_limit, r.magnitude, r.limited_by))
            except NotToleratedError as e:  # even the fault-free loop breaks a limit: tolerates nothing
                rows.append(_row(table, control, e.summary, 0.0, e.summary.first_violation))
    return rows


def _fmt(x, digits=3):
    return "—" if x is None else f"{x:.{digits}f}"


def format_tables(rows: List[dict], markdown: bool = False) -> str:
    out = []
    for table in (1, 2, 3):
        head = ["Control", "|T| [N·m]", "paper", "|e| [°]", "paper"]
        if table > 1:
            head += [f"|f{table - 1}|", "paper", "limited by"]
        lines = []
        for r in (r for r in rows if r["table"] == table):
            cells = [r["control"], _fmt(r["max_torque"]), _fmt(r["paper"]["max_torque"]), _fmt(r["max_error_deg"]),
                     _fmt(r["paper"]["max_error_deg"])]
            if table > 1:
                cells += [_fmt(r["fault_magnitude"]), _fmt(r["paper"]["fault_magnitude"]), r["limited_by"] or "—"]
            lines.append(cells)
        title = f"Table {table}. {TITLES[table]}."
        if markdown:
            out.append(f"### {title}\n")
            out.append("| " + " | ".join(h.replace("|", "\\|") for h in head) + " |")
            out.append("|" + "---|" * len(head))
            out += ["| " + " | ".join(c) + " |" for c in lines]
            out.append("")
        else:
            widths = [max(len(h), *(len(c[i]) for c in lines)) for i, h in enumerate(head)]
            out.append(title)
            out.append("  ".join(h.ljust(w) for h, w in zip(head, widths)))
            out += ["  ".join(c.ljust(w) for c, w in zip(cells, widths)) for cells in lines]
            out.append("")
    return "\n".join(out)


def make_figures(base: Scenario, out_dir: str, progress: Callable[[str], None] = lambda s: None) -> List[str]:
    from . import plots

    pd = control_scenario(base, "Cn PD+")
    ftc = control_scenario(base, "FTC(Cn PD+)")
    files = []

    def path(name):
        files.append(name)
        return os.path.join(out_dir, name)

    progress("figures: nominal case")
    r_pd, r_ftc = simulate(pd), simulate(ftc)
    plots.plot_trajectory(r_ftc, path("fig08_trajectory.png"), "Fig. 8: nominal trajectory")
    plots.plot_errors([r_pd, r_ftc], ["Cn PD+", "FTC(Cn PD+)"], path("fig09_error_nominal.png"),
                      "Fig. 9: tracking error, nominal conditions", limit_deg=None)
    for table, (fig_e, fig_z) in ((2, ("fig10_error_f1.png", "fig11_zhat_f1.png")),
                                  (3, ("fig12_error_f2.png", "fig13_zhat_f2.png"))):
        progress(f"figures: case {table}")
        if table == 2:
            fault = dict(actuator_fault=ActuatorFault(magnitude=ILLUSTRATION[2], onset=10.0))
            what = f"f1 = {ILLUSTRATION[2]:g} N·m"
        else:
            fault = dict(parameter_fault=ParameterFault("m", ILLUSTRATION[3], 10.0))
            what = f"f2 = +{ILLUSTRATION[3]:g} kg"
        a, b = simulate(pd.replace(**fault)), simulate(ftc.replace(**fault))
        n = 10 if table == 2 else 12
        plots.plot_errors([a, b], ["Cn PD+", "FTC(Cn PD+)"], path(fig_e), f"Fig. {n}: tracking error with {what}",
                          limit_deg=base.limits.error_deg, onset=10.0)
        plots.plot_zhat(b, path(fig_z), f"Fig. {n + 1}: uncertain polynomial ẑ₁ of FTC(Cn PD+), {what}")
    return files


def reproduce(out_dir: str = "reproduction", base: Optional[Scenario] = None, tol: float = 1e-3,
              figures: bool = True, quiet: bool = False) -> Dict:
    """Run everything; write tables.json, tables.md and the figures into out_dir."""
    base = base or Scenario()
    try:
        os.makedirs(out_dir, exist_ok=True)
        probe = os.path.join(out_dir, ".gpiftc-write-test")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError as e:
        raise OSError(f"--out {out_dir!r} is not a writable directory: {e.strerror or e}") from None
    t0 = time.perf_counter()

    def progress(msg: str):
        if not quiet:
            print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)

    rows = compute_tables(base, tol=tol, progress=progress)
    data = {"rows": rows, "assumptions": assumptions(base),
            "command": "gpiftc reproduce", "elapsed_s": None}
    files = make_figures(base, out_dir, progress) if figures else []
    data["elapsed_s"] = time.perf_counter() - t0
    data["figures"] = files

    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        return x

    with open(os.path.join(out_dir, "tables.json"), "w") as f:
        json.dump(clean(data), f, indent=2)
    with open(os.path.join(out_dir, "tables.md"), "w") as f:
        f.write("# gpiftc reproduction of Tables 1–3\n\nProduced by `gpiftc reproduce`; "
                "each cell beside the paper's value.\n\n")
        f.write(format_tables(rows, markdown=True))
    if not quiet:
        print(format_tables(rows))
        print(f"wrote {os.path.join(out_dir, 'tables.json')}, tables.md and {len(files)} figures "
              f"in {data['elapsed_s']:.1f} s")
    return data

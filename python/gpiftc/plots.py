"""matplotlib figures of results: tracking error, torque, ẑ₁ with the detection threshold; of
sweep results: the tolerance map and the histogram of the tolerated magnitude.

The file name's extension (.png, .pdf, .svg) chooses the format.
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING, Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from .config import Ftc, Scenario
    from .simulate import Result
    from .sweep.store import Results

# ẑ₁ is the observer's estimate of z₁ in the error dynamics it models, ë = u + z₁ (eq. 13): with
# e in rad and u = H⁻¹τ in rad/s², ẑ₁ (and the detection threshold) are in rad/s².
ZHAT_UNIT = "rad/s²"
FAULT_ESTIMATE_LEGEND = "f̂, the torque ẑ₁ stands for"
_OBSERVER_MODEL = {"ftc_output": "ë = H⁻¹τ_FTC + z₁", "applied_torque": "ë = H⁻¹(τ − τ_n) + z₁"}
_PLANT_NAMES = {"pendulum": "pendulum", "planar_arm": "2-link planar arm"}
_NOMINAL_NAMES = {
    "pd_plus": "PD+",
    "gpi": "GPI controller",
    "computed_torque": "computed torque",
    "python": "Python controller",
}
_FAULT_LINE: Dict[str, Any] = dict(color="gray", ls=":", lw=1.2)
_ALARM_LINE: Dict[str, Any] = dict(color="tab:red", ls=":", lw=1.2)


def _pyplot() -> Any:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.name == "nt")


def _save(fig: "Figure", path: Optional[str]) -> None:
    if path:
        import matplotlib.pyplot as plt

        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)


def _legend_outside(ax: "Axes", fontsize: float = 8) -> None:
    """The legend to the right of the axes, where it covers no curve."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=fontsize, frameon=False)


def _joint(vec: Sequence[float], i: int) -> float:
    """Entry i of a per-joint setting given as one value (every joint) or one value per joint."""
    return float(vec[i] if len(vec) > 1 else vec[0])


def _time_marks(ax: "Axes", onset: Optional[float], alarm: Optional[float], label: bool = True) -> None:
    if onset is not None:
        ax.axvline(onset, **_FAULT_LINE, label=f"fault at t_f = {onset:g} s" if label else None)
    if alarm is not None:
        text = f"alarm at {alarm:.3f} s"
        if onset is not None and alarm >= onset:
            text += f" ({1e3 * (alarm - onset):.0f} ms after t_f)"
        elif onset is not None:
            text += " (false alarm: before t_f)"
        ax.axvline(alarm, **_ALARM_LINE, label=text if label else None)


def _pm_lines(ax: "Axes", value: float, label: str, **style: Any) -> None:
    if math.isfinite(value):
        ax.axhline(value, **style, label=label)
        ax.axhline(-value, **style)


def control_name(scenario: "Scenario") -> str:
    """'pendulum, FTC around PD+' / '2-link planar arm, GPI controller alone'."""
    plant = _PLANT_NAMES.get(scenario.plant.kind, scenario.plant.kind)
    nominal = _NOMINAL_NAMES.get(scenario.nominal.kind, scenario.nominal.kind)
    return f"{plant}, FTC around {nominal}" if scenario.ftc is not None else f"{plant}, {nominal} alone"


def _ftc(scenario: "Scenario") -> "Ftc":
    """The scenario's FTC loop (a ẑ₁ plot needs one)."""
    if scenario.ftc is None:
        raise ValueError("scenario.ftc is None: the nominal loop alone has no FTC observer (no ẑ₁)")
    return scenario.ftc


def zhat_legend(scenario: "Scenario") -> str:
    """The legend entry of ẑ₁: what it estimates, from the observer input in use."""
    model = _OBSERVER_MODEL.get(_ftc(scenario).observer_input or "", "the error dynamics")
    return f"ẑ₁, the estimate of z₁ in {model}"


def plot_result(result: "Result", path: Optional[str] = None, title: Optional[str] = None) -> "Figure":
    """Stacked panels: the tracking error of every joint [°] with the error limit; per joint, the
    commanded torque and the torque the plant receives (sat(τ) + f_a + Δd) with that joint's limit
    [N·m]; with FTC, per joint, the detector's signal (ẑ₁ [rad/s²] or the fault estimate f̂ [N·m],
    Ftc.detection) with that joint's threshold. The fault onset and the
    first alarm are marked on every panel."""
    plt = _pyplot()
    sc, s = result.scenario, result.summary
    limits = sc.limits
    assert limits.error_deg is not None and limits.torque is not None  # a Scenario fills them in
    n = result.q.shape[1] if result.q.ndim == 2 else 1
    rows = 1 + n * (2 if sc.ftc is not None else 1)
    fig, axes = plt.subplots(
        rows, 1, figsize=(10, 2.3 * rows + 0.6), sharex=True, squeeze=False, constrained_layout=True
    )
    axes = axes[:, 0]
    joint = (lambda i: f", joint {i + 1}") if n > 1 else (lambda i: "")
    ax = axes[0]
    for i in range(n):
        ax.plot(result.t, np.degrees(result.tracking_error[:, i]), lw=1, label=f"q − q_d{joint(i)}")
    _pm_lines(ax, limits.error_deg, f"±{limits.error_deg:g}° limit", color="k", ls="--", lw=0.8)
    ax.set_ylabel("tracking error [°]")
    for i in range(n):
        ax = axes[1 + i]
        ax.plot(result.t, result.tau_cmd[:, i], lw=1, label="τ commanded")
        if np.any(result.tau_applied[:, i] != result.tau_cmd[:, i]):
            ax.plot(result.t, result.tau_applied[:, i], lw=1, ls="--", label="τ after saturation")
        ax.plot(result.t, result.tau_plant[:, i], lw=1, alpha=0.8, label="τ the plant receives\n(sat(τ) + f_a + Δd)")
        limit, sat = _joint(limits.torque, i), _joint(sc.tau_max, i)
        _pm_lines(ax, limit, f"±{limit:g} N·m limit", color="k", ls="--", lw=0.8)
        if sat != limit:
            _pm_lines(ax, sat, f"±{sat:g} N·m saturation", color="gray", ls="-.", lw=0.8)
        ax.set_ylabel(f"torque{joint(i)} [N·m]")
    if sc.ftc is not None:
        threshold = sc.ftc.threshold
        assert threshold is not None  # a Scenario fills it in
        on_zhat = sc.ftc.detection == "zhat1"
        signal, unit = (result.zhat1, ZHAT_UNIT) if on_zhat else (result.fault_estimate, "N·m")
        for i in range(n):
            ax = axes[1 + n + i]
            ax.plot(result.t, signal[:, i], lw=1, label=zhat_legend(sc) if on_zhat else FAULT_ESTIMATE_LEGEND)
            th = _joint(threshold, i)
            _pm_lines(ax, th, f"threshold ±{th:g} {unit}", color="tab:red", ls="--", lw=0.8)
            ax.set_ylabel(f"{'ẑ₁' if on_zhat else 'f̂'}{joint(i)} [{unit}]")
    for k, ax in enumerate(axes):
        _time_marks(ax, s.fault_onset, s.first_alarm_time if sc.ftc is not None else None, label=k == 0)
        ax.grid(alpha=0.3)
        _legend_outside(ax)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or control_name(sc))
    _save(fig, path)
    return fig


def _error_axis(ax: "Axes", runs: Sequence, limit_deg: Optional[float], onset: Optional[float]) -> None:
    """runs: (label, result, colour or None). Each legend entry gives the run's max |e|; the axis
    spans the largest of them and, with a limit, at least ±1.6 × the limit."""
    peak = 0.0
    for label, r, color in runs:
        e = r.summary.max_error_deg
        peak = max(peak, e if math.isfinite(e) else 0.0)
        ax.plot(r.t, np.degrees(r.tracking_error[:, 0]), lw=1, color=color, label=f"{label} (max |e| = {e:.3g}°)")
    if limit_deg is not None:
        _pm_lines(ax, limit_deg, f"±{limit_deg:g}° limit", color="k", ls="--", lw=0.8)
        span = max(1.6 * limit_deg, 1.05 * peak)
        ax.set_ylim(-span, span)
    _time_marks(ax, onset, None)
    ax.set_ylabel("tracking error q − q_d [°]")
    ax.grid(alpha=0.3)
    _legend_outside(ax)


def plot_errors(
    results: Sequence,
    labels: Sequence[str],
    path: str,
    title: str,
    limit_deg: Optional[float] = 2.0,
    onset: Optional[float] = None,
    colors: Optional[Sequence[Optional[str]]] = None,
) -> "Figure":
    """Tracking errors of several runs on one axis (the paper's Fig. 9)."""
    return plot_error_panels(
        [("", list(zip(labels, results, colors or [None] * len(results))))], path, title, limit_deg, onset
    )


def plot_error_panels(
    panels: Sequence, path: str, title: str, limit_deg: Optional[float] = 2.0, onset: Optional[float] = None
) -> "Figure":
    """Tracking errors, one axis per panel (the paper's Figs. 10, 12 with the GPI rows below).
    panels: (panel title, [(label, result, colour or None), ...])."""
    plt = _pyplot()
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(10, 3.6 * len(panels) + 0.4), sharex=True, squeeze=False, constrained_layout=True
    )
    for ax, (subtitle, runs) in zip(axes[:, 0], panels):
        _error_axis(ax, runs, limit_deg, onset)
        if subtitle:
            ax.set_title(subtitle, fontsize=10)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    _save(fig, path)
    return fig


def plot_zhat(result: "Result", path: Optional[str], title: str) -> "Figure":
    """ẑ₁ of the FTC observer with the ±threshold, t_f and the alarm (Figs. 11, 13): the whole run,
    and beside it a zoom on the fault onset where the alarm latency shows."""
    plt = _pyplot()
    sc, s = result.scenario, result.summary
    onset, alarm = s.fault_onset, s.first_alarm_time
    fig, (full, zoom) = plt.subplots(1, 2, figsize=(12, 4), width_ratios=(2.2, 1), constrained_layout=True)
    threshold = _ftc(sc).threshold
    assert threshold is not None  # a Scenario fills it in
    th = max(threshold)
    for ax in (full, zoom):
        ax.plot(result.t, result.zhat1[:, 0], lw=1, label=zhat_legend(sc))
        _pm_lines(ax, th, f"threshold ±{th:g} {ZHAT_UNIT}", color="tab:red", ls="--", lw=0.8)
        _time_marks(ax, onset, alarm, label=ax is full)
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
    full.set_ylabel(f"ẑ₁ [{ZHAT_UNIT}]")
    if onset is not None:
        end = (alarm if alarm is not None and alarm > onset else onset) + 0.25
        lo = onset - 0.1
        zoom.set_xlim(lo, end)
        window = (result.t >= lo) & (result.t <= end)
        if window.any():
            z = result.zhat1[window, 0]
            pad = 0.1 * (max(z.max(), th) - min(z.min(), -th))
            zoom.set_ylim(min(z.min(), -th) - pad, max(z.max(), th) + pad)
        zoom.set_title("zoom on t_f", fontsize=10)
    full.set_title(title)
    full.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, fontsize=8, frameon=False)
    _save(fig, path)
    return fig


def plot_trajectory(
    result: "Result", path: str, title: str = "Nominal trajectory", label: str = "measured q"
) -> "Figure":
    """q_d, q_n and the real q (Fig. 8); each legend entry gives its largest distance from q_d."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 4), constrained_layout=True)
    deg = np.degrees
    ax.plot(result.t, deg(result.q_d[:, 0]), lw=3, color="0.75", label="desired q_d")
    dn = np.max(np.abs(deg(result.q_n[:, 0] - result.q_d[:, 0])))
    for q, ls, color, text in (
        (result.q_n, "--", "tab:blue", f"nominal output q_n (max |q_n − q_d| = {dn:.2g}°)"),
        (result.q, ":", "tab:orange", f"{label} (max |q − q_d| = {result.summary.max_error_deg:.2g}°)"),
    ):
        ax.plot(result.t, deg(q[:, 0]), lw=1.2, ls=ls, color=color, label=text)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle θ [°]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=3, fontsize=8, frameon=False)
    _save(fig, path)
    return fig


# ----------------------------------------------------------------------------- names and units of sweep columns
_PARAMETER_UNITS = {
    "L": ("length L", "m"),
    "l1": ("link 1 length l₁", "m"),
    "lc1": ("link 1 centre of mass l_c1", "m"),
    "lc2": ("link 2 centre of mass l_c2", "m"),
    "M": ("bar mass M", "kg"),
    "m": ("extra mass m", "kg"),
    "m1": ("link 1 mass m₁", "kg"),
    "m2": ("link 2 mass m₂", "kg"),
    "N": ("gear ratio N", ""),
    "J": ("inertia J", "kg·m²"),
    "I1": ("link 1 inertia I₁", "kg·m²"),
    "I2": ("link 2 inertia I₂", "kg·m²"),
    "g": ("gravity g", "m/s²"),
    "B": ("viscous friction B", "N·m·s/rad"),
    "B1": ("viscous friction B₁", "N·m·s/rad"),
    "B2": ("viscous friction B₂", "N·m·s/rad"),
    "Fc": ("Coulomb friction F_c", "N·m"),
    "Fc1": ("Coulomb friction F_c1", "N·m"),
    "Fc2": ("Coulomb friction F_c2", "N·m"),
}
_COLUMN_UNITS = {
    "actuator_fault.magnitude": ("actuator fault magnitude a", "N·m; N·m/s for a ramp"),
    "actuator_fault.onset": ("actuator fault onset t_f", "s"),
    "actuator_fault.frequency": ("actuator fault frequency", "Hz"),
    "sensor_fault.bias": ("sensor bias", "rad"),
    "sensor_fault.drift": ("sensor drift", "rad/s"),
    "sensor_fault.onset": ("sensor fault onset t_f", "s"),
    "parameter_fault.delta": ("parameter fault Δα", "unit of the parameter"),
    "parameter_fault.onset": ("parameter fault onset t_f", "s"),
    "nominal.kp": ("PD+ gain K_p", "N·m/rad"),
    "nominal.kv": ("PD+ gain K_v", "N·m·s/rad"),
    "nominal.zeta": ("GPI controller ζ", ""),
    "nominal.omega_n": ("GPI controller ωₙ", "rad/s"),
    "ftc.zeta": ("FTC ζ", ""),
    "ftc.omega_n": ("FTC ωₙ", "rad/s"),
    "ftc.threshold": ("detection threshold", f"{ZHAT_UNIT} (ẑ₁) or N·m (f̂)"),
    "ftc.observer.order": ("FTC observer order p", ""),
    "ftc.observer.bandwidth": ("FTC observer bandwidth ω_o", "rad/s"),
    "nominal.observer.order": ("GPI observer order p", ""),
    "nominal.observer.bandwidth": ("GPI observer bandwidth ω_o", "rad/s"),
    "limits.error_deg": ("error limit", "°"),
    "limits.torque": ("torque limit", "N·m"),
    "tau_max": ("actuator saturation τ_max", "N·m"),
    "dt": ("time step dt", "s"),
    "duration": ("duration", "s"),
    "noise_std": ("measurement noise σ", "rad"),
    "seed": ("noise seed", ""),
    "trajectory.amplitude": ("trajectory amplitude", "rad"),
    "trajectory.frequency": ("trajectory frequency", "Hz"),
    "trajectory.offset": ("trajectory offset", "rad"),
    "trajectory.phase": ("trajectory phase", "rad"),
    "max_error_deg": ("max |q − q_d|", "°"),
    "error_margin_deg": ("error margin (limit − max |e|)", "°"),
    "max_nominal_error_deg": ("max |q − q_n|", "°"),
    "max_tau_commanded": ("max |τ| commanded", "N·m"),
    "max_tau_applied": ("max |τ| after saturation", "N·m"),
    "torque_margin": ("torque margin (limit − max |τ|)", "N·m"),
    "first_alarm_time": ("first alarm", "s"),
    "alarm_latency": ("alarm latency", "s"),
}


def quantity(column: str) -> Tuple[str, str]:
    """(name, unit) of a sweep column or Scenario path, e.g. ('actuator fault onset t_f', 's');
    path[i] adds '(joint i+1)' to the name; an unknown column is its own name, without a unit."""
    m = re.fullmatch(r"(.*)\[(\d+)\]", column)
    path, joint = (m.group(1), f" (joint {int(m.group(2)) + 1})") if m else (column, "")
    head, _, leaf = path.rpartition(".")
    if path in _COLUMN_UNITS:
        name, unit = _COLUMN_UNITS[path]
    elif head in ("plant", "model") and leaf in _PARAMETER_UNITS:
        name, unit = _PARAMETER_UNITS[leaf]
        name += " (nominal model)" if head == "model" else ""
    else:
        return column, ""
    return name + joint, unit


def quantity_label(column: str) -> str:
    """An axis label with the name and unit: 'actuator fault onset t_f [s]', 'max |q − q_d| [°]'."""
    name, unit = quantity(column)
    return f"{name} [{unit}]" if unit else name


# ----------------------------------------------------------------------------- sweep results (gpiftc.sweep)
def _sweep_axes(
    ax: Optional["Axes"], path: Optional[str], figsize: Tuple[float, float]
) -> Tuple[Union["Figure", "SubFigure"], "Axes", bool]:
    """(fig, ax, own): the given axes' figure (or subfigure), or a new figure (own), headless when it
    is only saved."""
    import matplotlib

    if path is not None and ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    if ax is not None:
        return ax.figure, ax, False
    fig, ax = plt.subplots(figsize=figsize)
    return fig, ax, True


def _save_sweep_figure(fig: Union["Figure", "SubFigure"], path: Optional[str], own: bool) -> None:
    """Write the figure to `path` (if given; a subfigure: the figure it is in); a figure of our own
    is then closed."""
    if path is not None:
        import matplotlib.pyplot as plt
        from matplotlib.figure import Figure

        root = fig if isinstance(fig, Figure) else fig.figure
        root.savefig(path, dpi=120, bbox_inches="tight")
        if own:  # then fig is root
            plt.close(root)


def plot_tolerance_map(
    results: "Results",
    x: str = "actuator_fault.onset",
    y: str = "actuator_fault.magnitude",
    value: str = "max_error_deg",
    limit: Optional[float] = None,
    path: Optional[str] = None,
    ax: Optional["Axes"] = None,
    title: Optional[str] = None,
) -> Union["Figure", "SubFigure"]:
    """max |e| (or `value`) over the x × y grid, worst case over every other column, with the
    Definition 1 boundary (value = limit, default the error limit: 2°) drawn as a contour."""
    from .sweep.tolerance import _cols

    c = _cols(results)
    for name in (x, y, value):
        if name not in c:
            raise ValueError(f"results have no column {name!r} (columns: {', '.join(c)})")
    xs, ys = np.unique(c[x]), np.unique(c[y])
    if len(xs) < 2 or len(ys) < 2:
        raise ValueError(f"a tolerance map needs at least 2 values of {x!r} and of {y!r}")
    z = np.full((len(ys), len(xs)), -np.inf)
    ix, iy = np.searchsorted(xs, c[x]), np.searchsorted(ys, c[y])
    v = np.where(np.isfinite(c[value]), c[value], np.inf)
    np.maximum.at(z, (iy, ix), v)
    if limit is None:
        limit = float(np.max(c["error_limit_deg"])) if value == "max_error_deg" and "error_limit_deg" in c else None
    fig, ax, own = _sweep_axes(ax, path, (6.4, 4.8))
    finite = z[np.isfinite(z)]
    vmax = 3 * limit if limit is not None else (float(finite.max()) if finite.size else 1.0)
    zc = np.minimum(np.where(np.isfinite(z), z, vmax), vmax)  # diverged runs (inf/NaN) shown at the top colour
    mesh = ax.pcolormesh(xs, ys, zc, shading="nearest", vmin=0.0, vmax=vmax, cmap="viridis")
    fig.colorbar(
        mesh,
        ax=ax,
        label=f"worst-case {quantity_label(value)}" + (f", clipped at {vmax:g}" if limit is not None else ""),
        extend="max",
    )
    if "tolerant" in c:  # cells where some run breaks Definition 1 (error, torque or divergence)
        bad = np.zeros_like(z, dtype=bool)
        np.logical_or.at(bad, (iy, ix), ~c["tolerant"].astype(bool))
        gx, gy = np.meshgrid(xs, ys)
        ax.scatter(gx[bad], gy[bad], marker="x", color="r", s=18, label="not tolerant (Definition 1)")
    if limit is not None and zc.min() < limit < zc.max():
        ax.contour(xs, ys, zc, levels=[limit], colors="m", linewidths=2)
        name, unit = quantity(value)
        ax.plot([], [], color="m", lw=2, label=f"{name} = {limit:g}{' ' + unit if unit not in ('', '°') else unit}")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8, frameon=False)
    ax.set_xlabel(quantity_label(x))
    ax.set_ylabel(quantity_label(y))
    ax.set_title(title or f"worst-case {quantity(value)[0]} per cell")
    _save_sweep_figure(fig, path, own)
    return fig


def plot_tolerated_histogram(
    results: "Results",
    magnitude: str = "actuator_fault.magnitude",
    by: Optional[Sequence[str]] = None,
    bins: int = 20,
    path: Optional[str] = None,
    ax: Optional["Axes"] = None,
    title: Optional[str] = None,
) -> Union["Figure", "SubFigure"]:
    """Histogram of the tolerated magnitude over Monte Carlo samples: from a tolerance_limit_per_point
    table (its 'tolerated' column, bisection precision) or from sweep results
    (tolerated_magnitudes: grid resolution)."""
    import matplotlib

    from .sweep.tolerance import _cols, tolerated_magnitudes

    c = _cols(results)
    tol = c["tolerated"] if "tolerated" in c else tolerated_magnitudes(results, magnitude, by)[1]
    fig, ax, own = _sweep_axes(ax, path, (6.4, 4.0))
    finite = tol[np.isfinite(tol)]
    ax.hist(finite, bins=bins, color="tab:blue", edgecolor="k")
    if len(finite) < len(tol):
        ax.text(
            0.02,
            0.95,
            f"not drawn: {len(tol) - len(finite)} not tolerant at the smallest magnitude",
            transform=ax.transAxes,
            va="top",
        )
    name = quantity(magnitude)[0]
    ax.set_xlabel(f"largest tolerated {quantity_label(magnitude)}" + ("" if "tolerated" in c else " (grid resolution)"))
    ax.set_ylabel("samples")
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    drawn = f"{len(finite)} of {len(tol)} samples drawn" if len(finite) < len(tol) else f"{len(tol)} samples"
    ax.set_title(title or f"largest tolerated {name}: {drawn}")
    _save_sweep_figure(fig, path, own)
    return fig


def plot_tradeoff(result: Any, path: Optional[str] = None, title: Optional[str] = None) -> "Figure":
    """A :class:`gpiftc.tuning.TuneResult`'s trade-off curve: the post-fault peak error [°] against
    the measurement noise std [rad], for the gains tuned at each σ (a cross where nothing is
    feasible, at the bottom) and for the gains tuned at the scenario's own noise (hollow where they
    break a constraint at that σ)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    points = sorted(result.tradeoff, key=lambda p: p.noise_std)
    if not points:
        raise ValueError("this result has no trade-off curve: give tune(..., noise_levels=[...])")
    sigma = np.array([p.noise_std for p in points])
    tuned = np.array([p.peak_error_deg if p.best is not None else math.nan for p in points])
    fixed = np.array([p.fixed_peak_error_deg for p in points])
    ok = np.array([p.fixed_feasible for p in points])
    ax.plot(sigma, tuned, "o-", color="tab:blue", label="gains tuned at each σ")
    if np.any(np.isfinite(fixed)):
        ax.plot(sigma, fixed, "--", color="tab:orange", lw=1)
        ax.plot(sigma[ok], fixed[ok], "s", color="tab:orange", label="gains tuned at the scenario's σ")
        ax.plot(sigma[~ok], fixed[~ok], "s", mfc="none", color="tab:orange", label="… breaking a constraint")
    infeasible = [p for p in points if p.best is None]
    if infeasible:
        low = np.nanmin(np.concatenate([tuned, fixed])) if np.any(np.isfinite(np.concatenate([tuned, fixed]))) else 1.0
        ax.plot(
            [p.noise_std for p in infeasible],
            [low] * len(infeasible),
            "x",
            color="tab:red",
            ms=9,
            label="nothing feasible (" + ", ".join(sorted({str(p.binding) for p in infeasible})) + ")",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("measurement noise std σ [rad]")
    ax.set_ylabel("post-fault peak |q − q_d| [°]")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title or f"tuned FTC gains: peak error after the fault against noise ({result.objective})")
    _legend_outside(ax)
    _save(fig, path)
    return fig

"""matplotlib figures of results: tracking error, torque, ẑ₁ with the detection threshold."""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display() -> bool:
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.name == "nt")


def _mark_alarm(ax, time: Optional[float], label: bool = True):
    if time is not None:
        ax.axvline(time, color="tab:red", ls=":", lw=1.2, label=f"alarm at {time:.3f} s" if label else None)


def plot_result(result, path: Optional[str] = None, title: Optional[str] = None):
    """Three panels: tracking error [°], commanded/applied torque [N m], ẑ₁ with ±threshold."""
    plt = _pyplot()
    sc = result.scenario
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, constrained_layout=True)
    n = result.q.shape[1] if result.q.ndim == 2 else 1
    for i in range(n):
        suffix = f" (joint {i + 1})" if n > 1 else ""
        axes[0].plot(result.t, np.degrees(result.error[:, i]), lw=1, label=f"q − q_d{suffix}")
        axes[1].plot(result.t, result.tau_cmd[:, i], lw=1, label=f"τ commanded{suffix}")
        axes[1].plot(result.t, result.tau_applied[:, i], lw=1, ls="--", label=f"τ applied{suffix}")
        axes[2].plot(result.t, result.zhat1[:, i], lw=1, label=f"ẑ₁{suffix}")
    lim = sc.limits.error_deg
    for s in (1, -1):
        axes[0].axhline(s * lim, color="k", ls="--", lw=0.8, label=f"±{lim:g}° limit" if s > 0 else None)
    tmax = max(sc.limits.torque)
    if np.isfinite(tmax):
        for s in (1, -1):
            axes[1].axhline(s * tmax, color="k", ls="--", lw=0.8, label=f"±{tmax:g} N m limit" if s > 0 else None)
    if sc.ftc is not None:
        th = max(sc.ftc.threshold)
        for s in (1, -1):
            axes[2].axhline(s * th, color="tab:red", ls="--", lw=0.8, label=f"threshold ±{th:g}" if s > 0 else None)
    _mark_alarm(axes[2], result.summary.first_alarm_time)
    axes[0].set_ylabel("tracking error [°]")
    axes[1].set_ylabel("torque [N m]")
    axes[2].set_ylabel("ẑ₁ [rad/s²]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title or f"{sc.plant.kind}, {'FTC(' if sc.ftc else ''}{sc.nominal.kind}{')' if sc.ftc else ''}")
    if path:
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig


def plot_errors(results: Sequence, labels: Sequence[str], path: str, title: str, limit_deg: Optional[float] = 2.0,
                onset: Optional[float] = None):
    """Tracking errors of several runs on one axis (the paper's Figs. 9, 10, 12)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for r, label in zip(results, labels):
        ax.plot(r.t, np.degrees(r.error[:, 0]), lw=1, label=label)
    if limit_deg is not None:
        ax.axhline(limit_deg, color="k", ls="--", lw=0.8, label=f"±{limit_deg:g}° limit")
        ax.axhline(-limit_deg, color="k", ls="--", lw=0.8)
    if onset is not None:
        ax.axvline(onset, color="gray", ls=":", lw=1, label=f"fault at t_f = {onset:g} s")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tracking error q − q_d [°]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_zhat(result, path: str, title: str):
    """ẑ₁ of the FTC observer with the ±threshold lines and the alarm time (Figs. 11, 13)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    ax.plot(result.t, result.zhat1[:, 0], lw=1, label="ẑ₁ (FTC observer)")
    th = max(result.scenario.ftc.threshold)
    ax.axhline(th, color="tab:red", ls="--", lw=0.8, label=f"threshold ±{th:g}")
    ax.axhline(-th, color="tab:red", ls="--", lw=0.8)
    _mark_alarm(ax, result.summary.first_alarm_time)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("uncertain polynomial ẑ₁ [rad/s²]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_trajectory(result, path: str, title: str = "Nominal trajectory"):
    """q_d and q_n (Fig. 8)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    ax.plot(result.t, np.degrees(result.q_d[:, 0]), lw=1.5, label="desired q_d")
    ax.plot(result.t, np.degrees(result.q_n[:, 0]), lw=1, ls="--", label="nominal output q_n")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle θ [°]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)

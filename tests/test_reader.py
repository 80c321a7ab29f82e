"""What a reader sees: the torque the plant receives, Result.to_dataframe / --csv, the tables'
units and disagreement notes, the figures and their formats, the sweep plots' labels."""

import csv
import math
import os
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import gpiftc
from gpiftc import ActuatorFault, Disturbance, Ftc, Limits, PlanarArm, Scenario, Sinusoid
from gpiftc import plots, reproduce
from gpiftc.cli import main

DOCS = os.path.join(os.path.dirname(__file__), os.pardir, "docs")


def _short(**kw):
    base = dict(duration=2.0, dt=1e-4, actuator_fault=ActuatorFault(magnitude=3.0, onset=1.0), decimation=7)
    base.update(kw)
    return Scenario(**base)


# ----------------------------------------------------------------------------- the torque the plant receives
@pytest.mark.parametrize("ftc", [Ftc(), None])
def test_tau_plant_is_saturated_torque_plus_fault_and_disturbance(ftc):
    """τ_p = sat(τ) + f_a + Δd, from the closed forms of the step fault and the sinusoidal disturbance.
    The saturation is tight enough to be active after the fault."""
    sc = _short(ftc=ftc, tau_max=2.0, disturbance=Disturbance(offset=0.01, amplitude=0.02, frequency=3.0, phase=0.4))
    r = gpiftc.simulate(sc)
    t = r.t
    f_a = np.where(t >= 1.0, 3.0, 0.0)
    d = 0.01 + 0.02 * np.sin(2 * math.pi * 3.0 * t + 0.4)
    expected = np.clip(r.tau_cmd[:, 0], -2.0, 2.0) + f_a + d
    assert np.any(np.abs(r.tau_cmd[:, 0]) > 2.0)  # saturation was active
    np.testing.assert_allclose(r.tau_plant[:, 0], expected, rtol=0, atol=1e-12)
    assert r.tau_plant.shape == r.tau_cmd.shape


# ----------------------------------------------------------------------------- to_dataframe, to_csv, --csv
def test_to_dataframe_columns_are_the_trace():
    r = gpiftc.simulate(_short())
    df = r.to_dataframe()
    recorded = [name for name, a in vars(r).items() if isinstance(a, np.ndarray)]  # the Result's arrays, in order
    assert list(df.columns) == recorded and len(recorded) == 13  # t, 11 signals, the alarm
    assert recorded[:3] == ["t", "q", "dq"] and recorded[-1] == "alarm"  # Result.columns' documented order
    assert len(df) == len(r.t) == math.ceil(20000 / 7)
    for name in df.columns:
        a = getattr(r, name)
        np.testing.assert_array_equal(df[name].to_numpy(), a if a.ndim == 1 else a[:, 0])
    assert df["alarm"].dtype == bool


def test_to_dataframe_names_each_joint():
    sc = Scenario(
        plant=PlanarArm(), duration=0.5, tau_max=100.0, limits=Limits(torque=100.0), trajectory=Sinusoid(amplitude=0.3)
    )
    r = gpiftc.simulate(sc)
    df = r.to_dataframe()
    assert "q[0]" in df and "q[1]" in df and "tau_plant[1]" in df and "q" not in df
    np.testing.assert_array_equal(df["zhat1[1]"].to_numpy(), r.zhat1[:, 1])


def test_to_dataframe_without_pandas_names_pandas(monkeypatch):
    r = gpiftc.simulate(_short())
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now raises ImportError
    with pytest.raises(ImportError, match="needs pandas"):
        r.to_dataframe()
    assert "t" in r.columns()  # the rest works without it


def test_no_trace_is_refused():
    r = gpiftc.simulate(_short(), record=False)
    with pytest.raises(ValueError, match="no trace"):
        r.to_dataframe()


def test_to_csv_round_trips_exactly(tmp_path):
    r = gpiftc.simulate(_short())
    path = tmp_path / "trace.csv"
    r.to_csv(str(path))
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(r.columns())
    assert len(rows) == len(r.t) + 1
    j = rows[0].index("zhat1")
    assert [float(row[j]) for row in rows[1:]] == r.zhat1[:, 0].tolist()
    k = rows[0].index("alarm")
    assert [row[k] == "True" for row in rows[1:]] == r.alarm.tolist()


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gpiftc.cli", *args], capture_output=True, text=True, cwd=cwd)


CONFIG = "duration = 2.0\n[actuator_fault]\nmagnitude = 3.0\nonset = 1.0\n"


def test_cli_simulate_csv(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(CONFIG)
    out = tmp_path / "trace.csv"
    p = _cli("simulate", str(cfg), "--csv", str(out))
    assert p.returncode == 0, p.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    r = gpiftc.simulate(Scenario.from_dict({"duration": 2.0, "actuator_fault": {"magnitude": 3.0, "onset": 1.0}}))
    assert len(rows) == len(r.t) + 1
    assert [float(x) for x in rows[-1][:2]] == [r.t[-1], r.q[-1, 0]]


@pytest.mark.parametrize("target", ["missing_dir/trace.csv", "blocker/trace.csv", "."])
def test_cli_simulate_csv_unwritable_refused_before_running(tmp_path, target):
    cfg = tmp_path / "s.toml"
    cfg.write_text(CONFIG)
    (tmp_path / "blocker").write_text("a file, not a directory")
    p = _cli("simulate", str(cfg), "--csv", target, cwd=tmp_path)
    assert p.returncode == 2
    assert p.stdout == ""  # refused before the run: no summary printed
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "--csv" in lines[0] and target in lines[0], p.stderr
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "missing_dir").exists()


def test_cli_simulate_csv_leaves_no_file_when_the_run_is_refused(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(CONFIG.replace("duration = 2.0", "duration = 2.0\ndecimation = 0"))
    p = _cli("simulate", str(cfg), "--csv", str(tmp_path / "t.csv"))
    assert p.returncode == 2 and "decimation = 0" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "t.csv").exists()


# ----------------------------------------------------------------------------- tables
def _rows(perturb=None):
    """Rows with the paper's values (ours = paper), one cell optionally scaled."""
    rows = []
    for table, controls in reproduce.PAPER.items():
        for control, (tau, err, mag) in controls.items():
            r = {
                "table": table,
                "control": control,
                "max_torque": tau,
                "max_error_deg": err,
                "fault_magnitude": mag,
                "limited_by": None if table == 1 else "error",
                "alarm_time": 10.1 if control.startswith("FTC") and table > 1 else None,
                "false_alarm": False,
                "paper": {"max_torque": tau, "max_error_deg": err, "fault_magnitude": mag},
            }
            for (t, c, col), factor in (perturb or {}).items():
                if (t, c) == (table, control):
                    r[col] = r[col] * factor
            rows.append(r)
    return rows


def test_tables_flag_only_cells_beyond_ten_percent():
    text = reproduce.format_tables(_rows({(3, "Cn PD+", "fault_magnitude"): 1.11, (2, "Cn PD+", "max_torque"): 1.09}))
    flagged = re.findall(r"\d+\.\d{3} \[(\d+)\]", text)
    assert flagged == ["1"], text
    assert f"{26.22 * 1.11:.3f} [1]" in text
    assert "see docs/reproduction.md#pd-mass-fault" in text
    assert reproduce.format_tables(_rows()).count("[1]") == 0


def test_tables_flag_unexplained_cells_as_such():
    text = reproduce.format_tables(_rows({(2, "Cn PD+", "max_torque"): 2.0}))
    assert "[1] more than 10 % from the paper: not explained in docs/reproduction.md" in text


def test_tables_give_units_and_the_alarm_time():
    text = reproduce.format_tables(_rows())
    heads = [line for line in text.splitlines() if line.startswith("Control")]
    assert len(heads) == 3
    for table, head in enumerate(heads, start=1):
        cols = re.split(r"\s{2,}", head)
        unitless = [c for c in cols if "[" not in c]
        assert unitless == ["Control"] + (["limited by"] if table > 1 else []), cols
        assert cols[-1] == "alarm [s]"
    assert "|f1| [N·m]" in heads[1] and "|f2| [kg]" in heads[2] and "max |e| [°]" in heads[0]
    assert "10.100" in text  # the alarm column


def test_markdown_notes_link_to_the_docs_inside_a_source_tree(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "reproduction.md").write_text("x")
    (tmp_path / "python" / "gpiftc").mkdir(parents=True)
    out = tmp_path / "reproduction"
    md = reproduce.format_tables(_rows({(3, "Cn PD+", "fault_magnitude"): 2.0}), markdown=True, out_dir=str(out))
    assert "[[1]](../docs/reproduction.md#pd-mass-fault)" in md
    assert "](../docs/reproduction.md#pd-mass-fault)" in md.split("- [1]")[1]


def _anchors(path):
    text = open(path, encoding="utf-8").read()
    return set(re.findall(r'<a id="([^"]+)"', text))


def test_every_disagreement_section_exists_in_docs():
    anchors = _anchors(os.path.join(DOCS, "reproduction.md"))
    assert set(reproduce.SECTIONS) <= anchors, set(reproduce.SECTIONS) - anchors
    assert set(reproduce.EXPLAINED.values()) <= set(reproduce.SECTIONS)


# ----------------------------------------------------------------------------- figures
def test_result_plot_one_torque_axis_per_joint_with_its_limit():
    sc = Scenario(
        plant=PlanarArm(),
        duration=1.0,
        tau_max=[50.0, 20.0],
        limits=Limits(torque=[60.0, 30.0]),
        trajectory=Sinusoid(amplitude=0.3),
        actuator_fault=ActuatorFault(magnitude=[5.0, 0.0], onset=0.5),
    )
    r = gpiftc.simulate(sc)
    fig = r.plot()
    assert fig._suptitle.get_text() == "2-link planar arm, FTC around PD+"
    axes = fig.axes
    assert len(axes) == 5  # error, torque per joint, the detector's signal per joint (the arm's: f̂)
    for i, (limit, sat) in enumerate(((60.0, 50.0), (30.0, 20.0))):
        ax = axes[1 + i]
        assert f"joint {i + 1}" in ax.get_ylabel() and "[N·m]" in ax.get_ylabel()
        levels = {
            round(line.get_ydata()[0], 9)
            for line in ax.get_lines()
            if len(set(line.get_ydata())) == 1 and line.get_xdata()[0] == 0 and len(line.get_xdata()) == 2
        }
        assert {limit, -limit, sat, -sat} <= levels, levels
        plant = next(line for line in ax.get_lines() if line.get_label().startswith("τ the plant receives"))
        np.testing.assert_array_equal(plant.get_ydata(), r.tau_plant[:, i])
    assert all(ax.get_ylabel().startswith("f̂") and "[N·m]" in ax.get_ylabel() for ax in axes[3:])


def test_result_plot_plain_title_without_ftc():
    fig = gpiftc.simulate(_short(ftc=None)).plot()
    assert fig._suptitle.get_text() == "pendulum, PD+ alone"
    assert len(fig.axes) == 2


def test_zhat_figure_marks_fault_and_alarm():
    r = gpiftc.simulate(_short())
    fig = plots.plot_zhat(r, None, "t")
    full, zoom = fig.axes
    labels = [line.get_label() for line in full.get_lines()]
    alarm = r.summary.first_alarm_time
    assert "fault at t_f = 1 s" in labels
    assert f"alarm at {alarm:.3f} s ({1e3 * (alarm - 1.0):.0f} ms after t_f)" in labels
    assert full.get_ylabel() == "ẑ₁ [rad/s²]"
    lo, hi = zoom.get_xlim()
    assert lo < 1.0 < alarm < hi < 2.0


@pytest.mark.parametrize("fmt, magic", [("svg", b"<?xml"), ("pdf", b"%PDF"), ("png", b"\x89PNG")])
def test_figures_in_each_format(tmp_path, fmt, magic):
    files = reproduce.make_figures(Scenario(duration=10.5), str(tmp_path), fmt=fmt)
    assert len(files) == 6 and all(f.endswith("." + fmt) for f in files)
    for f in files:
        assert (tmp_path / f).read_bytes().startswith(magic), f


def test_reproduce_refuses_an_unknown_format_before_running(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path / "o"), "--format", "gif", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "format must be one of png, pdf, svg, got 'gif'" in err
    assert not (tmp_path / "o").exists()


# ----------------------------------------------------------------------------- sweep plots
def test_quantity_labels_name_and_unit():
    assert plots.quantity_label("actuator_fault.onset") == "actuator fault onset t_f [s]"
    assert plots.quantity_label("plant.B") == "viscous friction B [N·m·s/rad]"
    assert plots.quantity_label("model.m") == "extra mass m (nominal model) [kg]"
    assert (
        plots.quantity_label("actuator_fault.magnitude[1]")
        == "actuator fault magnitude a (joint 2) [N·m; N·m/s for a ramp]"
    )
    assert plots.quantity_label("max_error_deg") == "max |q − q_d| [°]"
    assert plots.quantity_label("plant.unknown") == "plant.unknown"


def test_sweep_plots_label_axes_and_count_what_was_drawn():
    from gpiftc.sweep import plot_tolerance_map, plot_tolerated_histogram

    dtype = [
        ("actuator_fault.magnitude", float),
        ("actuator_fault.onset", float),
        ("sample", int),
        ("max_error_deg", float),
        ("error_limit_deg", float),
        ("tolerant", bool),
    ]
    rows = []
    for s in range(5):
        for m in (1.0, 2.0, 3.0):
            for onset in (1.0, 2.0):
                ok = s > 0 and m <= 1.0 + s % 3  # sample 0: not tolerant even at the smallest magnitude
                rows.append((m, onset, s, 1.0 if ok else 3.0, 2.0, ok))
    res = np.array(rows, dtype=dtype)
    fig = plot_tolerance_map(res)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "actuator fault onset t_f [s]"
    assert ax.get_ylabel() == "actuator fault magnitude a [N·m; N·m/s for a ramp]"
    assert "max |q − q_d| [°]" in fig.axes[1].get_ylabel()  # the colour bar
    fig = plot_tolerated_histogram(res, by=["sample"])
    ax = fig.axes[0]
    assert ax.get_title() == "largest tolerated actuator fault magnitude a: 4 of 5 samples drawn"
    assert sum(p.get_height() for p in ax.patches) == 4

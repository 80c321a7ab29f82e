"""Batch simulation (_core.simulate_batch) and parameter sweeps (gpiftc.sweep): equality with
single runs, thread-count independence, parameter paths, seeded Monte Carlo, resumable chunk
files, executors (thread/process pools, a Dask LocalCluster), the CLI and the plots."""

import concurrent.futures
import os
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import gpiftc
from gpiftc import ActuatorFault, GpiController, ParameterFault, PlanarArm, Scenario, _core
from gpiftc.sweep import (
    LogUniform,
    Normal,
    Uniform,
    apply_point,
    load,
    plot_tolerance_map,
    plot_tolerated_histogram,
    sweep,
    tolerated_magnitudes,
    valid_paths,
)

BASE = Scenario(duration=1.0, dt=2e-4)
FAULTED = BASE.replace(actuator_fault=ActuatorFault(magnitude=0.0, onset=0.5))  # a swept magnitude acts from 0.5 s
SUMMARY = (
    "max_error_deg",
    "max_tau_commanded",
    "max_tau_applied",
    "max_nominal_error_deg",
    "bounded",
    "tolerant",
    "first_alarm_time",
    "alarm_latency",
    "steps_run",
    "false_alarm",
)


def _single(sc):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gpiftc.simulate(sc, record=False).summary


def _same(a, b):
    """Structured arrays equal field by field (NaN equal to NaN)."""
    assert a.dtype == b.dtype and len(a) == len(b)
    for name in a.dtype.names:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def _as(v):
    return np.nan if v is None else v


def _scenarios():
    gpi = BASE.replace(nominal=GpiController())
    out = [BASE.replace(actuator_fault=ActuatorFault(magnitude=m, onset=0.3)) for m in (0.0, 1.0, 2.5, 6.0)]
    out += [gpi.replace(actuator_fault=ActuatorFault(magnitude=m, onset=0.3)) for m in (0.0, 0.05)]
    out += [BASE.replace(parameter_fault=ParameterFault(name="m", delta=5.0, onset=0.2), plant=gpiftc.Pendulum(B=0.03))]
    return out


# ----------------------------------------------------------------------------- the C++ batch
def test_batch_equals_single_runs_bit_for_bit_whatever_the_threads():
    scs = _scenarios()
    specs = [s.to_spec() for s in scs]
    ref = BASE.reference()
    singles = [_single(s) for s in scs]
    outs = [
        _core.simulate_batch(specs, [ref], threads=t, share_nominal=share) for t in (1, 2) for share in (True, False)
    ]
    assert outs[0]["shared_nominals"] >= 2  # PD+ runs share one nominal trajectory, GPI runs another
    assert outs[1]["shared_nominals"] == 0
    for out in outs:
        for k in SUMMARY:
            expected = np.array([_as(getattr(s, k)) for s in singles], dtype=float)
            np.testing.assert_array_equal(np.asarray(out["summary"][k], dtype=float), expected, err_msg=k)
    assert list(outs[0]["summary"]["first_violation"]) == [
        {None: 0, "error": 1, "torque": 2, "divergence": 3}[s.first_violation] for s in singles
    ]


def test_batch_planar_arm_per_run_references_and_traces():
    arm = Scenario(plant=PlanarArm(), duration=0.5, dt=2e-4, decimation=50)
    scs = [
        arm.replace(
            trajectory=gpiftc.Sinusoid(amplitude=a, frequency=0.5),
            actuator_fault=ActuatorFault(magnitude=[0.0, m], onset=0.1),
        )
        for a in (0.3, 0.6)
        for m in (0.0, 2.0)
    ]
    refs = [scs[0].reference(), scs[2].reference()]
    out = _core.simulate_batch([s.to_spec() for s in scs], refs, [0, 0, 1, 1], threads=2, traces=True)
    for sc, got, tr in zip(scs, out["summary"]["max_error_deg"], out["traces"]):
        single = gpiftc.simulate(sc)
        assert got == single.summary.max_error_deg
        np.testing.assert_array_equal(tr["q"], single.q)
        np.testing.assert_array_equal(tr["tau_cmd"], single.tau_cmd)


def test_batch_errors_name_the_run():
    specs = [s.to_spec() for s in _scenarios()[:3]]
    specs[2].nominal.controller.pd_plus.kp = [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match=r"run 2: nominal.kp must have 1 entry, got 3"):
        _core.simulate_batch(specs, [BASE.reference()], threads=2)
    with pytest.raises(TypeError):  # the typed configuration takes a NominalKind, not a name
        specs[2].nominal.controller.kind = "pid"
    with pytest.raises(ValueError, match=r"run 0: q_d must be an array of shape"):
        _core.simulate_batch(specs[:1], [tuple(a[:10] for a in BASE.reference())])
    with pytest.raises(ValueError, match="ref_index"):
        _core.simulate_batch(specs[:1], [BASE.reference()], [3])


# ----------------------------------------------------------------------------- parameter paths
def test_paths_apply_and_unknown_paths_list_the_valid_ones():
    sc = apply_point(
        BASE,
        {
            "actuator_fault.magnitude": 1.5,
            "actuator_fault.onset": 0.4,
            "plant.B": 0.02,
            "nominal.kp": 80.0,
            "ftc.omega_n": 40.0,
            "ftc.observer.order": 2,
            "parameter_fault.delta": 3.0,
            "parameter_fault.onset": 0.5,
        },
    )
    assert sc.actuator_fault.magnitude == (1.5,) and sc.actuator_fault.onset == 0.4
    assert sc.plant.B == 0.02 and sc.nominal.kp == (80.0,) and sc.ftc.omega_n == (40.0,)
    assert sc.ftc.observer.order == 2 and sc.parameter_fault.delta == 3.0
    assert sc.ftc.observer.lambdas[0] == pytest.approx((40.0, 600.0, 4000.0, 1e4))  # (s + 10)^4: ω_o = 10
    assert apply_point(BASE, {"ftc.observer.bandwidth": 30.0}).ftc.observer.order == 3
    arm = Scenario(plant=PlanarArm())
    assert apply_point(arm, {"actuator_fault.magnitude[1]": 2.0}).actuator_fault.magnitude == (3.4, 2.0)
    assert "plant.m2" in valid_paths(arm)
    with pytest.raises(ValueError, match=r"unknown sweep parameter 'plant.Bx'.*valid parameters:.*plant\.B,"):
        sweep(BASE, grid={"plant.Bx": [0.0, 1.0]})
    with pytest.raises(ValueError, match=r"'ftc.zeta'.*ftc = None"):
        sweep(BASE.replace(ftc=None), grid={"ftc.zeta": [1.0]})
    with pytest.raises(ValueError, match=r"grid 'plant.B' is empty"):
        sweep(BASE, grid={"plant.B": []})
    with pytest.raises(ValueError, match=r"grid 'plant.B': an empty range"):
        sweep(BASE, grid={"plant.B": {"start": 1.0, "stop": 0.0, "step": 0.1}})
    with pytest.raises(ValueError, match=r"Uniform: low \(1.0\) must be below high \(0.0\)"):
        sweep(BASE, random={"plant.B": Uniform(1.0, 0.0)}, samples=3)
    with pytest.raises(ValueError, match=r"plant.B = -0.5: pendulum.B must be >= 0"):
        sweep(BASE, grid={"plant.B": [0.1, -0.5]})


# ----------------------------------------------------------------------------- sweeps
def test_grid_and_monte_carlo_rows_match_single_runs():
    grid = {"actuator_fault.magnitude": [0.0, 2.0, 6.0], "actuator_fault.onset": [0.3, 0.6]}
    rand = {"plant.B": Uniform(0.0, 0.05), "plant.Fc": Normal(0.01, 0.003, low=0.0), "ftc.zeta": LogUniform(5, 20)}
    a = sweep(BASE, grid=grid, random=rand, samples=3, seed=7, progress=False, as_frame=False, chunk_size=5)
    assert len(a) == 18 and list(a["index"]) == list(range(18))
    assert list(a["actuator_fault.magnitude"][:6]) == [0.0] * 6 and list(a["sample"][:3]) == [0, 1, 2]
    np.testing.assert_array_equal(a["plant.B"][:3], a["plant.B"][3:6])  # the same draws at every grid point
    for row in a[[0, 7, 17]]:
        point = {p: row[p] for p in list(grid) + list(rand)}
        s = _single(apply_point(BASE, point))
        assert row["max_error_deg"] == s.max_error_deg and row["tolerant"] == s.tolerant
        assert row["error_margin_deg"] == 2.0 - s.max_error_deg
    assert not a["tolerant"][a["actuator_fault.magnitude"] == 6.0].any()
    assert a["tolerant"][a["actuator_fault.magnitude"] == 0.0].all()
    b = sweep(BASE, grid=grid, random=rand, samples=3, seed=7, progress=False, as_frame=False, threads=1)
    _same(a, b)  # chunking and thread count do not matter
    c = sweep(BASE, grid=grid, random=rand, samples=3, seed=8, progress=False, as_frame=False)
    assert not np.array_equal(a["plant.B"], c["plant.B"])
    df = sweep(BASE, grid=grid, random=rand, samples=3, seed=7, progress=False)
    import pandas as pd

    assert isinstance(df, pd.DataFrame)
    np.testing.assert_array_equal(df["max_error_deg"].to_numpy(), a["max_error_deg"])
    groups, tol = tolerated_magnitudes(a)
    assert len(tol) == 6 and set(tol) == {2.0}
    assert set(groups.dtype.names) == {"actuator_fault.onset", "plant.B", "plant.Fc", "ftc.zeta", "sample"}


def test_resume_after_a_failing_chunk_callback(tmp_path):
    kw = dict(
        grid={"actuator_fault.magnitude": np.linspace(0, 5, 6), "plant.B": [0.0, 0.02]},
        chunk_size=3,
        progress=False,
        as_frame=False,
    )
    ref = sweep(FAULTED, out=str(tmp_path / "ref"), **kw)

    def boom(i, rows):
        if i == 1:
            raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError, match="interrupted"):
        sweep(FAULTED, out=str(tmp_path / "run"), on_chunk=boom, **kw)
    assert sorted(f[-10:] for f in os.listdir(tmp_path / "run" / "chunks")) == ["000000.npz", "000001.npz"]
    seen = []
    again = sweep(FAULTED, out=str(tmp_path / "run"), on_chunk=lambda i, r: seen.append(i), **kw)
    assert seen == [2, 3]  # finished chunks are not redone
    _same(again, ref)
    for f in ("results.npz", "results.csv"):
        assert (tmp_path / "run" / f).read_bytes() == (tmp_path / "ref" / f).read_bytes()
    _same(load(str(tmp_path / "run"), as_frame=False), ref)
    with pytest.raises(ValueError, match="holds a different sweep"):
        sweep(FAULTED, out=str(tmp_path / "run"), **{**kw, "chunk_size": 4})


def test_killed_sweep_resumes_to_the_same_file(tmp_path):
    script = textwrap.dedent(f"""
        import os, signal, numpy as np
        from gpiftc import ActuatorFault, Scenario
        from gpiftc.sweep import sweep
        def kill(i, rows):
            if i == 2:
                os.kill(os.getpid(), signal.SIGKILL)
        sweep(Scenario(duration=1.0, dt=2e-4, actuator_fault=ActuatorFault(magnitude=0.0, onset=0.5)),
              grid={{"actuator_fault.magnitude": np.linspace(0, 5, 12)}},
              chunk_size=2, out={str(tmp_path / "run")!r}, progress=False, on_chunk=kill)
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == -9, p.stderr
    assert not (tmp_path / "run" / "results.npz").exists()
    assert len(os.listdir(tmp_path / "run" / "chunks")) == 3
    kw = dict(grid={"actuator_fault.magnitude": np.linspace(0, 5, 12)}, chunk_size=2, progress=False)
    seen = []
    sweep(FAULTED, out=str(tmp_path / "run"), on_chunk=lambda i, r: seen.append(i), **kw)
    sweep(FAULTED, out=str(tmp_path / "ref"), **kw)
    assert seen == [3, 4, 5]
    assert (tmp_path / "run" / "results.npz").read_bytes() == (tmp_path / "ref" / "results.npz").read_bytes()
    assert (tmp_path / "run" / "results.csv").read_bytes() == (tmp_path / "ref" / "results.csv").read_bytes()


def test_executors_give_the_in_process_results():
    kw = dict(
        grid={"actuator_fault.magnitude": [0.0, 3.0, 5.0]},
        random={"plant.B": Uniform(0.0, 0.04)},
        samples=2,
        seed=3,
        chunk_size=2,
        progress=False,
        as_frame=False,
    )
    local = sweep(FAULTED, **kw)
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        _same(sweep(FAULTED, executor=ex, **kw), local)
    with concurrent.futures.ProcessPoolExecutor(2) as ex:
        _same(sweep(FAULTED, executor=ex, **kw), local)


def test_dask_local_cluster_with_two_worker_processes():
    distributed = pytest.importorskip("distributed")
    kw = dict(
        grid={"actuator_fault.magnitude": [0.0, 1.0, 3.0, 5.0], "actuator_fault.onset": [0.3, 0.6]},
        chunk_size=3,
        progress=False,
        as_frame=False,
    )
    local = sweep(BASE, **kw)
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = sweep(BASE, executor=client, **kw)
        assert len(client.scheduler_info()["workers"]) == 2
    _same(remote, local)


# ----------------------------------------------------------------------------- CLI and plots
CONFIG = """
[scenario]
duration = 1.0
dt = 2e-4

[sweep]
chunk_size = 4
samples = 3
seed = 2

[sweep.grid]
"actuator_fault.magnitude" = {start = 0.0, stop = 5.0, num = 6}
actuator_fault.onset = [0.3, 0.6]

[sweep.random]
"plant.B" = {uniform = [0.0, 0.04]}

[sweep.plot]
map = {x = "actuator_fault.onset", y = "actuator_fault.magnitude", file = "map.png"}
histogram = {magnitude = "actuator_fault.magnitude", file = "hist.png"}
"""


def _cli(tmp_path, text, *args):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(text)
    return subprocess.run(
        [sys.executable, "-m", "gpiftc.cli", "sweep", str(cfg), "--out", str(tmp_path / "out"), "--no-progress", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_cli_sweep_and_plots(tmp_path):
    p = _cli(tmp_path, CONFIG)
    assert p.returncode == 0, p.stderr
    assert '"runs": 36' in p.stdout
    for f in ("results.npz", "results.csv", "map.png", "hist.png", "manifest.json"):
        assert (tmp_path / "out" / f).stat().st_size > 0
    res = load(str(tmp_path / "out" / "results.csv"))
    assert len(res) == 36 and "plant.B" in res.columns


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("chunk_size = 4", "chunk_sise = 4", "[sweep] unknown key 'chunk_sise'"),
        ("actuator_fault.onset =", "actuator_fault.onsett =", "unknown sweep parameter 'actuator_fault.onsett'"),
        ("uniform = [0.0, 0.04]", "uniformm = [0.0, 0.04]", "random 'plant.B': unknown key 'uniformm'"),
        ("num = 6", "num = 0", "grid 'actuator_fault.magnitude': num must be an integer >= 1"),
        ("duration = 1.0", "duraton = 1.0", "unknown key 'duraton'"),
    ],
)
def test_cli_config_typos_name_the_key(tmp_path, old, new, message):
    assert old in CONFIG
    p = _cli(tmp_path, CONFIG.replace(old, new))
    assert p.returncode == 2
    assert message in p.stderr and "Traceback" not in p.stderr


def test_plot_functions_write_pngs(tmp_path):
    a = sweep(
        BASE,
        grid={"actuator_fault.magnitude": [0.0, 2.0, 4.0, 6.0], "actuator_fault.onset": [0.3, 0.6]},
        random={"plant.Fc": Uniform(0.0, 0.03)},
        samples=2,
        progress=False,
    )
    plot_tolerance_map(a, path=str(tmp_path / "map.png"))
    plot_tolerated_histogram(a, path=str(tmp_path / "hist.png"), by=["sample"])
    assert (tmp_path / "map.png").stat().st_size > 0 and (tmp_path / "hist.png").stat().st_size > 0
    with pytest.raises(ValueError, match="no column 'plant.X'"):
        plot_tolerance_map(a, x="plant.X")


def test_tolerance_limits_per_draw_match_the_serial_search():
    from gpiftc.search import tolerance_limit
    from gpiftc.sweep import tolerance_limit_per_point

    base = BASE.replace(duration=1.5, actuator_fault=ActuatorFault(onset=0.5))
    r = tolerance_limit_per_point(
        base, random={"plant.B": Uniform(0.0, 0.05)}, samples=3, seed=4, high=8.0, tol=1e-2, as_frame=False
    )
    assert len(r) == 3 and set(r["limited_by"]) <= {"error", "torque", "divergence"}
    sc = apply_point(base, {"plant.B": r["plant.B"][0]})
    serial = tolerance_limit(sc, "actuator", tol=1e-2, onset=0.5)
    assert abs(r["tolerated"][0] - serial.magnitude) <= 2e-2
    assert r["tolerated"][0] < r["first_failing"][0] <= r["tolerated"][0] + 1e-2
    with pytest.raises(ValueError, match="empty range"):
        tolerance_limit_per_point(base, low=2.0, high=1.0)

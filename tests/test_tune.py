"""gpiftc.tune: the gain search against a fault and noise (docs/tuning.md)."""

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gpiftc
from cli_run import assert_one_line_error, run_cli
from gpiftc import ActuatorFault, Ftc, ObserverDesign, Scenario, SearchSpace
from gpiftc.tuning import CONSTRAINTS, InfeasibleError

SHORT = Scenario(actuator_fault=ActuatorFault(3.4, onset=1.5), duration=3.0, noise_std=1e-5)
SMALL = SearchSpace(bandwidth=(20.0, 100.0, 400.0), order=(2, 3), paper=(10.0,), zeta=(10.0,), omega_n=(60.0, 300.0))


def _post_fault_peak(scenario):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = gpiftc.simulate(scenario.replace(decimation=1))
    after = r.t >= scenario.actuator_fault.onset
    return math.degrees(np.abs(r.tracking_error[after]).max())


@pytest.fixture(scope="module")
def paper_case():
    sc = Scenario(actuator_fault=ActuatorFault(3.4, onset=10.0), noise_std=1e-5)
    return sc, gpiftc.tune(sc, progress=False)


def test_on_the_papers_pendulum_the_tuned_gains_cut_the_peak_error_tenfold(paper_case):
    sc, r = paper_case
    paper_peak = _post_fault_peak(sc)  # the paper's gains: 0.33 deg
    assert 0.32 < paper_peak < 0.34
    assert r.feasible and r.best is not None
    assert r.faulty.tolerant and r.fault_free.tolerant
    assert not r.faulty.false_alarm and r.fault_free.first_alarm_time is None
    assert r.peak_error_deg <= paper_peak / 10
    assert r.peak_error_deg == pytest.approx(_post_fault_peak(sc.replace(ftc=r.best)), rel=1e-12)
    assert r.alarm_latency is not None and r.alarm_latency > 0
    assert r.tolerance is not None and r.tolerance.magnitude >= 3.4
    assert r.counts["pruned"] == r.pruned > 0 and r.simulated + r.pruned == len(r.candidates)
    assert r.wall_time > 0  # reported; measured by examples/tuning.py, never asserted against a budget


def test_pruned_candidates_are_never_simulated_and_each_row_says_what_it_breaks(paper_case):
    _, r = paper_case
    t = r.candidates
    pruned = t["pruned"]
    assert np.all(np.isnan(t["max_error_deg"][pruned])) and np.all(t["violated"][pruned] == "stability")
    assert np.all(t["decay_rate"][pruned] < 0.1)
    assert np.all(t["decay_rate"][~pruned] >= 0.1)
    assert np.all(t["feasible"] == (t["violated"] == ""))
    assert int(t["feasible"].sum()) == r.n_feasible
    assert set(r.violations) == set(CONSTRAINTS) and r.violations["stability"] == r.pruned
    best = t[t["feasible"]]["objective"].min()
    assert r.objective_value == best
    df = r.to_pandas()
    assert len(df) == len(t) and "peak_error_deg" in df.columns


def test_a_noise_that_breaks_the_nominal_loops_torque_limit_is_infeasible_and_says_why():
    noisy = SHORT.replace(noise_std=2e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nominal = gpiftc.simulate(noisy.replace(ftc=None, actuator_fault=None), record=False).summary
    assert not nominal.torque_ok  # even the nominal loop alone breaks 4.48 N m
    r = gpiftc.tune(noisy, space=SMALL, progress=False)
    assert not r.feasible and r.best is None and r.faulty is None
    assert r.binding == "definition1" and "torque" in r.binding_detail
    with pytest.raises(InfeasibleError, match="definition1"):
        r.raise_if_infeasible()


def test_the_result_is_the_same_for_one_and_two_threads():
    runs = [gpiftc.tune(SHORT, space=SMALL, noise_levels=(1e-5, 1e-4), threads=k, progress=False) for k in (1, 2)]
    a, b = (r.as_dict() for r in runs)
    a.pop("wall_time"), b.pop("wall_time")
    assert a == b
    ta, tb = runs[0].candidates, runs[1].candidates
    for name in ta.dtype.names:
        if ta[name].dtype.kind == "f":
            np.testing.assert_array_equal(ta[name], tb[name])
        else:
            assert (ta[name] == tb[name]).all(), name


def test_the_tradeoff_curve_and_its_plot(tmp_path):
    r = gpiftc.tune(SHORT, space=SMALL, noise_levels=(1e-6, 1e-5, 1e-3), progress=False)
    assert [p.noise_std for p in r.tradeoff] == [1e-6, 1e-5, 1e-3]
    at_own = r.tradeoff[1]  # the scenario's own noise: the same search
    assert at_own.best == r.best and at_own.peak_error_deg == r.peak_error_deg
    assert at_own.fixed_peak_error_deg == r.peak_error_deg and at_own.fixed_feasible
    for p in r.tradeoff:
        assert (p.best is None) == (p.binding is not None)
    r.plot(str(tmp_path / "tradeoff.png"))
    assert (tmp_path / "tradeoff.png").stat().st_size > 0


def test_the_objectives_pick_the_best_feasible_candidate():
    by = {o: gpiftc.tune(SHORT, objective=o, space=SMALL, progress=False) for o in ("detection", "tolerance")}
    t = by["detection"].candidates
    assert by["detection"].alarm_latency == pytest.approx(np.nanmin(t["alarm_latency"][t["feasible"]]), abs=1e-12)
    t = by["tolerance"].candidates
    best = np.nanmax(t["tolerated"][t["feasible"]])
    assert -by["tolerance"].objective_value == best
    assert by["tolerance"].tolerance.magnitude == pytest.approx(best, abs=2e-2)


def test_a_torque_noise_limit_is_a_constraint():
    free = gpiftc.tune(SHORT, space=SMALL, progress=False)
    limit = 0.5 * free.torque_noise_rms
    r = gpiftc.tune(SHORT, space=SMALL, max_torque_noise_rms=limit, progress=False)
    assert r.best is None or r.torque_noise_rms <= limit
    assert r.violations["torque_noise"] > 0


# ----------------------------------------------------------------------------- bad input
@settings(max_examples=30, deadline=None)
@given(st.one_of(st.floats(max_value=0.0), st.just(math.nan), st.just(math.inf), st.just(-math.inf)))
def test_a_non_positive_or_non_finite_noise_level_is_refused(sigma):
    with pytest.raises(ValueError, match=r"noise_levels\[1\]"):
        gpiftc.tune(SHORT, space=SMALL, noise_levels=(1e-5, sigma), progress=False)


@pytest.mark.parametrize("name", ["zeta", "omega_n", "detection", "threshold", "prefilter"])
def test_an_empty_axis_is_refused_by_name(name):
    with pytest.raises(ValueError, match=f"space.{name} is empty"):
        SearchSpace(**{name: ()})


def test_an_empty_observer_set_is_refused():
    with pytest.raises(ValueError, match="no observer design"):
        SearchSpace(bandwidth=(), paper=())
    with pytest.raises(ValueError, match="space.order is empty"):
        SearchSpace(order=())


@settings(max_examples=40, deadline=None)
@given(
    st.sampled_from(["bandwidth", "paper", "zeta", "omega_n", "threshold"]),
    st.one_of(st.floats(max_value=0.0), st.just(math.nan), st.just(math.inf), st.text(max_size=3), st.none()),
)
def test_a_bad_candidate_is_refused_by_its_field(name, value):
    if value is None and name == "threshold":
        return  # None: the scenario's threshold
    with pytest.raises(ValueError, match=rf"space\.{name}\[0\]"):
        SearchSpace(**{name: (value,)})


@pytest.mark.parametrize("objective", ["peak_error", "tolerance", "detection"])
def test_an_objective_without_a_fault_is_refused(objective):
    with pytest.raises(ValueError, match=rf"objective = '{objective}' needs a fault.*has none"):
        gpiftc.tune(Scenario(duration=3.0), objective=objective, space=SMALL, progress=False)


def test_other_bad_arguments_are_refused_by_name():
    for kw, needle in (
        ({"objective": "fastest"}, "objective must be one of"),
        ({"space": {"zeta": (1.0,)}}, "space must be"),
        ({"stability_margin": 0.0}, "stability_margin"),
        ({"max_torque_noise_rms": -1.0}, "max_torque_noise_rms"),
        ({"threads": -1}, "threads"),
        ({"objective": "tolerance", "family": "wind"}, "fault family"),
    ):
        with pytest.raises(ValueError, match=needle):
            gpiftc.tune(SHORT, progress=False, **kw)
    with pytest.raises(ValueError, match="scenario must be"):
        gpiftc.tune("pendulum")


# ----------------------------------------------------------------------------- the command line
CONFIG = """
[scenario]
duration = 3.0
noise_std = 1e-5
actuator_fault = { magnitude = 3.4, onset = 1.5 }

[tune]
noise_levels = [1e-5, 1e-4]

[tune.space]
bandwidth = [20.0, 100.0]
order = [3]
paper = [10.0]
zeta = [10.0]
omega_n = [60.0]
threshold = ["default", 2.0]
observers = [{ roots = [-50, -50, -60, -60, -70] }]
"""


def test_the_command_line_writes_the_result_the_table_and_the_plot(tmp_path):
    cfg = tmp_path / "tune.toml"
    cfg.write_text(CONFIG)
    out, table, fig = tmp_path / "r.json", tmp_path / "r.csv", tmp_path / "r.png"
    p = run_cli("tune", cfg, "--json", out, "--csv", table, "--plot", fig, "--threads", 2, "--no-progress")
    assert p.returncode == 0, p.stderr
    report = json.loads(out.read_text())
    assert report == json.loads(p.stdout)
    assert report["feasible"] and report["counts"]["candidates"] == 8
    assert [q["noise_std"] for q in report["tradeoff"]] == [1e-5, 1e-4]
    assert len(table.read_text().splitlines()) == 9 and fig.stat().st_size > 0
    space = SearchSpace(
        bandwidth=(20.0, 100.0),
        order=(3,),
        paper=(10.0,),
        zeta=(10.0,),
        omega_n=(60.0,),
        threshold=(None, 2.0),
        observers=(ObserverDesign.from_roots([-50, -50, -60, -60, -70]),),
    )
    r = gpiftc.tune(SHORT, space=space, progress=False)
    assert report["peak_error_deg"] == r.peak_error_deg and report["best"]["observer"]["lambdas"] == [
        list(r.best.observer.lambdas[0])
    ]


def test_the_command_line_says_so_when_nothing_is_feasible(tmp_path):
    cfg = tmp_path / "tune.toml"
    cfg.write_text(CONFIG.replace("noise_std = 1e-5", "noise_std = 2e-2").replace("noise_levels = [1e-5, 1e-4]", ""))
    p = run_cli("tune", cfg, "--no-progress")
    assert p.returncode == 1 and "definition1" in p.stderr and json.loads(p.stdout)["feasible"] is False


@pytest.mark.parametrize(
    "args, edit, needles",
    [
        (["--noise", "0"], None, ["--noise", "0.0"]),
        (["--noise", "nan"], None, ["--noise"]),
        (["--objective", "fastest"], None, ["objective", "fastest"]),
        ([], ("zeta = [10.0]", "zeta = []"), ["space.zeta is empty"]),
        ([], ("zeta = [10.0]", "zeta = [10.0]\nspeed = 1"), ["[tune.space] unknown key 'speed'"]),
        ([], ("[tune]", "[tune]\nobjectiv = 'detection'"), ["[tune] unknown key 'objectiv'"]),
        ([], ("actuator_fault = { magnitude = 3.4, onset = 1.5 }", ""), ["needs a fault"]),
        (["--plot", "x.png"], ("noise_levels = [1e-5, 1e-4]", ""), ["--plot", "noise levels"]),
    ],
)
def test_the_command_line_refuses_bad_input_in_one_line(tmp_path, args, edit, needles):
    cfg = tmp_path / "tune.toml"
    cfg.write_text(CONFIG if edit is None else CONFIG.replace(*edit))
    p = run_cli("tune", cfg, "--no-progress", *args, cwd=tmp_path)
    assert_one_line_error(p, *needles)


def test_a_plain_scenario_file_is_tuned_with_the_default_space(tmp_path):
    from gpiftc.cli_config import tune_config

    sc, kw = tune_config({"duration": 3.0, "actuator_fault": {"onset": 1.5}})
    assert kw == {} and sc == Scenario(duration=3.0, actuator_fault=ActuatorFault(onset=1.5))
    assert isinstance(Ftc(), Ftc)


def test_a_store_resumes_the_search_without_running_the_finished_batches(tmp_path, monkeypatch):
    store = tmp_path / "store"
    first = gpiftc.tune(SHORT, space=SMALL, store=str(store), progress=False)
    files = sorted(p.name for p in store.iterdir())
    assert len(files) == 2  # one batch of faulty runs, one of fault-free runs

    def no_batches(*args, **kwargs):
        raise AssertionError("a stored batch ran again")

    monkeypatch.setattr(gpiftc.tuning, "simulate_batch", no_batches)
    again = gpiftc.tune(SHORT, space=SMALL, store=str(store), progress=False)
    a, b = first.as_dict(), again.as_dict()
    a.pop("wall_time"), b.pop("wall_time")
    assert a == b and sorted(p.name for p in store.iterdir()) == files

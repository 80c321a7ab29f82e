"""gpiftc export-firmware: the C header of a Scenario's controller (python/gpiftc/firmware.py).

The header's numbers are the scenario's and the kernel's (read back from the header text), its
observer matrices are the ZOH of the design (against scipy's expm), it is valid C99 for every
plant and scalar, the committed examples/firmware_mcu/gains.h is what f1.toml exports today, and
what the C API cannot run is refused by name."""

from __future__ import annotations

import ast
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from gpiftc import ActuatorFault, Ftc, GpiController, ObserverDesign, PdPlus, PlanarArm, Scenario
from gpiftc.cli import main as cli
from gpiftc.firmware import MAX_ORDER, config_values, controller_type, export_header

ROOT = Path(__file__).resolve().parents[1]
F1 = ROOT / "examples" / "firmware_mcu" / "f1.toml"
INCLUDE = ROOT / "cpp" / "include"


def fields(header: str) -> dict:
    """The `.name = value` initializers of the header, as Python values (INFINITY -> inf)."""
    body = header[header.index("= {\n") + 4 : header.index("\n};")]
    body = re.sub(r"/\*.*?\*/", "", body)
    out = {}
    for m in re.finditer(r"\.(\w+) = (\{[^=]*\}|[^,\n]+)", body):
        text = m.group(2).strip().rstrip(",").replace("{", "[").replace("}", "]").replace("INFINITY", "1e999")
        out[m.group(1)] = text if text.startswith("GPIFTC_") else ast.literal_eval(text)
    return out


def zoh(lambdas, dt):
    """Φ, Γ_u, Γ_y of the observer of eq. (4) by scipy's expm of the augmented matrix."""
    m = len(lambdas)
    a = np.diag(np.ones(m - 1), 1)
    a[:, 0] -= lambdas
    aug = np.zeros((m + 2, m + 2))
    aug[:m, :m] = a
    aug[1, m] = 1.0
    aug[:m, m + 1] = lambdas
    e = expm(aug * dt)
    return e[:m, :m], e[:m, m], e[:m, m + 1]


def f1_scenario() -> Scenario:
    import tomllib

    return Scenario.from_dict(tomllib.loads(F1.read_text()))


def test_committed_header_is_what_f1_exports():
    committed = (F1.parent / "gains.h").read_text()
    assert export_header(f1_scenario(), source="f1.toml") == committed, (
        "regenerate: cd examples/firmware_mcu && gpiftc export-firmware f1.toml --out gains.h"
    )


def test_header_holds_the_scenarios_constants_and_the_zoh_matrices():
    sc = Scenario(
        actuator_fault=ActuatorFault(3.4),
        nominal=PdPlus(kp=80.0, kv=40.0),
        tau_max=3.0,
        ftc=Ftc(zeta=8.0, omega_n=50.0, threshold=0.5),
        dt=2e-4,
    )
    f = fields(export_header(sc))
    assert f["model"] == sc.design_model.values() and f["model"][6:] == [0.0, 0.0]  # the plant without friction
    assert (f["kp"], f["kv"], f["zeta"], f["omega_n"], f["threshold"], f["tau_max"]) == (
        [80.0],
        [40.0],
        [8.0],
        [50.0],
        [0.5],
        [3.0],
    )
    assert f["dt"] == f["matrices_dt"] == 2e-4 and f["order"] == 3 and f["ftc_enabled"] == 1
    assert (f["integrator"], f["injection"], f["observer_input"], f["discretization"]) == (
        "GPIFTC_RK4",
        "GPIFTC_INJECT_REFERENCE",
        "GPIFTC_OBSERVER_FTC_OUTPUT",
        "GPIFTC_ZOH",
    )
    lam = list(sc.ftc.observer.lambdas[0])
    assert f["lambdas"] == [lam]
    phi, gu, gy = zoh(np.array(lam), sc.dt)
    m = len(lam)
    got_phi = np.array(f["phi"][0])
    assert got_phi.shape == (MAX_ORDER + 2, MAX_ORDER + 2)
    for got, want in ((got_phi[:m, :m], phi), (np.array(f["gamma_u"][0])[:m], gu), (np.array(f["gamma_y"][0])[:m], gy)):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * np.abs(want).max())
    assert 0.99 < f["spectral_radius"] < 1.0


def test_lower_order_is_padded_and_prefilter_exported():
    sc = Scenario(
        ftc=Ftc(observer=ObserverDesign.bandwidth(30.0, order=1), prefilter_order=2, prefilter_cutoff=200.0), dt=1e-4
    )
    f = fields(export_header(sc, scalar="double"))
    assert f["order"] == 1
    assert f["lambdas"][0][3:] == [0.0, 0.0]
    phi = np.array(f["phi"][0])
    assert not phi[3:, :].any() and not phi[:, 3:].any()
    # the 2nd-order prefilter ω²/(s² + 2ζω s + ω²) by ZOH
    w, z = 200.0, sc.ftc.prefilter_damping
    e = expm(np.array([[0, 1, 0], [-w * w, -2 * z * w, w * w], [0, 0, 0]]) * sc.dt)
    np.testing.assert_allclose(f["prefilter_phi"], e[:2, :2], rtol=1e-12)
    np.testing.assert_allclose(f["prefilter_gamma"], e[:2, 2], rtol=1e-12)


def test_arm_header_has_two_joints_and_infinite_saturation():
    sc = Scenario(plant=PlanarArm(), tau_max=math.inf)
    text = export_header(sc, scalar="double", name="arm_gains")
    f = fields(text)
    assert controller_type(sc, "double") == "gpiftc_arm_f64"
    assert "static const gpiftc_arm_f64_config arm_gains = {" in text
    assert f["tau_max"] == [math.inf, math.inf] and len(f["kp"]) == 2 and len(f["phi"]) == 2
    assert len(f["model"]) == 12


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
@pytest.mark.parametrize(
    "plant,scalar", [("pendulum", "float"), ("pendulum", "double"), ("planar_arm", "float"), ("planar_arm", "double")]
)
def test_header_is_valid_c99(tmp_path, plant, scalar):
    sc = Scenario(plant=PlanarArm()) if plant == "planar_arm" else Scenario()
    (tmp_path / "gains.h").write_text(export_header(sc, scalar=scalar))
    ctype = controller_type(sc, scalar)
    (tmp_path / "use.c").write_text(
        f'#include "gains.h"\nint main(void) {{ static {ctype} c; '
        f"return {ctype}_init_discrete(&c, &gpiftc_config); }}\n"
    )
    r = subprocess.run(
        [
            "cc",
            "-std=c99",
            "-pedantic",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
            "-I",
            str(INCLUDE),
            str(tmp_path / "use.c"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr


def test_refused_scenarios_name_the_field():
    with pytest.raises(ValueError, match=r"nominal.*'pd_plus'.*'gpi'"):
        config_values(Scenario(nominal=GpiController()))
    with pytest.raises(ValueError, match=r"ftc.observer.*p = 3.*p = 4"):
        export_header(Scenario(ftc=Ftc(observer=ObserverDesign.bandwidth(20.0, order=4))))
    with pytest.raises(ValueError, match=r"name must be a C identifier, got 'int'"):
        export_header(Scenario(), name="int")
    with pytest.raises(ValueError, match=r"name must be a C identifier, got '2x'"):
        export_header(Scenario(), name="2x")
    with pytest.raises(ValueError, match=r"scalar must be 'float' or 'double', got 'half'"):
        export_header(Scenario(), scalar="half")
    with pytest.raises(ValueError, match=r"scenario must be a gpiftc.Scenario"):
        config_values({"dt": 1e-4})


def test_ftc_off_is_exported_as_disabled():
    f = fields(export_header(Scenario(ftc=None)))
    assert f["ftc_enabled"] == 0 and f["order"] == 3  # the default design, unused until engaged


def test_cli_writes_the_header(tmp_path, capsys):
    out = tmp_path / "gains.h"
    assert cli(["export-firmware", str(F1), "--out", str(out)]) == 0
    assert "gpiftc_pendulum_f32_config gpiftc_config" in capsys.readouterr().out
    assert fields(out.read_text())["tau_max"] == [4.48]
    assert cli(["export-firmware", str(tmp_path / "missing.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing.toml" in err[0]
    bad = tmp_path / "gpi.toml"
    bad.write_text('[nominal]\nkind = "gpi"\n')
    assert cli(["export-firmware", str(bad), "--out", str(out)]) == 2
    assert "nominal.kind must be 'pd_plus'" in capsys.readouterr().err

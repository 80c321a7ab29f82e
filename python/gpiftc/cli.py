"""The `gpiftc` command line: reproduce, simulate, tolerance, sweep, export-firmware."""
from __future__ import annotations

import argparse
import json
import sys


def _load_toml(path: str) -> dict:
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        raise SystemExit("error: reading TOML needs Python >= 3.11")
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise ValueError(f"cannot read {path!r}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: invalid TOML: {e}") from None


def _load_scenario(path: str):
    from .config import Scenario

    return Scenario.from_dict(_load_toml(path))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="gpiftc", description="Cascade GPI fault-tolerant control (gpiftc)")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="the paper's Tables 1-3 and Figs. 8-13")
    rep.add_argument("--out", default="reproduction", help="output directory (default: ./reproduction)")
    rep.add_argument("--tol", type=float, default=1e-3, help="tolerance-search resolution (default 1e-3)")
    rep.add_argument("--no-figures", action="store_true", help="tables only")
    rep.add_argument("--quiet", action="store_true")
    sen = sub.add_parser("sensitivity", help="how the tables move with each assumption (docs/reproduction.md)")
    sen.add_argument("--out", default="sensitivity", help="output directory (default: ./sensitivity)")
    sen.add_argument("--tol", type=float, default=1e-2, help="tolerance-search resolution (default 1e-2)")
    sim = sub.add_parser("simulate", help="run one scenario from a TOML file and print its summary")
    sim.add_argument("config", help="scenario TOML file (keys as gpiftc.Scenario.from_dict)")
    sim.add_argument("--plot", help="write the result's figure to this PNG")
    tol = sub.add_parser("tolerance", help="largest tolerated fault magnitude for a scenario")
    tol.add_argument("config", nargs="?", help="scenario TOML file (default: the paper's scenario)")
    tol.add_argument("--family", default="actuator", help="actuator | mass | sensor_bias | parameter:NAME")
    tol.add_argument("--control", help="Cn GPI | Cn PD+ | FTC(Cn PD+) | FTC(Cn GPI) (overrides the file)")
    tol.add_argument("--tol", type=float, default=1e-3)
    tol.add_argument("--error-limit", type=float, help="max |q - q_d| [deg] (default 2)")
    tol.add_argument("--torque-limit", type=float, help="max |tau| [N m] (default 4.48)")
    swp = sub.add_parser("sweep", help="grid / Monte Carlo sweep from a TOML file (docs/sweeps.md)")
    swp.add_argument("config", help="sweep TOML file: [scenario] (as simulate) and [sweep] (grid, random, ...)")
    swp.add_argument("--out", help="output directory (default: [sweep] out, else ./sweep); rerun to resume")
    swp.add_argument("--threads", type=int, help="C++ threads per chunk (default: all cores in-process)")
    swp.add_argument("--chunk-size", type=int, help="runs per chunk (default: [sweep] chunk_size)")
    swp.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786) to spread chunks over")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")
    swp.add_argument("--overwrite", action="store_true", help="discard a different sweep's chunks in the output directory")
    exp = sub.add_parser("export-firmware", help="a C header with every constant of a scenario's controller (C API)")
    exp.add_argument("config", help="scenario TOML file (keys as gpiftc.Scenario.from_dict)")
    exp.add_argument("--out", required=True, help="header to write, e.g. gains.h")
    exp.add_argument("--scalar", default="float", choices=("float", "double"), help="the target's scalar (default float)")
    exp.add_argument("--name", default="gpiftc_config", help="name of the config constant (default gpiftc_config)")
    args = parser.parse_args(argv)
    try:
        return _run(args)
    except KeyboardInterrupt:
        print(f"gpiftc {args.command}: interrupted; rerun the same command to resume", file=sys.stderr)
        return 130
    except (ValueError, OSError) as e:
        print(f"gpiftc {args.command}: error: {e}", file=sys.stderr)
        return 2


def _run(args) -> int:
    import dataclasses

    from .config import Limits, Scenario
    from .simulate import simulate

    if args.command == "reproduce":
        from .reproduce import reproduce

        if not args.tol > 0:
            raise ValueError(f"--tol must be positive, got {args.tol}")
        reproduce(args.out, tol=args.tol, figures=not args.no_figures, quiet=args.quiet)
        return 0
    if args.command == "sensitivity":
        from .sensitivity import run

        if not args.tol > 0:
            raise ValueError(f"--tol must be positive, got {args.tol}")
        run(args.out, tol=args.tol)
        return 0
    if args.command == "simulate":
        result = simulate(_load_scenario(args.config))
        print(json.dumps(dataclasses.asdict(result.summary), indent=2))
        if args.plot:
            result.plot(args.plot)
        return 0
    if args.command == "tolerance":
        from .reproduce import control_scenario
        from .search import tolerance_limit

        sc = _load_scenario(args.config) if args.config else Scenario()
        if args.control:
            sc = control_scenario(sc, args.control)
        if args.error_limit is not None or args.torque_limit is not None:
            sc = sc.replace(limits=Limits(error_deg=args.error_limit if args.error_limit is not None else sc.limits.error_deg,
                                          torque=args.torque_limit if args.torque_limit is not None else sc.limits.torque))
        r = tolerance_limit(sc, args.family, tol=args.tol)
        out = r.as_dict()
        out["at_limit"] = dataclasses.asdict(r.at_limit)
        print(json.dumps(out, indent=2))
        return 0
    if args.command == "export-firmware":
        return _export_firmware(args)
    if args.command == "sweep":
        from .sweep import run_config

        data = _load_toml(args.config)
        client = None
        if args.scheduler:
            try:
                from distributed import Client
            except ImportError:
                raise ValueError("--scheduler needs dask[distributed] (pip install 'gpiftc[sweep]')") from None
            client = Client(args.scheduler)
        try:
            report = run_config(data, where=args.config, out=args.out, threads=args.threads, executor=client,
                                progress=not args.no_progress, chunk_size=args.chunk_size, overwrite=args.overwrite)
        finally:
            if client is not None:
                client.close()
        print(json.dumps(report, indent=2))
        return 0
    return 2


def _export_firmware(args) -> int:
    from .firmware import controller_type, write_header

    sc = _load_scenario(args.config)
    path = write_header(sc, args.out, scalar=args.scalar, name=args.name, source=args.config)
    print(f"wrote {path}: {controller_type(sc, args.scalar)}_config {args.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

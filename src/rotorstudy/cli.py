"""Command line: ``rotorstudy modal|campbell|calibrate|reconstruct|table3|run|orbit|branch|plot``."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


#: seconds between progress lines when the output is a file or a pipe
PROGRESS_EVERY_S = 10.0


def _modal_rows(modes, n: int) -> list:
    """The first ``n`` modes as rows, a frequency repeated by the next mode (an x/y pair at
    standstill) listed once: ROSS's quantities (``wn = |lambda|``, ``wd = Im lambda``,
    ``zeta = -Re lambda / |lambda|``, log decrement) in Hz, and the whirl."""
    rows, last = [], None
    for f, fd, z, ld, w in zip(modes.frequency_hz, modes.damped_hz, modes.damping_ratio, modes.log_dec, modes.whirl):
        if last is not None and abs(f - last) <= 1e-7 * max(abs(f), 1.0):
            continue
        if len(rows) >= n:
            break
        last = f
        rows.append(dict(mode=len(rows) + 1, natural_hz=float(f), damped_hz=float(fd), damping_ratio=float(z),
                         log_dec=float(ld), whirl=w))
    return rows


def _sfd_statement(engine, with_sfds: bool, damped: bool) -> str:
    if not engine.sfds:
        return "no squeeze-film dampers"
    names = ", ".join(s.name for s in engine.sfds)
    if not damped:
        return f"undamped: the squeeze-film dampers ({names}) left out with the rest of the damping"
    if not with_sfds:
        return f"squeeze-film dampers ({names}) left out (--no-sfd)"
    return (f"squeeze-film dampers ({names}) linearised about the centred ring: pi-film damping "
            "(pi/2) mu R L^3 / C^3, no stiffness")


def _cmd_modal(args) -> int:
    from .engine import assemble, load_engine, modal_analysis, spool_speeds
    from .engine.kinematics import reference_spool

    engine = load_engine(args.engine)
    asm = assemble(engine, bearings_linear=True)
    damped, with_sfds = not args.undamped, not args.no_sfd
    modes = modal_analysis(asm, spool_speeds(engine, args.speed, args.ratio), damped=damped, sfds=with_sfds)
    rows = _modal_rows(modes, args.n)
    model = (f"linear model at {reference_spool(engine)} {args.speed:g} rpm, bearings as linear springs; "
             + _sfd_statement(engine, with_sfds, damped))
    if args.json:
        print(json.dumps(dict(engine=engine.name, model=model, units=dict(natural_hz="Hz", damped_hz="Hz",
                                                                          damping_ratio="1", log_dec="1"),
                              modes=[{k: (round(v, 9) if isinstance(v, float) else v) for k, v in r.items()}
                                     for r in rows])))
        return 0
    print(f"# {engine.name}: {model}")
    print(f"{'mode':>4} {'f_n (Hz)':>12} {'f_d (Hz)':>12} {'zeta':>9} {'log dec':>9}  whirl")
    for r in rows:
        print(f"{r['mode']:>4} {r['natural_hz']:12.3f} {r['damped_hz']:12.3f} {r['damping_ratio']:9.5f} "
              f"{r['log_dec']:9.5f}  {r['whirl']}")
    return 0


def _cmd_campbell(args) -> int:
    from .engine import load_engine
    from .linear import plot_campbell

    output = args.output or f"{Path(args.engine).stem}_campbell.png"
    check_output(output, [args.engine])
    crit = plot_campbell(args.engine, output, rpm_max=args.max_rpm, n=args.points, n_modes=args.n,
                         speed_ratio=args.ratio, sfds=not args.no_sfd)
    print(f"wrote {output}")
    print(f"# {_sfd_statement(load_engine(args.engine), not args.no_sfd, True)}; critical speeds: crossings of "
          "each spool's 1x line with a mode its unbalance drives")
    print(f"{'spool':>8} {'mode':>4} {'ref. rpm':>11} {'spool rpm':>10} {'Hz':>8} {'zeta':>8}  whirl")
    for c in crit:
        print(f"{c['spool']:>8} {c['mode']:>4} {c['rpm']:11.0f} {c['spool_rpm']:10.0f} {c['frequency_hz']:8.2f} "
              f"{c['damping_ratio']:8.4f}  {c['whirl']}")
    return 0


def _cmd_calibrate(args) -> int:
    from .calibration import calibrate, write_factors

    res = calibrate(args.engine, start="one" if args.from_one else "file")
    for k, v in res.factors.items():
        print(f"{k:>20} = {v:.6g}")
    errors = res.errors_percent
    for f, t, e in zip(res.frequencies_hz, res.targets_hz, errors):
        print(f"  {f:10.3f} Hz   target {t:10.3f} Hz   error {e:+.3f} %")
    for c, t, e in zip(res.critical_rpm, res.critical_targets, errors[len(res.targets_hz):]):
        print(f"  node {t.node:>3} first critical {c:8.0f} rpm of {t.spool}   target {t.spool_rpm:8.0f}   error {e:+.2f} %")
    short = [m for m in res.margins if m.margin < 0]
    for m in short:
        print(f"  not buildable: {m.message()}")
    if args.write:
        write_factors(args.engine, res.factors)
        print(f"wrote the factors into {args.engine}")
    return 0 if not short else 1


def _cmd_ensemble_member(args) -> int:
    """``reconstruct --member NAME --write``: a member of the ensemble file as its engine file."""
    from .ensemble import EnsembleFile, write_member_engine

    ens = EnsembleFile.from_file(args.ensemble)
    if not args.write:
        raise CommandLineError("--member: give --write to write the member's engine file (-o, default "
                               "results/ensemble/<member>/engine.yaml)")
    out = args.output if args.output != DEFAULT_SEARCH_RECORD else f"results/ensemble/{args.member}/engine.yaml"
    check_output(out, [args.ensemble, args.search], ".yaml")
    path = write_member_engine(ens, args.member, out)
    m = ens.member(args.member)
    print(f"wrote member {m.name} (design {m.design}) of {args.ensemble} into {path}")
    return 0


def _cmd_choose_members(args, res, ds) -> None:
    """``reconstruct --analyse RECORD --choose N``: the ensemble file of N members of the record."""
    from .ensemble import EnsembleFile, choose_members, ensemble_text

    base = EnsembleFile.from_file(args.ensemble, members_needed=False)  # its damping ranges, tolerance and selection seed
    members, spread = choose_members(res, args.choose, base.selection_seed, base.tolerance, base.damping)
    text = ensemble_text(members, spread, base.damping, base.search_file, args.analyse,
                         int(ds.attrs.get("seed", res.space.options.seed)), base.tolerance, base.selection_seed,
                         base.source)
    Path(args.ensemble).write_text(text)
    print(f"chose {len(members)} of {spread['candidates']} buildable designs within {100 * base.tolerance:g} % of "
          f"Table 3 (discrepancy {spread['members_discrepancy']:.4g} against {spread['best_scoring_discrepancy']:.4g} "
          f"for the best-scoring); wrote {args.ensemble}")


def _cmd_morris_members(args) -> int:
    """``reconstruct --morris R -o FILE.yaml``: the points of a Morris design as an ensemble file."""
    import tempfile

    from .ensemble import EnsembleFile, ensemble_text, morris_members
    from .sensitivity import MorrisOptions

    if not str(args.output).endswith(".yaml") or args.output == DEFAULT_SEARCH_RECORD:
        raise CommandLineError("--morris: give -o FILE.yaml, the ensemble file of the design's points")
    check_output(args.output, [args.ensemble, args.search], ".yaml")
    base = EnsembleFile.from_file(args.ensemble)  # its members span the screened ranges
    try:
        opts = MorrisOptions(trajectories=args.morris, levels=args.levels, seed=base.selection_seed)
    except ValueError as exc:
        raise CommandLineError(f"--morris/--levels: {exc}") from exc
    with tempfile.TemporaryDirectory() as work:
        members, factors, x, failures = morris_members(base, opts, work, progress=lambda m: print(f"  {m}", flush=True))
    morris = dict(trajectories=opts.trajectories, levels=opts.levels, seed=opts.seed,
                  bounds={f.name: (f.lower, f.upper) for f in factors})
    Path(args.output).write_text(ensemble_text(members, {"points": len(members)}, base.damping, base.search_file, "",
                                               -1, base.tolerance, base.selection_seed,
                                               f"a Morris design of {len(factors)} factors over the range "
                                               f"{args.ensemble}'s members span, {opts.trajectories} trajectories "
                                               f"({len(members)} engines), each refit to Table 3",
                                               morris))
    print(f"wrote {len(members)} points of a Morris design over {len(factors)} factors into {args.output}")
    for f in failures:
        print(f"  not usable: {f}")
    return 1 if failures else 0


def _cmd_reconstruct(args) -> int:
    import dataclasses

    from . import __version__
    from .io import code_revision, write_csv, write_netcdf
    from .plots import save, search_figure
    from .reconstruction import (SearchResult, SearchSpace, critical_mode_record, search, search_dataset,
                                 within_table3, write_design)

    space = SearchSpace.from_file(args.search)
    changes = {k: v for k, v in (("generations", args.generations), ("seed", args.seed),
                                 ("workers", args.workers), ("frequencies", args.frequencies)) if v is not None}
    if changes:
        try:
            space = dataclasses.replace(space, options=dataclasses.replace(space.options, **changes))
        except ValueError as exc:
            raise CommandLineError(f"{args.search}: {exc}") from exc
    if args.member:
        return _cmd_ensemble_member(args)
    if args.morris is not None:
        return _cmd_morris_members(args)
    if args.choose is not None and not args.analyse:
        raise CommandLineError("--choose: give --analyse RECORD (the members come from a search's record)")
    if args.analyse:
        from .io import read_dataset

        ds = read_dataset(args.analyse)
        res = SearchResult.from_dataset(ds, space)
        print(f"rotorstudy reconstruct: the record {args.analyse} ({len(res.designs)} designs), analysed again",
              flush=True)
        if args.choose is not None:
            _cmd_choose_members(args, res, ds)
            return 0
    else:
        check_output(args.output, [args.search, space.engine_path])
        o = space.options
        print(f"rotorstudy reconstruct: {len(space.parameters)} parameters of {space.engine_path}, "
              f"{o.generations} generations of {max(5, o.population * len(space.parameters))} designs, "
              f"seed {o.seed}, {o.workers} worker(s)", flush=True)
        last = [0.0]

        def progress(msg):
            if time.perf_counter() - last[0] >= PROGRESS_EVERY_S:
                last[0] = time.perf_counter()
                print(f"  {msg}", flush=True)

        res = search(space, progress)
        ds = search_dataset(res, {"rotorstudy_version": __version__, "code_revision": code_revision()})
        write_netcdf(ds, args.output)
    meet_t3 = within_table3(res)
    modes = critical_mode_record(res, meet_t3[:args.modes])
    out = Path(args.analyse or args.output)
    if modes:
        write_csv(out.with_name(out.stem + "_critical_modes.csv"), modes, list(modes[0]), [
            f"the mode each critical speed is, for the {len(modes) // len(res.critical_targets_rpm)} best-scoring "
            f"of the {len(meet_t3)} buildable designs within Table 3's tolerance ({args.search});",
            "mount_strain_share: the strain share of the springs to ground in the mode that contributes most to the",
            "node's response to its spool's unbalance at the critical speed (rotorstudy.reconstruction.critical_mode_record)"])
    save(search_figure(ds, modes), out.with_suffix(".png"))
    best = res.best
    print(f"{len(res.designs)} designs in {res.seconds:.0f} s; {sum(d.meets for d in res.designs)} meet every "
          f"target; best score {best.score:.4g}; wrote {out}")
    for k, v in best.factors.items():
        print(f"{k:>20} = {v:.4g}")
    for e in res.errors_percent(best):
        print(f"  error {e:+.2f} %")
    if best.short_mm > 0:
        print(f"  not buildable: {best.short_mm:.3f} mm short")
    if args.write:
        write_design(space.engine_path, space, best.factors)
        print(f"wrote the best design into {space.engine_path}")
    return 0 if best.meets else 1


def _cmd_table3(args) -> int:
    from .linear import plot_mode_shapes, write_table3

    check_output(args.output, [args.engine], ".csv")
    rows = write_table3(args.engine, args.output)
    for r in rows:
        print(r)
    if args.figure:
        plot_mode_shapes(args.engine, args.figure)
    return 0


#: where ``rotorstudy reconstruct`` writes its record unless told
DEFAULT_SEARCH_RECORD = "results/reconstruction/search.nc"


def positive_float(text: str) -> float:
    value = float(text)
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r}; allowed: a finite number > 0")
    return value


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}; allowed: a whole number >= 1")
    return value


class CommandLineError(ValueError):
    """A command-line argument that cannot be used (an output that must not be written, a
    speed range out of bounds)."""


def check_output(path, inputs=(), suffix=None) -> Path:
    """Refuse, before any work, an output that is a folder, would overwrite an input, has
    the wrong suffix or lies where nothing can be written."""
    import os

    out = Path(path)
    if out.is_dir():
        raise CommandLineError(f"-o {path}: is a folder; allowed: a file path")
    if suffix and out.suffix != suffix:
        raise CommandLineError(f"-o {path}: allowed: a file name ending in {suffix}")
    for given in inputs:
        if Path(given).exists() and out.exists() and out.resolve() == Path(given).resolve():
            raise CommandLineError(f"-o {path}: is the input file {given}; allowed: a new path")
    parent = out.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise CommandLineError(f"-o {path}: cannot write into {parent}; allowed: a path in a writable folder")
    return out


def _cmd_run(args) -> int:
    print(f"rotorstudy run {args.case} at {args.speed:g} rpm: loading the solver...", flush=True)
    from .io import write_netcdf
    from .solver import load_case
    from .study.sweep import operating_point

    check_output(args.output, [args.case], ".nc")
    case = load_case(args.case)
    from . import kernels_compiled

    if not kernels_compiled():
        print("compiling the integrator and force kernels for this version (once; about a minute)...", flush=True)
    tol = float(case.integration.settle_tolerance)

    tty = sys.stdout.isatty()
    last = [time.monotonic()]

    def bar(transient, cap, orbit, stats):
        if orbit == orbit:
            text = (f"transient {transient:5.0f}/{cap:.0f} revolutions, residuals {orbit:.2g} / {stats:.2g} "
                    f"(settled when both stay below {tol:g})")
        else:  # the minimum transient, before any test
            text = f"transient {transient:5.0f}/{cap:.0f} revolutions (integration.min_transient_revolutions; no test yet)"
        if tty:
            done = int(30 * min(transient / cap, 1.0)) if cap > 0 else 30
            print(f"\r  [{'#' * done}{'.' * (30 - done)}] {text}", end="", flush=True)
        elif time.monotonic() - last[0] >= PROGRESS_EVERY_S:  # a file or a pipe: a line now and then
            last[0] = time.monotonic()
            print(f"  {text}", flush=True)

    print(f"case {case.name!r} at {args.speed:g} rpm: static equilibrium, then integrating until the motion has a "
          f"verdict (at most {float(case.integration.max_transient_revolutions):g} revolutions)", flush=True)
    ds, system, record = operating_point(case, args.speed, progress=bar)
    if sys.stdout.isatty():
        print()
    write_netcdf(ds, args.output)
    st = record.settling
    print(f"{system.describe()}: {st.describe()} after {st.transient_revolutions:g} revolutions of transient "
          f"(decay time {st.decay_time:.3g} s, residuals {st.residual:.2g} / {st.statistics_residual:.2g} of the "
          f"peak-to-peak); recorded {len(record.t) * system.dt:.3g} s; {system.time_step_note()}")
    print(f"wrote {args.output}")
    return 0


def _cmd_orbit(args) -> int:
    import numpy as np

    from .solver import CaseError, build_system, load_case, run_operating_point
    from .orbits import ShootingOptions, floquet_multipliers, periodic_orbit, stability
    from .solver.engine_orbits import EngineOrbits, engine_scale, forcing_period_steps
    from .solver.lyapunov import largest_lyapunov_exponent

    case = load_case(args.case)
    system = build_system(case, args.speed)
    record, state = run_operating_point(system)
    print(f"{system.describe()}: time integration {record.settling.describe()} after "
          f"{record.settling.transient_revolutions:g} revolutions")
    try:
        steps = forcing_period_steps(system)
    except ValueError as exc:
        raise CaseError(str(exc)) from exc
    orbits = EngineOrbits(case, state.angles, built=[system])

    def flow(x):
        return orbits.flow(x, args.speed)

    def tangent(x, V):
        return orbits.tangent(x, V, args.speed)

    x0 = np.concatenate([state.q, state.v])
    scale = engine_scale(system, x0)
    options = ShootingOptions(tol=args.tol, multipliers=args.k, stall_updates=3)
    orbit = periodic_orbit(flow, x0, scale, options, tangent)
    rec = system.assembly.dofs.indices(record.dofs)
    ptp = float(np.ptp(record.q, axis=0).max())
    print(f"shooting over the forcing period ({steps} steps): {'converged' if orbit.converged else 'NOT converged'}, "
          f"residual {orbit.residual:.2g} after {orbit.newton_iterations} Newton updates, "
          f"{orbit.flow_evaluations} integrations and {orbit.tangent_products} tangent products; orbit - "
          f"integration at the recorded nodes: {np.abs(orbit.x[rec] - x0[rec]).max() / ptp:.2g} of the peak-to-peak")
    if not orbit.converged:
        lyap = largest_lyapunov_exponent(system, state.copy(), revolutions=orbits.lyapunov_revolutions,
                                         windows=orbits.lyapunov_windows, newton_tol=orbits.newton_tol)
        print(f"largest Lyapunov exponent of the settled state: {lyap.exponent:.3g} +- {lyap.standard_error:.2g} 1/s at "
              f"{system.steps_per_revolution} steps per revolution: "
              + ("positive, chaotic: no periodic orbit attracts" if lyap.positive(orbits.lyapunov_sigmas)
                 else f"not positive beyond {orbits.lyapunov_sigmas:g} errors"))
        return 1
    mu = floquet_multipliers(flow, orbit.x, scale, options, tangent)
    print(f"Floquet multipliers (largest {args.k}): " + ", ".join(f"{m:.4g}" for m in mu))
    print(f"|mu|max = {np.abs(mu).max():.4g}: {stability(mu)}")
    return 0


def _cmd_branch(args) -> int:
    import numpy as np

    from .io import write_netcdf
    from .solver.case import load_case
    from .study.branches import periodic_branch, write_bifurcation_table, write_orbit_state_table
    from .yamlio import load_yaml

    check_output(args.output, [args.case], ".nc")
    case = load_case(args.case)
    doc = load_yaml(case.source_text)  # the case as read; its engine path, resolved, next
    doc["engine"] = case.engine_path
    n = int(round((args.rpm_stop - args.rpm_start) / args.rpm_step)) + 1
    if not 1 <= n <= 2000:
        raise CommandLineError(f"--rpm-start/--rpm-stop/--rpm-step: {n} speeds; allowed: 1 to 2000")
    rpms = args.rpm_start + args.rpm_step * np.arange(n)
    ds, rows = periodic_branch(doc, rpms, case.name, locate_tol=args.locate_tol)
    write_netcdf(ds, args.output)
    table = Path(args.output).with_name(Path(args.output).stem + "_bifurcations.csv")
    write_bifurcation_table(table, rows, ds, case.name, args.locate_tol)
    states = Path(args.output).with_name(Path(args.output).stem + "_states.csv")
    write_orbit_state_table(states, ds, None, case.name)
    for r in rows:
        print(f"{r['type']} at {r['rpm']:.0f} rpm (between {r['rpm_low']:.0f} and {r['rpm_high']:.0f}; "
              f"|mu|max {r['largest_multiplier_low']:.3f} -> {r['largest_multiplier_high']:.3f})")
    print(f"{int(ds['converged'].sum())} of {n} orbits converged; wrote {args.output}, {table} and {states}")
    return 0


def _cmd_plot(args) -> int:
    from .io import read_dataset
    from .plots import operating_point_figure, save

    ds = read_dataset(args.result)
    out_dir = Path(args.output or Path(args.result).with_suffix(""))
    nodes = args.nodes or [int(n) for n in ds["node"].values]
    for node in nodes:
        path = out_dir / f"node{node}.png"
        save(operating_point_figure(ds, node), path)
        print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    from .io import code_revision

    p = argparse.ArgumentParser(prog="rotorstudy", description=__doc__)
    p.add_argument("--version", action="version", version=f"rotorstudy {__version__} ({code_revision()})")
    sub = p.add_subparsers(dest="command", required=True)

    m = sub.add_parser("modal", help="natural frequencies of the linear model at a speed")
    m.add_argument("engine", help="engine YAML file (format: config/README.md)")
    m.add_argument("--speed", type=float, default=0.0, help="reference spool (speed ratio 1) speed, rpm")
    m.add_argument("--ratio", type=positive_float, default=None, help="speed ratio omega1/omega2 (default: engine file)")
    m.add_argument("--json", action="store_true",
                   help="print the modes as JSON: natural and damped frequency (Hz), damping ratio, log decrement, "
                        "whirl, lowest first")
    m.add_argument("--undamped", action="store_true", help="leave out the damping matrix (and the SFDs)")
    m.add_argument("--no-sfd", action="store_true",
                   help="leave out the squeeze-film dampers (default: linearised about the centred ring)")
    m.add_argument("-n", type=positive_int, default=10,
                   help="how many modes (distinct frequencies; at standstill an x/y pair is one), in both outputs")
    m.set_defaults(func=_cmd_modal)

    c = sub.add_parser("campbell", help="Campbell diagram and critical speeds")
    c.add_argument("engine", help="engine YAML file (format: config/README.md)")
    c.add_argument("-o", "--output", default=None,
                   help="PNG file of the diagram (default: <engine file's stem>_campbell.png here)")
    c.add_argument("--max-rpm", type=positive_float, default=None,
                   help="top of the speed axis (reference spool), rpm (default: where the slowest spool's 1x line "
                        "reaches 1.25 times the highest mode drawn)")
    c.add_argument("--points", type=positive_int, default=61, help="speeds computed from 0 to --max-rpm")
    c.add_argument("-n", type=positive_int, default=8, help="how many modes to follow (frequency order at each speed)")
    c.add_argument("--no-sfd", action="store_true",
                   help="leave out the squeeze-film dampers (default: linearised about the centred ring)")
    c.add_argument("--ratio", type=positive_float, default=None, help="speed ratio omega1/omega2 (default: engine file)")
    c.set_defaults(func=_cmd_campbell)

    k = sub.add_parser("calibrate", help="fit the engine file's calibration factors to its target frequencies")
    k.add_argument("engine", help="engine YAML file (format: config/README.md)")
    k.add_argument("--write", action="store_true", help="write the fitted factors into the engine file")
    k.add_argument("--from-one", action="store_true", help="start from factors of 1 (the bare reconstruction)")
    k.set_defaults(func=_cmd_calibrate)

    rc = sub.add_parser("reconstruct", help="search the values the paper leaves out against its linear results")
    rc.add_argument("search", help="search YAML file (format: config/README.md, 'Reconstruction search')")
    rc.add_argument("-o", "--output", default=DEFAULT_SEARCH_RECORD,
                    help="netCDF file of every evaluated design (with --member: the member's engine file)")
    rc.add_argument("--generations", type=int, default=None, help="generations (default: the search file's)")
    rc.add_argument("--seed", type=int, default=None, help="seed (default: the search file's)")
    rc.add_argument("--workers", type=int, default=None, help="processes (default: the search file's)")
    rc.add_argument("--frequencies", choices=["target", "constraint"], default=None,
                    help="Table 3 as targets in the score, or as a constraint (default: the search file's)")
    rc.add_argument("--analyse", default=None, metavar="RECORD",
                    help="no new search: analyse this record of an earlier one again (its modes, its figure)")
    rc.add_argument("--modes", type=int, default=200,
                    help="how many of the best designs within Table 3's tolerance get their critical modes analysed")
    rc.add_argument("--write", action="store_true",
                    help="write the best design's values into the engine file (with --member: the member's "
                         "engine file, -o)")
    rc.add_argument("--member", default=None, help="no search: a member of the ensemble file (with --write)")
    rc.add_argument("--ensemble", default="config/ensemble.yaml",
                    help="the ensemble file: its members, damping ranges and tolerance (config/README.md)")
    rc.add_argument("--morris", type=positive_int, default=None, metavar="R",
                    help="no search: a Morris design of R trajectories over the search's factors and the damping "
                         "ranges, each point refit to Table 3, written as an ensemble file (-o FILE.yaml)")
    rc.add_argument("--levels", type=positive_int, default=4, help="with --morris: grid levels per factor (even)")
    rc.add_argument("--choose", type=positive_int, default=None, metavar="N",
                    help="with --analyse: choose N members of the record for spread and write the ensemble file")
    rc.set_defaults(func=_cmd_reconstruct)

    t = sub.add_parser("table3", help="the paper's Table 3 from the linear model")
    t.add_argument("engine", help="engine YAML file (format: config/README.md)")
    t.add_argument("-o", "--output", default="results/tables/table3.csv", help="CSV file of the table")
    t.add_argument("--figure", default=None, help="also draw the first three mode shapes (Fig. 7) here")
    t.set_defaults(func=_cmd_table3)

    r = sub.add_parser("run", help="integrate one operating point of a case")
    r.add_argument("case", help="case YAML file (an engine, supports, rub, unbalance, integration; format: config/README.md)")
    r.add_argument("--speed", type=float, required=True, help="reference spool (speed ratio 1) speed, rpm")
    r.add_argument("-o", "--output", required=True, help="netCDF result file")
    r.set_defaults(func=_cmd_run)

    pl = sub.add_parser("plot", help="time trace, orbit, Poincare section and spectrum of a run")
    o = sub.add_parser("orbit", help="the periodic orbit through a settled state by shooting, and its Floquet "
                                     "multipliers")
    o.add_argument("case", help="case YAML file (an engine, supports, rub, unbalance, integration; format: config/README.md)")
    o.add_argument("--speed", type=float, required=True, help="reference spool (speed ratio 1) speed, rpm")
    o.add_argument("--tol", type=float, default=1e-8, help="residual |Phi_T(x) - x| / scale to stop at")
    o.add_argument("-k", type=int, default=6, help="how many multipliers")
    o.set_defaults(func=_cmd_orbit)
    br = sub.add_parser("branch", help="periodic orbits along speed by shooting, their stability and bifurcations")
    br.add_argument("case", help="case YAML file (an engine, supports, rub, unbalance, integration; format: config/README.md)")
    br.add_argument("--rpm-start", type=float, required=True, help="first speed (reference spool), rpm")
    br.add_argument("--rpm-stop", type=float, required=True, help="last speed, rpm (on the grid)")
    br.add_argument("--rpm-step", type=float, required=True, help="speed step of the grid, rpm")
    br.add_argument("--locate-tol", type=float, default=10.0, help="rpm to which a bifurcation is located")
    br.add_argument("-o", "--output", required=True, help="netCDF file; the bifurcations go beside it as CSV")
    br.set_defaults(func=_cmd_branch)
    pl.add_argument("result", help="netCDF result of rotorstudy run")
    pl.add_argument("-o", "--output", default=None, help="folder for the PNGs (default: beside the result)")
    pl.add_argument("--nodes", type=int, nargs="*", help="nodes to draw (default: every recorded node)")
    pl.set_defaults(func=_cmd_plot)
    return p


def main(argv=None) -> int:
    from .engine.model import EngineError
    from .forces import ForceInputError
    from .solver import CaseError, SimulationError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (EngineError, CaseError, SimulationError, ForceInputError, CommandLineError) as exc:
        print(f"rotorstudy: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file that cannot be read or written, named by the system's message
        print(f"rotorstudy: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

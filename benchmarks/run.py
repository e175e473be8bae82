"""Speed of rotorstudy on this machine: prints a table and writes results/benchmarks/benchmark.json.

    python benchmarks/run.py            # steps, forces, one chunk, solve_ivp baseline, memory (~5 min;
                                        # the Radau reference of the baseline alone ~2 min)
    python benchmarks/run.py --scaling  # also -j1 against -j2 on a reduced study (~2 min more)

All numbers are medians of repeated measurements taken side by side in this run.
"""
from __future__ import annotations

import argparse
import json
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # before numpy is imported
    os.environ.setdefault(_var, "1")
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from rotorstudy import __version__  # noqa: E402
from rotorstudy.forces.links import link_forces, link_forces_at, link_phases  # noqa: E402
from rotorstudy.solver import advance, build_system, case_from_dict, set_time_step, start_state  # noqa: E402
from rotorstudy.solver.state import State  # noqa: E402

ENGINE = str(ROOT / "config" / "engine.yaml")
GROUP2 = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
BASE = dict(engine=ENGINE, speed_ratio=1.5, supports=dict(sfds=["sfd2", "sfd3", "sfd4", "sfd6"]),
            unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14])


def median_time(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), times


#: the cut-off of the reduced model the benchmark times beside the full one, Hz (config/config.yaml)
REDUCTION = {"max_frequency": 10000.0}


def step_cost(rpm, rub, n_steps=5000, linear=False, reduction=None):
    supports = dict(variant="linear", sfds=[], springs=GROUP2) if linear else dict(BASE["supports"], springs=GROUP2)
    doc = dict(BASE, rub=dict(enabled=rub), supports=supports)
    if reduction:
        doc["reduction"] = reduction
    case = case_from_dict(doc)
    s = build_system(case, rpm)
    st = start_state(s)
    advance(s, st, 2000)  # past the start transient and the compilation
    runs = []
    med, _ = median_time(lambda: runs.append(advance(s, st, n_steps)))
    return 1e6 * med / n_steps, s, runs[-1].work


def force_cost(system, n=200000):
    """Microseconds per evaluation of all link forces at a new time (phases and forces),
    and per evaluation at a fixed time (forces only: a Newton iteration inside a step)."""
    from numba import njit

    L = system.links

    @njit(cache=False)
    def at_new_times(n, r, rd, kinds, params, omegas, angle0, dirs, phase, g, km, dm):
        acc = 0.0
        for k in range(n):
            acc += link_forces_at(r, rd, k * 1e-6, kinds, params, omegas, angle0, dirs, phase, g, km, dm)
        return acc

    @njit(cache=False)
    def at_one_time(n, r, rd, kinds, params, omegas, angle0, dirs, phase, g, km, dm):
        acc = 0.0
        link_phases(1e-3, kinds, params, omegas, angle0, phase)
        for k in range(n):
            r[0] += 1e-12 * (k % 2 - 0.5)
            acc += link_forces(r, rd, phase, kinds, params, omegas, dirs, g, km, dm)
        return acc

    st = start_state(system)
    advance(system, st, 500)
    r = system.B.T @ st.q
    rd = system.B.T @ st.v
    g = np.zeros(2 * L.n)
    km = np.zeros((L.n, 2, 2))
    dm = np.zeros((L.n, 2, 2))
    phase = np.zeros((L.n, 2))
    out = {}
    for label, fn in (("new_time", at_new_times), ("same_time", at_one_time)):
        args = (r, rd, L.kinds, L.params, system.omegas, st.angles, L.dirs, phase, g, km, dm)
        fn(10, *args)
        med, _ = median_time(lambda: fn(n, *args))
        out[label] = 1e6 * med / n
    return out


def chunk_cost(repeat=3, reduction=None):
    """Median wall time of one sweep chunk, its speeds, and the integrator steps it takes."""
    from rotorstudy.study.sweep import sweep_chunk

    doc = dict(BASE, supports=dict(BASE["supports"], springs=GROUP2), rub=dict(enabled=True), reduction=reduction)
    rpms = list(6300.0 + 150.0 * np.arange(16) + 150.0 * 16 * 4)  # the fifth chunk of a sweep
    first_max_transient = 1200.0
    out = {}

    def run():
        out["ds"] = sweep_chunk(doc, rpms, first_max_transient, "benchmark")

    med, _ = median_time(run, repeat)
    return med, rpms, int(out["ds"]["steps"].values.sum())


#: how the shooting benchmark takes its monodromy products: directional differences of the flow;
#: the exact tangent carried along a fresh run of the flow each time (engine_flow_jvp); the exact
#: tangent replayed along the flow already run from the same point (EngineOrbits.tangent)
SHOOTING_METHODS = ("differences", "tangent carried", "tangent replayed")

#: the shooting benchmark's cases: Fig 14a's (linear supports + rub, 20100 rpm, the full model at
#: 256 steps per revolution) and Fig 10a's (nonlinear supports, norub_g1_c1um of the paper's
#: config, 9000 rpm, the reduced model at the orbit study's 4096 steps per revolution, where the
#: differences are not to be trusted: the contacts make the map rough at their scale)
SHOOTING_CASES = {"linear supports + rub, 20100 rpm": dict(rpm=20100.0, study=None, methods=SHOOTING_METHODS, repeat=3),
                  "Fig 10a, nonlinear supports, 9000 rpm, 4096 steps/rev": dict(
                      rpm=9000.0, study="norub_g1_c1um", steps=4096, methods=("differences", "tangent replayed"), repeat=3)}


def _study_case(study, steps):
    """The case of ``study`` in the paper's config at ``steps`` per revolution (the step it asks)."""
    from rotorstudy.study.config import all_studies, case_dict
    from rotorstudy.yamlio import load_yaml

    cfg = load_yaml((ROOT / "config" / "config.yaml").read_bytes())
    doc = case_dict(cfg, all_studies(cfg)[study], ROOT)
    doc.setdefault("integration", {})["steps_per_revolution"] = int(steps)
    doc["integration"]["max_time_step"] = 1.0
    return case_from_dict(doc, study)


def shooting_cost(rpm=20100.0, study=None, steps=None, methods=SHOOTING_METHODS, repeat=3):
    """One periodic orbit by shooting and its six largest Floquet multipliers from the settled
    state of a time integration (:meth:`EngineOrbits.settled`), on the engine with linear
    supports and the rub (``study`` None) or on ``study`` of the paper's config at ``steps`` per
    revolution: median wall times, the integrations over one forcing period (flows) and the
    exact tangent's products each takes, with the monodromy products by each of ``methods``
    (:data:`SHOOTING_METHODS`), side by side."""
    from rotorstudy.orbits import ShootingOptions, floquet_multipliers, periodic_orbit
    from rotorstudy.solver.engine_orbits import EngineOrbits, engine_flow, engine_flow_jvp, engine_scale

    if study is None:
        case = case_from_dict(dict(BASE, supports=dict(variant="linear", springs=GROUP2),
                                   rub=dict(enabled=True, k_c=1e9)))
    else:
        case = _study_case(study, steps)
    s = build_system(case, rpm)
    state, verdict, _ = EngineOrbits(case, np.zeros(2), built=[s]).settled(rpm)
    flow, n_steps = engine_flow(s, state.angles)
    orbits = EngineOrbits(case, state.angles, built=[s])
    kinds = {"differences": (flow, None, "differences"), "tangent carried": (flow, engine_flow_jvp(s, state.angles), "tangent"),
             "tangent replayed": (lambda x: orbits.flow(x, rpm), lambda x, V: orbits.tangent(x, V, rpm), "tangent")}
    x0 = np.concatenate([state.q, state.v])
    scale = engine_scale(s, x0)
    res = dict(rpm=rpm, study=study, start=verdict, state_size=2 * s.n, steps_per_flow=n_steps, methods=list(methods))
    for how in methods:
        fl, tangent, monodromy = kinds[how]
        opts = ShootingOptions(tol=1e-8, multipliers=6, monodromy=monodromy)
        out = {}

        def solve():
            out["orbit"] = periodic_orbit(fl, x0, scale, opts, tangent)

        def multipliers():
            out["mu"] = floquet_multipliers(fl, out["orbit"].x, scale, opts, tangent)

        t_orbit, _ = median_time(solve, repeat)
        t_mu, _ = median_time(multipliers, repeat)
        calls = {"flows": 0, "products": 0}

        def counted(x):
            calls["flows"] += 1
            return fl(x)

        def counted_tangent(x, V):
            calls["products"] += 1
            return tangent(x, V)

        floquet_multipliers(counted, out["orbit"].x, scale, opts, counted_tangent if tangent else None)
        res[how] = dict(orbit_wall_s=t_orbit, orbit_flow_evaluations=out["orbit"].flow_evaluations,
                        orbit_tangent_products=out["orbit"].tangent_products,
                        orbit_newton=out["orbit"].newton_iterations, orbit_residual=out["orbit"].residual,
                        multipliers_wall_s=t_mu, multipliers_flow_evaluations=calls["flows"],
                        multipliers_tangent_products=calls["products"],
                        largest_multiplier=float(np.abs(out["mu"][0])))
    return res


def solve_ivp_baseline(rpm=10800.0, revolutions=2.0, settle_revolutions=40, samples_per_revolution=64):
    """RK45 (rtol 1e-6) on the same equations against our integrator, both against a fine reference.

    The window starts on the attractor (after ``settle_revolutions`` of our
    integrator) from the same ``(q, v)`` for every method; the error is the
    largest deviation from the reference at ``samples_per_revolution`` instants
    per revolution over nodes 5 and 14 (x, y), relative to the reference's
    peak-to-peak over the window. Our integrator runs at 256 (the study's
    setting) to 65536 steps per revolution, to find what it costs at RK45's
    accuracy: its error falls as dt^2 to ~1e-6 at 16384 steps/rev; beyond that
    round-off takes over, growing as dt^-2 (the acceleration update
    ``a = (q1 - q_hat) / (beta dt^2)`` cancels: ~5e-7 at 65536, ~7e-6 at 262144
    steps/rev measured against each other). RK45 also runs at rtol 1e-3: its
    step is set by the stiff contact modes (stability), not by the tolerance,
    so it costs the same.
    """
    from scipy.integrate import solve_ivp

    case = case_from_dict(dict(BASE, rub=dict(enabled=False)))
    s = build_system(case, rpm)
    st = start_state(s)
    advance(s, st, settle_revolutions * s.steps_per_revolution)
    a = s.assembly
    n = s.n
    Minv = np.linalg.inv(a.M)

    t0 = st.t
    angles0 = st.angles.copy()

    def rhs(t, y):
        q, v = y[:n], y[n:]
        ang = angles0 + s.omegas * (t - t0)
        g, *_ = s.link_state(q, v, ang)
        return np.concatenate([v, Minv @ (s.external_force(ang) + s.B @ g - s.Ct @ v - a.K @ q)])

    period = 60.0 / rpm
    n_samples = int(round(revolutions * samples_per_revolution))
    t_eval = t0 + period / samples_per_revolution * np.arange(1, n_samples + 1)
    y0 = np.concatenate([st.q, st.v])
    watch = [a.dofs.index(nd, d) for nd in (5, 14) for d in ("x", "y")]

    t_start = time.perf_counter()
    ref = solve_ivp(rhs, (t0, t_eval[-1]), y0, method="Radau", rtol=1e-10, atol=1e-15, t_eval=t_eval)
    t_ref = time.perf_counter() - t_start
    x_ref = ref.y[watch]
    scale = np.ptp(x_ref, axis=1).max()

    def error(x):
        return float(np.abs(x - x_ref).max() / scale)

    rk45 = {}
    for rtol in (1e-6, 1e-3):
        t_start = time.perf_counter()
        rk = solve_ivp(rhs, (t0, t_eval[-1]), y0, method="RK45", rtol=rtol, atol=rtol * 1e-6, t_eval=t_eval)
        rk45[f"{rtol:g}"] = dict(wall_s=time.perf_counter() - t_start, rhs_evaluations=int(rk.nfev),
                                 relative_error=error(rk.y[watch]))
    t_rk = rk45["1e-06"]["wall_s"]

    start = State(t0, st.q.copy(), st.v.copy(), s.acceleration(st.q, st.v, angles0), angles0.copy())
    ours = {}
    for steps in (256, 1024, 4096, 16384, 65536):
        set_time_step(s, steps)
        n_steps = int(round(revolutions * steps))
        every = steps // samples_per_revolution
        keys = [a.dofs.keys[i] for i in watch]

        def run():
            state = start.copy()
            rec_q, *_ = advance(s, state, n_steps, keys)
            return rec_q

        run()  # compiled already; warms the caches for this step
        t_run, _ = median_time(run, 3)
        ours[steps] = dict(wall_s=t_run, relative_error=error(run()[every - 1::every].T))
    t_ours = ours[256]["wall_s"]
    rk_error = rk45["1e-06"]["relative_error"]
    as_accurate = [k for k, v in ours.items() if v["relative_error"] <= rk_error]
    return dict(window_s=float(t_eval[-1] - t0), rpm=rpm,
                start=f"on the attractor after {settle_revolutions} revolutions",
                reference="scipy Radau rtol 1e-10 atol 1e-15", reference_wall_s=t_ref,
                rk45_wall_s=t_rk, rk45_rhs_evaluations=rk45["1e-06"]["rhs_evaluations"], rk45_relative_error=rk_error,
                rk45_by_rtol=rk45,
                rotorstudy_wall_s=t_ours, rotorstudy_steps_per_revolution=256, speedup=t_rk / t_ours,
                rotorstudy_relative_error=ours[256]["relative_error"],
                rotorstudy_by_steps={str(k): v for k, v in ours.items()},
                speedup_at_equal_accuracy=t_rk / ours[as_accurate[0]]["wall_s"] if as_accurate else None,
                rotorstudy_best_relative_error=min(v["relative_error"] for v in ours.values()))


def peak_memory_of_chunk():
    """Peak resident memory of a fresh process that runs one sweep chunk, MiB.

    Linux's ``VmHWM`` of the child (its own address space's high-water mark): its ``ru_maxrss``
    keeps the resident size the parent had when it forked, so after the solve_ivp baseline (about
    900 MiB here) it reported that instead of the chunk's 240 MiB. ``ru_maxrss`` where there is no
    ``/proc``."""
    code = (
        "import resource, sys; sys.path.insert(0, %r)\n"
        "from benchmarks.run import chunk_cost\n"
        "chunk_cost(repeat=1)\n"
        "try:\n"
        "    hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM:')][0].split()[1]\n"
        "except OSError:\n"
        "    hwm = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "print(hwm)\n" % str(ROOT)
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    return int(out.stdout.strip().splitlines()[-1]) / 1024.0  # MiB (both are in KiB on Linux)


def scaling():
    cfg = ROOT / "benchmarks" / "config_scaling.yaml"
    out = {}
    for j in (1, 2):
        work = ROOT / "results" / "benchmarks" / f"scaling_j{j}"
        subprocess.run(["rm", "-rf", str(work)], check=True)
        work.mkdir(parents=True)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), f"-j{j}", "--quiet",
                        "--configfile", str(cfg), "--directory", str(work)], check=True, capture_output=True)
        out[f"j{j}_s"] = time.perf_counter() - t0
    out["speedup_j2_over_j1"] = out["j1_s"] / out["j2_s"]
    return out


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), so that a time can be told apart from a machine."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scaling", action="store_true")
    ap.add_argument("-o", "--output", default=str(ROOT / "results" / "benchmarks" / "benchmark.json"))
    args = ap.parse_args()
    res = dict(rotorstudy_version=__version__, machine=platform.machine(), cpu_model=cpu_model(),
               cpus=os.cpu_count(), python=platform.python_version())
    steps = {}
    # each operating point timed on the full model and on the reduced one, side by side
    for label, rpm, rub, linear in [("low speed 6300 rpm", 6300.0, False, False),
                                    ("near 1st critical 8400 rpm", 8400.0, False, False),
                                    ("top speed 42300 rpm + rub", 42300.0, True, False),
                                    ("linear supports 20100 rpm + rub", 20100.0, True, True)]:
        for reduction in (None, REDUCTION):
            us, system, work = step_cost(rpm, rub, linear=linear, reduction=reduction)
            per_step = {k: v / work["steps"] for k, v in work.items() if k != "steps"}
            key = label if reduction is None else f"{label}, reduced {reduction['max_frequency']:g} Hz"
            steps[key] = dict(rpm=rpm, rub=rub, linear_supports=linear, reduction=reduction, us_per_step=us,
                              links=len(system.links.names), dofs=system.n, per_step=per_step,
                              # the work of one simulated second: independent of the machine
                              per_simulated_second=dict(steps=1.0 / system.dt,
                                                        **{k: v / system.dt for k, v in per_step.items()}))
            if not linear and reduction is None:
                forces_system = system
    res["integrator_step"] = steps
    res["force_evaluation_us"] = force_cost(forces_system)
    res["force_evaluation_links"] = "6 bearings x 18 elements, 4 SFDs, 1 rub x 20 blades"
    wall, rpms, chunk_steps = chunk_cost()
    res["sweep_chunk"] = dict(speeds=len(rpms), rpm_range=[rpms[0], rpms[-1]], wall_s=wall, steps=chunk_steps,
                              us_per_step_all_in=1e6 * wall / chunk_steps,
                              note="nonlinear supports Group2 + rub, each speed integrated until settled "
                                   "(rotorstudy.solver.steady_state), then 3 forcing periods recorded")
    wall_r, _, steps_r = chunk_cost(reduction=REDUCTION)
    res["sweep_chunk_reduced"] = dict(res["sweep_chunk"], wall_s=wall_r, steps=steps_r,
                                      us_per_step_all_in=1e6 * wall_r / steps_r, reduction=REDUCTION)
    res["shooting"] = {label: shooting_cost(**kw) for label, kw in SHOOTING_CASES.items()}
    res["solve_ivp_baseline"] = solve_ivp_baseline()
    res["peak_memory_chunk_mib"] = peak_memory_of_chunk()
    if args.scaling:
        res["scaling"] = scaling()

    print(f"rotorstudy {__version__} on {res['cpu_model']} ({res['machine']}, {res['cpus']} cores)")
    print(f"{'measurement':<44} {'value':>14}")
    for label, d in steps.items():
        ps = d["per_step"]
        print(f"{'us per step, ' + label:<60} {d['us_per_step']:>8.2f}   {d['dofs']:3d} DOFs; per step: "
              f"{ps['link_evaluations']:.2f} force evaluations, {ps['newton_updates']:.2f} Newton updates, "
              f"{ps['factorizations']:.2f} LU")
    fe = res["force_evaluation_us"]
    print(f"{'us per evaluation of all link forces, new t':<44} {fe['new_time']:>14.3f}")
    print(f"{'us per evaluation, same t (Newton iteration)':<44} {fe['same_time']:>14.3f}")
    print(f"{'s per sweep chunk (16 speeds, with rub)':<44} {wall:>14.2f}")
    print(f"{'  the same per step (set-up, analysis incl.)':<44} {1e6 * wall / chunk_steps:>14.2f}")
    print(f"{'s per sweep chunk, reduced model':<44} {wall_r:>14.2f}")
    print(f"{'  the same per step (set-up, analysis incl.)':<44} {1e6 * wall_r / steps_r:>14.2f}")
    for label, sh in res["shooting"].items():
        print(f"shooting, {label} ({sh['state_size']} states, {sh['steps_per_flow']} steps per flow):")
        for how in sh["methods"]:
            h = sh[how]
            print(f"{'  ' + how + ': orbit (s), flows+products':<44} {h['orbit_wall_s']:>14.3f} "
                  f"{h['orbit_flow_evaluations']:>4d}+{h['orbit_tangent_products']:<4d}")
            print(f"{'  ' + how + ': six multipliers (s), flows+products':<44} {h['multipliers_wall_s']:>14.3f} "
                  f"{h['multipliers_flow_evaluations']:>4d}+{h['multipliers_tangent_products']:<4d} "
                  f"(|mu|max {h['largest_multiplier']:.6f})")
    b = res["solve_ivp_baseline"]
    print(f"{'solve_ivp RK45 wall (s), 2 revs at 10800':<44} {b['rk45_wall_s']:>14.3f}")
    print(f"{'Radau reference wall (s), same window':<44} {b['reference_wall_s']:>14.3f}")
    print(f"{'rotorstudy wall (s), same window':<44} {b['rotorstudy_wall_s']:>14.4f}")
    print(f"{'speed-up over RK45':<44} {b['speedup']:>14.1f}")
    print(f"{'RK45 relative error vs Radau reference':<44} {b['rk45_relative_error']:>14.2e}")
    loose = b["rk45_by_rtol"]["0.001"]
    print(f"{'RK45 rtol 1e-3: wall (s), error':<44} {loose['wall_s']:>14.3f} {loose['relative_error']:>8.2e}")
    for steps, d in b["rotorstudy_by_steps"].items():
        label = f"rotorstudy {steps} steps/rev: error, speed-up"
        print(f"{label:<44} {d['relative_error']:>14.2e} {b['rk45_wall_s'] / d['wall_s']:>8.1f}")
    eq = b["speedup_at_equal_accuracy"]
    print(f"{'speed-up over RK45 at equal accuracy':<44} "
          + (f"{eq:>14.1f}" if eq else f"{'none':>14} (best rotorstudy error {b['rotorstudy_best_relative_error']:.1e})"))
    print(f"{'peak memory of one chunk job (MiB)':<44} {res['peak_memory_chunk_mib']:>14.1f}")
    if args.scaling:
        sc = res["scaling"]
        print(f"{'reduced study -j1 (s)':<44} {sc['j1_s']:>14.1f}")
        print(f"{'reduced study -j2 (s)':<44} {sc['j2_s']:>14.1f}")
        print(f"{'speed-up -j2 over -j1':<44} {sc['speedup_j2_over_j1']:>14.2f}")
    write_json(res, args.output)


def exported_checkout(ref: str, into: Path) -> Path:
    """A checkout to measure beside this one: ``ref`` itself if it is a folder, else the commit
    ``ref`` of this repository exported into ``into`` (``git archive``: its ``src``, ``benchmarks``
    and ``config``), so that ``make benchmark`` needs nothing but the repository's history."""
    if Path(ref).is_dir():
        return Path(ref).resolve()
    try:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", ref, "src", "benchmarks", "config"],
                                 capture_output=True, check=True).stdout
    except (subprocess.CalledProcessError, FileNotFoundError) as err:
        detail = getattr(err, "stderr", b"") or b""
        raise SystemExit(f"--against {ref}: neither a folder nor a commit of {ROOT} ({detail.decode().strip() or err})")
    into.mkdir(parents=True, exist_ok=True)
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into


def write_json(res: dict, path) -> None:
    """Write a benchmark's results (with the machine they were measured on) and say where."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

"""Where a step's time goes, phase by phase, on this machine.

    python benchmarks/step_phases.py [--rpm 8400] [--calls 200000] [--json out.json]

Each phase kernel of the generalized-alpha step is timed alone, on the arrays of a settled
operating point (nonlinear supports, no rub, the paper's Group 1), in a compiled loop of
``--calls`` calls, for the full and the reduced model; the per-step count of each phase
(force evaluations, Newton updates, factorizations) comes from a run of 5000 steps there, so
that the table's last column adds up to an estimate of the step, printed beside the measured
step: every phase a function of its own (the linear response, the link predictors, the Newton
predictor, the forces and each evaluation's residual, the Newton updates and matrices, the
update with ``P g``, and the predictor loop the step has inline, as the tangent's copy of it);
what is left is the Newton loop's own bookkeeping, the guard, the record and the loops'
overhead. Medians of 5 repeats, in microseconds.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]


def _timed(fn, *args, repeat=5):
    fn(*args)  # compile
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def phases(reduced: bool, rpm: float, calls: int) -> dict:
    from rotorstudy.forces.links import link_forces, link_phases
    from rotorstudy.solver import build_system, case_from_dict
    from rotorstudy.solver.linear_step import (_add_harmonic_response, _add_harmonic_loads, _block_solve,
                                               _fused_history, _history_product, link_predictors, update_state)
    from rotorstudy.solver.link_solve import _affine_product, _lu_solve, _newton_matrix, _residual_sum
    from rotorstudy.solver.state import start_state
    from rotorstudy.solver.stepping import advance, run_inputs

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from run import BASE  # the benchmark's case (nonlinear supports, Group 1)

    doc = dict(BASE)
    if reduced:
        doc["reduction"] = {"max_frequency": 10000.0}
    s = build_system(case_from_dict(doc), rpm)
    st = start_state(s)
    advance(s, st, 20000)
    run = advance(s, st, 5000)
    per_step = {k: v / 5000 for k, v in run.work.items()}
    t0 = time.perf_counter()
    advance(s, st, 20000)
    step_us = (time.perf_counter() - t0) / 20000 * 1e6
    sa = s.step_arrays
    L = s.links
    n, m2, nl = s.n, len(sa["dof_a"]), L.n
    q = st.q[sa["perm"]].copy()
    uw, uw_rows, out = np.ones((n, 2)) * 1e-6, np.ones((2, n)) * 1e-6, np.zeros(n)
    fused = sa["blk_hist"].shape[0] > 0

    @njit
    def loop_history(k, ptr, idx, val, uw, aq, f, out):
        for _ in range(k):
            _history_product(ptr, idx, val, uw, aq, 0.5, f, 1.0, out)

    @njit
    def loop_block(k, starts, blocks, rhs, out):
        for _ in range(k):
            _block_solve(starts, blocks, rhs, out)

    @njit
    def loop_fused(k, starts, blocks, uw_rows, q, qf, out):
        for _ in range(k):
            _fused_history(starts, blocks, uw_rows, q, 0.5, qf, out)

    @njit
    def loop_harmonic_fused(k, q_lin, exc_dofs, exc_cols, exc_amp, exc_omega, exc_phase, starts):
        for i in range(k):
            _add_harmonic_response(q_lin, 0.5, 1e-7 * i, 1.0, 1e-7 * i + 1e-5, exc_dofs, exc_cols, exc_amp, exc_omega,
                                   exc_phase, starts)

    @njit
    def loop_harmonic_sparse(k, rhs, exc_dofs, exc_amp, exc_omega, exc_phase):
        for i in range(k):
            _add_harmonic_loads(rhs, 0.5, 1e-7 * i, 1.0, 1e-7 * i + 1e-5, exc_dofs, exc_amp, exc_omega, exc_phase)

    @njit
    def loop_link_predictors(k, links, fused, q_lin, q_hat, v_hat, g_scaled, r_lin, r_hat, rd_hat):
        for _ in range(k):
            link_predictors(links, fused, q_lin, q_hat, v_hat, g_scaled, r_lin, r_hat, rd_hat)

    @njit
    def loop_affine(k, b, S, x, out):
        for _ in range(k):
            _affine_product(b, S, x, out)

    @njit
    def loop_residual(k, r, r_lin, S, g, res):
        for _ in range(k):
            _residual_sum(r, r_lin, S, g, res)

    @njit
    def loop_update(k, q, v, a, sc, fused, links, g, g_scaled, q_lin, q_hat, v_hat, aq, rhs):
        for _ in range(k):
            update_state(q, v, a, sc, fused, links, g, g_scaled, q_lin, q_hat, v_hat, aq, rhs)
            g_scaled[0] = 0.0  # the fused form accumulates g into it: keep it bounded

    @njit
    def loop_forces(k, r, rd, t, kinds, params, omegas, angle0, dirs, phase, g, km, dm):
        for i in range(k):
            link_phases(t + 1e-7 * i, kinds, params, omegas, angle0, phase)
            link_forces(r, rd, phase, kinds, params, omegas, dirs, g, km, dm)

    @njit
    def loop_lu_solve(k, jac, piv, b):
        for _ in range(k):
            _lu_solve(jac, piv, b)

    @njit
    def loop_newton_matrix(k, S, km, dm, cv, jac, piv, work):
        for _ in range(k):
            _newton_matrix(S, km, dm, cv, jac, piv, work)

    r = np.zeros(m2)
    rd = np.zeros(m2)
    for i in range(m2):
        a_, b_ = sa["dof_a"][i], sa["dof_b"][i]
        r[i] = (q[a_] if a_ >= 0 else 0.0) - (q[b_] if b_ >= 0 else 0.0)
    g, km, dm, phase = np.zeros(m2), np.zeros((nl, 2, 2)), np.zeros((nl, 2, 2)), np.zeros((nl, 2))
    angle0 = np.asarray(st.angles, float)
    jac, piv, work = np.zeros((m2, m2)), np.zeros(m2, np.int64), np.zeros(m2)
    link_forces(r, rd, phase, L.kinds, L.params, s.omegas, L.dirs, g, km, dm)
    _newton_matrix(sa["S"], km, dm, 1e3, jac, piv, work)
    rows = {}
    if fused:
        rows["fused history and A^-1 (dense blocks)"] = (_timed(loop_fused, calls, sa["blk_start"], sa["blk_hist"], uw_rows,
                                                                 q, sa["q_force"], out), 1.0)
    else:
        rows["history product (sparse, two columns)"] = (_timed(loop_history, calls, sa["h_ptr"], sa["h_idx"], sa["h_val"], uw,
                                                                out.copy(), sa["f_const"], out), 1.0)
        rows["A^-1 rhs by blocks"] = (_timed(loop_block, calls, sa["blk_start"], sa["blk_inv"], out.copy() + 1e-6, out), 1.0)
    linear, loads, links = run_inputs(s, st.angles)
    if fused:
        rows["unbalance response (two instants)"] = (
            _timed(loop_harmonic_fused, calls, out, loads.exc_dofs, loads.exc_cols, loads.exc_amp, loads.exc_omega,
                   loads.exc_phase, linear.blk_start), 1.0)
    else:
        rows["unbalance loads (two instants)"] = (
            _timed(loop_harmonic_sparse, calls, out, loads.exc_dofs, loads.exc_amp, loads.exc_omega, loads.exc_phase), 1.0)
    vecs = [np.full(m2, 1e-7) for _ in range(4)]  # link-coordinate work vectors
    rows["link predictors (gathers, S g0)"] = (_timed(loop_link_predictors, calls, links, fused, out, out, out,
                                                      *vecs), 1.0)
    rows["Newton predictor r_lin + S (2 g1 - g0)"] = (_timed(loop_affine, calls, vecs[0], sa["S"], vecs[1], vecs[2]), 1.0)
    rows["all link forces (with their phases)"] = (_timed(loop_forces, calls, r, rd, 0.0, L.kinds, L.params, s.omegas,
                                                           angle0, L.dirs, phase, g, km, dm), per_step["link_evaluations"])
    rows["residual r - r_lin - S g (each evaluation)"] = (_timed(loop_residual, calls, r, vecs[0], sa["S"], g, vecs[1]),
                                                          per_step["link_evaluations"])
    rows[f"Newton update (LU solve, {m2} x {m2})"] = (_timed(loop_lu_solve, calls, jac, piv, np.ones(m2)),
                                                     per_step["newton_updates"])
    rows["Newton matrix and its LU"] = (_timed(loop_newton_matrix, calls, sa["S"], km, dm, 1e3, jac.copy(), piv, work),
                                        per_step["factorizations"])
    sc = sa["scheme"]
    qq, vv, aa = (np.ascontiguousarray(x[sa["perm"]]) for x in (st.q, st.v, st.a))
    rows.update(predictor_row(qq, vv, aa, sc, fused, calls))
    rows["update: P g and the Newmark relations"] = (_timed(loop_update, calls, qq, vv, aa, sc, fused, links, g,
                                                            np.zeros(m2), out.copy(), qq.copy(), vv.copy(),
                                                            np.zeros(n), np.zeros(n)), 1.0)
    table = {k: {"us_per_call": t / calls * 1e6, "per_step": c, "us_per_step": t / calls * 1e6 * c} for k, (t, c) in rows.items()}
    return dict(model="reduced" if reduced else "full", dofs=int(n), link_coordinates=int(m2), rpm=rpm,
                measured_step_us=step_us, phases=table, per_step=per_step,
                sum_of_phases_us=sum(v["us_per_step"] for v in table.values()),
                floor=step_floor(s, per_step, r, phase))


def predictor_row(q, v, a, sc, fused, calls: int) -> dict:
    """The kernel's inline predictor loop (the Newmark predictors and the history weights), timed
    as the function the tangent step calls for it (:func:`rotorstudy.solver.tangent._predict`, the
    same loop) on the settled state ``q, v, a`` (block order)."""
    from rotorstudy.solver.tangent import _predict

    n = q.shape[0]
    q_hat, v_hat, uw, uw_rows = np.zeros(n), np.zeros(n), np.zeros((n, 2)), np.zeros((2, n))

    @njit
    def loop_predict(k, q, v, a, sc, fused, q_hat, v_hat, uw, uw_rows):
        for _ in range(k):
            _predict(q, v, a, sc.dt, sc.am, sc.af, sc.gamma, sc.beta, sc.cq, sc.cv, sc.cm, fused, q_hat, v_hat, uw,
                     uw_rows)

    return {"predictor and history weights (inline loop)": (_timed(loop_predict, calls, q, v, a, sc, fused, q_hat,
                                                                    v_hat, uw, uw_rows), 1.0)}


def step_work(system, per_step: dict, r, phase) -> dict:
    """The arithmetic (flops, a multiply-add counting 2) and the bytes of matrices read by one
    step of ``system``, phase by phase, at the per-step counts of ``per_step`` (link evaluations,
    Newton updates, factorizations) and with the rolling elements in contact at the link
    coordinates ``r`` (first elements' directions ``phase``). What any implementation of this
    scheme must do: the dense products over their nonzeros, the links' contact laws, the Newton
    solves on the link coordinates; loop overhead, branches and the predictor's bookkeeping are
    not counted."""
    from rotorstudy.forces import bearing, rub, sfd

    sa, L = system.step_arrays, system.links
    n, m2 = system.n, len(sa["dof_a"])
    ev, up, fa = per_step["link_evaluations"], per_step["newton_updates"], per_step["factorizations"]
    blocks = np.diff(sa["blk_start"])
    dense = int(np.sum(blocks**2))
    if sa["blk_hist"].shape[0]:
        linear = dict(flops=4 * dense + 6 * n, bytes=16 * dense)  # two dense block products
    else:
        nnz = len(sa["h_idx"])
        linear = dict(flops=4 * nnz + 2 * dense, bytes=12 * nnz + 8 * dense)  # sparse history + block solve
    ranges = sa["p_ranges"]
    p_nnz = int(np.sum(ranges[:, 1] - ranges[:, 0] + ranges[:, 3] - ranges[:, 2]))
    contact = elements = 0
    for l in range(L.n):
        if L.kinds[l] == bearing.KIND:
            p = L.params[l]
            k = int(p[bearing.N_ROLLING])
            c0, s0 = phase[l]
            x, y = r[2 * l], r[2 * l + 1]
            d = (c0 * x + s0 * y) * L.dirs[l, 0, :k] + (c0 * y - s0 * x) * L.dirs[l, 1, :k] - p[bearing.CLEARANCE]
            elements += k
            contact += int(np.sum(d > 0))
    n_sfd = int(np.sum(L.kinds == sfd.KIND))
    n_rub = int(np.sum(L.kinds == rub.KIND))
    # per evaluation: 4 flops an element's deflection, 12 and a root a contact's load and
    # stiffness, about 60 a film (half-film integrals, one atan), the residual r - r_lin - S g
    link = dict(flops=4 * elements + 13 * contact + 60 * n_sfd + 200 * n_rub + 2 * m2 * m2,
                bytes=8 * m2 * m2)
    return {
        "linear response": {"flops": linear["flops"], "bytes": linear["bytes"]},
        "P g (link columns)": {"flops": 2 * p_nnz + 3 * n, "bytes": 8 * p_nnz},
        "link forces and residual": {"flops": ev * link["flops"], "bytes": ev * link["bytes"]},
        "Newton updates": {"flops": up * 2 * m2 * m2, "bytes": up * 8 * m2 * m2},
        "Newton matrix and LU": {"flops": fa * (2 * m2**3 / 3 + 8 * m2 * m2), "bytes": fa * 16 * m2 * m2},
        "in contact": {"elements": elements, "contacts": contact},
    }


@njit(fastmath=True)
def _dot_rate(x, y, repeats):
    acc = 0.0
    for _ in range(repeats):
        for i in range(x.shape[0]):
            acc += x[i] * y[i]
        x[0] += acc * 1e-300
    return acc


@njit(fastmath=True)
def _read_rate(x, repeats):
    acc = 0.0
    for _ in range(repeats):
        for i in range(x.shape[0]):
            acc += x[i]
        x[0] += acc * 1e-300
    return acc


def machine_rates() -> dict:
    """This core's dense rates: multiply-adds of a dot product held in L1 (GFLOP/s) and the
    sum of an array held in L2 (GB/s, 256 KiB), vectorized (fastmath), the best of three
    medians of 5."""
    x, y = np.random.default_rng(0).random(1024), np.random.default_rng(1).random(1024)
    big = np.random.default_rng(2).random(32768)
    _dot_rate(x, y, 1)
    _read_rate(big, 1)
    t = min(_timed(_dot_rate, x, y, 20000) for _ in range(3))  # the best: a peak rate
    t2 = min(_timed(_read_rate, big, 500) for _ in range(3))
    return dict(l1_dot_gflops=2 * 1024 * 20000 / t / 1e9, l2_read_gbs=8 * 32768 * 500 / t2 / 1e9)


def step_floor(system, per_step: dict, r, phase) -> dict:
    """:func:`step_work` with the time it needs at :func:`machine_rates`: each phase at the
    larger of its flops at the L1 multiply-add rate and its bytes at the L2 read rate."""
    work = step_work(system, per_step, r, phase)
    rates = machine_rates()
    phases = {k: v for k, v in work.items() if "flops" in v}
    for v in phases.values():
        v["floor_us"] = max(v["flops"] / rates["l1_dot_gflops"] / 1e3, v["bytes"] / rates["l2_read_gbs"] / 1e3)
    return dict(rates=rates, phases=phases, contact=work["in contact"],
                flops=sum(v["flops"] for v in phases.values()), bytes=sum(v["bytes"] for v in phases.values()),
                floor_us=sum(v["floor_us"] for v in phases.values()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, default=8400.0, help="reference spool speed, rpm")
    ap.add_argument("--calls", type=int, default=200000, help="calls per timed loop")
    ap.add_argument("--json", default=str(ROOT / "results" / "benchmarks" / "step_phases.json"), help="JSON output")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from run import cpu_model

    res = dict(cpu=cpu_model(), models=[phases(red, args.rpm, args.calls) for red in (False, True)])
    for m in res["models"]:
        print(f"\n{m['model']} model ({m['dofs']} DOFs, {m['link_coordinates']} link coordinates), {m['rpm']:g} rpm, "
              f"{res['cpu']}")
        print(f"{'phase':<44} {'us per call':>12} {'per step':>9} {'us per step':>12}")
        for k, v in m["phases"].items():
            print(f"{k:<44} {v['us_per_call']:>12.3f} {v['per_step']:>9.2f} {v['us_per_step']:>12.3f}")
        print(f"{'sum of the timed phases':<44} {'':>12} {'':>9} {m['sum_of_phases_us']:>12.3f}")
        print(f"{'measured step':<44} {'':>12} {'':>9} {m['measured_step_us']:>12.3f}")
        fl = m["floor"]
        print(f"\nthe step's floor ({fl['rates']['l1_dot_gflops']:.1f} GFLOP/s multiply-adds in L1, "
              f"{fl['rates']['l2_read_gbs']:.1f} GB/s read from L2; {fl['contact']['contacts']} of "
              f"{fl['contact']['elements']} rolling elements in contact)")
        print(f"{'phase':<44} {'flops':>12} {'bytes':>9} {'floor us':>12}")
        for k, v in fl["phases"].items():
            print(f"{k:<44} {v['flops']:>12.0f} {v['bytes']:>9.0f} {v['floor_us']:>12.3f}")
        print(f"{'floor of the step':<44} {fl['flops']:>12.0f} {fl['bytes']:>9.0f} {fl['floor_us']:>12.3f}")
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2))
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

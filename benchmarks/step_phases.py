"""Where a step's time goes, phase by phase, on this machine; with ``--against``, beside another
checkout's, and the floor of each phase.

    python benchmarks/step_phases.py [--rpm 8400] [--calls 200000] [--json out.json]
    python benchmarks/step_phases.py --against COMMIT_OR_CHECKOUT [--models reduced] [--figure phases.png]
    python benchmarks/step_phases.py --from-json results/benchmarks/step_phases.json --figure phases.png

Each phase of the generalized-alpha step is timed alone, on the arrays of a settled operating
point (nonlinear supports, no rub, the paper's Group 1), in a compiled loop of ``--calls`` calls,
for the full and the reduced model: the linear response, the unbalance response, the link
predictors, the predictor loop the step has inline (as the tangent's copy of it), the update with
``P g``, and the whole link solve *in place*: the run's own link solves of 5000 steps replayed
with their inputs (each step's linear response and Newmark predictors, the link phases), from the
run's start as the kernel starts them, so that its Newton work is the run's (both are printed).
The link solve's parts (the Newton predictor, the link forces and each evaluation's residual, the
Newton updates and matrices) are timed alone too, as its breakdown; what the solve takes beyond
them is the Newton loop's own bookkeeping. The per-step counts come from the run. The parts in the
sum leave out only the divergence guard and the loop's own overhead. Medians of 5 repeats, in
microseconds.

``--against`` runs the same measurement on another checkout (a folder, or a commit of this
repository, exported with ``git archive``) in a fresh process with its ``src`` first on its path,
before this one's, and prints the two side by side with each phase's floor: the arithmetic and
matrix bytes any implementation of the scheme must move (:func:`step_work`) at this core's
measured rates.
"""
from __future__ import annotations

import argparse
import inspect
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit

from rotorstudy.forces.links import link_forces, link_phases
from rotorstudy.solver.linear_step import (_add_harmonic_loads, _add_harmonic_response, _block_solve, _fused_history,
                                           _history_product, link_predictors, update_state)
from rotorstudy.solver.link_solve import (CHECK_EVERY, NewtonOptions, _affine_product, _gather, _lu_solve,
                                          _newton_matrix, _residual_sum, link_solve, newton_work)

try:  # the step's link predictors from the last step's link equation; an older checkout's multiply by S
    from rotorstudy.solver.linear_step import link_predictors_after_solve
except ImportError:
    link_predictors_after_solve = None
try:  # the extrapolated Newton step (issue 44); an older checkout starts from r_lin + S g_ext
    from rotorstudy.solver.link_solve import extrapolated_newton_predictor, predictor_history
except ImportError:
    extrapolated_newton_predictor = predictor_history = None

ROOT = Path(__file__).resolve().parents[1]
#: steps of the run whose link solves are replayed in place
REPLAY_STEPS = 5000


def _timed(fn, *args, repeat=5):
    fn(*args)  # compile
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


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
def loop_link_predictors(k, links, fused, q_lin, q_hat, v_hat, c_g, r0, lin_hist, r_lin, r_hat, rd_hat):
    for _ in range(k):
        link_predictors_after_solve(links, fused, q_lin, q_hat, v_hat, c_g, r0, lin_hist, r_lin, r_hat, rd_hat)


@njit
def loop_link_predictors_by_s(k, links, fused, q_lin, q_hat, v_hat, g_scaled, r_lin, r_hat, rd_hat):
    for _ in range(k):
        link_predictors(links, fused, q_lin, q_hat, v_hat, g_scaled, r_lin, r_hat, rd_hat)


@njit
def loop_forced_predictor(k, b, S, x, out):
    for _ in range(k):
        _affine_product(b, S, x, out)


@njit
def loop_newton_predictor(k, r, r_prev, r_lin, lin_hist, jac, piv, out):
    for _ in range(k):
        extrapolated_newton_predictor(r, r_prev, r_lin, lin_hist, jac, piv, True, out)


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


@njit
def replay_link_solves(start, r_lin, r_hat, rd_hat, dt, cv, links, newton, counts):
    """The run's link solves, step by step from its start (``start``: r, r (the step before), g, g
    as the kernel sets them), with each step's link phases; the Newton work into ``counts``."""
    m2 = r_lin.shape[1]
    r, r_prev, g = start[0].copy(), start[1].copy(), start[2].copy()
    lin_hist = np.empty((2, m2))
    predictor_history(r, g, links.S, lin_hist)
    work = newton_work(m2, links.kinds.shape[0])
    memory = np.array([0.0, 0.5, float(CHECK_EVERY)])  # as the kernel starts a run
    phase = np.zeros((links.kinds.shape[0], 2))
    for k in range(r_lin.shape[0]):
        link_phases((k + 1) * dt, links.kinds, links.params, links.omegas, links.angle0, phase)
        status, u, e, f, eps = link_solve(r, r_prev, r_lin[k], lin_hist, r_hat[k], rd_hat[k], cv, links, g, phase,
                                          newton, work, memory)
        counts[0] += u
        counts[1] += e
        counts[2] += f


@njit
def replay_link_solves_forced(start, r_lin, r_hat, rd_hat, dt, cv, links, newton, counts):
    """:func:`replay_link_solves` for a checkout whose link solve starts from ``r_lin + S g_ext``
    (no ``r_prev``)."""
    m2 = r_lin.shape[1]
    r, g, g_prev = start[0].copy(), start[2].copy(), start[3].copy()
    work = newton_work(m2, links.kinds.shape[0])
    memory = np.array([0.0, 0.5, float(CHECK_EVERY)])
    phase = np.zeros((links.kinds.shape[0], 2))
    for k in range(r_lin.shape[0]):
        link_phases((k + 1) * dt, links.kinds, links.params, links.omegas, links.angle0, phase)
        status, u, e, f, eps = link_solve(r, r_lin[k], r_hat[k], rd_hat[k], cv, links, g, g_prev, phase, newton,
                                          work, memory)
        counts[0] += u
        counts[1] += e
        counts[2] += f


def _operating_point(reduced: bool, rpm: float):
    """The benchmark's case (``run.BASE``) at ``rpm``, settled: its system, state, Newton work per
    step (5000 steps) and the measured step (20000 steps), us."""
    from rotorstudy.solver import build_system, case_from_dict
    from rotorstudy.solver.state import start_state
    from rotorstudy.solver.stepping import advance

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
    return s, st, per_step, (time.perf_counter() - t0) / 20000 * 1e6


def _link_coordinates(s, x):
    """The link coordinates ``B^T x`` of a state vector ``x`` (assembly order), by the kernel's
    own gather."""
    sa = s.step_arrays
    out = np.empty(len(sa["dof_a"]))
    _gather(np.ascontiguousarray(x[sa["perm"]]), sa["dof_a"], sa["dof_b"], out)
    return out


def link_solve_in_place(s, st, calls: int) -> tuple:
    """The whole link solve timed in place (module docstring): ``REPLAY_STEPS`` steps of a run from
    ``st`` kept with their link coordinates, each step's linear response recovered as ``r - S g(r)``,
    and the solves replayed from the run's start. Returns (row, the replay's work per step)."""
    from rotorstudy.solver.stepping import advance, run_inputs

    sa, sc = s.step_arrays, s.step_arrays["scheme"]
    S, m2 = sa["S"], sa["S"].shape[0]
    _, _, links = run_inputs(s, st.angles)
    run = advance(s, st.copy(), REPLAY_STEPS, keep_links=True)
    rows = run.links.rows
    r, r_hat, rd_hat = (np.ascontiguousarray(rows[:, k * m2:(k + 1) * m2]) for k in range(3))
    nl = links.kinds.shape[0]
    phase, km, dm, g = np.zeros((nl, 2)), np.zeros((nl, 2, 2)), np.zeros((nl, 2, 2)), np.zeros(m2)
    r_lin = np.empty_like(r)
    for k in range(REPLAY_STEPS):
        link_phases((k + 1) * sc.dt, links.kinds, links.params, links.omegas, links.angle0, phase)
        link_forces(r[k], rd_hat[k] + sc.cv * (r[k] - r_hat[k]), phase, links.kinds, links.params, links.omegas,
                    links.dirs, g, km, dm)
        r_lin[k] = r[k] - S @ g
    r0, rd0 = _link_coordinates(s, st.q), _link_coordinates(s, st.v)
    link_phases(0.0, links.kinds, links.params, links.omegas, links.angle0, phase)
    g0 = np.zeros(m2)
    link_forces(r0, rd0, phase, links.kinds, links.params, links.omegas, links.dirs, g0, km, dm)
    start = np.stack([r0, r0, g0, g0])
    integ = s.case.integration.stepper
    newton = NewtonOptions(float(integ.newton_tol), int(integ.newton_max))
    replay = replay_link_solves if "lin_hist" in inspect.signature(link_solve.py_func).parameters else \
        replay_link_solves_forced
    counts = np.zeros(3, dtype=np.int64)
    replay(start, r_lin, r_hat, rd_hat, sc.dt, sc.cv, links, newton, counts)
    work = dict(zip(("newton_updates", "link_evaluations", "factorizations"), (counts / REPLAY_STEPS).tolist()))
    repeats = max(1, calls // REPLAY_STEPS)

    def many():
        for _ in range(repeats):
            replay(start, r_lin, r_hat, rd_hat, sc.dt, sc.cv, links, newton, np.zeros(3, dtype=np.int64))

    us = _timed(many) / (repeats * REPLAY_STEPS) * 1e6
    return _row(us, 1.0), work


def _row(us_per_call: float, per_step: float, part_of: str = "step") -> dict:
    """A phase: its time a call, its calls a step and their product; ``part_of`` "step" for the
    parts that add up to the step, "link solve" for the solve's breakdown."""
    return {"us_per_call": us_per_call, "per_step": per_step, "us_per_step": us_per_call * per_step, "part_of": part_of}


def linear_rows(s, st, calls: int) -> dict:
    """The step's parts outside the link solve, timed alone on the settled state ``st``."""
    from rotorstudy.solver.stepping import run_inputs
    from rotorstudy.solver.tangent import _predict

    sa, n = s.step_arrays, s.n
    m2 = len(sa["dof_a"])
    fused = sa["blk_hist"].shape[0] > 0
    q, v, a = (np.ascontiguousarray(x[sa["perm"]]) for x in (st.q, st.v, st.a))
    uw, uw_rows, out = np.ones((n, 2)) * 1e-6, np.ones((2, n)) * 1e-6, np.zeros(n)
    rows = {}
    if fused:
        t = _timed(loop_fused, calls, sa["blk_start"], sa["blk_hist"], uw_rows, q, sa["q_force"], out)
        rows["fused history and A^-1 (dense blocks)"] = _row(t / calls * 1e6, 1.0)
    else:
        t = _timed(loop_history, calls, sa["h_ptr"], sa["h_idx"], sa["h_val"], uw, out.copy(), sa["f_const"], out)
        rows["history product (sparse, two columns)"] = _row(t / calls * 1e6, 1.0)
        t = _timed(loop_block, calls, sa["blk_start"], sa["blk_inv"], out.copy() + 1e-6, out)
        rows["A^-1 rhs by blocks"] = _row(t / calls * 1e6, 1.0)
    linear, loads, links = run_inputs(s, st.angles)
    if fused:
        t = _timed(loop_harmonic_fused, calls, out, loads.exc_dofs, loads.exc_cols, loads.exc_amp, loads.exc_omega,
                   loads.exc_phase, linear.blk_start)
        rows["unbalance response (two instants)"] = _row(t / calls * 1e6, 1.0)
    else:
        t = _timed(loop_harmonic_sparse, calls, out, loads.exc_dofs, loads.exc_amp, loads.exc_omega, loads.exc_phase)
        rows["unbalance loads (two instants)"] = _row(t / calls * 1e6, 1.0)
    vecs = [np.full(m2, 1e-7) for _ in range(4)]  # link-coordinate work vectors
    if link_predictors_after_solve is not None:
        t = _timed(loop_link_predictors, calls, links, fused, out, out, out, 0.5, vecs[0], np.full((2, m2), 1e-7),
                   *vecs[1:])
    else:
        t = _timed(loop_link_predictors_by_s, calls, links, fused, out, out, out, *vecs)
    rows["link predictors (gathers, S g0)"] = _row(t / calls * 1e6, 1.0)
    q_hat, v_hat, uw2, uw_rows2 = np.zeros(n), np.zeros(n), np.zeros((n, 2)), np.zeros((2, n))
    sc = sa["scheme"]

    @njit
    def loop_predict(k, q, v, a, sc, fused, q_hat, v_hat, uw, uw_rows):
        for _ in range(k):
            _predict(q, v, a, sc.dt, sc.am, sc.af, sc.gamma, sc.beta, sc.cq, sc.cv, sc.cm, fused, q_hat, v_hat, uw,
                     uw_rows)

    # the step's inline loop, timed as the tangent's copy of it (the same loop)
    t = _timed(loop_predict, calls, q, v, a, sc, fused, q_hat, v_hat, uw2, uw_rows2)
    rows["predictor and history weights (inline loop)"] = _row(t / calls * 1e6, 1.0)
    t = _timed(loop_update, calls, q, v, a, sc, fused, links, np.zeros(m2), np.zeros(m2), out.copy(), q.copy(),
               v.copy(), np.zeros(n), np.zeros(n))
    rows["update: P g and the Newmark relations"] = _row(t / calls * 1e6, 1.0)
    return rows


def link_rows(s, st, per_step: dict, calls: int) -> tuple:
    """The link solve's parts, timed alone at the settled state ``st`` and counted at the run's
    ``per_step`` work; returns (rows, the link coordinates, the first elements' directions)."""
    sa, L = s.step_arrays, s.links
    m2, nl, S = len(sa["dof_a"]), L.n, sa["S"]
    r = _link_coordinates(s, st.q)
    rd = np.zeros(m2)
    g, km, dm, phase = np.zeros(m2), np.zeros((nl, 2, 2)), np.zeros((nl, 2, 2)), np.zeros((nl, 2))
    angle0 = np.asarray(st.angles, float)
    jac, piv, work = np.zeros((m2, m2)), np.zeros(m2, np.int64), np.zeros(m2)
    link_forces(r, rd, phase, L.kinds, L.params, s.omegas, L.dirs, g, km, dm)
    _newton_matrix(S, km, dm, 1e3, jac, piv, work)
    vecs = [np.full(m2, 1e-7) for _ in range(4)]
    rows = {}
    if extrapolated_newton_predictor is not None:
        t = _timed(loop_newton_predictor, calls, r, r * 0.99, vecs[0], np.stack([vecs[1], vecs[2]]), jac, piv, vecs[3])
        rows["Newton predictor: extrapolated Newton step"] = _row(t / calls * 1e6, 1.0, "link solve")
    else:
        t = _timed(loop_forced_predictor, calls, vecs[0], S, vecs[1], vecs[2])
        rows["Newton predictor: r_lin + S (2 g1 - g0)"] = _row(t / calls * 1e6, 1.0, "link solve")
    ev = per_step["link_evaluations"]
    t = _timed(loop_forces, calls, r, rd, 0.0, L.kinds, L.params, s.omegas, angle0, L.dirs, phase, g, km, dm)
    rows["all link forces (with their phases)"] = _row(t / calls * 1e6, ev, "link solve")
    t = _timed(loop_residual, calls, r, vecs[0], S, g, vecs[1])
    rows["residual r - r_lin - S g (each evaluation)"] = _row(t / calls * 1e6, ev, "link solve")
    t = _timed(loop_lu_solve, calls, jac, piv, np.ones(m2))
    rows[f"Newton update (LU solve, {m2} x {m2})"] = _row(t / calls * 1e6, per_step["newton_updates"], "link solve")
    t = _timed(loop_newton_matrix, calls, S, km, dm, 1e3, jac.copy(), piv, work)
    rows["Newton matrix and its LU"] = _row(t / calls * 1e6, per_step["factorizations"], "link solve")
    return rows, r, phase


def phases(reduced: bool, rpm: float, calls: int) -> dict:
    """Every phase of the step at ``rpm`` (module docstring) for the reduced or the full model."""
    s, st, per_step, step_us = _operating_point(reduced, rpm)
    rows = linear_rows(s, st, calls)
    solve, replay_work = link_solve_in_place(s, st, calls)
    breakdown, r, phase = link_rows(s, st, per_step, calls)
    rows["link solve (the run's, replayed in place)"] = solve
    rows.update(breakdown)
    parts = sum(v["us_per_step"] for v in breakdown.values())
    rows["  of which the Newton loop's own work"] = _row(solve["us_per_step"] - parts, 1.0, "link solve")
    total = sum(v["us_per_step"] for v in rows.values() if v["part_of"] == "step")
    return dict(model="reduced" if reduced else "full", dofs=int(s.n), link_coordinates=int(len(r)), rpm=rpm,
                measured_step_us=step_us, phases=rows, per_step=per_step, replay_per_step=replay_work,
                sum_of_phases_us=total, floor=step_floor(s, per_step, r, phase))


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


#: the floor of :func:`step_work` that each timed phase is held against
FLOOR_OF = {"fused history and A^-1 (dense blocks)": ("linear response",),
            "history product (sparse, two columns)": ("linear response",),
            "update: P g and the Newmark relations": ("P g (link columns)",),
            "link solve (the run's, replayed in place)": ("link forces and residual", "Newton updates",
                                                          "Newton matrix and LU"),
            "all link forces (with their phases)": ("link forces and residual",),
            "Newton matrix and its LU": ("Newton matrix and LU",)}


def floor_of(name: str, floor: dict):
    """The floor (us a step) of phase ``name`` from :func:`step_floor`'s phases, or None."""
    keys = FLOOR_OF.get(name) or (("Newton updates",) if name.startswith("Newton update (") else ())
    return sum(floor["phases"][k]["floor_us"] for k in keys) if keys else None


CHILD = r"""
import json, sys
sys.path.insert(0, sys.argv[1] + "/src")
import rotorstudy  # the other checkout's, before anything puts this one's on the path
sys.path.insert(0, sys.argv[2])
import step_phases
res = step_phases.measure(float(sys.argv[4]), int(sys.argv[5]), sys.argv[6].split(","))
open(sys.argv[3], "w").write(json.dumps(res))
"""


def measure(rpm: float, calls: int, models) -> dict:
    """:func:`phases` of the ``models`` ("full", "reduced") on this machine."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from run import cpu_model

    return dict(cpu=cpu_model(), rotorstudy=str(Path(sys.modules["rotorstudy"].__file__).parents[1]),
                models=[phases(m == "reduced", rpm, calls) for m in models])


def measure_other(other: str, rpm: float, calls: int, models) -> dict:
    """:func:`measure` of another checkout (a folder or a commit of this repository) in a fresh process."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from run import exported_checkout

    with tempfile.TemporaryDirectory() as tmp:
        path = exported_checkout(other, Path(tmp))
        out = Path(tmp) / "phases.json"
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH="")
        subprocess.run([sys.executable, "-c", CHILD, str(path), str(ROOT / "benchmarks"), str(out), repr(rpm),
                        str(calls), ",".join(models)], env=env, check=True, cwd=str(path))
        res = json.loads(out.read_text())
    res["checkout"] = other
    return res


def print_phases(m: dict, cpu: str) -> None:
    """One model's phase table and floor."""
    print(f"\n{m['model']} model ({m['dofs']} DOFs, {m['link_coordinates']} link coordinates), {m['rpm']:g} rpm, {cpu}")
    print(f"{'phase':<46} {'us per call':>12} {'per step':>9} {'us per step':>12}")
    for k, v in m["phases"].items():
        print(f"{k:<46} {v['us_per_call']:>12.3f} {v['per_step']:>9.2f} {v['us_per_step']:>12.3f}")
    print(f"{'sum of the parts of the step':<46} {'':>12} {'':>9} {m['sum_of_phases_us']:>12.3f}")
    print(f"{'measured step':<46} {'':>12} {'':>9} {m['measured_step_us']:>12.3f}")
    rp = m["replay_per_step"]
    print(f"Newton work a step: run {m['per_step']['link_evaluations']:.2f} evaluations, "
          f"{m['per_step']['newton_updates']:.2f} updates, {m['per_step']['factorizations']:.2f} factorizations; "
          f"its replay {rp['link_evaluations']:.2f}, {rp['newton_updates']:.2f}, {rp['factorizations']:.2f}")
    fl = m["floor"]
    print(f"\nthe step's floor ({fl['rates']['l1_dot_gflops']:.1f} GFLOP/s multiply-adds in L1, "
          f"{fl['rates']['l2_read_gbs']:.1f} GB/s read from L2; {fl['contact']['contacts']} of "
          f"{fl['contact']['elements']} rolling elements in contact)")
    print(f"{'phase':<46} {'flops':>12} {'bytes':>9} {'floor us':>12}")
    for k, v in fl["phases"].items():
        print(f"{k:<46} {v['flops']:>12.0f} {v['bytes']:>9.0f} {v['floor_us']:>12.3f}")
    print(f"{'floor of the step':<46} {fl['flops']:>12.0f} {fl['bytes']:>9.0f} {fl['floor_us']:>12.3f}")


def print_side_by_side(before: dict, after: dict) -> None:
    """Each model's phases, us a step, before (the other checkout) and after (this one), with the
    floor at this checkout's work."""
    for b, a in zip(before["models"], after["models"]):
        print(f"\n{a['model']} model, {a['rpm']:g} rpm, us a step: before = {before['checkout']}, after = this "
              f"checkout; {after['cpu']}")
        print(f"{'phase':<46} {'before':>8} {'after':>8} {'after/before':>12} {'floor':>8}")
        names = list(dict.fromkeys(list(b["phases"]) + list(a["phases"])))
        for k in names:
            x, y = b["phases"].get(k), a["phases"].get(k)
            fl = floor_of(k, a["floor"])
            cells = [f"{x['us_per_step']:>8.3f}" if x else f"{'-':>8}", f"{y['us_per_step']:>8.3f}" if y else f"{'-':>8}",
                     f"{y['us_per_step'] / x['us_per_step']:>12.2f}" if x and y and x["us_per_step"] > 0 else f"{'':>12}",
                     f"{fl:>8.3f}" if fl is not None else f"{'':>8}"]
            print(f"{k:<46} " + " ".join(cells))
        for label, key in (("sum of the parts of the step", "sum_of_phases_us"), ("measured step", "measured_step_us")):
            print(f"{label:<46} {b[key]:>8.3f} {a[key]:>8.3f} {a[key] / b[key]:>12.2f}"
                  + (f" {a['floor']['floor_us']:>8.3f}" if key == "measured_step_us" else ""))
        for label, m in (("before", b), ("after", a)):
            w = m["per_step"]
            print(f"  {label}: {w['link_evaluations']:.2f} link evaluations, {w['newton_updates']:.2f} Newton updates, "
                  f"{w['factorizations']:.2f} factorizations a step; parts {m['sum_of_phases_us'] / m['measured_step_us']:.2f}"
                  f" of the step")


def side_by_side_figure(before: dict, after: dict, path: Path) -> None:
    """Each model's phases (us a step) before and after as paired bars, the floor marked, into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = list(zip(before["models"], after["models"]))
    fig, axes = plt.subplots(1, len(models), figsize=(7.0 * len(models), 6.5), squeeze=False)
    for ax, (b, a) in zip(axes[0], models):
        names = [k for k in dict.fromkeys(list(b["phases"]) + list(a["phases"]))]
        names += ["sum of the parts", "measured step"]
        get = lambda m, k: (m["sum_of_phases_us"] if k == "sum of the parts" else m["measured_step_us"]
                            if k == "measured step" else m["phases"].get(k, {}).get("us_per_step", 0.0))
        y = np.arange(len(names))[::-1]
        ax.barh(y + 0.2, [get(b, k) for k in names], height=0.4, color="0.65", label=f"before ({before['checkout']})")
        ax.barh(y - 0.2, [get(a, k) for k in names], height=0.4, color="tab:blue", label="after (this checkout)")
        floors = [floor_of(k, a["floor"]) for k in names[:-2]] + [None, a["floor"]["floor_us"]]
        for yi, f in zip(y, floors):
            if f is not None:
                ax.plot([f, f], [yi - 0.45, yi + 0.45], color="k", lw=1.5)
        ax.plot([], [], color="k", lw=1.5, label="floor (flops and bytes at this core's rates)")
        ax.set_yticks(y)
        ax.set_yticklabels([k.strip() for k in names], fontsize=8)
        ax.set_xlabel("us per step")
        ax.set_title(f"{a['model']} model, {a['rpm']:g} rpm ({after['cpu']})", fontsize=10)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=1, fontsize=8, frameon=False)
        ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print(f"wrote {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, default=8400.0, help="reference spool speed, rpm")
    ap.add_argument("--calls", type=int, default=200000, help="calls per timed loop")
    ap.add_argument("--models", default="full,reduced", help="comma-separated: full, reduced")
    ap.add_argument("--against", help="another checkout (folder) or a commit of this repository: before and after")
    ap.add_argument("--json", default=str(ROOT / "results" / "benchmarks" / "step_phases.json"), help="JSON output")
    ap.add_argument("--figure", type=Path, help="with --against: the phases before and after as a PNG")
    ap.add_argument("--from-json", type=Path, help="redraw --figure from a JSON this script wrote (no measurement)")
    args = ap.parse_args(argv)
    if args.from_json:
        res = json.loads(args.from_json.read_text())
        side_by_side_figure(res["before"], res, args.figure or args.from_json.with_suffix(".png"))
        return 0
    models = [m.strip() for m in args.models.split(",")]
    bad = [m for m in models if m not in ("full", "reduced")]
    if bad:
        ap.error(f"--models: {bad} (allowed: full, reduced)")
    before = measure_other(args.against, args.rpm, args.calls, models) if args.against else None
    res = measure(args.rpm, args.calls, models)
    for m in res["models"]:
        print_phases(m, res["cpu"])
    if before:
        print_side_by_side(before, res)
        if args.figure:
            side_by_side_figure(before, res, args.figure)
        res = dict(res, before=before)
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2))
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

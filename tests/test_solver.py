"""Integrator physics: energy, modal solution, an independent stiff ODE solver, step refinement, divergence."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorstudy.solver import (advance, build_system, case_from_dict, run_operating_point,
                               start_state)
from rotorstudy.solver.state import State
from rotorstudy.yamlio import load_yaml

from conftest import ENGINE

DATA = Path(__file__).parent / "data"
STEPS = int(__import__("os").environ.get("ROTORSTUDY_TEST_STEPS", "256"))  # the study default (config.yaml)
PAPER = dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(sfds=["sfd2", "sfd3", "sfd4", "sfd6"]),
             unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5, 14])


def linear_engine(tmp_path, damped: bool, gravity: bool = False):
    doc = load_yaml((DATA / "single_rotor.yaml").read_bytes())
    for c in doc["components"]:
        c["rayleigh"] = dict(alpha=2.0 if damped else 0.0, beta=2e-5 if damped else 0.0, source="test")
    if gravity:
        doc["gravity"] = dict(g=9.81, source="test")
    p = tmp_path / "engine.yaml"
    import yaml

    p.write_text(yaml.safe_dump(doc))
    return p


def free_vibration_system(tmp_path, damped, rho_inf, steps):
    eng = linear_engine(tmp_path, damped)
    case = case_from_dict(dict(engine=str(eng), supports=dict(variant="linear"),
                               integration=dict(steps_per_revolution=steps, rho_inf=rho_inf)))
    s = build_system(case, 6000.0)
    rng = np.random.default_rng(3)
    q0 = np.linalg.solve(s.assembly.K, rng.normal(size=s.n) * 100.0)  # a smooth initial deflection
    return s, q0


def test_linear_undamped_spinning_conserves_energy(tmp_path):
    """Trapezoidal rule (rho_inf = 1): gyroscopic forces do no work; energy stays to round-off."""
    s, q0 = free_vibration_system(tmp_path, damped=False, rho_inf=1.0, steps=64)
    a = s.assembly
    assert np.abs(s.Ct).max() > 0  # gyroscopic terms are present
    st = State(0.0, q0.copy(), np.zeros(s.n), np.linalg.solve(a.M, -a.K @ q0), np.zeros(len(s.omegas)))
    e0 = 0.5 * q0 @ a.K @ q0
    energies = []
    for _ in range(20):
        advance(s, st, 100)
        energies.append(0.5 * st.v @ a.M @ st.v + 0.5 * st.q @ a.K @ st.q)
    assert np.max(np.abs(np.array(energies) / e0 - 1.0)) < 1e-9


def test_linear_damped_free_decay_matches_modal_solution(tmp_path):
    s, q0 = free_vibration_system(tmp_path, damped=True, rho_inf=0.8, steps=1024)
    a = s.assembly
    n = s.n
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(a.M, a.K), -np.linalg.solve(a.M, s.Ct)]])
    lam, V = np.linalg.eig(A)
    c = np.linalg.solve(V, np.concatenate([q0, np.zeros(n)]))
    st = State(0.0, q0.copy(), np.zeros(n), np.linalg.solve(a.M, -a.K @ q0), np.zeros(len(s.omegas)))
    n_steps = 1024 * 3
    advance(s, st, n_steps)
    exact = np.real(V @ (c * np.exp(lam * st.t)))[:n]
    scale = np.abs(q0).max()
    assert np.abs(st.q - exact).max() < 2e-3 * scale
    assert np.abs(exact).max() < 0.9 * scale  # it did decay


@pytest.fixture(scope="module")
def paper_system_short():
    case = case_from_dict(dict(PAPER, integration=dict(steps_per_revolution=1024)))
    return build_system(case, 10800.0)


def test_matches_independent_stiff_solver(paper_system_short):
    """Full 152-DOF model with bearings and SFDs against scipy's Radau over half a revolution."""
    s = paper_system_short
    a = s.assembly
    st = start_state(s)
    y0 = np.concatenate([st.q, st.v])
    Minv = np.linalg.inv(a.M)
    n = s.n

    def rhs(t, y):
        q, v = y[:n], y[n:]
        ang = s.angles_at(t)
        g, *_ = s.link_state(q, v, ang)
        return np.concatenate([v, Minv @ (s.external_force(ang) + s.B @ g - s.Ct @ v - a.K @ q)])

    n_steps = 512
    t_end = n_steps * s.dt
    i5 = a.dofs.index(5, "x")
    ref = solve_ivp(rhs, (0.0, t_end), y0, method="Radau", rtol=1e-8, atol=1e-13, t_eval=[t_end])
    assert ref.success
    advance(s, st, n_steps)
    moved = np.abs(ref.y[:n, -1] - y0[:n]).max()
    assert moved > 1e-7  # the window holds real motion
    assert abs(st.q[i5] - ref.y[i5, -1]) < 0.01 * abs(ref.y[i5, -1] - y0[i5]) + 1e-9
    rotor = [a.dofs.index(nd, d) for nd in range(1, 17) for d in ("x", "y")]
    err = np.abs(st.q[rotor] - ref.y[rotor, -1]).max()
    assert err < 0.02 * np.abs(ref.y[rotor, -1] - y0[rotor]).max()


def test_block_order_inverse_is_the_dense_inverse(paper_system_short):
    """The effective matrix splits into rotor1, rotor2 and the static structure's two planes;
    the block inverses are the dense inverse, and P = A^-1 B touches only two blocks per link."""
    from rotorstudy.solver.linear_step import effective_matrix

    s = paper_system_short
    sa = s.step_arrays
    a = s.assembly
    perm, starts = sa["perm"], sa["blk_start"]
    assert sorted(np.diff(starts)) == [32, 32, 44, 44]
    A = effective_matrix(a.K, s.Ct, a.M, sa["scheme"])[np.ix_(perm, perm)]
    inv = np.zeros_like(A)
    for b in range(len(starts) - 1):
        s0, s1 = starts[b], starts[b + 1]
        inv[s0:s1, s0:s1] = sa["blk_inv"][b, : s1 - s0, : s1 - s0]
    dense = np.linalg.inv(A)
    assert np.abs(inv - dense).max() <= 1e-12 * np.abs(dense).max()
    P = dense @ s.B[perm]
    assert np.abs(sa["PT"].T - P).max() <= 1e-12 * np.abs(P).max()
    for j, (r0, r1, r2, r3) in enumerate(sa["p_ranges"]):
        outside = np.ones(len(perm), bool)
        outside[r0:r1] = outside[r2:r3] = False
        assert np.all(P[outside, j] == 0.0)


@pytest.mark.parametrize("rpm, rub", [(6300.0, False), (8400.0, False), (42300.0, True)])
def test_step_refinement_peak_to_peak(rpm, rub):
    """Halving dt (steps per revolution and the cap on dt) changes the steady RMS amplitude of nodes
    5 and 14 by less than 0.5 % and their peak-to-peak by less than 2 %.

    The peak-to-peak is an extreme value: the outer rings' small irregular motion inside the 1 um
    bearing clearance moves it between any two runs (the orbit residual of a settled run,
    0.2-0.6 %), with any time step, and with the rounding of the kernels: at 6300 rpm node 14's x
    peak-to-peak at 256 steps moved by 0.66 % when the kernels' sums were reassociated (0.963 ->
    0.969 um), which took its change under halving dt from 0.51 % to 1.32 %; averaged over the
    record's two forcing periods it changes by 1.6-1.8 % either way. The RMS averages the rattling
    out and shows the discretization itself (measured 0.02-0.08 % at 6300 rpm; at 42300 rpm 0.04 %
    without the rub and 0.25 % with it, whose blade passing at 20 x gets 12.8 steps per period).
    """
    from rotorstudy.solver.case import INTEGRATION_DEFAULTS

    pp, rms = [], []
    for factor in (1, 2):
        case = case_from_dict(dict(PAPER, rub=dict(enabled=rub),
                                   integration=dict(steps_per_revolution=factor * STEPS,
                                                    max_time_step=INTEGRATION_DEFAULTS["max_time_step"] / factor,
                                                    min_transient_revolutions=120, max_transient_revolutions=120,
                                                    record_revolutions=48, record_forcing_periods=2)))
        s = build_system(case, rpm)
        rec, _ = run_operating_point(s)
        pp.append(rec.q.max(axis=0) - rec.q.min(axis=0))
        rms.append(rec.q.std(axis=0))
    change = np.abs(rms[1] / rms[0] - 1.0)
    assert np.all(change < 0.005), change
    change = np.abs(pp[1] / pp[0] - 1.0)
    assert np.all(change < 0.02), change


def test_divergence_names_case_and_speed_and_leaves_no_file(tmp_path):
    case_file = tmp_path / "bad.yaml"
    case_file.write_text(
        f"engine: {ENGINE}\nname: tight-damper\nspeed_ratio: 1.5\nsfd: {{clearance: 1.0e-6}}\n"
        "unbalance: [{node: 5, value: 1.0e-3}]\nintegration: {max_transient_revolutions: 5, record_revolutions: 2}\n"
        "record_nodes: [5]\n")
    out = tmp_path / "out.nc"
    proc = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "run", str(case_file), "--speed", "10800",
                           "-o", str(out)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "tight-damper" in proc.stderr and "10800" in proc.stderr
    assert not out.exists() and not list(tmp_path.glob("*.nc*"))


def test_vc_vibration_peaks_where_eq30_puts_them():
    """Section 4.1.1: 900/600 rpm, VC peaks at B_n times the rotating frequency (eq 30)."""
    from rotorstudy.analysis import amplitude_spectrum

    case = case_from_dict(dict(PAPER, integration=dict(steps_per_revolution=128, max_transient_revolutions=40,
                                                       record_revolutions=48),
                               record_nodes=[1, 7, 9, 10, 13, 15]))
    s = build_system(case, 900.0)
    rec, _ = run_operating_point(s)
    f, amp = amplitude_spectrum(rec.t, rec.q)
    df = f[1] - f[0]
    for j, (node, d) in enumerate(rec.dofs):
        if d != "y":
            continue
        fr = 15.0 if node in (1, 7) else 10.0
        bn = 7.2 if node in (1, 7) else 6.75
        f_vc = bn * fr
        window = (f > 0.5 * f_vc) & (f < 1.5 * f_vc)
        band = (f > f_vc - 3 * df) & (f < f_vc + 3 * df)
        # the strongest line within +-50 % is the VC frequency (the Hann window spreads a line over
        # +-1 bin), at least twice any other line there (the other rotor's VC harmonics among them)
        assert abs(f[window][np.argmax(amp[window, j])] - f_vc) <= df, (node, f_vc)
        assert amp[band, j].max() > 2.0 * amp[window & ~band, j].max(), (node, f[band][np.argmax(amp[band, j])])


def test_block_solves_match_dense_solve_for_small_and_large_blocks():
    """Blocks up to 64 DOFs go through a vectorised loop, larger ones through BLAS."""
    from rotorstudy.solver.linear_step import _block_solve, _block_solve_blas, block_inverse

    rng = np.random.default_rng(5)
    for sizes in ([20, 30, 12], [100, 20]):
        starts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        A = np.zeros((starts[-1], starts[-1]))
        for s0, s1 in zip(starts[:-1], starts[1:]):
            A[s0:s1, s0:s1] = rng.normal(size=(s1 - s0, s1 - s0)) + 10 * np.eye(s1 - s0)
        blocks = block_inverse(A, starts)
        rhs = rng.normal(size=starts[-1])
        expected = np.linalg.solve(A, rhs)
        out = np.zeros_like(rhs)
        if max(sizes) > 64:
            _block_solve_blas(starts, blocks, rhs, out, np.zeros(blocks.shape[1]), np.zeros(blocks.shape[1]))
        else:
            _block_solve(starts, blocks, rhs, out)
        assert np.allclose(out, expected, rtol=1e-12, atol=1e-14)


def test_system_at_a_new_speed_like_a_fresh_build():
    """``build_system(..., like=)`` (what a sweep does) equals building the case afresh at that speed."""
    case = case_from_dict(dict(PAPER, rub=dict(enabled=True)))
    first = build_system(case, 9000.0)
    reused = build_system(case, 21000.0, engine=first.engine, like=first)
    fresh = build_system(case, 21000.0, engine=first.engine)
    assert reused.assembly is first.assembly  # the speed-independent parts are shared
    np.testing.assert_array_equal(reused.links.params, fresh.links.params)  # incl. rub reference positions
    np.testing.assert_array_equal(reused.Ct, fresh.Ct)
    assert not np.array_equal(reused.Ct, first.Ct)  # the gyroscopic part follows the speed
    assert reused.dt == fresh.dt
    for key, value in fresh.step_arrays.items():
        np.testing.assert_array_equal(reused.step_arrays[key], value, err_msg=key)


def test_step_kernels_match_dense_linear_algebra(paper_system_short):
    """The step's sparse history product, ``A q``, ``P g`` by column ranges and the small LU
    against their dense NumPy twins on the paper's engine (block order)."""
    from rotorstudy.solver.linear_step import (_add_columns, _effective_product, _history_product, effective_matrix,
                                               history_operator)
    from rotorstudy.solver.link_solve import _lu_factor, _lu_solve

    s = paper_system_short
    sa, a = s.step_arrays, s.assembly
    perm = sa["perm"]
    M, Ct, K = (m[np.ix_(perm, perm)] for m in (a.M, s.Ct, a.K))
    A = effective_matrix(K, Ct, M, sa["scheme"])
    ptr, idx, val, a_val = history_operator(K, Ct, M, A, sa["scheme"])
    af = sa["scheme"].af
    rng = np.random.default_rng(11)
    n = len(perm)
    uw, q, f = rng.normal(size=(n, 2)), rng.normal(size=n), rng.normal(size=n)
    aq = np.zeros(n)
    _effective_product(ptr, idx, a_val, q, aq)
    assert np.allclose(aq, A @ q, rtol=1e-12, atol=1e-12 * np.abs(A @ q).max())
    out = np.zeros(n)
    _history_product(ptr, idx, val, uw, aq, 0.3, f, 0.7, out)
    expected = (M @ uw[:, 0] + Ct @ uw[:, 1]) / (1.0 - af) - 0.3 * (A @ q) + 0.7 * f
    assert np.allclose(out, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())

    g = rng.normal(size=s.B.shape[1])
    base = rng.normal(size=n)
    out = base.copy()
    _add_columns(sa["PT"], sa["p_ranges"], g, out)
    expected = base + sa["PT"].T @ g
    assert np.allclose(out, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())

    J = rng.normal(size=(22, 22))
    J[0, 0] = 0.0  # needs a row exchange
    rhs = rng.normal(size=22)
    for m in (21, 7, 3):  # the substitutions' blocks of four and their remainders
        lu, piv, x = J[:m, :m].T.copy(), np.zeros(m, dtype=np.int64), rhs[:m].copy()
        _lu_factor(lu, piv, np.empty(m))
        _lu_solve(lu, piv, x)
        assert np.allclose(x, np.linalg.solve(J[:m, :m], rhs[:m]), rtol=1e-10, atol=1e-12)
    lu, piv, x = J.T.copy(), np.zeros(22, dtype=np.int64), rhs.copy()  # stored by columns
    _lu_factor(lu, piv, np.empty(22))
    _lu_solve(lu, piv, x)
    assert np.allclose(x, np.linalg.solve(J, rhs), rtol=1e-10, atol=1e-12)
    # the factors are LAPACK's: P A = L U with the pivots' reciprocals on U's diagonal
    import scipy.linalg
    lu_ref, piv_ref = scipy.linalg.lu_factor(J)
    assert np.array_equal(piv, piv_ref)
    ours = lu.T.copy()
    np.fill_diagonal(ours, 1.0 / np.diag(ours))
    assert np.allclose(ours, lu_ref, rtol=1e-10, atol=1e-12 * np.abs(lu_ref).max())
    # the link residual r - r_lin - S g (two rows at a time) and its max norm, odd size too
    from rotorstudy.solver.link_solve import _residual_sum
    for m in (22, 21):
        S, g, r, r_lin = J[:m, :m], rng.normal(size=m), rng.normal(size=m), rng.normal(size=m)
        res = np.empty(m)
        norm = _residual_sum(r, r_lin, S, g, res)
        assert np.allclose(res, r - r_lin - S @ g, rtol=1e-13, atol=1e-13)
        assert norm == np.abs(res).max()
    g[3] = np.nan
    assert _residual_sum(r, r_lin, S, g, res) == np.inf


GROUP2 = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}
RIG = Path(__file__).resolve().parents[1] / "examples" / "rub_rig" / "engine.yaml"


@pytest.mark.parametrize("doc", [
    dict(PAPER, supports=dict(PAPER["supports"], springs=GROUP2), bearing_clearance=1e-6, rub=dict(enabled=True)),
    dict(PAPER, supports=dict(variant="linear"), rub=dict(enabled=True, k_c=2e8)),
    dict(engine=str(RIG), supports=dict(sfds=["sfd_drive"]), unbalance=[dict(node=4, value=2e-5)],
         record_nodes=[4], rub=dict(enabled=True)),
], ids=["paper-nonlinear-rub", "paper-linear-rub", "rig-rub"])
def test_static_equilibrium_balances_the_forces_and_centres_the_rub(doc):
    """The gravity load is balanced (a part in 1e9), and the rub's reference position is the
    disk-casing position of the same engine at rest without the rub: a line search that found
    no descent used to be taken for convergence, leaving a rotor hanging inside its bearing
    clearance and, in the paper's nonlinear-support rub cases, the blade gap 1.9 um off."""
    from rotorstudy.forces.links import RUB
    from rotorstudy.solver.system import static_equilibrium

    s = build_system(case_from_dict(doc), 10000.0)
    q = static_equilibrium(s)
    zero = np.zeros(s.n)
    g, _, _, _ = s.link_state(q, zero, np.zeros(len(s.omegas)))
    res = s.assembly.f_gravity + s.B @ g - s.assembly.K @ q
    assert np.abs(res).max() <= 1e-9 * np.abs(s.assembly.f_gravity).max()
    free = build_system(case_from_dict(dict(doc, rub=dict(enabled=False))), 10000.0)
    q0 = static_equilibrium(free)
    rub = int(np.nonzero(s.links.kinds == RUB)[0][0])
    col = s.B[:, 2 * rub:2 * rub + 2]
    assert np.allclose(s.links.params[rub, 8:10], col.T @ q0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("doc", [dict(PAPER, rub=dict(enabled=True)),
                                 dict(PAPER, supports=dict(variant="linear"), rub=dict(enabled=True, k_c=2e8))],
                         ids=["nonlinear-supports", "linear-supports"])
def test_fused_and_sparse_linear_parts_give_the_same_step(doc):
    """The two forms of the step's linear part (sparse history product and block solve, or two
    dense block products with A^-1 M and A^-1 Ct) are the same arithmetic reordered, but for where
    the fused form takes the last step's link loads from: that step's link equation
    (:func:`~rotorstudy.solver.linear_step.link_predictors_after_solve`), which holds to the
    Newton tolerance. So, with the link equations solved to 1e-16 m, 400 steps from the static
    equilibrium agree to rounding, gravity, unbalances and links included. Rounding
    differences grow where the rings rattle in their clearance, so "to rounding" is measured on
    the system itself: the sparse form from a start moved by 1e-15 of itself, times ten, in the
    most sensitive of three directions of that move (how much a perturbation grows depends on its
    direction: one direction alone gave 1.7e-13 m in one full-suite run, within 1.3 % of the
    fused form's difference, and 3e-12 m run alone). At the case's own tolerance the two forms
    differ by less than that tolerance moves the sparse form itself (measured: 0.50 and 0.31 of it,
    nonlinear and linear supports; allowed: twice)."""
    from rotorstudy.solver import set_time_step

    def run(fused, pattern=None, tol=1e-16):
        s = build_system(case_from_dict(doc), 21000.0)
        set_time_step(s, s.steps_per_revolution, fused=fused)
        assert (s.step_arrays["blk_hist"].shape[0] > 0) == fused
        st = start_state(s)
        if pattern is not None:
            st.q *= 1.0 + 1e-15 * pattern(np.arange(st.q.size))
        advance(s, st, 400, newton_tol=tol)
        return st

    sparse, fused = run(False), run(True)
    nudged = [run(False, p) for p in (np.cos, np.sin, lambda k: (-1.0) ** k)]
    moved, speed = np.abs(sparse.q).max(), np.abs(sparse.v).max()
    dq = max(np.abs(n.q - sparse.q).max() for n in nudged)
    dv = max(np.abs(n.v - sparse.v).max() for n in nudged)
    assert np.abs(fused.q - sparse.q).max() < max(1e-9 * moved, 10 * dq)
    assert np.abs(fused.v - sparse.v).max() < max(1e-8 * speed, 10 * dv)
    own_sparse, own_fused = run(False, tol=None), run(True, tol=None)
    assert np.abs(own_fused.q - own_sparse.q).max() < 2.0 * np.abs(own_sparse.q - sparse.q).max()


def test_fused_history_kernels_match_dense_linear_algebra(paper_system_short):
    """``_fused_history`` and ``_add_harmonic_response`` against ``A^-1`` applied densely."""
    from rotorstudy.solver.linear_step import (_add_harmonic_response, _fused_history,
                                               block_inverse, effective_matrix, fused_history_operator,
                                               harmonic_columns)

    s = paper_system_short
    sa, a = s.step_arrays, s.assembly
    perm, starts = sa["perm"], sa["blk_start"]
    M, Ct, K = (m[np.ix_(perm, perm)] for m in (a.M, s.Ct, a.K))
    A = effective_matrix(K, Ct, M, sa["scheme"])
    af = sa["scheme"].af
    H = fused_history_operator(M, Ct, A, starts, sa["scheme"])
    rng = np.random.default_rng(3)
    n = len(perm)
    uw, q, qf = rng.normal(size=(2, n)), rng.normal(size=n), rng.normal(size=n)
    out = np.zeros(n)
    _fused_history(starts, H, uw, q, 0.3, qf, out)
    Ainv = np.linalg.inv(A)
    expected = Ainv @ (M @ uw[0] + Ct @ uw[1]) / (1.0 - af) - 0.3 * q + qf
    assert np.allclose(out, expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())

    cols = harmonic_columns(block_inverse(A, starts), starts, sa["exc_dofs"])
    t, coef, t1, coef1 = 1.3e-3, 0.7, 1.35e-3, 1.0
    out = np.zeros(n)
    _add_harmonic_response(out, coef, t, coef1, t1, sa["exc_dofs"], cols, s.exc_amp, s.exc_omega, s.exc_phase, starts)
    f = np.zeros(n)
    for (ix, iy), amp, om, ph in zip(sa["exc_dofs"], s.exc_amp, s.exc_omega, s.exc_phase):
        for c, tt in ((coef, t), (coef1, t1)):
            f[ix] += c * amp * np.cos(om * tt + ph)
            f[iy] += c * amp * np.sin(om * tt + ph)
    expected = Ainv @ f
    assert np.allclose(out, expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())


def test_linearised_bearing_stiffness_is_the_exact_cage_average(tmp_path):
    """A rigid rotor hanging by gravity on two 8-ball bearings with 20 um clearance: few balls
    carry it, each from the angle where it enters its clearance, where the Hertz stiffness grows
    from zero as sqrt(overlap). The linearised stiffness is the average over the cage, which for
    N identical balls is (N / 2 pi) times the integral over one turn of one ball's stiffness
    c n max(x cos b + y sin b - c0, 0)^(n-1) (cos b, sin b)(cos b, sin b)^T, computed here by
    adaptive quadrature between the contact angles: the two agree to 1e-4 (16 cage positions
    were 3.4 % low)."""
    import yaml
    from scipy.integrate import quad

    from rotorstudy.solver.linearised import linearised_links
    from rotorstudy.solver.system import static_equilibrium

    doc = yaml.safe_load((DATA / "single_rotor.yaml").read_text())
    doc["gravity"] = dict(g=9.81, source="assumed")
    for b in doc["bearings"]:
        b.update(n_rolling=8, clearance=20e-6)
    path = tmp_path / "rig.yaml"
    path.write_text(yaml.safe_dump(doc))
    case = case_from_dict(dict(engine=str(path), supports=dict(variant="nonlinear"), record_nodes=[3]))
    s = build_system(case, 6000.0)
    q = static_equilibrium(s)
    lin = linearised_links(s, q)
    r = s.B.T @ q
    for l, name in enumerate(s.links.names):
        b = next(x for x in s.engine.bearings if x.name == name)
        x, y = r[2 * l], r[2 * l + 1]
        e, phi = np.hypot(x, y), np.arctan2(y, x)
        assert e > b.clearance  # hanging in contact
        half = np.arccos(b.clearance / e)  # contact for |beta - phi| < half

        def avg(f):
            val, _ = quad(lambda t: b.c_b * b.exponent * (x * np.cos(t) + y * np.sin(t) - b.clearance)
                          ** (b.exponent - 1) * f(t), phi - half, phi + half, epsabs=0, epsrel=1e-10, limit=200)
            return b.n_rolling / (2 * np.pi) * val

        exact = np.array([[avg(lambda t: np.cos(t) ** 2), avg(lambda t: np.cos(t) * np.sin(t))],
                          [avg(lambda t: np.cos(t) * np.sin(t)), avg(lambda t: np.sin(t) ** 2)]])
        np.testing.assert_allclose(lin.k_links[l], exact, rtol=1e-4, atol=1e-4 * np.abs(exact).max())


def test_run_reports_progress_to_a_pipe(tmp_path):
    """`rotorstudy run ... > file`: the output says at once what runs, then its verdict and the
    step used (a file or a pipe gets lines, not a terminal's bar)."""
    case_file = tmp_path / "rig.yaml"
    case_file.write_text(f"engine: {DATA / 'single_rotor.yaml'}\nname: rig\nunbalance: [{{node: 3, value: 1.0e-5}}]\n"
                         "integration: {max_transient_revolutions: 60}\nrecord_nodes: [3]\n")
    proc = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "run", str(case_file), "--speed", "6000",
                           "-o", str(tmp_path / "o.nc")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("rotorstudy run ") and "loading the solver" in lines[0]  # before the imports
    assert any(l.startswith("case 'rig' at 6000 rpm: static equilibrium, then integrating") for l in lines)
    assert any("time step" in l and "steps per revolution" in l for l in lines)


def test_the_minimum_transient_reports_its_progress(tmp_path):
    """A case with `min_transient_revolutions` reports progress through that phase too (it ran
    as one block before, with nothing to show until its first test): at every test interval,
    residuals NaN (no test yet), then at every test."""
    case_file = tmp_path / "rig.yaml"
    case_file.write_text(f"engine: {DATA / 'single_rotor.yaml'}\nname: rig\nunbalance: [{{node: 3, value: 1.0e-5}}]\n"
                         "integration: {min_transient_revolutions: 40, max_transient_revolutions: 80}\nrecord_nodes: [3]\n")
    from rotorstudy.solver import build_system, load_case, run_operating_point

    calls = []
    system = build_system(load_case(case_file), 6000.0)
    run_operating_point(system, progress=lambda *a: calls.append(a))
    early = [c for c in calls if np.isnan(c[2])]
    assert len(early) >= 4, calls
    assert early[-1][0] == pytest.approx(40.0, abs=1.0 / system.steps_per_revolution)
    assert [c[0] for c in early] == sorted(c[0] for c in early)
    assert all(np.isfinite(c[2]) for c in calls[len(early):]) and len(calls) > len(early)


def test_integration_options_are_typed_checked_once_and_shared_unchanged(tmp_path):
    """The case's integration block becomes a frozen, typed IntegrationOptions; a tightened
    Newton tolerance for one call (advance(newton_tol=...)) leaves the shared case as it was,
    and advance returns its work instead of writing it on the system."""
    import dataclasses

    from rotorstudy.io import WORK_COUNTS as DATASET_WORK_COUNTS
    from rotorstudy.solver.case import CaseError, IntegrationOptions
    from rotorstudy.solver.stepping import WORK_COUNTS

    opts = IntegrationOptions.from_mapping({"steps_per_revolution": 128, "max_transient_revolutions": 50})
    assert isinstance(opts.steps_per_revolution, int) and isinstance(opts.max_transient_revolutions, float)
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.newton_tol = 1.0
    assert dataclasses.replace(opts, newton_max=5).newton_max == 5 and opts.newton_max == 30
    with pytest.raises(CaseError, match="integration.newton_max"):
        IntegrationOptions(newton_max=2.5)
    with pytest.raises(TypeError):
        IntegrationOptions.from_mapping({"newton_tolerance": 1e-9})
    assert tuple(WORK_COUNTS) == tuple(DATASET_WORK_COUNTS)

    s, _ = free_vibration_system(tmp_path, damped=True, rho_inf=0.5, steps=64)
    before = s.case.integration
    st = start_state(s)
    run = advance(s, st, 50, newton_tol=1e-14)
    assert s.case.integration is before and s.case.integration.newton_tol == 1e-10
    assert run.work["steps"] == 50 and set(run.work) == set(WORK_COUNTS)
    assert not hasattr(s, "run_stats")


def test_the_stepper_and_the_steady_state_test_read_options_apart():
    """The integration block's keys split into what the stepper reads and what the steady-state
    test reads, each key in one of them; the step's module asks only for the first, the test's
    modules only for the second (their sources name no option of the other)."""
    import ast
    import dataclasses

    from rotorstudy.solver import case, operating_point, steady_state, stepping

    opts = case.IntegrationOptions(newton_tol=1e-11, settle_tolerance=0.004)
    stepper, steady = opts.stepper, opts.steady_state
    names = [f.name for f in dataclasses.fields(case.IntegrationOptions)]
    assert sorted(case.STEPPER_KEYS + case.STEADY_STATE_KEYS) == sorted(names)
    assert stepper.newton_tol == 1e-11 and steady.settle_tolerance == 0.004
    assert not hasattr(stepper, "settle_tolerance") and not hasattr(steady, "newton_tol")
    for module, foreign in ((stepping, case.STEADY_STATE_KEYS), (steady_state, case.STEPPER_KEYS),
                            (operating_point, case.STEPPER_KEYS)):
        tree = ast.parse(open(module.__file__).read())
        used = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute) and (
            (isinstance(n.value, ast.Name) and n.value.id == "integ")
            or (isinstance(n.value, ast.Attribute) and n.value.attr in ("integration", "stepper", "steady_state")))}
        assert not used & set(foreign), (module.__name__, used & set(foreign))

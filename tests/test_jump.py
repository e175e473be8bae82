"""The jump phenomenon of a squeeze-film damper, against the closed form.

A rigid rotor on two stiff linear bearings in outer rings; each ring sits on a centring spring
to ground and a short-bearing pi-film SFD against a heavy housing on a stiff mount. No gravity,
so the rings are centred, and the synchronous response is a circular centred orbit. The film
force on such an orbit is computed here from the short-bearing pressure alone (quadrature of the
positive pressure; no rotorstudy code), and the orbit's amplitude equation has three roots over
a band of speeds, the middle one unstable: a run-up follows the upper branch to its fold and
drops, a run-down follows the lower one and jumps up.
"""
import warnings

import numpy as np
import pytest
import yaml
from scipy.integrate import IntegrationWarning, quad
from scipy.optimize import brentq

from rotorstudy.analysis.regimes import REGIMES, VERDICTS
from rotorstudy.study.sweep import final_state, sweep_chunk

# the rig (SI): film, rotor half mass (per bearing), ring, housing, bearing / cage / mount
# stiffness and damping, unbalance per side
RIG = dict(mu=0.004, R=0.04, L=0.012, C=2e-4, m1=5.0, m_r=0.5, m_h=50.0, k_b=2e8, c_b=2000.0, k_s=2.0e6,
           k_h=2e9, c_h=400.0, U=2e-4)
SHAFT = dict(length=0.05, od=0.05, id=0.0)  # two elements; E = 1000 x steel: a rigid rotor
RHO = 7850.0
GRID = np.arange(3000.0, 12001.0, 600.0)
TOL = 0.0025  # the case's settle_tolerance (the default)


def film_force(eps, w, p=RIG):
    """``(F_r, F_t)`` of the pi film on a journal whirling at ``w`` on a centred circle of radius
    ``eps C``: radial (outward positive) and tangential (in the whirl's sense) components,
    from the short-bearing pressure ``p = 6 mu dh/dt (z^2 - L^2/4) / h^3`` where it is positive."""
    def pressure(psi):  # integrated over the length: mu L^3 (-dh/dt) / h^3
        return p["mu"] * p["L"] ** 3 * eps * w * np.sin(psi) / (p["C"] ** 2 * (1 - eps * np.cos(psi)) ** 3)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        fr = -p["R"] * quad(lambda s: pressure(s) * np.cos(s), 0.0, np.pi, epsabs=0.0, epsrel=1e-12, limit=200)[0]
        ft = -p["R"] * quad(lambda s: pressure(s) * np.sin(s), 0.0, np.pi, epsabs=0.0, epsrel=1e-12, limit=200)[0]
    return fr, ft


def synchronous_response(eps, w, p=RIG):
    """Complex amplitudes (rotor, ring, housing) of one side's forward synchronous response when
    the film acts as the complex stiffness of its circular orbit of radius ``eps C``."""
    fr, ft = film_force(eps, w, p)
    g = (fr + 1j * ft) / (eps * p["C"])  # film force = g (z_ring - z_housing)
    kb, kh = p["k_b"] + 1j * w * p["c_b"], p["k_h"] + 1j * w * p["c_h"]
    A = np.array([[kb - p["m1"] * w * w, -kb, 0.0],
                  [-kb, kb + p["k_s"] - p["m_r"] * w * w - g, g],
                  [0.0, g, kh - p["m_h"] * w * w - g]], complex)
    return np.linalg.solve(A, np.array([p["U"] * w * w, 0.0, 0.0], complex))


def orbits(rpm, p=RIG):
    """Every circular centred orbit at ``rpm``: ``[(eps, rotor radius m)]``, by eccentricity."""
    w = rpm * np.pi / 30.0

    def mismatch(eps):
        z = synchronous_response(eps, w, p)
        return abs(z[1] - z[2]) / p["C"] - eps

    # the upper two roots lie within 0.003 of each other near the fold: a fine grid there
    grid = np.concatenate([np.linspace(1e-4, 0.85, 100, endpoint=False), np.linspace(0.85, 0.98, 300)])
    r = [mismatch(e) for e in grid]
    roots = [brentq(mismatch, a, b, xtol=1e-13) for a, b, ra, rb in zip(grid[:-1], grid[1:], r[:-1], r[1:])
             if ra * rb < 0]
    return [(e, abs(synchronous_response(e, w, p)[0])) for e in roots]


def stable_orbits(rpm):
    """The stable orbits: all of a single root, the outer two of three (the middle one is the
    saddle between them)."""
    o = orbits(rpm)
    return [o[0], o[-1]] if len(o) == 3 else o


def followed_branch(rpms):
    """The rotor radius a quasi-static sweep over ``rpms`` follows: at each speed the stable orbit
    nearest the one before (a jump where that branch ends)."""
    out, last = [], None
    for rpm in rpms:
        cands = stable_orbits(rpm)
        pick = cands[0] if last is None else min(cands, key=lambda o: abs(o[0] - last))
        out.append(pick[1])
        last = pick[0]
    return np.array(out)


def folds(lo=6000.0, hi=11000.0, step=250.0, tol=5.0):
    """Speeds where the number of orbits changes (the ends of the band of three), each bisected
    to ``tol`` rpm from a scan every ``step`` rpm."""
    rpms = np.arange(lo, hi + step / 2, step)
    n = [len(orbits(r)) for r in rpms]
    out = []
    for i in np.nonzero(np.diff(n))[0]:
        a, b, na = rpms[i], rpms[i + 1], n[i]
        while b - a > tol:
            m = 0.5 * (a + b)
            a, b = (m, b) if len(orbits(m)) == na else (a, m)
        out.append(0.5 * (a + b))
    return out


def rig_doc():
    src = "assumed: jump benchmark (tests/test_jump.py)"
    p = RIG
    shaft_mass = RHO * np.pi * (SHAFT["od"] / 2) ** 2 * 2 * SHAFT["length"]

    def bearing(name, a, b):
        return dict(name=name, nodes=[a, b], kxx=p["k_b"], kxy=0.0, kyx=0.0, kyy=p["k_b"], cxx=p["c_b"], cxy=0.0,
                    cyx=0.0, cyy=p["c_b"], source=src)

    def side(i, z):
        ring, housing = 11 + i, 21 + i
        return (dict(node=ring, name=f"ring{i}", mass=p["m_r"], z=z, source=src),
                dict(node=housing, name=f"housing{i}", mass=p["m_h"], z=z, source=src),
                dict(name=f"cage{i}", nodes=[ring, "ground"], kx=p["k_s"], ky=p["k_s"], source=src),
                dict(name=f"mount{i}", nodes=[housing, "ground"], kx=p["k_h"], ky=p["k_h"], cx=p["c_h"], cy=p["c_h"],
                     source=src),
                dict(name=f"sfd{i}", ring=ring, housing=housing, mu=p["mu"], radius=p["R"], length=p["L"],
                     clearance=p["C"], source=src))

    sides = [side(0, 0.0), side(1, 2 * SHAFT["length"])]
    return dict(
        name="SFD jump rig", spools={"rotor": dict(speed_ratio=1.0, source=src)},
        components=[dict(name="rotor", spool="rotor", nodes=[1, 2, 3],
                         material=dict(E=2.1e14, nu=0.3, rho=RHO, source=src),
                         rayleigh=dict(alpha=0.0, beta=0.0, source=src),
                         elements=[dict(SHAFT, source=src), dict(SHAFT, source=src)])],
        disks=[dict(node=2, mass=2 * p["m1"] - shaft_mass, Id=0.03, Ip=0.05, source=src)],
        point_masses=[s[k] for s in sides for k in (0, 1)],
        springs=[s[k] for s in sides for k in (2, 3)],
        sfds=[s[4] for s in sides],
        linear_bearings=[bearing("bearing0", 1, 11), bearing("bearing1", 3, 12)])


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    path = tmp_path_factory.mktemp("jump") / "rig.yaml"
    path.write_text(yaml.safe_dump(rig_doc()))
    return path


def _case(rig, steps=256):
    return dict(engine=str(rig), supports=dict(variant="nonlinear"), unbalance=[dict(node=2, value=2 * RIG["U"])],
                record_nodes=[2], integration=dict(steps_per_revolution=steps, max_time_step=1.0))


def _radius(ds):
    return ds["peak_to_peak"].sel(node=2, direction="x").values / 2


@pytest.fixture(scope="module")
def sweeps(rig):
    """Run-up and run-down at the studies' step and at half of it (the step-refinement error)."""
    out = {}
    for steps in (256, 512):
        for direction, grid in (("up", GRID), ("down", GRID[::-1])):
            out[direction, steps] = sweep_chunk(_case(rig, steps), grid, 400.0, f"jump/{direction}")
    return out


def test_the_closed_form_has_a_band_of_three_orbits():
    lo, hi = folds()
    assert 6800 < lo < 7000 and 9600 < hi < 9800  # the grid has speeds inside the band and either side
    assert len(orbits(8400.0)) == 3 and len(orbits(6000.0)) == 1 and len(orbits(10800.0)) == 1


@pytest.mark.parametrize("direction", ["up", "down"])
def test_every_speed_is_settled_on_the_branch_its_sweep_follows(sweeps, direction):
    """The verdict right both ways: every speed of both sweeps is called settled (before, the
    centred linearisation's decay time of the film, 14 times the orbit's own above 12000 rpm,
    left periodic orbits unsettled or irregular), and each lies on the stable closed-form orbit
    its sweep direction follows, within three times the step-refinement change (256 -> 512 steps
    per revolution) plus what the settled test leaves of a transient (1.6 x settle_tolerance of
    the peak-to-peak); a settled speed is classified periodic (the verdict and the classifier
    agree)."""
    ds, fine = sweeps[direction, 256], sweeps[direction, 512]
    grid = ds["rpm"].values
    expected = followed_branch(grid)
    a, a_fine = _radius(ds), _radius(fine)
    settled = ds["verdict"].values == VERDICTS.index("settled")
    assert settled.all(), list(zip(grid[~settled], ds["verdict"].values[~settled]))
    bound = 3 * np.abs(a - a_fine) + 1.6 * TOL * 2 * a
    wrong = settled & ~(np.abs(a - expected) <= bound)
    assert not wrong.any(), list(zip(grid[wrong], a[wrong], expected[wrong]))
    assert all(REGIMES[c] == "period-1" for c in ds["regime_code"].sel(node=2).values[settled])


def test_jumps_fall_within_one_grid_step_of_the_folds(sweeps):
    """The run-up drops where the upper branch ends, the run-down jumps up where the lower one ends
    (the largest fall, or rise, of the amplitude from one speed of the sweep to the next)."""
    lo, hi = folds()
    step = GRID[1] - GRID[0]
    for direction, fold, sign in (("up", hi, -1.0), ("down", lo, 1.0)):
        ds = sweeps[direction, 256]
        a, rpm = _radius(ds), ds["rpm"].values
        jump = int(np.argmax(sign * np.diff(a)))
        assert abs(a[jump + 1] - a[jump]) > 0.4 * max(a[jump], a[jump + 1])  # a jump (here 49-75 %), not a slope
        assert min(rpm[jump], rpm[jump + 1]) - 1e-9 <= fold <= max(rpm[jump], rpm[jump + 1]) + 1e-9, (fold, rpm[jump])
        assert abs(rpm[jump + 1] - rpm[jump]) == step


def test_a_chained_chunk_boundary_inside_the_band_keeps_the_branch(rig, sweeps):
    """The run-up split into two chunks with the boundary inside the band: the second chunk,
    started from the first one's final state, is on the upper branch like the one-chunk run-up
    (to rounding: the same steps); started from the static equilibrium it lands on the lower one."""
    whole = sweeps["up", 256]
    cut = int(np.searchsorted(GRID, 8400.0))
    first = sweep_chunk(_case(rig), GRID[:cut], 400.0, "jump/up")
    chained = sweep_chunk(_case(rig), GRID[cut:], 400.0, "jump/up", start=final_state(first))
    static = sweep_chunk(_case(rig), GRID[cut:], 400.0, "jump/up")
    np.testing.assert_allclose(_radius(chained), _radius(whole)[cut:], rtol=1e-9)
    assert "continued" in chained.attrs["first_speed_start"] and "static" in static.attrs["first_speed_start"]
    upper = followed_branch(GRID)[cut]
    lower = stable_orbits(GRID[cut])[0][1]
    assert abs(_radius(chained)[0] - upper) < 0.01 * upper
    assert abs(_radius(static)[0] - lower) < 0.01 * lower


def test_a_speed_past_the_fold_is_not_settled_mid_jump(rig):
    """From the upper branch at 9600 rpm to 10200 rpm, past the fold: the orbit falls to the lower
    branch. With the decay time that sets the test's horizon underestimated (as the centred
    linearisation does near a fold), the residuals stay level for a while mid-fall; that is
    never a settled state (before: 'settled' after 30 revolutions, residual 0.39, 68 % above the
    branch), nor irregular motion: the verdict waits for the branch it falls to."""
    from rotorstudy.solver import build_system, case_from_dict, restart_state, run_operating_point

    up = sweep_chunk(_case(rig), [6000.0, 7800.0, 9600.0], 400.0, "jump/up")
    lower = stable_orbits(10200.0)[0][1]
    s = build_system(case_from_dict(_case(rig)), 10200.0)
    rec, _ = run_operating_point(s, restart_state(s, final_state(up)), decay_time=0.002)
    a = (rec.q[:, 0].max() - rec.q[:, 0].min()) / 2
    assert rec.settling.verdict in ("settled", "unsettled")
    if rec.settling.settled:
        assert rec.settling.residual <= TOL
        assert abs(a - lower) <= 1.6 * TOL * 2 * a


def test_an_sfd_case_reaches_its_speed_on_the_run_up_branch(rig):
    """Where two responses coexist (8400 rpm, inside the band), an SFD case run as the SFD study
    runs it (a run-up through six steps below, from the static equilibrium) ends on the upper
    branch, and its static start on the lower one: the table gets both, labelled."""
    from rotorstudy.study.sfd import sfd_case, vibration_amplitude

    ramp = [8400.0 - 600.0 * k for k in range(6, 0, -1)]
    ds = sfd_case(_case(rig), 8400.0, ramp, "jump/sfd")
    low, high = (o[1] for o in stable_orbits(8400.0))
    up, static = vibration_amplitude(ds, 2, "run_up"), vibration_amplitude(ds, 2, "static")
    assert abs(up / 2 - high) < 0.01 * high and abs(static / 2 - low) < 0.01 * low
    assert "run-up" in ds.attrs["start"]


def test_run_ups_that_begin_alike_run_their_common_speeds_once_and_reach_what_each_reaches_alone(rig, monkeypatch):
    """The SFD study's two evaluation speeds are reached by run-ups whose paths begin with the
    same speeds: run together (``run_ups``, ``sfd_cases``), each ends in bitwise the state and the
    record it reaches run alone, and the common speeds are integrated once (5 speeds run
    instead of 3 + 4)."""
    import rotorstudy.study.sweep as sweep
    from rotorstudy.study.sfd import sfd_case, sfd_cases

    runs = []
    real = sweep.run_operating_point
    monkeypatch.setattr(sweep, "run_operating_point", lambda system, *a, **k: runs.append(system.rpm) or real(system, *a, **k))
    case = _case(rig)
    ramps = {"low": [7200.0, 7800.0], "high": [7200.0, 7800.0, 8400.0]}
    together = sweep.run_ups(case, {"low": ramps["low"] + [8000.0], "high": ramps["high"] + [9000.0]}, "jump/ups")
    assert len(runs) == 5
    for key, rpm in (("low", 8000.0), ("high", 9000.0)):
        _, _, alone = sweep.run_up_operating_point(case, rpm, ramps[key], "jump/up")
        rec = together[key][1]
        assert np.array_equal(rec.q, alone.q) and np.array_equal(rec.t, alone.t)
    assert len(runs) == 5 + 3 + 4
    ds = sfd_cases(case, {"low": (8000.0, ramps["low"], None), "high": (9000.0, ramps["high"], None)}, "jump/sfd")
    one = sfd_case(case, 9000.0, ramps["high"], "jump/sfd")
    assert np.array_equal(ds["high"]["peak_to_peak"].values, one["peak_to_peak"].values)
    assert np.array_equal(ds["high"]["static_peak_to_peak"].values, one["static_peak_to_peak"].values)


def test_the_sfd_limit_stops_the_run_at_the_step_that_reaches_it(rig):
    """The run-up from rest at 8400 rpm passes an eccentricity ratio of 0.3 (its orbit: 0.9 on the
    upper branch): with ``sfd_eps_limit`` 0.3 one call of 3000 steps stops at the step whose link
    solve reaches it, the same time the run stepped one step a call stops at (before, the call's
    end was reported, not the crossing)."""
    import re

    from rotorstudy.solver import SimulationError, advance, build_system, case_from_dict, start_state

    doc = _case(rig)
    doc["integration"] = dict(doc["integration"], sfd_eps_limit=0.3)
    s = build_system(case_from_dict(doc), 8400.0)

    def failure_time(slice_steps):
        st = start_state(s)
        with pytest.raises(SimulationError, match="damper clearance") as err:
            for _ in range(3000 // slice_steps):
                advance(s, st, slice_steps)
        return float(re.search(r"diverged at t = ([0-9.eE+-]+) s", str(err.value)).group(1))

    whole, stepped = failure_time(3000), failure_time(1)
    assert whole == stepped and whole < 3000 * s.dt * 0.99

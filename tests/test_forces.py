"""Nonlinear link forces against closed forms, quadrature and their NumPy twins."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorstudy.forces import (ForceInputError, bearing_force, bearing_kernel, rub_force, rub_kernel,
                               sfd_force, sfd_kernel)
from rotorstudy.forces import bearing_force_reference, rub_force_reference, sfd_force_reference

SFD = dict(mu=3.8e-3, radius=0.04, length=0.015, clearance=2e-4)
BALL = dict(omega=1000.0, n_rolling=18, c_b=1.5e10, clearance=1e-6, r_inner=0.025, r_outer=0.0375, exponent=1.5)
ROLLER = dict(BALL, exponent=10 / 9)
RUB = dict(omega=1130.0, n_blades=20, k_c=1e9, friction=0.3, gap=1e-6, depth=5e-6, angle=math.pi,
           half_width=math.radians(5))

um = st.floats(-20e-6, 20e-6)


# ---------------------------------------------------------------- SFD
@pytest.mark.parametrize("eps", [0.001, 0.03, 0.049, 0.051, 0.2, 0.5, 0.8, 0.9, 0.95])
@pytest.mark.parametrize("angle", [0.0, 1.0, -2.5, math.pi])
def test_sfd_centred_circular_orbit_closed_form(eps, angle):
    C, Om = SFD["clearance"], 700.0
    er = np.array([math.cos(angle), math.sin(angle)])
    et = np.array([-er[1], er[0]])
    x, y = eps * C * er
    vx, vy = eps * C * Om * et
    f = np.array(sfd_force(x, y, vx, vy, **SFD))
    k = SFD["mu"] * SFD["radius"] * SFD["length"] ** 3 / C**2
    fr = -k * 2 * eps**2 * Om / (1 - eps**2) ** 2
    ft = -k * math.pi * eps * Om / (2 * (1 - eps**2) ** 1.5)
    assert f @ er == pytest.approx(fr, rel=1e-9)
    assert f @ et == pytest.approx(ft, rel=1e-9)


@settings(max_examples=150, deadline=None)
@given(eps=st.floats(0.0, 0.95), phi=st.floats(-math.pi, math.pi), vx=st.floats(-0.2, 0.2), vy=st.floats(-0.2, 0.2))
def test_sfd_matches_quadrature_of_positive_pressure(eps, phi, vx, vy):
    if math.hypot(vx, vy) < 1e-6:
        return
    C = SFD["clearance"]
    x, y = eps * C * math.cos(phi), eps * C * math.sin(phi)
    f = np.array(sfd_force(x, y, vx, vy, **SFD))
    ref = np.array(sfd_force_reference(x, y, vx, vy, **SFD))
    assert np.linalg.norm(f - ref) <= 1e-6 * np.linalg.norm(ref) + 1e-12


@pytest.mark.parametrize("eps", [0.0, 1e-6, 3e-4, 0.013, 0.03, 0.0499])
def test_sfd_small_eccentricity_series_matches_the_general_series_and_quadrature(eps):
    """Below eps 0.05 the film integrals come from the half film's own series, stopped where its
    terms no longer count: the same sums as the general 16-term series over that interval (to
    rounding), and the force the quadrature of the positive pressure gives."""
    from rotorstudy.forces.sfd import _half_film_series, _sommerfeld_series

    C = SFD["clearance"]
    for rel in np.linspace(-math.pi, math.pi, 13):
        c, s = math.cos(rel), math.sin(rel)
        ours = np.array(_half_film_series(eps, c, s))
        general = np.array(_sommerfeld_series(eps, s, -c, -s, c, math.pi))
        assert np.abs(ours - general).max() <= 1e-15 * np.abs(general).max()
        x, y = eps * C * math.cos(0.3), eps * C * math.sin(0.3)
        vx, vy = 0.05 * math.cos(0.3 + rel), 0.05 * math.sin(0.3 + rel)
        f = np.array(sfd_force(x, y, vx, vy, **SFD))
        ref = np.array(sfd_force_reference(x, y, vx, vy, **SFD))
        assert np.linalg.norm(f - ref) <= 1e-9 * np.linalg.norm(ref)


@settings(max_examples=200, deadline=None)
@given(eps=st.floats(0.0, 0.97), phi=st.floats(-4, 4), vx=st.floats(-1, 1), vy=st.floats(-1, 1))
def test_sfd_never_does_positive_work(eps, phi, vx, vy):
    C = SFD["clearance"]
    x, y = eps * C * math.cos(phi), eps * C * math.sin(phi)
    fx, fy, dxx, dxy, dyy, e = sfd_kernel(x, y, vx, vy, *SFD.values())
    assert fx * vx + fy * vy <= 1e-15
    # the film damping matrix is symmetric positive semi-definite
    assert dxx >= 0 and dyy >= 0 and dxx * dyy - dxy * dxy >= -1e-9 * (dxx * dyy + 1e-30)


def test_sfd_damping_matrix_is_velocity_jacobian():
    C = SFD["clearance"]
    x, y, vx, vy = 0.3 * C, -0.2 * C, 0.02, 0.05
    _, _, dxx, dxy, dyy, _ = sfd_kernel(x, y, vx, vy, *SFD.values())
    h = 1e-7
    jac = np.zeros((2, 2))
    for j, (dvx, dvy) in enumerate([(h, 0), (0, h)]):
        fp = np.array(sfd_force(x, y, vx + dvx, vy + dvy, **SFD))
        fm = np.array(sfd_force(x, y, vx - dvx, vy - dvy, **SFD))
        jac[:, j] = (fp - fm) / (2 * h)
    assert np.allclose(-jac, [[dxx, dxy], [dxy, dyy]], rtol=1e-6)


@pytest.mark.parametrize("eps, phi, vdir", [(0.0, 0.0, 0.3), (0.02, 1.0, -2.0), (0.3, -0.4, 2.9), (0.6, 2.0, 0.1),
                                             (0.8, -2.5, -1.2), (0.9, 0.7, 2.2)])
def test_sfd_position_stiffness_is_the_position_jacobian(eps, phi, vdir):
    """The film's position stiffness (for the exact tangent of a step) is ``-dF/dx`` of the
    closed-form force to 1e-7 (central differences of 1e-5 C, whose own error is below that),
    and of the independent quadrature of the film pressure to 1e-5; symmetric; zero without squeeze."""
    from rotorstudy.forces.sfd import sfd_film_stiffness

    C = SFD["clearance"]
    x, y = eps * C * math.cos(phi), eps * C * math.sin(phi)
    vx, vy = 0.05 * math.cos(vdir), 0.05 * math.sin(vdir)
    scale = SFD["mu"] * SFD["radius"] * SFD["length"] ** 3 / C**3
    k = np.array(sfd_film_stiffness(x, y, vx, vy, scale, 1.0 / C)).reshape(2, 2)
    h = 1e-5 * C
    fd = np.zeros((2, 2))
    ref = np.zeros((2, 2))
    for c, (dx, dy) in enumerate([(h, 0.0), (0.0, h)]):
        fd[:, c] = -(np.array(sfd_force(x + dx, y + dy, vx, vy, **SFD)) - np.array(sfd_force(x - dx, y - dy, vx, vy, **SFD))) / (2 * h)
        ref[:, c] = -(np.array(sfd_force_reference(x + dx, y + dy, vx, vy, **SFD))
                      - np.array(sfd_force_reference(x - dx, y - dy, vx, vy, **SFD))) / (2 * h)
    assert np.abs(k - fd).max() <= 1e-7 * np.abs(fd).max()
    assert np.abs(k - ref).max() <= 1e-5 * np.abs(ref).max()
    assert k[0, 1] == k[1, 0]
    assert sfd_film_stiffness(x, y, 0.0, 0.0, scale, 1.0 / C) == (0.0, 0.0, 0.0, 0.0)


def test_sfd_at_full_eccentricity_reports_nan_and_public_function_refuses():
    C = SFD["clearance"]
    out = sfd_kernel(C, 0.0, 0.0, 0.1, *SFD.values())
    assert all(math.isnan(v) for v in out[:5]) and out[5] == pytest.approx(1.0)
    with pytest.raises(ForceInputError, match="eccentricity"):
        sfd_force(0.0, 1.0 * C, 0.1, 0.0, **SFD)


# ---------------------------------------------------------------- bearing
def test_bearing_zero_inside_clearance():
    for ang in np.linspace(0, 2 * np.pi, 13):
        r = 0.999 * BALL["clearance"]
        assert bearing_force(r * math.cos(ang), r * math.sin(ang), 0.37, **BALL) == (0.0, 0.0)


@settings(max_examples=200, deadline=None)
@given(x=um, y=um, t=st.floats(0, 0.1), roller=st.booleans())
def test_bearing_kernel_matches_reference_and_pushes_back(x, y, t, roller):
    p = ROLLER if roller else BALL
    f = np.array(bearing_force(x, y, t, **p))
    ref = np.array(bearing_force_reference(x, y, t, **p))
    assert np.allclose(f, ref, rtol=1e-10, atol=1e-9)
    assert f @ np.array([x, y]) <= 1e-12  # the force on the rotor points back towards the centre


@settings(max_examples=100, deadline=None)
@given(x=um, y=um, angle=st.floats(-4, 4))
def test_ball_sums_branch_free_match_the_contact_loop(x, y, angle):
    """The ball law's branch-free sums (every element, ``max(d, 0)``) are the general contact
    loop's (only elements in contact, ``exp((e - 1) log d)``) at exponent 3/2, to rounding."""
    from rotorstudy.forces.bearing import _ball_sums, _contact_sums
    from rotorstudy.forces.common import element_directions

    t = element_directions(18)
    cx = math.cos(angle) * x + math.sin(angle) * y
    cy = math.cos(angle) * y - math.sin(angle) * x
    ball = np.array(_ball_sums(cx, cy, t[0], t[1], t[2], t[3], t[4], 18, 1e-6))
    general = np.array(_contact_sums(cx, cy, t[0], t[1], t[2], t[3], t[4], 18, 1e-6, 1.5))
    scale = np.abs(general).max()
    assert np.abs(ball - general).max() <= 1e-13 * scale + (0.0 if scale > 0 else 1e-300)


@settings(max_examples=50, deadline=None)
@given(x=um, y=um, t=st.floats(0, 0.1))
def test_bearing_periodic_in_ball_pass_period(x, y, t):
    omega_cage = BALL["omega"] * BALL["r_inner"] / (BALL["r_inner"] + BALL["r_outer"])
    period = 2 * math.pi / (BALL["n_rolling"] * omega_cage)
    a = np.array(bearing_force(x, y, t, **BALL))
    b = np.array(bearing_force(x, y, t + 3 * period, **BALL))
    assert np.allclose(a, b, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize("p", [BALL, ROLLER])
def test_bearing_continuous_across_contact_onset(p):
    """Lipschitz across the onset: no jump larger than the largest tangent stiffness allows."""
    c = p["clearance"]
    xs = np.linspace(0.9 * c, 1.1 * c, 4001)
    f = np.array([bearing_force(x, 0.0, 0.0, **p)[0] for x in xs])
    # tangent stiffness grows with the deflection: its value at the far end bounds the slope
    k_max = bearing_kernel(xs[-1], 0.0, 0.0, p["n_rolling"], p["c_b"], c, p["exponent"])[2]
    assert f[0] == 0.0 and f[-1] < 0.0
    assert np.max(np.abs(np.diff(f))) <= 1.01 * k_max * (xs[1] - xs[0])


def test_bearing_stiffness_matches_finite_difference():
    x, y, ang = 3e-6, -2e-6, 0.3
    _, _, kxx, kxy, kyy = bearing_kernel(x, y, ang, 18, 1.5e10, 1e-6, 10 / 9)
    h = 1e-11
    num = np.zeros((2, 2))
    for j, (dx, dy) in enumerate([(h, 0), (0, h)]):
        fp = np.array(bearing_kernel(x + dx, y + dy, ang, 18, 1.5e10, 1e-6, 10 / 9)[:2])
        fm = np.array(bearing_kernel(x - dx, y - dy, ang, 18, 1.5e10, 1e-6, 10 / 9)[:2])
        num[:, j] = -(fp - fm) / (2 * h)
    assert np.allclose(num, [[kxx, kxy], [kxy, kyy]], rtol=1e-5)


# ---------------------------------------------------------------- rub
def test_rub_zero_while_gap_open():
    # blades at 9 + 18 k degrees: none within +-5 deg of the deformed zone at 180 deg
    t = math.radians(9.0 - 18.0) / RUB["omega"]
    assert rub_force(0.9e-6, 0.0, t, **RUB) == (0.0, 0.0)
    assert rub_force(0.0, 0.9e-6, 0.0, **dict(RUB, depth=0.0)) == (0.0, 0.0)
    # a blade at 180 deg in the deformed zone touches although the rotor is centred
    assert rub_force(0.0, 0.0, math.radians(180.0 - 18.0) / RUB["omega"], **RUB)[0] > 0


@settings(max_examples=200, deadline=None)
@given(x=um, y=um, t=st.floats(0, 0.05), angle=st.floats(-7, 7), omega=st.sampled_from([1130.0, -800.0]))
def test_rub_kernel_matches_reference(x, y, t, angle, omega):
    p = dict(RUB, angle=angle, omega=omega)
    f = np.array(rub_force(x, y, t, **p))
    ref = np.array(rub_force_reference(x, y, t, **p))
    assert np.allclose(f, ref, rtol=1e-9, atol=1e-6)


@settings(max_examples=100, deadline=None)
@given(r=st.floats(1.5e-6, 20e-6), ang=st.floats(-math.pi, math.pi), t=st.floats(0, 0.05))
def test_rub_normal_force_opposes_penetration(r, ang, t):
    x, y = r * math.cos(ang), r * math.sin(ang)
    fn_only = np.array(rub_force(x, y, t, **dict(RUB, friction=0.0, depth=0.0)))
    assert fn_only @ np.array([x, y]) < 0  # pushed back out of the casing


@settings(max_examples=100, deadline=None)
@given(ang=st.floats(-math.pi, math.pi), omega=st.sampled_from([900.0, -900.0]), pen=st.floats(1e-8, 5e-6))
def test_rub_friction_opposes_blade_slip(ang, omega, pen):
    """One blade at angle theta touching: friction lies along -sign(omega) (-sin, cos)."""
    p = dict(RUB, n_blades=1, omega=omega, depth=0.0)
    t = (ang - 2 * math.pi) / omega  # blade 1 sits at 2 pi / 1 + omega t = ang
    r = p["gap"] + pen
    x, y = r * math.cos(ang), r * math.sin(ang)
    f = np.array(rub_force(x, y, t, **p))
    n = np.array([math.cos(ang), math.sin(ang)])
    tangent = np.array([-math.sin(ang), math.cos(ang)])  # blade tip motion for omega > 0
    assert f @ n == pytest.approx(-p["k_c"] * pen, rel=1e-6)
    assert f @ tangent * math.copysign(1.0, omega) == pytest.approx(-0.3 * p["k_c"] * pen, rel=1e-6)


def test_rub_deformation_zone_wraps_at_180_degrees():
    base = dict(RUB, gap=1e-6, depth=5e-6, half_width=math.radians(5))
    # a blade exactly at 180 deg with the rotor centred penetrates depth - gap
    t = (math.pi - 2 * math.pi / 20) / RUB["omega"]
    for angle in (math.pi, -math.pi, 3 * math.pi):
        fx, fy = rub_force(0.0, 0.0, t, **dict(base, angle=angle, friction=0.0))
        assert fx == pytest.approx(1e9 * 4e-6, rel=1e-6)  # pushed towards +x, away from the zone
        assert abs(fy) < 1e-3


def test_rub_casing_receives_opposite_force():
    """In the assembled link table the casing DOFs get -g: B has -1 at the second body."""
    from rotorstudy.solver import build_system, case_from_dict
    from conftest import ENGINE

    s = build_system(case_from_dict({"engine": str(ENGINE), "rub": {"enabled": True}}), 10000.0)
    l = s.links.names.index("rub1")
    g = np.zeros(2 * s.links.n)
    g[2 * l:2 * l + 2] = [3.0, -4.0]
    f = s.B @ g
    dofs = s.assembly.dofs
    assert f[dofs.index(5, "x")] == 3.0 and f[dofs.index(31, "x")] == -3.0
    assert f[dofs.index(5, "y")] == -4.0 and f[dofs.index(31, "y")] == 4.0
    assert f.sum() == 0.0


def test_rub_stiffness_matches_finite_difference():
    args = (20, 1e9, 0.3, 1e-6, 5e-6, math.pi, math.radians(5), 1.0)
    x, y, ang = -3e-6, 2e-6, 0.1
    out = rub_kernel(x, y, ang, *args)
    h = 1e-12
    num = np.zeros((2, 2))
    for j, (dx, dy) in enumerate([(h, 0), (0, h)]):
        fp = np.array(rub_kernel(x + dx, y + dy, ang, *args)[:2])
        fm = np.array(rub_kernel(x - dx, y - dy, ang, *args)[:2])
        num[:, j] = -(fp - fm) / (2 * h)
    assert np.allclose(num, np.array(out[2:]).reshape(2, 2), rtol=1e-5)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("fn, args, kw, key", [
    (bearing_force, (0, 0, 0), dict(BALL, clearance=0.0), "clearance"),
    (bearing_force, (0, 0, 0), dict(BALL, c_b=-1.0), "c_b"),
    (bearing_force, (0, 0, 0), dict(BALL, n_rolling=0), "n_rolling"),
    (sfd_force, (0, 0, 0, 0), dict(SFD, clearance=-1e-4), "clearance"),
    (sfd_force, (3e-4, 0, 0, 0), SFD, "eccentricity"),
    (rub_force, (0, 0, 0), dict(RUB, k_c=0.0), "k_c"),
    (rub_force, (0, 0, 0), dict(RUB, gap=0.0), "gap"),
    (rub_force, (0, 0, 0), dict(RUB, n_blades=0), "n_blades"),
])
def test_bad_input_gets_a_clear_error(fn, args, kw, key):
    with pytest.raises(ForceInputError, match=rf"{key}.*allowed"):
        fn(*args, **kw)


def test_sfd_tiny_offset_does_not_underflow():
    """A centred ring 1e-161 m off-centre: the unit vectors must not be spoiled by x*x underflowing."""
    x = 1e-161
    f = np.array(sfd_force(x, 0.0, 0.0, 0.125, **SFD))
    c = SFD["clearance"]
    expected = -SFD["mu"] * SFD["radius"] * SFD["length"] ** 3 / c**3 * math.pi / 2 * 0.125
    assert f[1] == pytest.approx(expected, rel=1e-12)



def test_sfd_subnormal_velocity_keeps_a_unit_direction():
    """Hypothesis found vx = -vy = 5e-324: hypot and division there gave (-1, 1), not a unit
    vector, and a film damping matrix that was not positive semi-definite."""
    C = SFD["clearance"]
    for vx, vy in ((-5e-324, 5e-324), (1e-320, 3e-321), (0.0, -5e-324)):
        fx, fy, dxx, dxy, dyy, _ = sfd_kernel(0.5 * C, 0.0, vx, vy, *SFD.values())
        ref = sfd_kernel(0.5 * C, 0.0, vx * 1e300, vy * 1e300, *SFD.values())
        assert dxx >= 0 and dyy >= 0 and dxx * dyy - dxy * dxy >= -1e-9 * dxx * dyy
        assert np.allclose([dxx, dxy, dyy], ref[2:5], rtol=1e-12)


@settings(max_examples=300, deadline=None)
@given(angle=st.floats(-1e5, 1e5))
def test_table_cos_sin_matches_libm(angle):
    """The cage and blade angles' (cos, sin) by table and angle addition, against libm.

    Error budget (eps = 2**-53, results of magnitude <= 1): the table entries and the
    Taylor terms are rounded (eps/2 each, two of each), the two products and their sum
    round (3 eps/2), libm itself is within eps; about 6 eps in all. The argument
    reduction ``angle - k step`` carries the rounding of ``step = 2 pi / 1024`` times ``k``
    and of the product ``k step``: at most ``2 eps |angle|``, the argument's own precision.
    """
    from rotorstudy.forces import cos_sin

    c, s = cos_sin(angle)
    eps = 2.0**-53
    tol = 6.0 * eps + 2.0 * eps * abs(angle)
    assert abs(c - math.cos(angle)) <= tol and abs(s - math.sin(angle)) <= tol

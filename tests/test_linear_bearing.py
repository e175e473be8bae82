"""The linear bearing/seal link kind: a 2x2 stiffness and damping from a speed table in the engine
YAML, in the linearised (modal) analysis and in time integration, against closed forms."""
import numpy as np
import pytest
import yaml

from rotorstudy.engine import load_engine
from rotorstudy.engine.assembly import assemble
from rotorstudy.forces import ForceInputError, linear_bearing_force, linear_bearing_force_reference
from rotorstudy.solver import build_system, case_from_dict, run_operating_point
from rotorstudy.solver.case import CaseError
from rotorstudy.solver.linearised import linearised_links, unbalance_response

from test_steady_state import DATA

TABLE = dict(rpm=[0.0, 20000.0], kxx=[1.0e7, 3.0e7], kxy=[1.0e5, 2.0e5], kyx=[-1.0e5, -2.0e5], kyy=[1.5e7, 2.5e7],
             cxx=[400.0, 600.0], cxy=[50.0, 50.0], cyx=[-50.0, -50.0], cyy=[300.0, 500.0])


def _rig(tmp_path, table=TABLE):
    """The single-rotor rig on two tabulated linear bearings to ground instead of its ball bearings."""
    doc = yaml.safe_load((DATA / "single_rotor.yaml").read_text())
    doc["bearings"], doc["point_masses"], doc["springs"] = [], [], []  # no rings: the rotor on the two alone
    doc["linear_bearings"] = [dict(name="lbA", nodes=[1, "ground"], source="assumed", **table),
                              dict(name="lbB", nodes=["ground", 5], source="assumed", **table)]
    path = tmp_path / "rig.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _with_bearings_by_hand(a, K, C, f):
    """``K`` and ``C`` plus the rig's two bearings' 2x2 blocks at nodes 1 and 5 (to ground),
    interpolated a fraction ``f`` along TABLE: the closed form the linear analyses must equal."""
    K, C = K.copy(), C.copy()
    Kb = np.array([[TABLE[k][0] + f * (TABLE[k][1] - TABLE[k][0]) for k in row] for row in (("kxx", "kxy"), ("kyx", "kyy"))])
    Cb = np.array([[TABLE[k][0] + f * (TABLE[k][1] - TABLE[k][0]) for k in row] for row in (("cxx", "cxy"), ("cyx", "cyy"))])
    for node in (1, 5):
        idx = a.translation_pair(node)
        K[np.ix_(idx, idx)] += Kb
        C[np.ix_(idx, idx)] += Cb
    return K, C


def _case(path, **extra):
    return case_from_dict(dict(engine=str(path), supports=dict(variant="linear"), unbalance=[dict(node=3, value=1e-5)],
                               record_nodes=[3], **extra))


def test_kernel_is_its_reference_twin_and_checks_its_input():
    rng = np.random.default_rng(4)
    for _ in range(20):
        K, C = rng.normal(size=(2, 2)) * 1e7, rng.normal(size=(2, 2)) * 1e3
        x, y, vx, vy = rng.normal(size=4) * [1e-5, 1e-5, 1e-2, 1e-2]
        assert np.allclose(linear_bearing_force(x, y, vx, vy, stiffness=K, damping=C),
                           linear_bearing_force_reference(x, y, vx, vy, K, C), rtol=1e-14, atol=1e-12)
    with pytest.raises(ForceInputError, match=r"stiffness = .*allowed: a finite 2x2 matrix"):
        linear_bearing_force(0.0, 0.0, 0.0, 0.0, stiffness=[[1.0, np.nan], [0.0, 1.0]], damping=np.zeros((2, 2)))


def test_coefficients_interpolate_along_the_table(tmp_path):
    lb = load_engine(_rig(tmp_path)).linear_bearings[0]
    K, C = lb.coefficients_at(5000.0)  # a quarter of the way
    assert K == pytest.approx(np.array([[1.5e7, 1.25e5], [-1.25e5, 1.75e7]]))
    assert C == pytest.approx(np.array([[450.0, 50.0], [-50.0, 350.0]]))


@pytest.mark.parametrize("reduction", [None, {"max_frequency": 20000.0}], ids=["full", "reduced"])
def test_unbalance_response_is_the_closed_form_in_modal_analysis_and_time_integration(tmp_path, reduction):
    """At 9000 rpm (coefficients interpolated 45 % along the table, cross-coupled), the unbalance
    response of the rotor solved in closed form from the assembled matrices plus the bearings'
    2x2 blocks equals the linearised engine's (links' stiffness and damping) and the settled time
    integration's peak-to-peak, within 1 %."""
    path = _rig(tmp_path)
    rpm = 9000.0
    w = rpm * np.pi / 30.0
    engine = load_engine(path)
    a = assemble(engine, bearings_linear=True)
    K, C = _with_bearings_by_hand(a, a.K, a.C, 0.45)
    F = np.zeros(a.dofs.n, complex)
    ix, iy = a.translation_pair(3)
    F[ix], F[iy] = 1e-5 * w * w, -1j * 1e-5 * w * w
    X = np.linalg.solve(K - w * w * a.M + 1j * w * (C + a.gyroscopic({"shaft": w})), F)
    expected = 2.0 * abs(X[iy])

    case = _case(path, reduction=reduction, integration=dict(steps_per_revolution=512, max_transient_revolutions=3000))
    s = build_system(case, rpm)
    modal = unbalance_response(s, [rpm], [3], linearised_links(s))[0, 0]
    assert modal == pytest.approx(expected, rel=1e-3 if reduction is None else 1e-2)
    rec, _ = run_operating_point(s)
    assert rec.settling.settled
    assert np.ptp(rec.q[:, 1]) == pytest.approx(expected, rel=0.01)


def test_a_speed_outside_the_table_is_refused(tmp_path):
    with pytest.raises(CaseError, match=r"linear_bearings: lbA: 24000.0 rpm of shaft is outside its coefficient "
                                        r"table; allowed: 0-20000 rpm"):
        build_system(_case(_rig(tmp_path)), 24000.0)


def test_cross_coupled_stiffness_beyond_the_damping_destabilises_the_rotor(tmp_path):
    """A tangential (cross-coupled) stiffness ``(kxy - kyx) / 2`` pushes a forward whirl along;
    past what the damping takes out the rotor is unstable, as oil whip: the linearised engine's
    least-damped eigenvalue crosses into the right half-plane, and the time integration stops
    with a message naming the case and the speed."""
    from rotorstudy.solver import SimulationError, start_state
    from rotorstudy.solver.linearised import state_matrix

    growth = {}
    for label, kxy in (("small", 1.0e5), ("large", 3.0e6)):
        table = dict(TABLE, kxy=[kxy, kxy], kyx=[-kxy, -kxy])
        s = build_system(_case(_rig(tmp_path, table)), 9000.0)
        lam = np.linalg.eigvals(state_matrix(s, linearised_links(s)))
        growth[label] = float(lam.real.max())
    assert growth["small"] < 0.0 < growth["large"]
    from rotorstudy.solver.linearised import decay_time

    assert decay_time(s) == float("-inf")  # a growing mode, told apart from an undamped one (+inf)
    with pytest.raises(SimulationError, match=r"at 9000.0 rpm: diverged"):
        run_operating_point(s, start_state(s), max_transient_revolutions=3000)


def test_constant_coefficients_need_no_speed_table(tmp_path):
    """No rpm and a number per coefficient: the same bearing at every speed, the same as a table
    of equal rows; a list without rpm is refused with its key."""
    doc = yaml.safe_load(_rig(tmp_path).read_text())
    const = {k: TABLE[k][0] for k in TABLE if k != "rpm"}
    doc["linear_bearings"] = [dict(name=n, nodes=ends, source="assumed", **const)
                              for n, ends in (("lbA", [1, "ground"]), ("lbB", ["ground", 5]))]
    path = tmp_path / "const.yaml"
    path.write_text(yaml.safe_dump(doc))
    lb = load_engine(path).linear_bearings[0]
    for rpm in (0.0, 9000.0, 3.0e5):
        K, C = lb.coefficients_at(rpm)
        assert K == pytest.approx(np.array([[1.0e7, 1.0e5], [-1.0e5, 1.5e7]]))
        assert C == pytest.approx(np.array([[400.0, 50.0], [-50.0, 300.0]]))
    build_system(_case(path), 90000.0)  # any speed
    doc["linear_bearings"][0]["kxx"] = [1.0e7, 2.0e7]
    path.write_text(yaml.safe_dump(doc))
    from rotorstudy.engine.model import EngineError
    with pytest.raises(EngineError, match=r"linear_bearings\[0\]\.kxx: a list without rpm"):
        load_engine(path)


def test_modal_analysis_includes_the_linear_bearings(tmp_path):
    """A rotor held by linear bearings alone is not free-free in a linear analysis: the modes of
    `rotorstudy modal` (modal_analysis, Table 3's undamped_frequencies) are those of the
    assembled rotor plus the bearings' 2x2 blocks at the speed, computed here by hand."""
    import scipy.linalg as sla

    from rotorstudy.engine import modal_analysis
    from rotorstudy.engine.modal import undamped_frequencies

    engine = load_engine(_rig(tmp_path))
    a = assemble(engine, bearings_linear=True)
    rpm = 9000.0
    w = rpm * np.pi / 30.0
    K, C = _with_bearings_by_hand(a, a.K, a.C + a.gyroscopic({"shaft": w}), 0.45)  # 9000 rpm: 45 % along
    n = a.dofs.n
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(a.M, K), -np.linalg.solve(a.M, C)]])
    lam = sla.eigvals(A)
    lam = np.sort(np.abs(lam[lam.imag > 1e-6 * np.abs(lam)]))[:6] / (2 * np.pi)
    modes = modal_analysis(a, {"shaft": w})
    np.testing.assert_allclose(modes.frequency_hz[:6], lam, rtol=1e-9)
    assert modes.frequency_hz[0] > 50.0  # held, not free-free (0 Hz)
    K0 = a.K.copy()
    Kb0 = np.array([[TABLE[k][0] for k in row] for row in (("kxx", "kxy"), ("kyx", "kyy"))])
    for node in (1, 5):
        idx = a.translation_pair(node)
        K0[np.ix_(idx, idx)] += 0.5 * (Kb0 + Kb0.T)
    ref = np.sqrt(np.clip(sla.eigh(K0, a.M, eigvals_only=True), 0, None)) / (2 * np.pi)
    np.testing.assert_allclose(undamped_frequencies(a)[:6], ref[:6], rtol=1e-9)


def test_unbalance_response_takes_each_speeds_coefficients(tmp_path):
    """The linearised unbalance response at 4000 rpm is the same whether the system was built at
    4000 or at 14500 rpm: each speed takes its own row of the bearings' table (it kept the build
    speed's before, 55 % off)."""
    path = _rig(tmp_path)
    case = _case(path)
    at = {rpm: build_system(case, rpm) for rpm in (4000.0, 14500.0)}
    resp = {rpm: unbalance_response(s, [4000.0, 9000.0], [3]) for rpm, s in at.items()}
    np.testing.assert_allclose(resp[14500.0], resp[4000.0], rtol=1e-9)


def test_the_linearised_peak_to_peak_of_two_spools_is_that_of_their_sum():
    """Two unbalance responses at the orders 1 and 1.5: the peak-to-peak of their sum over the
    common period, against a dense sampling of the closed-form signal (a cos t + b cos(1.5 t + p)),
    at most the bound 2 (|a| + |b|) the project used before (3.63 against 4 for a = b = 1, p = 0);
    on the paper's engine at 12000 rpm, between the larger spool's own and that bound."""
    from conftest import ENGINE

    from rotorstudy.solver import build_system, case_from_dict
    from rotorstudy.solver.linearised import linearised_links, two_frequency_peak_to_peak, unbalance_response

    t = np.linspace(0.0, 4.0 * np.pi, 2_000_001)
    for a, b, p in ((1.0, 1.0, 0.0), (1.0, 0.6, 1.0), (0.3, 1.0, 2.5)):
        y = a * np.cos(t) + b * np.cos(1.5 * t + p)
        pp = two_frequency_peak_to_peak(np.array([[a], [b * np.exp(1j * p)]]), np.array([1.0, 1.5]), 2, 1.0)[0]
        assert pp == pytest.approx(np.ptp(y), rel=1e-4)
        assert pp <= 2 * (a + b) + 1e-12
    one = two_frequency_peak_to_peak(np.array([[0.7 * np.exp(0.3j)]]), np.array([1.0]), 2, 1.0)[0]
    assert one == pytest.approx(1.4, rel=1e-14)  # one component: 2 |Y| exactly
    case = case_from_dict(dict(engine=str(ENGINE), speed_ratio=1.5, supports=dict(sfds=["sfd2", "sfd3", "sfd4", "sfd6"]),
                               unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)], record_nodes=[5]))
    s = build_system(case, 12000.0)
    lin = linearised_links(s)
    both = unbalance_response(s, [12000.0], [5], lin)[0, 0]
    own = [unbalance_response(s, [12000.0], [5], lin, spool=sp)[0, 0] for sp in ("rotor1", "rotor2")]
    assert max(own) < both < sum(own)


def _friswell_592(tmp_path, bearing=None):
    """Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines* (CUP 2010), Example 5.9.2:
    a 1.5 m steel shaft of 50 mm in six Timoshenko elements, disks of 280 and 350 mm (70 mm
    wide, 50 mm bore) at 0.5 and 1 m, on two undamped anisotropic bearings (1 MN/m in x,
    0.8 MN/m in y) at its ends (``bearing``: other coefficients, ROSS's names).
    E = 211 GPa, G = 81.2 GPa, rho = 7810 kg/m^3."""
    E, G, rho = 211e9, 81.2e9, 7810.0

    def disk(node, od, width=0.07, bore=0.05):
        m = rho * np.pi / 4 * (od**2 - bore**2) * width
        r2 = (od**2 + bore**2) / 4
        return dict(node=node, mass=float(m), Ip=float(m * r2 / 2), Id=float(m * (3 * r2 + width**2) / 12),
                    source="Friswell et al. 2010, Example 5.9.2")

    bearing = dict(**(bearing or dict(kxx=1e6, kyy=0.8e6, kxy=0.0, kyx=0.0, cxx=0.0, cyy=0.0, cxy=0.0, cyx=0.0)),
                   source="Friswell et al. 2010, Example 5.9.2")
    doc = dict(name="Friswell Example 5.9.2", spools=dict(shaft=dict(speed_ratio=1.0, source="one spool")),
               components=[dict(name="shaft", spool="shaft", nodes=list(range(1, 8)),
                                material=dict(E=E, nu=float(E / (2 * G) - 1), rho=rho, source="Friswell et al. 2010"),
                                elements=[dict(length=0.25, od=0.05, id=0.0, source="Friswell et al. 2010")] * 6)],
               disks=[disk(3, 0.28), disk(5, 0.35)],
               linear_bearings=[dict(name="b1", nodes=[1, "ground"], **bearing),
                                dict(name="b2", nodes=["ground", 7], **bearing)])
    path = tmp_path / "friswell_5_9_2.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("rpm, published_rad_s", [
    # the textbook's natural frequencies (Hz, 4 digits: 13.16 13.79 40.51 43.66 108.1 114.1 at rest;
    # 13.10 13.83 38.14 45.72 92.87 128.4 at 4000 rev/min), as ROSS's documented run of the example
    # prints them in rad/s (docs/examples/example_05_09_02 of petrobras/ross)
    (0.0, [82.65303734, 86.65811435, 254.52047828, 274.31285391, 679.48903239, 716.78631221]),
    (4000.0, [82.32547398, 86.86369902, 239.64228361, 287.24958074, 583.48782916, 806.8872843]),
])
def test_a_textbook_rotor_on_anisotropic_linear_bearings(tmp_path, rpm, published_rad_s):
    """A published rotor whose bearings are tabulated coefficients: the modal analysis of the
    engine file (the linear bearings in it, gyroscopic coupling at 4000 rev/min) gives the
    textbook's six natural frequencies, and the independent code's, to 1e-8."""
    from rotorstudy.engine import modal_analysis

    a = assemble(load_engine(_friswell_592(tmp_path)), bearings_linear=True)
    modes = modal_analysis(a, {"shaft": rpm * np.pi / 30.0})
    np.testing.assert_allclose(modes.frequency_hz[:6] * 2 * np.pi, published_rad_s, rtol=1e-8)
    book_hz = {0.0: [13.16, 13.79, 40.51, 43.66, 108.1, 114.1], 4000.0: [13.10, 13.83, 38.14, 45.72, 92.87, 128.4]}[rpm]
    np.testing.assert_allclose(modes.frequency_hz[:6], book_hz, rtol=6e-4)


@pytest.mark.parametrize("rpm", ["0.0", "4000.0"])
def test_damped_modes_of_a_rotor_on_cross_coupled_bearings_match_ross(tmp_path, rpm):
    """Held out: the textbook rotor on damped, cross-coupled bearings, against ROSS's damped
    modal analysis (tests/data/ross_damped_reference.py wrote the reference with ROSS 2.3.0):
    natural frequency |lambda|, damped frequency Im lambda, damping ratio and log decrement of
    the first six lateral modes, through the CLI's rows (what `rotorstudy modal` prints), to 1e-8
    (measured: 3e-12; the issue asked 0.05 %). The damped frequencies differ from the
    natural ones by up to 2.7 % here: reporting omega_n alone would miss ROSS's omega_d."""
    import json

    from rotorstudy.cli import _modal_rows
    from rotorstudy.engine import modal_analysis

    ref = json.loads((DATA / "ross_damped_reference.json").read_text())
    expect = ref["speeds"][rpm]
    a = assemble(load_engine(_friswell_592(tmp_path, ref["bearing"])), bearings_linear=True)
    rows = _modal_rows(modal_analysis(a, {"shaft": float(rpm) * np.pi / 30.0}), 6)
    assert len(rows) == 6
    np.testing.assert_allclose([r["natural_hz"] * 2 * np.pi for r in rows], expect["wn_rad_s"], rtol=1e-8)
    np.testing.assert_allclose([r["damped_hz"] * 2 * np.pi for r in rows], expect["wd_rad_s"], rtol=1e-8)
    np.testing.assert_allclose([r["damping_ratio"] for r in rows], expect["damping_ratio"], atol=1e-8)
    np.testing.assert_allclose([r["log_dec"] for r in rows], expect["log_dec"], rtol=1e-7)
    wn, wd = np.array(expect["wn_rad_s"]), np.array(expect["wd_rad_s"])
    assert np.max(1.0 - wd / wn) > 0.02  # the check sees the difference between the two


def test_a_run_relinearises_bearings_whose_coefficients_follow_the_speed(tmp_path):
    """A run's decay times (study.sweep.DecayTimes) linearise the links once, except where linear
    bearings are: their coefficients follow the speed, so each speed's decay time is its own
    (here it changes along the table)."""
    from rotorstudy.solver.linearised import decay_time
    from rotorstudy.study.sweep import DecayTimes

    case = _case(_rig(tmp_path))
    decay = DecayTimes()
    system, taus = None, []
    for rpm in (3000.0, 9000.0, 15000.0):
        system = build_system(case, rpm, like=system)
        taus.append(decay(system))
        assert taus[-1] == decay_time(system)
    assert len(set(taus)) == 3

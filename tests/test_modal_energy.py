"""Strain and kinetic energy shares of the modes (rotorstudy.modal_energy)."""
import numpy as np
import pytest

from rotorstudy.engine.assembly import DofMap
from rotorstudy.modal_energy import mode_energy_rows, system_mode_rows, whirl
from rotorstudy.solver import build_system, case_from_dict
from rotorstudy.solver.linearised import linearised_links

from test_steady_state import FIG10A


def test_two_masses_on_two_springs_in_closed_form():
    """m1 on k1 to ground, m2 on k2 to m1, in x and y alike: the modes' frequencies and the share
    of each spring and mass in closed form (the undamped 2-DOF chain)."""
    m1, m2, k1, k2 = 2.0, 1.0, 3.0e6, 1.0e6
    dofs = DofMap(((1, "x"), (1, "y"), (2, "x"), (2, "y")))
    K1 = np.zeros((4, 4))
    K1[0, 0] = K1[1, 1] = k1
    K2 = np.zeros((4, 4))
    for i, j in ((0, 2), (1, 3)):
        K2[np.ix_([i, j], [i, j])] = k2 * np.array([[1, -1], [-1, 1]])
    M1, M2 = np.diag([m1, m1, 0, 0]), np.diag([0, 0, m2, m2])
    rows = mode_energy_rows("chain", M1 + M2, K1 + K2, np.zeros((4, 4)), {"k1": ("spring", K1), "k2": ("spring", K2)},
                            {"m1": M1, "m2": M2}, dofs, [1, 2], 1, max_hz=1e4, distinct=True)
    assert len(rows) == 2
    # closed form: det(K - w^2 M) = 0 per direction
    a, b, c = m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2
    w2 = np.sort([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    for row, w in zip(rows, w2):
        assert row["frequency_hz"] == pytest.approx(np.sqrt(w) / (2 * np.pi), rel=1e-6)
        ratio = (k1 + k2 - m1 * w) / k2  # x2 / x1 of the mode
        v1, v2 = k1, k2 * (ratio - 1) ** 2
        assert row["strain_k1"] == pytest.approx(v1 / (v1 + v2), rel=1e-9)
        assert row["strain_k2"] == pytest.approx(v2 / (v1 + v2), rel=1e-9)
        assert row["kinetic_m2"] == pytest.approx(m2 * ratio ** 2 / (m1 + m2 * ratio ** 2), rel=1e-9)
        assert row["strain_energy_total_J"] == pytest.approx(row["kinetic_energy_total_J"], rel=1e-9)  # undamped


def test_whirl_sense_of_circular_orbits():
    assert whirl(1.0, -1j) == pytest.approx(1.0)  # y lags x by a quarter turn: forward (about +z)
    assert whirl(1.0, 1j) == pytest.approx(-1.0)
    assert whirl(1.0, 0.0) == pytest.approx(0.0)  # a straight line


def test_engine_shares_add_up_to_the_whole():
    """The linearised engine at 12000 rpm (Fig 10a configuration): every mode's strain shares over
    the components, springs and links, and its kinetic shares over the components and point
    masses, add up to one, because the parts add up to the assembled matrices; the mode that
    rotor1's unbalance drives near there whirls forward."""
    s = build_system(case_from_dict(FIG10A), 12000.0)
    lin = linearised_links(s)
    a = s.assembly
    assert np.allclose(sum(a.K_parts.values()), a.K, rtol=0, atol=1e-9 * np.abs(a.K).max())
    assert np.allclose(sum(a.M_parts.values()), a.M, rtol=0, atol=1e-12 * np.abs(a.M).max())
    rows = system_mode_rows("fig10a", s, lin, [5, 14], 5)
    assert len(rows) > 10
    for r in rows:
        strain = sum(v for k, v in r.items() if k.startswith("strain_") and not k.startswith("strain_energy"))
        kinetic = sum(v for k, v in r.items() if k.startswith("kinetic_") and not k.startswith("kinetic_energy"))
        assert strain == pytest.approx(1.0, abs=1e-9) and kinetic == pytest.approx(1.0, abs=1e-9)
    near = min((r for r in rows if r["whirl"] > 0), key=lambda r: abs(r["frequency_hz"] - 196.0))
    assert abs(near["frequency_hz"] - 196.0) < 5.0 and near["strain_cage6"] > 0.2


@pytest.mark.parametrize("spool, node, rpm", [("rotor1", 5, 11789.0), ("rotor2", 14, 12480.0)])
def test_the_modes_terms_add_up_to_the_unbalance_response(spool, node, rpm):
    """The modal expansion of the linearised engine's response to one spool's unbalance (every
    eigenvalue's term) equals the response solved directly (solver.linearised), and the mode that
    contributes most at the critical speeds is the one the critical-speed table names: rotor1's
    the SFD-cage mode near 196 Hz, rotor2's the rear-mount mode near 139 Hz."""
    from rotorstudy.engine.kinematics import RPM, spool_speeds
    from rotorstudy.modal_energy import driven_mode, unbalance_mode_contributions
    from rotorstudy.solver.linearised import unbalance_response

    s = build_system(case_from_dict(FIG10A), rpm)
    lin = linearised_links(s)
    _, terms = unbalance_mode_contributions(s, lin, spool, node, max_hz=None)
    direct = unbalance_response(s, [rpm], [node], lin, spool=spool)[0, 0]  # 2 |Y|
    assert 2 * abs(terms.sum()) == pytest.approx(direct, rel=1e-7)
    rows = system_mode_rows("critical", s, lin, [5, 14], node)
    m = driven_mode(s, lin, rows, spool, node)
    w_hz = spool_speeds(s.engine, rpm, s.case.speed_ratio)[spool] / RPM / 60.0
    assert m["whirl"] > 0 and abs(m["frequency_hz"] - w_hz) < 0.05 * w_hz
    if spool == "rotor1":
        assert m["strain_cage6"] > 0.2
    else:
        assert m["strain_mount_rear"] > 0.5

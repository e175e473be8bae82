"""The classifier on the rotor model itself: a period-1 case and a chaotic case."""
import numpy as np
import pytest

from rotorstudy.analysis.regimes import REGIMES
from rotorstudy.solver import build_system, case_from_dict, largest_lyapunov, run_operating_point
from rotorstudy.study import REGIME_DEFAULTS, regime_indicators

from conftest import ENGINE

GROUP1 = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [1e8, 2.5e7, 2.5e7, 2.5e7, 1e8, 2.5e7])}


def steady(rpm, clearance):
    case = case_from_dict(dict(
        engine=str(ENGINE), speed_ratio=1.5, bearing_clearance=clearance,
        supports=dict(sfds=["sfd2", "sfd3", "sfd4", "sfd6"], springs=GROUP1),
        unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)],
        integration=dict(transient_revolutions=150, record_revolutions=48), record_nodes=[5]))
    s = build_system(case, rpm)
    rec, state = run_operating_point(s)
    from rotorstudy.analysis import poincare_section

    _, sec, _ = poincare_section(rec.t, rec.q, rec.v, s.speeds["rotor1"] / 3)  # common period: 3 rotor1 revs
    ind = regime_indicators(rec.t, rec.q, sec, s.speeds["rotor1"] / (2 * np.pi) / 3, s.steps_per_revolution,
                            REGIME_DEFAULTS)
    return s, state, ind


def test_period_one_case_has_poincare_spread_below_tolerance():
    # (its full-state Lyapunov exponent is positive, about 200 1/s: the outer rings rattle
    # chaotically inside the 1 um bearing clearance at a scale far below the rotor's orbit,
    # so the exponent does not separate the regimes of the observed node; see issue 6 notes)
    s, state, ind = steady(12000.0, 1e-6)
    assert REGIMES[ind["regime_code"]] == "period-1"
    assert ind["poincare_spread"] < REGIME_DEFAULTS["rel_tol"]
    assert ind["zero_one_K"] < REGIME_DEFAULTS["k_chaos"]


def test_chaotic_case_has_positive_exponent_stable_under_doubling():
    s, state, ind = steady(9900.0, 1e-5)
    assert REGIMES[ind["regime_code"]] == "chaotic"
    assert ind["zero_one_K"] > 0.9
    lam30 = largest_lyapunov(s, state.copy(), 30)
    lam60 = largest_lyapunov(s, state.copy(), 60)
    assert lam30 > 0 and lam60 > 0
    assert lam60 == pytest.approx(lam30, rel=0.5)

"""The classifier on the rotor model itself, on settled motion: a period-1 case and a chaotic case."""
import numpy as np
import pytest

from rotorstudy.analysis.regimes import REGIMES
from rotorstudy.solver import build_system, case_from_dict, run_operating_point
from rotorstudy.study.sweep import largest_lyapunov
from rotorstudy.study.sweep import REGIME_DEFAULTS, classifier_section, regime_indicators, section_samples

from conftest import ENGINE

GROUP1 = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [1e8, 2.5e7, 2.5e7, 2.5e7, 1e8, 2.5e7])}
GROUP2 = {f"cage{i}": {"kx": k, "ky": k} for i, k in zip(range(1, 7), [5e7, 1.5e7, 1.5e7, 1e7, 5e7, 1.5e7])}


def steady(rpm, clearance, springs, rub):
    case = case_from_dict(dict(
        engine=str(ENGINE), speed_ratio=1.5, bearing_clearance=clearance,
        supports=dict(sfds=["sfd2", "sfd3", "sfd4", "sfd6"], springs=springs), rub=dict(enabled=rub),
        unbalance=[dict(node=5, value=1e-5), dict(node=14, value=2e-5)],
        integration=dict(max_transient_revolutions=1200), record_nodes=[5]))
    s = build_system(case, rpm)
    rec, state = run_operating_point(s)
    # a verdict, not the cap: the rattling rings keep the orbit from repeating to the settle
    # tolerance (steady_irregular), the chaotic case too
    assert rec.settling.verdict != "unsettled"
    label, stride = classifier_section(s)
    assert (label, stride) == ("common", 10)  # 3-revolution sections, 30-revolution forcing period
    sec = section_samples(s, rec, 64)[label]
    f0 = s.reference_omega / (2 * np.pi) / 30
    ind = regime_indicators(rec.t, rec.q, sec, stride, f0, s.steps_per_revolution, REGIME_DEFAULTS, 2)
    return s, state, ind


def test_period_one_case_has_poincare_spread_below_tolerance():
    # Fig 10a's configuration at 12000 rpm, near node 5's first resonance
    # (its full-state Lyapunov exponent is positive: the outer rings rattle irregularly inside
    # the 1 um bearing clearance at a scale far below the rotor's orbit, so the exponent does not
    # separate the regimes of the observed node)
    s, state, ind = steady(12000.0, 1e-6, GROUP1, rub=False)
    assert REGIMES[ind["regime_code"]] == "period-1"
    assert ind["poincare_spread"] < 0.25 * REGIME_DEFAULTS["rel_tol"]
    assert ind["zero_one_K"] < 0.2


def test_chaotic_case_has_positive_exponent_stable_under_doubling():
    # Fig 16c's configuration (Group2, 10 um clearance, rub k_c = 1e9 N/m) at 15150 rpm, inside
    # the chaotic band its sweep shows from 15000 to 15450 rpm (started here from rest; the
    # exponent measured 478 and 487 1/s over 30 and 60 revolutions)
    s, state, ind = steady(15150.0, 1e-5, GROUP2, rub=True)
    assert REGIMES[ind["regime_code"]] == "chaotic"
    assert ind["zero_one_K"] > 0.9
    lam30 = largest_lyapunov(s, state.copy(), 30)
    lam60 = largest_lyapunov(s, state.copy(), 60)
    assert lam30 > 0 and lam60 > 0
    assert lam60 == pytest.approx(lam30, rel=0.5)

"""The paper's conclusions as criteria: each tested on small synthetic result sets where it holds
and where it fails, the evidence read from a sweep dataset, and the claims file checked."""
import json
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from rotorstudy.analysis.regimes import REGIMES
from rotorstudy.conclusions import Claims, Evidence, Settings, StudyEvidence, evaluate, study_evidence
from rotorstudy.conclusions.criteria import CRITERIA
from rotorstudy.conclusions.measures import routes_to_chaos
from rotorstudy.conclusions.table import Claim
from rotorstudy.conclusions.verdicts import Part, combine

ROOT = Path(__file__).resolve().parents[1]
S = Settings()
RPM = np.arange(6000.0, 42001.0, 1500.0)  # 25 speeds, 13 below... 4 below 12000 rpm


def make_study(name, pattern, nodes=(5, 14), p2p=None, vc=None, periods=None):
    """A study whose every node has the class ``pattern(rpm)`` (a function of the speed, or one
    class string), peak-to-peak ``p2p(rpm)`` and VC ratio ``vc(rpm)``."""
    f = pattern if callable(pattern) else (lambda r, c=pattern: c)
    classes = np.array([f(r) for r in RPM])
    per = np.array([periods(r) for r in RPM]) if periods else np.where(classes == "periodic", 1, 0)
    amp = np.array([p2p(r) for r in RPM]) if p2p else np.full(len(RPM), 1e-5)
    ratio = np.array([vc(r) for r in RPM]) if vc else np.zeros(len(RPM))
    return StudyEvidence(name, RPM.copy(), {n: classes.copy() for n in nodes}, {n: per.copy() for n in nodes},
                         {n: amp.copy() for n in nodes}, {n: ratio.copy() for n in nodes})


def verdict(name, ev, **params):
    return combine(CRITERIA[name].check(ev, S, **params))[0]


def periodic_above(limit):
    return lambda r: "periodic" if r >= limit else "quasi-periodic"


# -- stability without rub (Sec 5 (2)) ------------------------------------------------------------

def test_no_rub_stability_holds_fails_and_is_undecided_without_its_studies():
    good = Evidence({"norub_soft_small": make_study("soft", periodic_above(9000)),
                     "norub_stiff_small": make_study("stiff", periodic_above(20000)),
                     "norub_stiff_large": make_study("large", periodic_above(35000))})
    assert verdict("no_rub_stability", good) == "holds"
    bad = Evidence({"norub_soft_small": make_study("soft", periodic_above(35000)),
                    "norub_stiff_small": make_study("stiff", periodic_above(20000)),
                    "norub_stiff_large": make_study("large", periodic_above(9000))})
    assert verdict("no_rub_stability", bad) == "fails"
    # a difference within the margin is no finding: one speed of 25 is 0.04 < 0.05
    near = Evidence({"norub_soft_small": make_study("soft", periodic_above(18000)),
                     "norub_stiff_small": make_study("stiff", periodic_above(19500)),
                     "norub_stiff_large": make_study("large", periodic_above(35000))})
    assert verdict("no_rub_stability", near) == "fails"
    missing = Evidence({"norub_soft_small": make_study("soft", periodic_above(9000))})
    assert verdict("no_rub_stability", missing) == "undecided"


# -- VC at low speed (Sec 5 (1)) -----------------------------------------------------------------

def _vc_world(large_below, unstable_with_vc=True):
    """Five bearing studies: the small-clearance rub study has a VC line below 9000 rpm, the
    large-clearance ones below ``large_below``, the no-rub small-clearance ones none; with
    ``unstable_with_vc`` a node is quasi-periodic where its VC line occurs, else periodic."""
    def study_with_vc_below(name, limit):
        def cls(r):
            return "quasi-periodic" if unstable_with_vc and r < limit else "periodic"
        return make_study(name, cls, vc=lambda r: 0.5 if r < limit else 0.0)

    return Evidence({"norub_stiff_small": study_with_vc_below("a", 0.0),
                     "norub_stiff_large": study_with_vc_below("b", large_below),
                     "norub_soft_small": study_with_vc_below("c", 0.0),
                     "nlrub_r15_small": study_with_vc_below("d", 9000.0),
                     "nlrub_r15_large": study_with_vc_below("e", large_below)})


def test_vc_low_speed_holds_where_vc_is_larger_with_clearance_and_rub_and_costs_stability():
    assert verdict("vc_low_speed", _vc_world(large_below=12000.0)) == "holds"


def test_vc_low_speed_fails_where_the_larger_clearance_has_no_more_vc():
    parts = CRITERIA["vc_low_speed"].check(_vc_world(large_below=9000.0), S)
    assert combine(parts)[0] == "fails"
    assert [p.holds for p in parts if p.text.startswith("(b) VC share, rub")] == [False]


def test_vc_low_speed_fails_where_vc_does_not_cost_stability():
    parts = CRITERIA["vc_low_speed"].check(_vc_world(large_below=12000.0, unstable_with_vc=False), S)
    assert [p.holds for p in parts if p.text.startswith("(d)")] == [False]
    assert all(p.holds for p in parts if not p.text.startswith("(d)"))


# -- the SFD design (Sec 5 (3)) and Tables 6-7 ----------------------------------------------------

def table(clearance, mu, length, radius, paper=None):
    steps = {"clearance": ([2e-4, 1e-4, 5e-5], clearance), "mu": ([3.8e-3, 7.6e-3, 1.14e-2], mu),
             "length": ([0.01, 0.015, 0.02], length), "radius": ([0.04, 0.045, 0.05], radius)}
    rows = []
    for k, (vals, effs) in steps.items():
        for i, (v, e) in enumerate(zip(vals, effs)):
            rows.append(dict(parameter=k, value_si=str(v), efficiency_resonance_percent=str(e),
                             paper_efficiency_percent=str(paper[k][i] if paper else "nan")))
    return rows


PAPER6 = {"clearance": [5.9, 56.1, 90.7], "mu": [56.2, 77.3, 81.2], "length": [49.7, 81.2, 89.8],
          "radius": [89.8, 90.7, 91.4]}


def test_sfd_design_holds_on_the_papers_own_tables_and_fails_on_a_strong_radius():
    paper_like = Evidence({}, sfd_tables={"table6": table(**PAPER6), "table7": table(**PAPER6)})
    assert verdict("sfd_design", paper_like) == "holds"
    radius_strong = dict(PAPER6, radius=[40.0, 70.0, 91.4])
    ev = Evidence({}, sfd_tables={"table6": table(**radius_strong), "table7": table(**PAPER6)})
    assert verdict("sfd_design", ev) == "fails"
    flat = dict(PAPER6, clearance=[80.0, 84.7, 78.5])  # the smallest clearance not the best
    assert verdict("sfd_design", Evidence({}, sfd_tables={"table6": table(**flat), "table7": table(**PAPER6)})) == "fails"
    assert verdict("sfd_design", Evidence({})) == "undecided"


def test_sfd_levels_count_the_efficiencies_within_ten_points():
    ev = Evidence({}, sfd_tables={"table6": table(**PAPER6, paper=PAPER6)})
    parts = CRITERIA["sfd_levels"].check(ev, S, table="table6")
    assert combine(parts)[0] == "holds" and parts[0].numbers["within"] == 12
    off = dict(PAPER6, mu=[56.2, 77.3, 60.0])  # 21.2 points off
    parts = CRITERIA["sfd_levels"].check(Evidence({}, sfd_tables={"table6": table(**off, paper=PAPER6)}), S, table="table6")
    assert combine(parts)[0] == "fails" and parts[0].numbers["within"] == 11


def test_sfd_trends_follow_the_sign_of_each_step():
    assert verdict("sfd_trends", Evidence({}, sfd_tables={"table7": table(**PAPER6)}), table="table7") == "holds"
    falling = dict(PAPER6, length=[89.8, 81.2, 49.7])
    assert verdict("sfd_trends", Evidence({}, sfd_tables={"table7": table(**falling)}), table="table7") == "fails"


# -- regimes and routes with rub (Sec 5 (4)) ------------------------------------------------------

def test_routes_to_chaos_are_counted_from_the_run_up():
    def cls(r):
        return {6000.0: "periodic", 7500.0: "periodic", 9000.0: "quasi-periodic", 10500.0: "chaotic"}.get(r, "periodic")
    # a period doubling (1 -> 2) at 6000 -> 7500 rpm, chaos two speeds later; an explosive onset
    # (periodic to chaotic between neighbours) at 13500 -> 15000 rpm
    st = make_study("s", lambda r: "chaotic" if r == 15000.0 else cls(r),
                    periods=lambda r: 2 if r == 7500.0 else 1, nodes=(5,))
    assert routes_to_chaos(st, window=4) == {"period-doubling": 1, "explosive": 1}
    assert routes_to_chaos(st, window=1)["period-doubling"] == 0  # chaos comes after two speeds


def test_rub_regimes_and_routes_holds_with_all_three_regimes_and_both_routes():
    def mixed(r):
        if r < 9000:
            return "periodic"
        if r < 15000:
            return "quasi-periodic"
        return "chaotic" if r in (16500.0, 18000.0, 19500.0, 24000.0) else "periodic"

    def periods(r):
        return 2 if r == 22500.0 else 1

    st = make_study("r", mixed, periods=periods)
    ev = Evidence({"linrub_high": st, "nlrub_r15_small": st})
    assert verdict("rub_regimes_and_routes", ev) == "holds"
    calm = make_study("c", periodic_above(9000))
    assert verdict("rub_regimes_and_routes", Evidence({"linrub_high": calm, "nlrub_r15_small": st})) == "fails"


# -- nonlinear against linear supports (Sec 5 (5)) ------------------------------------------------

def test_nonlinear_supports_widen_the_irregular_range_at_high_speed():
    nl = make_study("nl", lambda r: "quasi-periodic" if r >= 24000 or r < 9000 else "periodic",
                    vc=lambda r: 0.5 if r < 12000 else 0.0)
    lin = make_study("lin", lambda r: "chaotic" if r >= 36000 else "periodic")
    assert verdict("nonlinear_against_linear_supports", Evidence({"nlrub_r15_small": nl, "linrub_high": lin})) == "holds"
    assert verdict("nonlinear_against_linear_supports", Evidence({"nlrub_r15_small": lin, "linrub_high": nl})) == "fails"


# -- the rub's parameters (Sec 5 (6)) --------------------------------------------------------------

def test_rub_parameters_compare_the_ratio_effect_with_stiffness_and_clearance():
    def ev(ratio_shift):
        return Evidence({"nlrub_r15_small": make_study("a", periodic_above(15000)),
                         "nlrub_r10_small": make_study("b", periodic_above(15000 + ratio_shift)),
                         "nlrub_r15_large": make_study("c", periodic_above(30000)),
                         "nlrub_r10_large": make_study("d", periodic_above(30000 + ratio_shift)),
                         "linrub_low": make_study("e", periodic_above(12000)),
                         "linrub_high": make_study("f", periodic_above(27000))})

    assert verdict("rub_parameters", ev(1500)) == "holds"
    assert verdict("rub_parameters", ev(18000)) == "fails"  # the ratio moves stability more than k_c does
    assert verdict("rub_parameters", Evidence({})) == "undecided"


# -- critical speeds, resonance peaks, sequences ---------------------------------------------------

def test_critical_speed_within_the_calibration_tolerance():
    rows = [dict(node="5", spool="rotor1", paper_rpm="10800", sweep_rpm="11000", linearised_rpm="11100")]
    assert verdict("critical_speed", Evidence({}, critical_speeds=rows), node=5) == "holds"
    rows[0]["sweep_rpm"] = "12300"  # +13.9 %
    assert verdict("critical_speed", Evidence({}, critical_speeds=rows), node=5) == "fails"
    assert verdict("critical_speed", Evidence({}, critical_speeds=rows), node=14) == "undecided"


def peak(at, height):
    return lambda r: height * 1e-6 / (1.0 + ((r - at) / 2000.0) ** 2)


def test_resonance_shift_needs_both_the_height_and_the_speed():
    low_kc = make_study("low", "periodic", p2p=peak(13500, 80.0))
    high_kc = make_study("high", "periodic", p2p=peak(18000, 40.0))
    kw = dict(node=5, study="linrub_low", reference="linrub_high", height="higher", speed="lower")
    assert verdict("resonance_shift", Evidence({"linrub_low": low_kc, "linrub_high": high_kc}), **kw) == "holds"
    same_speed = make_study("low", "periodic", p2p=peak(18000, 80.0))
    assert verdict("resonance_shift", Evidence({"linrub_low": same_speed, "linrub_high": high_kc}), **kw) == "fails"
    lower = make_study("low", "periodic", p2p=peak(13500, 39.0))
    assert verdict("resonance_shift", Evidence({"linrub_low": lower, "linrub_high": high_kc}), **kw) == "fails"


def test_more_periodic_less_chaotic_and_high_speed_stability():
    calm = make_study("calm", lambda r: "chaotic" if r >= 39000 else "periodic")
    wild = make_study("wild", lambda r: "chaotic" if r >= 24000 else "periodic")
    kw = dict(node=5, study="linrub_low", reference="linrub_high")
    assert verdict("more_periodic_less_chaotic", Evidence({"linrub_low": calm, "linrub_high": wild}), **kw) == "holds"
    assert verdict("more_periodic_less_chaotic", Evidence({"linrub_low": wild, "linrub_high": calm}), **kw) == "fails"
    kw = dict(node=14, study="nlrub_r15_small", reference="linrub_high")
    assert verdict("high_speed_stability", Evidence({"nlrub_r15_small": calm, "linrub_high": wild}), **kw) == "holds"
    assert verdict("high_speed_stability", Evidence({"nlrub_r15_small": wild, "linrub_high": calm}), **kw) == "fails"


def test_supports_with_rub_lower_peak_more_low_speed_quasi_periodic_earlier_chaos():
    nl = make_study("nl", lambda r: "quasi-periodic" if r < 12000 else ("chaotic" if r >= 24000 else "periodic"),
                    p2p=peak(15000, 20.0))
    lin = make_study("lin", lambda r: "chaotic" if r >= 33000 else "periodic", p2p=peak(15000, 40.0))
    assert verdict("supports_with_rub", Evidence({"nlrub_r15_small": nl, "linrub_high": lin}), node=5) == "holds"
    assert verdict("supports_with_rub", Evidence({"nlrub_r15_small": lin, "linrub_high": nl}), node=5) == "fails"


def test_period_one_range():
    kw = dict(node=5, more="norub_soft_small", less="norub_stiff_small")
    long = make_study("long", "periodic")
    short = make_study("short", periodic_above(30000))
    assert verdict("period_one_range", Evidence({"norub_soft_small": long, "norub_stiff_small": short}), **kw) == "holds"
    assert verdict("period_one_range", Evidence({"norub_soft_small": short, "norub_stiff_small": long}), **kw) == "fails"
    p3 = make_study("p3", "periodic", periods=lambda r: 3)  # periodic, but not period 1
    assert verdict("period_one_range", Evidence({"norub_soft_small": p3, "norub_stiff_small": short}), **kw) == "fails"


def test_a_failing_part_outweighs_an_undecided_one():
    assert combine([Part("a", True), Part("b", None)])[0] == "undecided"
    assert combine([Part("a", False), Part("b", None)]) == ("fails", "a")
    assert combine([Part("a", True)])[0] == "holds"


# -- the evidence of a sweep dataset --------------------------------------------------------------

def sweep_dataset(rpm, codes, spectrum_lines):
    """A gathered sweep of two nodes on one branch with the variables the evidence reads."""
    nodes = [5, 14]
    orders = np.arange(0, 241) / 10.0  # 0.1-order bins up to 24
    spec = np.zeros((1, len(rpm), len(orders), 2))
    for order, amp in spectrum_lines.items():
        spec[0, :, int(round(order * 10)), :] = amp
    ds = xr.Dataset(
        {"regime_code": (("branch", "rpm", "node"), np.array(codes, int)[None, :, None].repeat(2, axis=2)),
         "poincare_period": (("branch", "rpm", "node"), np.ones((1, len(rpm), 2), int)),
         "peak_to_peak": (("branch", "rpm", "node", "direction"), np.full((1, len(rpm), 2, 2), 1e-5)),
         "spectrum": (("branch", "rpm", "order", "node"), spec),
         "rpm_rotor1": (("branch", "rpm"), np.asarray(rpm)[None, :]),
         "rpm_rotor2": (("branch", "rpm"), np.asarray(rpm)[None, :] / 1.5)},
        coords={"branch": ["up"], "rpm": rpm, "node": nodes, "direction": ["x", "y"], "order": orders})
    ds.attrs["forcing_orders"] = json.dumps({"unbalance at node 5": 1.0, "unbalance at node 14": 1 / 1.5,
                                             "ball pass of bearing3": 7.2, "ball pass of bearing1": 4.5,
                                             "blade passing of rub1": 20.0})
    return ds


def test_the_vc_family_is_the_ball_pass_orders_their_octaves_and_sidebands():
    from rotorstudy.conclusions.evidence import vc_family

    assert vc_family([7.2], [1.0]) == [6.2, 7.2, 8.2, 14.4]
    assert vc_family([4.5, 4.5], [1.0, 0.5]) == [3.5, 4.0, 4.5, 5.0, 5.5, 9.0]
    assert vc_family([], [1.0]) == []


def test_study_evidence_reads_classes_and_the_vc_ratio_of_a_sweep():
    rpm = np.array([8000.0, 9000.0, 10000.0])
    codes = [REGIMES.index("period-2"), REGIMES.index("quasi-periodic"), REGIMES.index("chaotic")]
    st = study_evidence(sweep_dataset(rpm, codes, {1.0: 4e-6, 7.2: 1e-6, 4.5: 3e-7, 20.0: 9e-6, 3.0: 5e-6}), "s")
    assert list(st.classes[5]) == ["periodic", "quasi-periodic", "chaotic"]
    # the largest VC line (7.2: 1e-6) over the largest unbalance line (1: 4e-6); the blade passing
    # line (20) and a line at order 3 (in no VC family: 4.5 +- 1 or 2/3, 7.2 +- 1 or 2/3) are neither
    np.testing.assert_allclose(st.vc_ratio[14], 0.25)
    st = study_evidence(sweep_dataset(rpm, codes, {1.0: 4e-6, 7.2: 1e-6, 8.2: 2e-6}), "s")
    np.testing.assert_allclose(st.vc_ratio[5], 0.5)  # the upper sideband 7.2 + 1 is the largest VC line
    np.testing.assert_allclose(st.spool_rpm["rotor2"], rpm / 1.5)


# -- the claims file -------------------------------------------------------------------------------

def test_the_papers_claims_file_names_known_criteria_for_every_conclusion(tmp_path):
    claims = Claims.from_file(ROOT / "config" / "paper_conclusions.yaml")
    ids = [c.id for c in claims.claims]
    assert [i for i in ids if i.startswith("5.")] == [f"5.{k}" for k in range(1, 7)]  # Sec 5's six conclusions
    assert {"4.1.3a", "4.1.3b", "T6.levels", "T7.levels"} <= set(ids)
    # evaluated on no results at all, every claim is undecided and says why (none raises)
    findings = evaluate(claims, Evidence({}))
    assert {f.verdict for f in findings} == {"undecided"} and all(f.why for f in findings)


@pytest.mark.parametrize("edit, message", [
    ("criterion: vc_low_speed", "claims[0].criterion: 'nonsense'; allowed:"),
    ("low_speed_rpm: 12000.0", "settings.low_speed_rpm: -1.0; allowed: 0 < value"),
])
def test_a_bad_claims_file_names_the_key(tmp_path, edit, message):
    text = (ROOT / "config" / "paper_conclusions.yaml").read_text()
    bad = text.replace(edit, {"criterion: vc_low_speed": "criterion: nonsense",
                              "low_speed_rpm: 12000.0": "low_speed_rpm: -1.0"}[edit], 1)
    path = tmp_path / "claims.yaml"
    path.write_text(bad)
    with pytest.raises(ValueError, match=re.escape(message)):
        Claims.from_file(path)


def test_a_claim_naming_an_unknown_role_is_refused(tmp_path):
    path = tmp_path / "claims.yaml"
    path.write_text("claims:\n  - {id: x, source: s, claim: c, criterion: high_speed_stability, node: 5,"
                    " study: nlrub_fast, reference: linrub_high}\n")
    with pytest.raises(ValueError, match="'nlrub_fast' is not a role"):
        Claims.from_file(path)


def test_each_criterion_states_its_words_with_the_settings():
    for c in Claims.from_file(ROOT / "config" / "paper_conclusions.yaml").claims:
        words = CRITERIA[c.criterion].words.format(**{**S.__dict__, **c.params})
        assert "{" not in words and len(words) > 40, c.id
    assert isinstance(Claim("a", "b", "c", "d", {}).params, dict)

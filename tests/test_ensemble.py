"""The ensemble: members chosen for spread by linear criteria only, a member as its engine file,
its file's checks, and the tables across the members."""
import json
from pathlib import Path

import numpy as np
import pytest

from rotorstudy.engine.model import EngineError, load_engine
from rotorstudy.ensemble import EnsembleFile, candidates, choose_members, ensemble_text, unit_coordinates, write_member_engine
from rotorstudy.reconstruction import Design, SearchResult, SearchSpace
from rotorstudy.yamlio import load_yaml

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "ensemble_tiny.yaml"


def synthetic_record(space, n=60, seed=0):
    """A record of ``n`` designs: the best-scoring ones clustered in a corner of the factor cube,
    a third too far from Table 3, a sixth not buildable."""
    rng = np.random.default_rng(seed)
    targets = np.array([140.73, 210.79, 270.12])
    res = SearchResult(space, targets, np.array([10800.0, 10200.0]), (0.01, 0.03))
    for i in range(n):
        u = rng.random(len(space.parameters))
        factors = {p.name: float(np.exp(np.log(p.lower) + x * (np.log(p.upper) - np.log(p.lower))))
                   for p, x in zip(space.parameters, u)}
        off = 0.03 if i % 3 == 0 else 0.004 * (2 * rng.random() - 1)
        short = 0.5 if i % 6 == 1 else 0.0
        score = float(np.sum(u))  # low factors score best: the best cluster near the cube's corner
        res.designs.append(Design(factors, targets * (1 + off), np.array([12000.0, 9000.0]), short, score, False))
    return res


@pytest.fixture(scope="module")
def space():
    return SearchSpace.from_file(ROOT / "config" / "reconstruction.yaml")


def test_members_are_buildable_within_table3_distinct_and_spread(space):
    ens = EnsembleFile.from_file(ROOT / "config" / "ensemble.yaml", members_needed=False)
    res = synthetic_record(space)
    pool = candidates(res, 0.01)
    assert pool and all(d.short_mm == 0 and np.all(np.abs(d.frequencies_hz / res.targets_hz - 1) <= 0.01) for _, d in pool)
    members, spread = choose_members(res, 6, seed=7, tolerance=0.01, damping=ens.damping)
    assert len({m.design for m in members}) == 6
    assert {m.design for m in members} <= {i for i, _ in pool}
    for m in members:  # damping inside its sourced range
        for r in ens.damping:
            assert r.lower <= m.damping[r.name] <= r.upper
    # spread: more evenly over the factors than the best-scoring designs, which cluster
    assert spread["members_discrepancy"] < spread["best_scoring_discrepancy"]
    again, _ = choose_members(res, 6, seed=7, tolerance=0.01, damping=ens.damping)
    assert [m.design for m in again] == [m.design for m in members]  # seeded
    other, _ = choose_members(res, 6, seed=8, tolerance=0.01, damping=ens.damping)
    assert [m.design for m in other] != [m.design for m in members]


def test_too_few_candidates_are_refused(space):
    ens = EnsembleFile.from_file(ROOT / "config" / "ensemble.yaml", members_needed=False)
    with pytest.raises(EngineError, match="buildable designs within 1 % of Table 3 .* at least the 100 members"):
        choose_members(synthetic_record(space), 100, seed=7, tolerance=0.01, damping=ens.damping)


def test_the_chosen_ensemble_file_reads_back(space, tmp_path):
    ens = EnsembleFile.from_file(ROOT / "config" / "ensemble.yaml", members_needed=False)
    members, spread = choose_members(synthetic_record(space), 3, seed=7, tolerance=0.01, damping=ens.damping)
    path = tmp_path / "ensemble.yaml"
    path.write_text(ensemble_text(members, spread, ens.damping, "config/reconstruction.yaml", "search.nc", 1, 0.01, 7,
                                  "a test"))
    back = EnsembleFile.from_file(path, root=ROOT)
    assert [m.name for m in back.members] == ["m1", "m2", "m3"]
    for a, b in zip(members, back.members):
        assert a.design == b.design
        np.testing.assert_allclose(unit_coordinates(space, b.factors), unit_coordinates(space, a.factors), atol=1e-7)


def test_a_member_engine_file_carries_its_factors_and_damping(tmp_path):
    ens = EnsembleFile.from_file(TINY, root=ROOT)
    out = write_member_engine(ens, "m1", tmp_path / "m1" / "engine.yaml")
    base, member = (load_yaml(p.read_bytes()) for p in (ROOT / "config" / "engine.yaml", out))
    springs = {s["name"]: s for s in base["springs"]}
    mspr = {s["name"]: s for s in member["springs"]}
    # mount_front: kx by its design factor 1.1, cx by 1.1 and the loss factor 0.05 / 0.10
    assert mspr["mount_front"]["kx"] == pytest.approx(1.1 * springs["mount_front"]["kx"], rel=1e-3)
    assert mspr["mount_front"]["cx"] == pytest.approx(1.1 * 0.5 * springs["mount_front"]["cx"], rel=1e-3)
    # the struts keep their stiffness, their damping by 0.02 / 0.015
    assert mspr["strut_rear_a"]["kx"] == pytest.approx(springs["strut_rear_a"]["kx"], rel=1e-9)
    assert mspr["strut_rear_a"]["cy"] == pytest.approx(0.02 / 0.015 * springs["strut_rear_a"]["cy"], rel=1e-3)
    assert mspr["cage1"] == springs["cage1"]  # the paper's squirrel cages untouched
    for c, mc in zip(base["components"], member["components"]):
        assert mc["rayleigh"]["alpha"] == pytest.approx(1.5 * c["rayleigh"]["alpha"], rel=1e-3)
        assert mc["rayleigh"]["beta"] == pytest.approx(1.5 * c["rayleigh"]["beta"], rel=1e-3)
    rings = {p["name"]: p for p in base["point_masses"] if "name" in p}
    mrings = {p["name"]: p for p in member["point_masses"] if "name" in p}
    assert mrings["ring3"]["mass"] == pytest.approx(1.2 * rings["ring3"]["mass"], rel=1e-3)
    r1, mr1 = (next(c for c in d["components"] if c["name"] == "rotor1") for d in (base, member))
    assert mr1["elements"][4]["od"] == pytest.approx(1.02 * r1["elements"][4]["od"], rel=1e-3)
    assert out.read_text().startswith("# ensemble member m1 of ")
    assert load_engine(out).name  # a buildable engine the loader accepts
    assert not list(out.parent.glob("*.tmp"))


@pytest.mark.parametrize("edit, message", [
    ("rayleigh: 1.5", "members[0].damping.rayleigh: 3.0; allowed: 0.5 to 2.0"),
    ("rings: 1.2", "members[0].factors.rings: 9.0; allowed: 0.5 to 3.0"),
    ("tolerance: 0.05", "tolerance: 0.5; allowed: 0 < value < 0.2"),
    ("file_value: 0.10", "damping.mount_loss_factor: range [0.05, 0.15] and file_value 0.3"),
])
def test_a_bad_ensemble_file_names_the_key_and_what_is_allowed(tmp_path, edit, message):
    repl = {"rayleigh: 1.5": "rayleigh: 3.0", "rings: 1.2": "rings: 9.0", "tolerance: 0.05": "tolerance: 0.5",
            "file_value: 0.10": "file_value: 0.3"}[edit]
    path = tmp_path / "ens.yaml"
    path.write_text(TINY.read_text().replace(edit, repl, 1))
    with pytest.raises(EngineError, match=__import__("re").escape(message)):
        EnsembleFile.from_file(path, root=ROOT)


def test_an_unknown_member_is_refused_with_the_members_named():
    with pytest.raises(EngineError, match="no member 'm9'; allowed: m1"):
        EnsembleFile.from_file(TINY, root=ROOT).member("m9")


# -- across the members ----------------------------------------------------------------------------

def conclusions_of(verdicts):
    return [dict(id=f"c{i}", source="s", claim=f"claim {i}", verdict=v, numbers=json.dumps({"agreement": 0.5}))
            for i, v in enumerate(verdicts)]


def test_conclusion_rows_count_the_members_and_keep_the_default_apart():
    from rotorstudy.conclusions.ensemble import conclusion_rows

    rows = conclusion_rows({"default": conclusions_of(["holds", "fails"]), "m1": conclusions_of(["fails", "fails"]),
                            "m2": conclusions_of(["holds", "fails"]), "m3": conclusions_of(["holds", "fails"])})
    assert (rows[0]["default"], rows[0]["holds"], rows[0]["fails"], rows[0]["members"]) == ("holds", 2, 1, 3)
    assert rows[0]["summary"] == "holds on 2 of 3" and rows[1]["summary"] == "fails on every member"
    with pytest.raises(ValueError, match="list other claims"):
        conclusion_rows({"m1": conclusions_of(["holds"]), "m2": [dict(conclusions_of(["holds"])[0], id="x")]})


def test_quantity_rows_give_the_spread_beside_the_paper():
    from rotorstudy.conclusions.ensemble import quantity_rows

    q = {"default": {"cs": (11000.0, "rpm", 10800.0)}, "m1": {"cs": (10000.0, "rpm", 10800.0)},
         "m2": {"cs": (12000.0, "rpm", 10800.0)}, "m3": {"cs": (13000.0, "rpm", 10800.0)}}
    (row,) = quantity_rows(q)
    assert (row["min"], row["median"], row["max"], row["default"]) == (10000.0, 12000.0, 13000.0, 11000.0)
    assert row["paper_within_spread"]
    q["m1"] = {"cs": (11500.0, "rpm", 10800.0)}
    assert not quantity_rows(q)[0]["paper_within_spread"]


def test_the_ensemble_figures_draw_every_member_and_claim():
    from rotorstudy.conclusions.ensemble import conclusion_rows, conclusions_figure, quantities_figure, quantity_rows

    rows = conclusion_rows({m: conclusions_of(["holds", "fails", "undecided"]) for m in ("default", "m1", "m2")})
    fig = conclusions_figure(rows)
    ax = fig.axes[0]
    assert ax.images[0].get_array().shape == (3, 3)  # claims x members (the default first)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["default", "m1", "m2"]
    assert {t.get_text() for t in fig.legends[0].get_texts()} == {"holds", "fails", "undecided"}
    q = {m: {"critical speed rotor1 (sweep)": (v, "rpm", 10800.0), "table6 clearance = 0.0002": (50.0 + v / 1e3, "%", 5.9),
             "table7 mu = 0.0038": (40.0, "%", 39.9)} for m, v in (("default", 11000.0), ("m1", 12000.0), ("m2", 9000.0))}
    fig = quantities_figure(quantity_rows(q))
    assert len(fig.axes) == 3 and {t.get_text() for t in fig.legends[0].get_texts()} == {"members", "default engine", "paper"}


# -- a Morris design as members ----------------------------------------------------------------------

def test_morris_points_are_refit_to_table3_and_screened_in_closed_form(tmp_path):
    """A Morris design over the rings' mass (between two members' values) and the Rayleigh factor:
    every point's engine is refit to Table 3 by the engine file's calibration factors, so each
    is a member like the ensemble's; the points read back from the written ensemble file; and a
    number that is 5 x ln(rings) screens to mu* = 5 ln(upper / lower), the Rayleigh factor to 0."""
    import dataclasses

    from rotorstudy.ensemble import ensemble_text, morris_members
    from rotorstudy.sensitivity import MorrisOptions, ensemble_factors, member_points, sensitivity_rows

    search = tmp_path / "search.yaml"
    doc = load_yaml((ROOT / "config" / "reconstruction.yaml").read_bytes())
    keep = {k: doc["parameters"][k] for k in ("rings", "mount_front")}
    search.write_text("engine: config/engine.yaml\nparameters:\n" + "".join(
        f"  {k}: {json.dumps(v)}\n" for k, v in keep.items()))
    base = EnsembleFile.from_file(TINY, root=ROOT)
    base = dataclasses.replace(base, search_file=str(search), tolerance=0.01, damping=base.damping[2:],
                               members=tuple(dataclasses.replace(base.members[0], name=f"h{i}",
                                                                 factors={"rings": r, "mount_front": 1.0})
                                             for i, r in enumerate((0.9, 1.2))))
    opts = MorrisOptions(trajectories=2, levels=4, seed=3)
    members, factors, x, failures = morris_members(base, opts, tmp_path / "work")
    # mount_front is a calibration factor of the engine file: refit, not screened
    assert [(f.name, f.lower, f.upper) for f in factors] == [("rings", 0.9, 1.2), ("rayleigh", 0.5, 2.0)]
    assert len(members) == 6 and not failures, failures
    for m in members:
        assert max(abs(e) for e in m.table3_errors_percent) <= 1.0
        assert set(m.calibration) == {"strut_front", "mount_front", "mount_rear"}
    morris = dict(trajectories=2, levels=4, seed=3, bounds={f.name: (f.lower, f.upper) for f in factors})
    out = tmp_path / "morris.yaml"
    out.write_text(ensemble_text(members, {"points": 6}, base.damping, str(search), "", -1, 0.01, 7, "a test", morris))
    back = EnsembleFile.from_file(out, root=ROOT)
    engine = write_member_engine(back, "p3", tmp_path / "p3.yaml")
    cal = load_yaml(engine.read_bytes())["calibration"]["factors"]
    assert cal["mount_front"]["value"] == pytest.approx(members[2].calibration["mount_front"], rel=1e-5)
    fx = ensemble_factors(back)
    points = member_points(fx, back.members)
    np.testing.assert_allclose(points, x, rtol=0, atol=1e-7)
    numbers = [{"c": {"n": 5.0 * p[0]}} for p in points]  # 5 x ln(rings)
    rows = {r["factor"]: r for r in sensitivity_rows(fx, points, numbers, opts)}
    assert rows["rings"]["mu_star"] == pytest.approx(5.0 * np.log(1.2 / 0.9), rel=1e-6)
    assert rows["rayleigh"]["mu_star"] == pytest.approx(0.0, abs=1e-9)


def test_member_m5s_10um_rub_case_starts_and_its_rub_reference_is_the_equilibrium_without_rubs(tmp_path):
    """Member m5 of config/ensemble.yaml with the 10 um rub study's case at its first speed: the
    rub's reference position is the gravity equilibrium of the engine with the rubs left out of
    the balance (before, a rub of k_c 1e-30 N/m kept its Newton floor and the solve ended in NaN,
    'static equilibrium under gravity did not converge'), equal to the equilibrium of the same
    case with the rub disabled."""
    from rotorstudy.forces.kinds import rub
    from rotorstudy.solver import build_system, case_from_dict
    from rotorstudy.solver.system import RUB, static_equilibrium
    from rotorstudy.study.config import all_studies, case_dict

    engine = write_member_engine(EnsembleFile.from_file(ROOT / "config" / "ensemble.yaml", root=ROOT), "m5",
                                 tmp_path / "m5.yaml")
    cfg = load_yaml((ROOT / "config" / "config.yaml").read_bytes())
    case = dict(case_dict(cfg, all_studies(cfg)["nlrub_r15_c10um"], ROOT), engine=str(engine))
    case.pop("reduction", None)  # the full model: q holds the nodes' displacements
    system = build_system(case_from_dict(case, "m5"), 6300.0)
    l = int(np.nonzero(system.links.kinds == RUB)[0][0])
    ref = system.links.params[l, rub.X0:rub.Y0 + 1]
    no_rub = build_system(case_from_dict(dict(case, rub={"enabled": False}), "m5"), 6300.0)
    q = static_equilibrium(no_rub)
    disk, casing = 5, 31
    dofs = no_rub.assembly.dofs
    rel = np.array([q[dofs.index(disk, d)] - q[dofs.index(casing, d)] for d in ("x", "y")])
    np.testing.assert_allclose(ref, rel, rtol=0, atol=1e-12)
    assert abs(ref[1]) > 1e-6  # the rotor sags under gravity: a reference of its own, not zero

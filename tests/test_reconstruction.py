"""The reconstruction search (rotorstudy.reconstruction): its space, its score, its record, and
writing a design into the engine file."""
import shutil

import numpy as np
import pytest
import yaml

from rotorstudy.engine.model import EngineError

from conftest import ROOT

SEARCH = ROOT / "config" / "reconstruction.yaml"


def _space_file(tmp_path, parameters, search=None, engine=None):
    path = tmp_path / "search.yaml"
    path.write_text(yaml.safe_dump({"engine": str(engine or ROOT / "config" / "engine.yaml"),
                                    "search": search or {"generations": 1, "population": 2, "seed": 3},
                                    "parameters": parameters}))
    return path


def test_the_project_search_file_reads_and_scales_only_what_it_names(engine_path):
    from rotorstudy.reconstruction import SearchSpace
    from rotorstudy.yamlio import load_yaml

    space = SearchSpace.from_file(SEARCH)
    doc = load_yaml(engine_path.read_bytes())
    factors = {n: 1.0 for n in space.names}
    factors["rotor2_inner"] = 0.8
    new = space.apply(doc, factors)
    old_r2 = next(c for c in doc["components"] if c["name"] == "rotor2")["elements"]
    new_r2 = next(c for c in new["components"] if c["name"] == "rotor2")["elements"]
    for i, (a, b) in enumerate(zip(old_r2, new_r2)):
        f = 0.8 if i in (1, 2, 3) else 1.0
        assert b["od"] == pytest.approx(f * a["od"], rel=1e-15) and b["id"] == pytest.approx(f * a["id"], rel=1e-15)
        assert b["length"] == a["length"]
    assert [s for s in new["springs"]] == [s for s in doc["springs"]]
    assert new["calibration"] == doc["calibration"]


@pytest.mark.parametrize("parameters, match", [
    ({"c": {"springs": ["mount_rear"], "keys": ["cx", "cy"], "bounds": [0.5, 2], "why": "w"}},
     r"parameters\.c\.keys: cx without kx: damping is not a search parameter"),
    ({"c": {"springs": ["cage1"], "keys": ["kx", "ky"], "bounds": [0.5, 2], "why": "w"}},
     r"parameters\.c\.springs: 'cage1' has values from the paper"),
    ({"c": {"components": ["casing"], "keys": ["od"], "bounds": [0.5, 2], "why": "w"}},
     r"parameters\.c\.components: 'casing' has values from the paper"),
    ({"c": {"springs": ["mount_rear"], "keys": ["kx"], "bounds": [2, 0.5], "why": "w"}},
     r"parameters\.c\.bounds: \[2, 0\.5\]; allowed: \[lower, upper\] with 0 < lower < upper"),
    ({"c": {"springs": ["mount_rear"], "keys": ["kx"], "bounds": [0.5, 2]}}, r"parameters\.c\.why: missing"),
    ({"c": {"springs": ["mount_rear"], "keys": ["E"], "bounds": [0.5, 2], "why": "w"}}, r"parameters\.c\.keys"),
])
def test_a_bad_search_file_is_refused_naming_the_key(tmp_path, parameters, match):
    from rotorstudy.reconstruction import SearchSpace

    path = _space_file(tmp_path, parameters)
    with pytest.raises(EngineError, match=match) as err:
        SearchSpace.from_file(path)
    assert str(path) in str(err.value)


def test_bad_search_options_are_refused_once(tmp_path):
    from rotorstudy.reconstruction import SearchSpace

    p = {"m": {"springs": ["mount_rear"], "keys": ["kx", "ky"], "bounds": [0.5, 2], "why": "w"}}
    with pytest.raises(EngineError, match=r"search\.population: 1; allowed: >= 2"):
        SearchSpace.from_file(_space_file(tmp_path, p, search={"population": 1}))
    with pytest.raises(EngineError, match=r"unexpected keyword argument 'generation'"):
        SearchSpace.from_file(_space_file(tmp_path, p, search={"generation": 3}))


def test_score_counts_each_error_over_its_tolerance():
    from rotorstudy.reconstruction import CONSTRAINT_WEIGHT, SHORT_PENALTY, score_design

    score, meets = score_design([0.005, -0.01], [0.03, 0.0], 0.0, (0.01, 0.03))
    assert score == pytest.approx(0.25 + 1 + 1) and meets
    score, meets = score_design([0.0101], [0.0], 0.0, (0.01, 0.03))
    assert score == pytest.approx(1.0201) and not meets
    score, meets = score_design([0.0], [0.0], 0.2, (0.01, 0.03))
    assert score == pytest.approx(SHORT_PENALTY * 0.04) and not meets
    # Table 3 as a constraint: free inside its tolerance, steep outside
    score, meets = score_design([0.005, -0.01], [0.03], 0.0, (0.01, 0.03), "constraint")
    assert score == pytest.approx(1.0) and meets
    score, meets = score_design([0.015], [0.0], 0.0, (0.01, 0.03), "constraint")
    assert score == pytest.approx(CONSTRAINT_WEIGHT * 0.25) and not meets


def test_the_unit_design_measures_as_the_calibration_does(engine_path):
    """The search's design at factors of one is the engine file: the same frequencies and critical
    speeds as the calibration's own evaluation, and buildable."""
    from rotorstudy.calibration import evaluate
    from rotorstudy.reconstruction import SearchSpace, evaluate_design
    from rotorstudy.yamlio import load_yaml

    space = SearchSpace.from_file(SEARCH)
    doc = load_yaml(engine_path.read_bytes())
    d = evaluate_design(space, doc, {n: 1.0 for n in space.names})
    f, c, margins = evaluate(doc, str(engine_path))
    np.testing.assert_array_equal(d.frequencies_hz, f)
    np.testing.assert_array_equal(d.critical_rpm, c)
    assert d.short_mm == 0.0 and min(m.margin for m in margins) >= 0.0


def test_an_unbuildable_design_scores_its_shortfall(engine_path):
    """Rotor2's inner shaft grown past rotor1's bore cannot be built: the design says by how much."""
    from rotorstudy.reconstruction import SearchSpace, evaluate_design
    from rotorstudy.yamlio import load_yaml

    space = SearchSpace.from_file(SEARCH)
    doc = load_yaml(engine_path.read_bytes())
    factors = {n: 1.0 for n in space.names}
    factors["rotor2_inner"] = 1.25  # od 29.1 -> 36.375 mm inside rotor1's 38 mm journal bores, 1 mm each side
    d = evaluate_design(space, doc, factors)
    # 0.375 mm short under each of the three journal elements of rotor1 it runs through
    assert d.short_mm == pytest.approx(np.sqrt(3) * 0.375, rel=1e-9) and not d.meets


def test_a_small_search_is_reproducible_and_keeps_every_design(tmp_path, engine_path):
    from rotorstudy.reconstruction import SearchSpace, search, search_dataset

    doc = yaml.safe_load(engine_path.read_text())
    del doc["calibration"]["critical_speeds"]  # Table 3 alone: milliseconds a design
    engine = tmp_path / "engine.yaml"
    engine.write_text(yaml.safe_dump(doc))

    p = {"mount_rear": {"springs": ["mount_rear"], "keys": ["kx", "ky", "cx", "cy"], "bounds": [0.5, 2.0], "why": "w"},
         "rings": {"point_masses": ["ring6"], "keys": ["mass"], "bounds": [0.5, 2.0], "why": "w"}}
    space = SearchSpace.from_file(_space_file(tmp_path, p, search={"generations": 1, "population": 2, "seed": 5},
                                              engine=engine))
    a, b = search(space), search(space)
    assert len(a.designs) == 10  # SciPy's smallest population, 5, and one generation
    assert [d.factors for d in a.designs] == [d.factors for d in b.designs]
    assert a.best.score == min(d.score for d in a.designs)
    for d in a.designs:
        assert all(0.5 <= v <= 2.0 for v in d.factors.values())
    ds = search_dataset(a, {"rotorstudy_version": "test"})
    assert ds.sizes["design"] == 10 and ds["frequency"].attrs["units"] == "Hz"
    assert ds["critical_speed"].attrs["units"] == "rpm" and ds.attrs["rotorstudy_version"] == "test"
    np.testing.assert_allclose(ds["score"].values, [d.score for d in a.designs])
    # the record read back (rotorstudy reconstruct --analyse) is the same record
    path = tmp_path / "search.nc"
    from rotorstudy.io import read_dataset, write_netcdf
    from rotorstudy.reconstruction import SearchResult

    write_netcdf(ds, path)
    back = SearchResult.from_dataset(read_dataset(path), space)
    for d, e in zip(back.designs, a.designs):
        assert d.factors == pytest.approx(e.factors, rel=1e-15)
    assert [d.score for d in back.designs] == [d.score for d in a.designs]
    assert back.best.factors == a.best.factors


def test_writing_a_design_into_the_engine_file_keeps_its_layout_and_gives_its_values(tmp_path, engine_path):
    from rotorstudy.calibration import evaluate
    from rotorstudy.reconstruction import SearchSpace, write_design
    from rotorstudy.yamlio import load_yaml

    engine = tmp_path / "engine.yaml"
    shutil.copy(engine_path, engine)
    space = SearchSpace.from_file(SEARCH, engine_path=engine)
    doc = load_yaml(engine.read_bytes())
    factors = {n: 1.0 for n in space.names}
    factors.update(rotor2_inner=0.9, strut_rear=0.5, rings=1.3, rotor1_shaft_bore=0.95)
    before = engine.read_text().splitlines()
    write_design(engine, space, factors)
    after = engine.read_text().splitlines()
    assert len(before) == len(after)
    assert sum(a != b for a, b in zip(before, after)) == 3 + 2 + 6 + 1  # one line per scaled entry
    f_new, c_new, _ = evaluate(load_yaml(engine.read_bytes()), str(engine))
    f_exp, c_exp, _ = evaluate(space.apply(doc, factors), str(engine))
    np.testing.assert_allclose(f_new, f_exp, rtol=1e-3)
    np.testing.assert_allclose(c_new, c_exp, rtol=2e-3)

"""Bad input, as a new user would write it: every case gets a message that names the file and
the key, raised as the tool's own error (no traceback of a Python error from deep inside).

Four tables: the engine file, the case file, the study config and the command line. The
engine table also sets every number of one item of each engine section to NaN and to
infinity, one at a time."""
import copy
import math
import re
from pathlib import Path

import pytest
import yaml

from rotorstudy.engine import EngineError
from rotorstudy.engine.model import build_engine, load_engine
from rotorstudy.solver import CaseError, build_system, case_from_dict, load_case
from rotorstudy.study.config import ConfigError, validate_config
from rotorstudy.yamlio import load_yaml

ROOT = Path(__file__).resolve().parents[1]
ENGINE = ROOT / "config" / "engine.yaml"
CONFIG = ROOT / "config" / "config.yaml"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
ENGINE_DOC = load_yaml(ENGINE.read_bytes())
CONFIG_DOC = load_yaml(CONFIG.read_bytes())


def _numeric_leaves(doc):
    """Paths of the numbers of the first item of every list section (and of mappings)."""
    out = []

    def walk(obj, path):
        if isinstance(obj, dict):
            for k, v in obj.items():
                walk(v, (*path, k))
        elif isinstance(obj, list):
            if obj:
                walk(obj[0], (*path, 0))
        elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
            out.append(path)

    for section in ("components", "disks", "point_masses", "springs", "bearings", "sfds", "rubs", "gravity"):
        walk(doc[section], (section,))
    return out


def _key(path):
    return "".join(f"[{p}]" if isinstance(p, int) else (f".{p}" if i else p) for i, p in enumerate(path))


def _set(doc, path, value):
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


# ---------------------------------------------------------------- engine file

NON_FINITE = [(path, v) for path in _numeric_leaves(ENGINE_DOC) for v in (math.nan, math.inf)]


@pytest.mark.parametrize("path, value", NON_FINITE, ids=[f"{_key(p)}={v}" for p, v in NON_FINITE])
def test_non_finite_engine_number_names_its_key(path, value):
    doc = copy.deepcopy(ENGINE_DOC)
    _set(doc, path, value)
    with pytest.raises(EngineError) as err:
        build_engine(doc, "bad_engine.yaml")
    assert f"bad_engine.yaml: {_key(path)}: value {value!r} is not a finite number" in str(err.value)


def _drop(section, name):
    return lambda d: d.__setitem__(section, [x for x in d[section] if x["name"] != name])


ENGINE_CASES = [
    (lambda d: d["components"][0]["elements"][2].__setitem__("length", -0.01), r"components\[0\]\.elements\[2\]\.length"),
    (lambda d: d["components"][0]["elements"][0].__setitem__("E", "steel"), r"components\[0\]\.elements\[0\]\.E"),
    (lambda d: d["components"][0].__setitem__("nodes", d["components"][0]["nodes"][:-1]), r"components\[0\]\.elements"),
    (lambda d: d["springs"][0].__setitem__("kx", -1.0), r"springs\[0\]\.kx"),
    (lambda d: d["springs"][0].__setitem__("nodes", [36, 36]), r"springs\[0\]\.nodes"),
    (lambda d: d["springs"][0].__setitem__("nodes", ["ground", "ground"]), r"springs\[0\]\.nodes"),
    (lambda d: d["springs"][1].__setitem__("name", d["springs"][0]["name"]), r"springs\[1\]\.name"),
    (lambda d: d["bearings"][0].__setitem__("n_rolling", 0), r"bearings\[0\]\.n_rolling"),
    (lambda d: d["bearings"][0].__setitem__("ring", d["bearings"][0]["rotor"]), r"bearings\[0\]\.ring"),
    (lambda d: d["bearings"][0].__setitem__("r_outer", d["bearings"][0]["r_inner"] / 2), r"bearings\[0\]\.r_outer"),
    (lambda d: d["bearings"][0].__setitem__("clearance", -1e-6), r"bearings\[0\]\.clearance"),
    (lambda d: d["sfds"][0].__setitem__("housing", d["sfds"][0]["ring"]), r"sfds\[0\]\.housing"),
    (lambda d: d["sfds"][0].__setitem__("mu", 0.0), r"sfds\[0\]\.mu"),
    (lambda d: d["sfds"][0].__setitem__("ring", 999), r"sfds\[0\]\.ring"),
    (lambda d: d["rubs"][0].__setitem__("casing", d["rubs"][0]["disk"] + 1), r"rubs\[0\]\.casing"),
    (lambda d: d["rubs"][0].__setitem__("n_blades", 0), r"rubs\[0\]\.n_blades"),
    (lambda d: d["rubs"][0].__setitem__("half_width_deg", 270.0), r"rubs\[0\]\.half_width_deg"),
    (lambda d: d["rubs"][0].__setitem__("gap", 0.0), r"rubs\[0\]\.gap"),
    (lambda d: d["components"][0]["elements"][0].__setitem__("length", 1e-300), r"components\[0\]\.elements\[0\]\.length"),
    (lambda d: d["disks"].append(dict(d["disks"][0])), r"disks\[\d+\]\.node: node \d+ already has"),  # the force refuses it too
    (lambda d: d["rubs"][0].__setitem__("casing", d["point_masses"][0]["node"]), r"rubs\[0\]\.casing"),
    (lambda d: d["gravity"].__setitem__("direction", [0.0, 0.0]), r"gravity\.direction"),
    (lambda d: d["spools"]["rotor2"].__setitem__("speed_ratio", -1.0), r"spools\.rotor2\.speed_ratio"),
    (lambda d: d["spools"]["rotor1"].__setitem__("speed_ratio", 0.5), r"spools: 0 spools with speed_ratio 1"),
    (lambda d: d["disks"][0].__setitem__("node", 99), r"disks\[0\]"),
    (lambda d: d["point_masses"][0].__setitem__("mass", -0.2), r"point_masses\[0\]\.mass"),
    (lambda d: next(iter(d["calibration"]["factors"].values())).__setitem__("value", 1e6),
     r"calibration\.factors\.[a-z_0-9]+\.value"),
    (lambda d: d.__setitem__("colour", "red"), r"<top level>.*allowed keys"),
    (lambda d: d["components"][0]["elements"][0].__setitem__("od", 0.09), r"components\[0\]\.elements\[0\]\.od"),
]


@pytest.mark.parametrize("mutate, key", ENGINE_CASES, ids=[k for _, k in ENGINE_CASES])
def test_bad_engine_input_names_its_key(mutate, key):
    doc = copy.deepcopy(ENGINE_DOC)
    mutate(doc)
    with pytest.raises(EngineError) as err:
        build_engine(doc, "bad_engine.yaml")
    assert re.search(rf"bad_engine\.yaml: {key}", str(err.value)), str(err.value)


def test_casing_held_only_by_the_rub_is_refused():
    doc = copy.deepcopy(ENGINE_DOC)
    casing = {n for c in doc["components"] if c["name"] == "casing" for n in c["nodes"]}
    doc["springs"] = [s for s in doc["springs"] if not set(s["nodes"]) & casing]
    del doc["calibration"]  # its factors name the removed struts
    with pytest.raises(EngineError, match="component casing: .*(rub|intermittent)"):
        build_engine(doc, "bad_engine.yaml")


def test_every_problem_of_an_engine_file_at_once():
    doc = copy.deepcopy(ENGINE_DOC)
    doc["springs"][0]["kx"] = math.nan
    doc["bearings"][0]["n_rolling"] = 0
    doc["sfds"][0]["mu"] = -1.0
    with pytest.raises(EngineError) as err:
        build_engine(doc, "bad_engine.yaml")
    lines = str(err.value).splitlines()
    assert len(lines) == 3 and all(line.startswith("bad_engine.yaml: ") for line in lines)


# ---------------------------------------------------------------- case file

BASE_CASE = dict(engine=str(ENGINE), record_nodes=[5, 14], unbalance=[dict(node=5, value=1e-5)])

CASE_CASES = [
    ({"speeed_ratio": 1.5}, r"<top level>: .*speeed_ratio"),
    ({"speed_ratio": math.nan}, r"speed_ratio: value nan is not a finite number"),
    ({"speed_ratio": 0.0}, r"speed_ratio"),
    ({"speed_ratio": 1e6}, r"speed_ratio"),
    ({"bearing_clearance": -1e-6}, r"bearing_clearance"),
    ({"record_nodes": []}, r"record_nodes"),
    ({"bearing_clearance": math.inf}, r"bearing_clearance: value inf"),
    ({"supports": {"variant": "rigid"}}, r"supports\.variant"),
    ({"supports": {"springs": {"cage1": {"kx": math.nan}}}}, r"supports\.springs\.cage1\.kx"),
    ({"supports": {"springs": {"cage1": {"kz": 1e7}}}}, r"supports\.springs\.cage1"),
    ({"sfd": {"mu": 0.0}}, r"sfd\.mu"),
    ({"sfd": {"clearance": math.nan}}, r"sfd\.clearance"),
    ({"rub": {"kc": 1e9}}, r"rub: .*kc"),
    ({"rub": {"enabled": True, "k_c": -1e9}}, r"rub\.k_c"),
    ({"rub": {"friction": math.inf}}, r"rub\.friction"),
    ({"rub": {"n_blades": 0}}, r"rub\.n_blades"),
    ({"unbalance": [{"node": 5}]}, r"unbalance\[0\]"),
    ({"unbalance": [{"node": 5, "value": math.nan}]}, r"unbalance\[0\]\.value"),
    ({"integration": {"steps_per_revolution": 0}}, r"integration\.steps_per_revolution"),
    ({"integration": {"steps_per_revolution": 10 ** 7}}, r"integration\.steps_per_revolution"),
    ({"integration": {"record_revolutions": 1e12}}, r"integration\.record_revolutions"),
    ({"integration": {"max_transient_revolutions": 1e12}}, r"integration\.max_transient_revolutions"),
    ({"integration": {"settle_tolerance": 0.0}}, r"integration\.settle_tolerance"),
    ({"integration": {"rho_inf": 2.0}}, r"integration\.rho_inf"),
    ({"integration": {"newton_max": 0}}, r"integration\.newton_max"),
    ({"integration": {"newton_tol": 1.0}}, r"integration\.newton_tol"),
    ({"integration": {"record_forcing_periods": 1}}, r"integration\.record_forcing_periods"),
    ({"integration": {"sfd_eps_limit": 1.0}}, r"integration\.sfd_eps_limit"),
    ({"record_nodes": [0]}, r"record_nodes\[0\]"),
]


@pytest.mark.parametrize("over, key", CASE_CASES, ids=[k for _, k in CASE_CASES])
def test_bad_case_key_names_its_key(over, key):
    doc = dict(copy.deepcopy(BASE_CASE), **over)
    with pytest.raises(CaseError) as err:
        case_from_dict(doc, "bad_case.yaml")
    assert re.search(rf"bad_case\.yaml: {key}", str(err.value)), str(err.value)


REFERENCE_CASES = [
    ({"supports": {"sfds": ["sfd9"]}}, r"supports\.sfds\[0\]: unknown SFD 'sfd9'"),
    ({"supports": {"sfds": ["sfd2", "sfd2"]}}, r"supports\.sfds\[1\]: SFD 'sfd2' is listed twice"),
    ({"supports": {"variant": "linear", "sfds": ["sfd2"]}}, r"supports\.sfds: the linear support variant"),
    ({"supports": {"springs": {"cage9": {"kx": 1e7, "ky": 1e7}}}}, r"supports\.springs\.cage9: unknown spring"),
    ({"unbalance": [{"node": 99, "value": 1e-5}]}, r"unbalance\[0\]\.node: no node 99"),
    ({"unbalance": [{"node": 31, "value": 1e-5}]}, r"unbalance\[0\]\.node: node 31 is not on a spinning"),
    ({"record_nodes": [5, 99]}, r"record_nodes\[1\]: no node 99"),
]


@pytest.mark.parametrize("over, key", REFERENCE_CASES, ids=[k for _, k in REFERENCE_CASES])
def test_case_naming_what_the_engine_lacks(over, key):
    case = case_from_dict(dict(copy.deepcopy(BASE_CASE), **over), "bad_case.yaml")
    with pytest.raises(CaseError) as err:
        build_system(case, 10800.0)
    assert re.search(rf"bad_case\.yaml: {key}", str(err.value)), str(err.value)


def test_a_node_the_engine_lacks_is_refused_with_the_nodes_it_has():
    """The example rig's nodes are 1-7, 11-13, 21 and 22: a record node 41 is refused with those,
    not with 'nodes 1-22' (which would offer 8-10 and 14-20, which it lacks)."""
    root = Path(__file__).resolve().parents[1] / "examples" / "rub_rig"
    case = case_from_dict(dict(engine=str(root / "engine.yaml"), record_nodes=[4, 41]), "rig_case.yaml")
    with pytest.raises(CaseError, match=r"rig_case\.yaml: record_nodes\[1\]: no node 41; allowed: nodes 1-7, 11-13, 21, 22"):
        build_system(case, 6000.0)


@pytest.mark.parametrize("rpm", [0.0, -100.0, math.nan, math.inf, 1e9])
def test_speed_out_of_range(rpm):
    case = case_from_dict(copy.deepcopy(BASE_CASE), "bad_case.yaml")
    with pytest.raises(CaseError, match=r"bad_case\.yaml: speed: .*allowed: 0 < speed <= "):
        build_system(case, rpm)


def test_time_step_that_would_hang_is_refused():
    case = case_from_dict(dict(copy.deepcopy(BASE_CASE), integration={"max_time_step": 1e-12}), "bad_case.yaml")
    with pytest.raises(CaseError, match=r"bad_case\.yaml: integration\.max_time_step: .*allowed: at most"):
        build_system(case, 10800.0)


UNREADABLE = [
    ("engine", "name: a\nname: b\n", "duplicate key 'name'"),
    ("engine", "name: [unclosed\n", "not valid YAML"),
    ("engine", "\x00\x01binary", "not valid YAML"),
    ("engine", "- a list\n", "<top level>"),
    ("case", "engine: e.yaml\nengine: f.yaml\n", "duplicate key 'engine'"),
    ("case", "engine: [e.yaml\n", "not valid YAML"),
    ("case", "\x7fELF\x02\x01", "not valid YAML"),
    ("case", "- engine\n", "<top level>"),
]


def test_an_alias_bomb_is_refused_at_once(tmp_path):
    """Nine levels of ten nested aliases ("billion laughs", 1 KB): refused before anything is
    built, within a second; a plain alias (as yaml.safe_dump writes for a repeated value) is fine."""
    import time

    from rotorstudy.engine import load_engine
    from rotorstudy.engine.model import EngineError

    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 10)]
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\nname: *a9\n")
    t0 = time.perf_counter()
    with pytest.raises(EngineError, match=r"expands to [0-9.]+e\+10 values through its aliases"):
        load_engine(path)
    assert time.perf_counter() - t0 < 1.0
    from rotorstudy.yamlio import load_yaml

    assert load_yaml("a: &x [1, 2]\nb: *x\n") == {"a": [1, 2], "b": [1, 2]}


def test_a_long_value_is_cut_in_messages():
    from rotorstudy.yamlio import schema_problems

    lines = schema_problems({"name": "x" * 100000}, {"type": "object", "properties": {"name": {"type": "integer"}}})
    assert len(lines) == 1 and len(lines[0]) < 1000 and "characters" in lines[0]


@pytest.mark.parametrize("kind, text, key", UNREADABLE)
def test_unreadable_engine_or_case_file(tmp_path, kind, text, key):
    path = tmp_path / f"{kind}.yaml"
    path.write_bytes(text.encode())
    load, error = (load_engine, EngineError) if kind == "engine" else (load_case, CaseError)
    with pytest.raises(error) as err:
        load(path)
    assert str(path) in str(err.value) and key in str(err.value)


# ---------------------------------------------------------------- study config

def _edit(path, value):
    def f(c):
        node = c
        for p in path[:-1]:
            node = node[p]
        node[path[-1]] = value
    return f


def _drop_study_key(study, key):
    return lambda c: c["studies"][study].pop(key)


CONFIG_CASES = [
    (_edit(("studies", "norub_g1_c1um", "case", "bearing_clearance"), 5),
     r"studies\.norub_g1_c1um\.case\.bearing_clearance: 5 m is not a rolling bearing's radial clearance .*"
     r"allowed: 1e-08 to 0\.001 m; did you mean 5e-06 m \(5 um\)\?"),
    (_edit(("defaults", "unbalance"), [{"node": 5, "value": 10.0}]),
     r"defaults\.unbalance\[0\]\.value: 10 kg m is not an unbalance .*did you mean 1e-05 kg m \(10 g mm\)"),
    (_edit(("maps", "rub_stiffness_map", "parameter", "values"), [1e8, 1e15]),
     r"maps\.rub_stiffness_map\.parameter\.values\[1\]: 1e\+15 N/m is not a blade-casing contact stiffness"),
    (_edit(("conclusions", "roles", "linrub_high"), "linrub_kc_hihg"),
     r"conclusions\.roles\.linrub_high: 'linrub_kc_hihg' is not a study of this config; allowed: norub_g1_c1um"),
    (_edit(("conclusions", "roles", "linrub_fast"), "linrub_kc_high"), r"conclusions\.roles: .*linrub_fast"),
    (_edit(("conclusions", "claims"), "config/no_such_claims.yaml"), r"conclusions\.claims: 'config/no_such_claims\.yaml' is not a file"),
    (_edit(("ensemble", "sweep", "rpm_step"), 1700.0),
     r"ensemble\.sweep\.rpm_step: 1700\.0 does not divide study '.*'s speed range \(6300-42300 rpm\); allowed: a divisor of 36000"),
    (_edit(("ensemble", "members"), "config/no_such_ensemble.yaml"), r"ensemble\.members: 'config/no_such_ensemble\.yaml' is not a file"),
    (_edit(("defaults", "speeed_ratio"), 1.5), r"defaults: .*speeed_ratio"),
    (_edit(("defaults", "integration", "steps_per_revolution"), 0), r"defaults\.integration\.steps_per_revolution"),
    (_edit(("defaults", "integration", "record_revolutions"), 1e12), r"defaults\.integration\.record_revolutions"),
    (_edit(("defaults", "integration", "rho_inf"), math.nan), r"defaults\.integration\.rho_inf: value nan"),
    (_edit(("studies", "norub_g1_c1um", "case", "bearing_clearance"), -1.0),
     r"studies\.norub_g1_c1um\.case\.bearing_clearance"),
    (_edit(("studies", "linrub_kc_high", "case", "rub", "kc"), 1e9), r"studies\.linrub_kc_high\.case\.rub: .*kc"),
    (_edit(("studies", "norub_g1_c1um", "case", "supports"), {"sfds": ["sfd9"]}),
     r"studies\.norub_g1_c1um .*supports\.sfds\[0\]: unknown SFD 'sfd9'"),
    (_edit(("studies", "norub_g1_c1um", "case", "unbalance"), [{"node": 99, "value": 1e-5}]),
     r"studies\.norub_g1_c1um .*unbalance\[0\]\.node: no node 99"),
    (_edit(("studies", "norub_g1_c1um", "figures", "fig10a", "node"), 99), r"studies\.norub_g1_c1um\.figures\.fig10a\.node"),
    (_edit(("studies", "norub_g1_c1um", "figures", "fig10a", "spool"), "rotor3"),
     r"studies\.norub_g1_c1um\.figures\.fig10a\.spool"),
    (_edit(("studies", "norub_g1_c1um", "group"), "group9"), r"studies\.norub_g1_c1um\.group: unknown support group"),
    (_edit(("studies", "norub_g1_c1um", "colour"), "red"), r"studies\.norub_g1_c1um: .*colour"),
    (lambda c: c["studies"].__setitem__("no/rub", c["studies"]["norub_g1_c1um"]), r"studies: 'no/rub' does not match"),
    (_edit(("defaults", "record_nodes"), []), r"defaults\.record_nodes: \[\] should be non-empty"),
    (_edit(("support_groups", "group1", "cage9"), 1e7), r"unknown spring"),
    (_edit(("support_groups", "group1", "cage1"), math.inf), r"support_groups\.group1\.cage1: value inf"),
    (_edit(("sweep", "rpm_step"), 0.01), r"sweep\.rpm_step: .*allowed: at most"),
    (_edit(("sweep", "rpm_step"), -150.0), r"sweep\.rpm_step"),
    (_edit(("sweep", "rpm_stop"), 1000.0), r"sweep\.rpm_stop: .*below rpm_start"),
    (_edit(("sweep", "rpm_stop"), 42310.0), r"sweep\.rpm_stop: .*not on the grid"),
    (_edit(("sweep", "chunk_size"), 0), r"sweep\.chunk_size"),
    (_edit(("sweep", "rpm_start"), math.nan), r"sweep\.rpm_start: value nan"),
    (_edit(("sweep", "classification", "rel_tol"), 2.0), r"sweep\.classification\.rel_tol"),
    (_edit(("studies", "norub_g1_c1um", "sweep"), {"rpm_stop": 10.0}), r"studies\.norub_g1_c1um\.sweep\.rpm_stop"),
    (_edit(("vc", "rpm"), -1.0), r"vc\.rpm"),
    (_edit(("vc", "figures", "fig08", "nodes"), [99]), r"vc\.figures\.fig08\.nodes\[0\]"),
    (_edit(("sfd", "targets", "rotor1", "node"), 99), r"sfd\.targets\.rotor1\.node"),
    (_edit(("sfd", "targets", "rotor1", "spool"), "rotor9"), r"sfd\.targets\.rotor1\.spool"),
    (_edit(("maps", "rub_stiffness_map", "node"), 99), r"maps\.rub_stiffness_map\.node"),
    (_edit(("maps", "rub_stiffness_map", "parameter", "values"), [1e8, math.nan]),
     r"maps\.rub_stiffness_map\.parameter\.values\[1\]: value nan"),
    (_edit(("maps", "rub_stiffness_map", "parameter", "key"), "rub.kc"),
     r"maps\.rub_stiffness_map\.variants\.[a-z]+ \(parameter value 0\): .*kc"),
    (_drop_study_key("norub_g1_c1um", "figures"), r"studies\.norub_g1_c1um: 'figures' is a required property"),
    (lambda c: c["studies"]["norub_g1_c10um"].__setitem__("figures", {"fig10a": {"node": 5, "spool": "rotor1"}}),
     r"figure fig10a|fig10a: drawn by two studies"),
    (lambda c: c.pop("engine"), r"'engine' is a required property"),
    (_edit(("orbits", "studies", "norub_g9"), {}), r"orbits\.studies\.norub_g9: unknown study 'norub_g9'"),
    (_edit(("orbits", "rpm_step"), 200.0), r"orbits\.rpm_step: 200.0 is not a whole multiple"),
    (_edit(("orbits", "studies", "norub_g1_c1um", "rpm_step"), 200.0),
     r"orbits\.studies\.norub_g1_c1um\.rpm_step: 200.0 is not a whole multiple"),
    (_edit(("orbits", "studies", "norub_g1_c1um", "steps_per_revolution"), 3),
     r"orbits\.studies\.norub_g1_c1um\.steps_per_revolution: value 3 is out of range; allowed: >= 16"),
    (_edit(("orbits", "studies", "norub_g1_c1um", "step"), 3), r"orbits\.studies\.norub_g1_c1um: .*'step'"),
    (_edit(("orbits", "studies", "norub_g1_c1um", "extra_rpm"), [14400.0, 14410.0]),
     r"orbits\.studies\.norub_g1_c1um\.extra_rpm\[1\]: 14410.0 is not a speed of the study's sweep"),
]


@pytest.mark.parametrize("mutate, key", CONFIG_CASES, ids=[k for _, k in CONFIG_CASES])
def test_bad_study_config_names_its_key(mutate, key):
    config = copy.deepcopy(CONFIG_DOC)
    mutate(config)
    with pytest.raises(ConfigError) as err:
        validate_config(config, SCHEMA, "my_study.yaml", root=ROOT)
    assert re.search(rf"my_study\.yaml: .*{key}", str(err.value)), str(err.value)


def test_duplicate_key_in_the_study_config_file(tmp_path):
    text = CONFIG.read_text().replace("  rpm_step: 150.0\n", "  rpm_step: 150.0\n  rpm_step: 300.0\n", 1)
    assert text != CONFIG.read_text()
    path = tmp_path / "dup.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"(?s)dup\.yaml: not valid YAML: .*duplicate key 'rpm_step'"):
        validate_config(yaml.safe_load(text), SCHEMA, str(path), root=ROOT)


def test_the_paper_config_is_valid():
    validate_config(copy.deepcopy(CONFIG_DOC), SCHEMA, str(CONFIG), root=ROOT)


# ---------------------------------------------------------------- command line

def _case_file(tmp_path, **over):
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(dict(copy.deepcopy(BASE_CASE), **over)))
    return path


@pytest.mark.parametrize("argv, key", [
    (lambda t, c: ["run", str(c), "--speed", "1e9", "-o", str(t / "o.nc")], "speed"),
    (lambda t, c: ["run", str(c), "--speed", "nan", "-o", str(t / "o.nc")], "speed"),
    (lambda t, c: ["run", str(c), "--speed", "10800", "-o", str(t)], "is a folder"),
    (lambda t, c: ["run", str(c), "--speed", "10800", "-o", str(c)], "allowed: a file name ending in .nc"),
    (lambda t, c: ["run", str(c), "--speed", "10800", "-o", str(t / "o.txt")], "ending in .nc"),
    (lambda t, c: ["run", str(t / "missing.yaml"), "--speed", "10800", "-o", str(t / "o.nc")], "cannot read case file"),
    (lambda t, c: ["run", str(ROOT / "README.md"), "--speed", "10800", "-o", str(t / "o.nc")], "not valid YAML"),
    (lambda t, c: ["modal", str(t / "missing.yaml")], "cannot read engine file"),
    (lambda t, c: ["table3", str(ENGINE), "-o", str(t)], "is a folder"),
    (lambda t, c: ["campbell", str(ENGINE), "-o", str(ENGINE)], "is the input file"),
])
def test_command_line_errors_are_messages(tmp_path, capsys, argv, key):
    from rotorstudy.cli import main

    case = _case_file(tmp_path)
    assert main(argv(tmp_path, case)) == 2
    err = capsys.readouterr().err
    assert err.startswith("rotorstudy: error: ") and key in err, err
    assert not (tmp_path / "o.nc").exists()


def test_a_tab_in_an_engine_or_case_file_is_named_with_its_line(tmp_path, capsys):
    """A tab where YAML wants spaces: the message names the file, the line and the column, and
    says that YAML indents with spaces only (PyYAML's own words name neither)."""
    from rotorstudy.cli import main

    engine = tmp_path / "engine.yaml"
    lines = ENGINE.read_text().split("\n")
    at = next(i for i, line in enumerate(lines) if line.startswith("spools:"))
    lines.insert(at + 1, "\t# indented with a tab")
    engine.write_text("\n".join(lines))
    assert main(["modal", str(engine)]) == 2
    err = capsys.readouterr().err
    assert f"{engine}: not valid YAML: line {at + 2}, column 1: " in err and "a tab: YAML indents with spaces only" in err
    case = tmp_path / "case.yaml"
    case.write_text("engine: engine.yaml\nunbalance: [{node: 5, value: 1.0e-5}\nrecord_nodes: [5]\n")
    assert main(["run", str(case), "--speed", "10800", "-o", str(tmp_path / "o.nc")]) == 2
    err = capsys.readouterr().err
    assert f"{case}: not valid YAML: line 3, column " in err and "(a tab" not in err


def test_output_over_the_case_file_leaves_it_intact(tmp_path):
    from rotorstudy.cli import main

    case = _case_file(tmp_path)
    nc_case = tmp_path / "case.nc"
    nc_case.write_bytes(case.read_bytes())
    before = nc_case.read_bytes()
    assert main(["run", str(nc_case), "--speed", "10800", "-o", str(nc_case)]) == 2
    assert nc_case.read_bytes() == before


def test_a_newton_iteration_cut_short_names_its_key():
    """`newton_max: 1` is allowed but too few for the bearing contacts: the divergence message
    names the case, the speed and the key with its allowed range."""
    from rotorstudy.solver import SimulationError, build_system, case_from_dict, run_operating_point

    case = case_from_dict(dict(engine=str(ENGINE), speed_ratio=1.5, bearing_clearance=1e-6,
                               supports=dict(variant="nonlinear"), unbalance=[dict(node=5, value=1e-5)],
                               record_nodes=[5], integration=dict(newton_max=1, max_transient_revolutions=20)))
    with pytest.raises(SimulationError, match=r"12000\.0 rpm.*integration\.newton_max = 1 .*allowed: newton_max 1-1000"):
        run_operating_point(build_system(case, 12000.0))


def test_every_cli_argument_has_help_text():
    """`rotorstudy <command> --help` explains every argument (positional ones too)."""
    import argparse

    from rotorstudy.cli import build_parser

    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subs.choices.items():
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"rotorstudy {name}: {action.dest} has no help"


def test_a_meant_implausible_value_is_let_through_by_naming_its_key():
    """allow_implausible: the rare real case outside a physical range passes when its key is listed
    (and only that key)."""
    config = copy.deepcopy(CONFIG_DOC)
    config["studies"]["norub_g1_c1um"]["case"]["bearing_clearance"] = 2e-3
    config["studies"]["norub_g1_c10um"]["case"]["bearing_clearance"] = 2e-3
    config["allow_implausible"] = ["studies.norub_g1_c1um.case.bearing_clearance"]
    with pytest.raises(ConfigError) as err:
        validate_config(config, ROOT / "workflow" / "schemas" / "config.schema.yaml", root=ROOT)
    assert "studies.norub_g1_c10um.case.bearing_clearance" in str(err.value)
    assert "studies.norub_g1_c1um." not in str(err.value)

"""The paper's engine as data: topology, Table 3, input errors, another engine."""
import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorstudy.engine import EngineError, assemble, load_engine, modal_analysis
from rotorstudy.engine.model import build_engine
from rotorstudy.linear import PAPER_TABLE3, table3_rows
from rotorstudy.yamlio import load_yaml

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]


def test_paper_topology(paper_engine):
    e = paper_engine
    assert sum(len(c.elements) for c in e.components) == 30
    assert len(e.beam_nodes) + len(e.point_masses) == 41
    a = assemble(e)
    assert a.dofs.n == 152
    assert [c.nodes for c in e.components][:2] == [list(range(1, 9)), list(range(9, 17))]
    assert {b.name: b.spool for b in e.bearings} == {
        "bearing1": "rotor2", "bearing2": "rotor2", "bearing3": "rotor1",
        "bearing4": "rotor1", "bearing5": "rotor2", "bearing6": "rotor2"}
    assert [f.name for f in e.sfds] == ["sfd2", "sfd3", "sfd4", "sfd6"]
    # Table 4: B_n = N_b R_i / (R_o + R_i)
    assert [round(b.vc_order, 3) for b in e.bearings] == [6.75, 6.75, 7.2, 7.2, 6.75, 6.75]


def test_assembled_matrices(paper_engine):
    a = assemble(paper_engine, bearings_linear=True)
    for m in (a.M, a.K, a.C):
        assert np.allclose(m, m.T, atol=1e-12 * np.abs(m).max())
    assert np.linalg.eigvalsh(a.M).min() > 0
    assert np.linalg.eigvalsh(a.K).min() > -1e-6 * np.abs(a.K).max()
    for G in a.G.values():
        assert np.allclose(G, -G.T)
    # gravity: the vertical loads add up to total mass times g, and there is no horizontal load
    y = np.array([d == "y" for _, d in a.dofs.keys])
    x = np.array([d == "x" for _, d in a.dofs.keys])
    assert -a.f_gravity[y].sum() == pytest.approx(9.81 * _total_mass(a), rel=1e-12)
    assert np.all(a.f_gravity[x] == 0)
    assert 80 < _total_mass(a) < 120


def _total_mass(a):
    ones = np.array([1.0 if d == "y" else 0.0 for _, d in a.dofs.keys])
    return ones @ a.M @ ones


def test_table3_within_one_percent(engine_path):
    rows = table3_rows(engine_path)
    assert [r["mode"] for r in rows] == [1, 2, 3]
    for r, (_, paper, _) in zip(rows, PAPER_TABLE3):
        assert abs(r["rotorstudy_hz"] / paper - 1) < 0.01


def test_modal_cli_json(engine_path):
    """--json: per mode ROSS's quantities (natural and damped frequency, damping ratio, log
    decrement, whirl) with their units, and what the model holds (the SFDs linearised)."""
    out = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "modal", str(engine_path), "--speed", "0", "--json"],
                         capture_output=True, text=True, check=True).stdout
    doc = json.loads(out)
    freqs = [m["natural_hz"] for m in doc["modes"]]
    assert freqs == sorted(freqs) and doc["units"]["natural_hz"] == "Hz"
    assert "sfd2, sfd3, sfd4, sfd6" in doc["model"] and "centred" in doc["model"]
    for f, (_, paper, _) in zip(freqs, PAPER_TABLE3):
        assert abs(f / paper - 1) < 0.01
    for m in doc["modes"]:
        z = m["damping_ratio"]
        assert 0 < m["damped_hz"] < m["natural_hz"] and m["damped_hz"] == pytest.approx(m["natural_hz"] * np.sqrt(1 - z * z))
        assert m["log_dec"] == pytest.approx(2 * np.pi * z / np.sqrt(1 - z * z))


@pytest.mark.parametrize("speed", ["0", "10000"])
def test_modal_cli_table_and_json_list_the_same_modes(engine_path, speed):
    """`-n 3` gives three modes in the table and in --json, the same frequencies (at standstill
    an x/y pair is one mode; at speed its backward and forward branches are two)."""
    def run(*extra):
        return subprocess.run([sys.executable, "-m", "rotorstudy.cli", "modal", str(engine_path), "--speed", speed,
                               "-n", "3", *extra], capture_output=True, text=True, check=True).stdout

    rows = [line.split() for line in run().splitlines() if line.strip() and line.split()[0].isdigit()]
    modes = json.loads(run("--json"))["modes"]
    assert [int(r[0]) for r in rows] == [1, 2, 3] and len(modes) == 3
    for r, m in zip(rows, modes):
        np.testing.assert_allclose([float(v) for v in r[1:5]],
                                   [m["natural_hz"], m["damped_hz"], m["damping_ratio"], m["log_dec"]], atol=5e-4)
        assert r[5] == m["whirl"]


def _with_viscosity(paper_engine, factor):
    e = copy.deepcopy(paper_engine)
    for f in e.sfds:
        f.mu *= factor
    return assemble(e, bearings_linear=True)


def test_the_squeeze_film_dampers_are_in_the_modal_analysis(paper_engine):
    """The SFDs linearised about the centred ring (pi film, short bearing): no stiffness and
    ``c = (pi / 2) mu R L^3 / C^3`` between ring and housing in x and y. At standstill (no
    gyroscopic terms, symmetric matrices) each mode's decay rate is exactly
    ``phi^H (C + C_sfd) phi / (2 phi^H M phi)``: the film's damping is in the eigenproblem. Ten
    times the viscosity raises the damping ratio of a mode whose rings move (it left zeta at
    0.00417 when the films were left out of the model); --no-sfd leaves it independent of it."""
    from rotorstudy.engine.modal import sfd_matrices

    a = _with_viscosity(paper_engine, 1.0)
    K_sfd, C_sfd = sfd_matrices(a)
    assert not K_sfd.any()
    for f in paper_engine.sfds:
        c = 0.5 * np.pi * f.mu * f.radius * f.length ** 3 / f.clearance ** 3
        (rx, ry), (hx, hy) = a.translation_pair(f.ring), a.translation_pair(f.housing)
        assert C_sfd[rx, rx] == pytest.approx(c) and C_sfd[ry, ry] == pytest.approx(c)
        assert C_sfd[rx, hx] == pytest.approx(-c) and C_sfd[hy, hy] >= c and C_sfd[rx, ry] == 0
    m = modal_analysis(a, {}, sfds=True, n_modes=12)
    D = a.C + C_sfd
    for j in range(12):
        phi = m.shapes[:, j]
        sigma = m.damping_ratio[j] * m.frequency_hz[j] * 2 * np.pi
        assert sigma == pytest.approx(np.real(phi.conj() @ D @ phi) / (2 * np.real(phi.conj() @ a.M @ phi)), rel=1e-9)
    share = [np.real(m.shapes[:, j].conj() @ C_sfd @ m.shapes[:, j]) / np.real(m.shapes[:, j].conj() @ D @ m.shapes[:, j])
             for j in range(12)]
    assert max(share) > 0.1
    j = int(np.argmax(share))
    zeta = [modal_analysis(_with_viscosity(paper_engine, k), {}, sfds=True).damping_ratio[j] for k in (1.0, 10.0)]
    assert zeta[1] > zeta[0] * 1.5
    no_sfd = [modal_analysis(_with_viscosity(paper_engine, k), {}, sfds=False).damping_ratio[j] for k in (1.0, 10.0)]
    assert no_sfd[0] == no_sfd[1] and zeta[0] > no_sfd[0]


def test_critical_speeds_are_crossings_of_the_modes_the_spool_drives():
    """The example rig's Campbell diagram: its backward modes (an axisymmetric rotor: a forward
    unbalance cannot reach them) and its casing mode (the linear model decouples it from the
    shaft) are crossed by the 1x line but are not critical speeds; every critical speed is a
    forward mode with shaft motion. The default top speed comes from the engine: the 1x line
    ends above every drawn mode's standstill frequency."""
    from rotorstudy.engine.modal import campbell, default_max_rpm
    from rotorstudy.linear import linear_assembly

    a = linear_assembly(ROOT / "examples" / "rub_rig" / "engine.yaml")
    top = default_max_rpm(a, 8)
    cd = campbell(a, np.linspace(0.0, top, 41), n_modes=8)
    assert cd.critical and cd.undriven
    assert all(c["whirl"] == "forward" and c["participation"] > 1e-2 for c in cd.critical)
    assert all(c["participation"] < 1e-8 for c in cd.undriven)
    assert any(c["whirl"] == "forward" for c in cd.undriven)  # the casing mode
    assert np.all(cd.frequency_hz[0] < top / 60.0 / 1.2)


def test_campbell_cli_writes_where_the_user_is(tmp_path):
    """`rotorstudy campbell ENGINE` without -o writes <engine stem>_campbell.png in the current
    folder (not the project's results/), its speed range from the engine."""
    proc = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "campbell",
                           str(ROOT / "examples" / "rub_rig" / "engine.yaml"), "--points", "11"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "engine_campbell.png").is_file() and "critical speeds" in proc.stdout
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("ratio", ["0", "-1.5", "inf"])
def test_modal_cli_refuses_a_speed_ratio_that_is_not_positive(engine_path, ratio):
    proc = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "modal", str(engine_path), "--ratio", ratio],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "allowed: a finite number > 0" in proc.stderr and "Traceback" not in proc.stderr


def test_speed_splits_modes_into_backward_and_forward(paper_engine):
    from rotorstudy.engine import spool_speeds

    a = assemble(paper_engine, bearings_linear=True)
    m = modal_analysis(a, spool_speeds(paper_engine, 30000.0))
    pair = m.frequency_hz[:2]
    assert pair[1] > pair[0]
    assert m.whirl[:2] == ["backward", "forward"]


def test_another_engine_without_code_change():
    e = load_engine(DATA / "single_rotor.yaml")
    a = assemble(e, bearings_linear=True)
    assert a.dofs.n == 5 * 4 + 2 * 2
    f = modal_analysis(a, {}).distinct()
    assert 10 < f[0] < 1000


def _doc(engine_path):
    return load_yaml(Path(engine_path).read_bytes())


@pytest.mark.parametrize(
    "mutate, key, allowed",
    [
        (lambda d: d["components"][0]["elements"][2].__setitem__("length", -0.01),
         "components[0].elements[2].length", "allowed: > 0"),
        (lambda d: d["components"][1]["elements"][0].__setitem__("id", 0.2),
         "components[1].elements[0].id", "allowed: 0 <= id < od"),
        (lambda d: d["springs"][0].__setitem__("nodes", [36, 99]), "springs[0].nodes", "unknown node 99"),
        (lambda d: d["bearings"][2].__setitem__("rotor", 77), "bearings[2].rotor", "unknown node 77"),
        (lambda d: d["components"][4]["nodes"].__setitem__(0, 3), "components[4].nodes[0]", "already defined"),
        (lambda d: d["components"][0]["elements"][0].__setitem__("colour", "red"),
         "components[0].elements[0]", "allowed keys"),
    ],
)
def test_bad_engine_input_names_file_key_and_rule(engine_path, mutate, key, allowed):
    doc = copy.deepcopy(_doc(engine_path))
    mutate(doc)
    with pytest.raises(EngineError) as exc:
        build_engine(doc, "bad_engine.yaml")
    msg = str(exc.value)
    assert msg.startswith("bad_engine.yaml: ")
    assert key in msg and allowed in msg


def test_component_connected_to_nothing(engine_path):
    doc = copy.deepcopy(_doc(engine_path))
    doc["springs"] = [s for s in doc["springs"] if not s["name"].startswith("strut_rear")]
    doc["bearings"] = [b for b in doc["bearings"] if b["name"] not in ("bearing4", "bearing5", "bearing6")]
    doc["sfds"] = [f for f in doc["sfds"] if f["name"] not in ("sfd4", "sfd6")]
    doc["springs"] = [s for s in doc["springs"] if s["name"] not in ("cage4", "cage5", "cage6")]
    doc["point_masses"] = [p for p in doc["point_masses"] if p["name"] not in ("ring4", "ring5", "ring6")]
    del doc["calibration"]
    with pytest.raises(EngineError, match="component back_housing: connected to nothing"):
        build_engine(doc, "lonely.yaml")


def test_missing_source_is_an_error(engine_path):
    doc = copy.deepcopy(_doc(engine_path))
    del doc["disks"][0]["source"]
    with pytest.raises(EngineError, match=r"disks\[0\]: .source. is a required property"):
        build_engine(doc, "nosource.yaml")


def test_calibration_is_reproducible(engine_path):
    """Rerunning the documented calibration from the file lands on the file's factors, meets
    Table 3 within 1 % and keeps the first critical speeds at the compromise the README reports
    (no buildable engine found meets them within 3 %), with every shaft fitting."""
    from rotorstudy.calibration import calibrate

    res = calibrate(engine_path)
    stored = {k: v["value"] for k, v in _doc(engine_path)["calibration"]["factors"].items()}
    for k, v in res.factors.items():
        assert v == pytest.approx(stored[k], rel=2e-3)
    errors = res.errors_percent
    assert np.all(np.abs(errors[:3]) < 1.0)
    # README "Validation": node 5 about +9 %, node 14 about -23 % (its first peak is the engine's
    # first mode passing rotor2's 1x); these bounds catch a reconstruction that drifts further
    assert abs(errors[3]) < 10.0 and abs(errors[4]) < 25.0
    assert min(m.margin for m in res.margins) >= 0.0


def test_paper_engine_can_be_built(paper_engine):
    """Every shaft element at a bearing fits its bore (2 r_inner, Table 4), the coaxial shafts
    clear each other by at least 1 mm, walls are at least 1.5 mm; rotor masses are those of a
    small turboshaft: the disks of Table 1 plus a lighter shaft."""
    from rotorstudy.engine.model import physical_margins

    e = paper_engine
    margins = physical_margins(e.components, e.bearings, {c.name: i for i, c in enumerate(e.components)})
    assert len(margins) > 40 and min(m.margin for m in margins) >= 0.0
    for c in e.components[:2]:
        shaft = sum(el.rho * np.pi / 4 * (el.od**2 - el.id_**2) * el.length for el in c.elements)
        disks = sum(d.mass for d in e.disks if d.node in c.nodes)
        assert 1.0 < shaft < disks, (c.name, shaft, disks)


@pytest.mark.parametrize("mutate, key, words", [
    (lambda d: d["components"][0]["elements"][0].update(od=0.060, id=0.050),
     r"components\[0\]\.elements\[0\]\.od", "bore of bearing3"),
    (lambda d: d["components"][1]["elements"][1].update(od=0.040, id=0.020),
     r"components\[0\]\.elements\[0\]\.id", "must clear rotor2"),
    (lambda d: d["components"][1]["elements"][2].update(od=0.030, id=0.028),
     r"components\[1\]\.elements\[2\]\.id", "must be at least 1.5 mm"),
])
def test_an_engine_that_cannot_be_built_is_refused(engine_path, mutate, key, words):
    doc = copy.deepcopy(_doc(engine_path))
    mutate(doc)
    with pytest.raises(EngineError, match=key) as err:
        build_engine(doc, "unbuildable.yaml")
    assert words in str(err.value) and "unbuildable.yaml" in str(err.value)


def test_linearised_critical_speed_matches_a_nonlinear_run_up(engine_path):
    """The calibration's cheap estimate of node 5's first critical speed (links linearised at the
    static equilibrium) against the peak of a nonlinear run-up of the same configuration: within
    5 % (measured +4.4 %: at the resonance the rolling contacts carry more than the static load,
    and stiffen)."""
    from rotorstudy.calibration import critical_speeds, critical_targets
    from rotorstudy.analysis.resonance import resonance_peak
    from rotorstudy.study.sweep import sweep_chunk

    doc = _doc(engine_path)
    targets, case_keys, rpm_range = critical_targets(doc["calibration"])
    engine = build_engine(doc, str(engine_path))
    estimate = critical_speeds(engine, targets[:1], case_keys, rpm_range, str(engine_path))[0]
    rpms = estimate + np.arange(-900.0, 901.0, 150.0)
    ds = sweep_chunk(dict(case_keys, engine=str(engine_path), record_nodes=[5]), rpms, 1200.0, "run-up")
    peak = resonance_peak(rpms, ds["peak_to_peak"].sel(node=5, direction="y").values)
    assert peak == pytest.approx(estimate, rel=0.05)


def test_the_engine_drawing_seats_every_bearing_and_states_the_model_masses(paper_engine):
    """engine_geometry.png: each bearing's inner ring reaches down to its journal (it was drawn
    from the raceway, clear of the shaft), and the title's shaft and disk masses are those of the
    model's mass matrices, which docs/model.md quotes."""
    import re

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.patches import Rectangle

    from rotorstudy.plots import _outer_radius, engine_geometry_figure

    e = paper_engine
    fig = engine_geometry_figure(e)
    ax = fig.axes[0]
    for b in e.bearings:
        z = e.node_z[b.rotor] * 1e3
        mine = [p for p in ax.patches if isinstance(p, Rectangle) and abs(p.get_x() + p.get_width() / 2 - z) < 1e-6
                and p.get_zorder() == 3 and p.get_y() >= 0]
        assert min(p.get_y() for p in mine) == pytest.approx(_outer_radius(e, b.rotor) * 1e3), b.name
        assert max(p.get_y() + p.get_height() for p in mine) == pytest.approx(b.r_outer * 1e3), b.name
    a = assemble(e)
    readme = (Path(__file__).resolve().parents[1] / "docs" / "model.md").read_text()
    quoted = [float(x) for x in re.findall(r"\((\d+\.\d) kg of shaft\s+for (\d+\.\d) kg of disks\)", readme)[0]]
    quoted += [float(x) for x in re.findall(r"\((\d+\.\d) kg for (\d+\.\d) kg\s+of disks\)", readme)[0]]
    model = []
    for c in e.components[:2]:
        idx = [a.dofs.index(n, "x") for n in c.nodes]
        model += [float(a.M[np.ix_(idx, idx)].sum()) - sum(d.mass for d in e.disks if d.node in c.nodes),
                  sum(d.mass for d in e.disks if d.node in c.nodes)]
        assert f"{c.name}: shaft {model[-2]:.1f} kg + disks {model[-1]:.1f} kg" in ax.get_title()
    np.testing.assert_allclose(quoted, model, atol=0.05)

"""A link kind is one module of rotorstudy.forces.kinds (its engine entry and schema, row and
what the system needs), one kernel module and one branch of the compiled dispatch: a test adds
a fake kind to a copy of the package, touching exactly those three files, and checks it against
the assembled spring it duplicates."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"

#: the fake kind: an isotropic spring and damper between two nodes (or a node and ground)
PIN_KIND = '''"""A pin: an isotropic spring and damper between two nodes, ``f = -(k r + c rd)``."""
from dataclasses import dataclass

import numpy as np

from . import N_PARAMS

KIND = 4
NAME = "pin"
SECTION = "pins"
K, C = range(2)
ENTRY_SCHEMA = {
    "type": "object", "additionalProperties": False, "required": ["name", "nodes", "k", "c", "source"],
    "properties": {"name": {"type": "string"},
                   "nodes": {"type": "array", "minItems": 2, "maxItems": 2,
                             "items": {"anyOf": [{"$ref": "#/$defs/node"}, {"const": "ground"}]}},
                   "k": {"$ref": "#/$defs/nonnegative"}, "c": {"$ref": "#/$defs/nonnegative"},
                   "source": {"$ref": "#/$defs/source"}},
}


@dataclass
class PinLink:
    name: str
    node_a: int
    node_b: int
    k: float
    c: float


def parse(entry, key, reg):
    a, b = reg.two_ends(entry["nodes"], key)
    return PinLink(entry["name"], a, b, float(entry["k"]), float(entry["c"]))


def nodes(link):
    return link.node_a, link.node_b


def active(case, link):
    return True


def row(link, spool_index):
    out = np.zeros(N_PARAMS)
    out[K], out[C] = link.k, link.c
    return out


def bound(link, factor):
    return 1.0
'''

PIN_KERNEL = '''"""The pin's force (kind: :mod:`.kinds.pin`)."""
from numba import njit

from .kinds.pin import C, K, KIND  # noqa: F401


@njit(cache=True, _nrt=False)
def link_force(x, y, vx, vy, p):
    return -(p[K] * x + p[C] * vx), -(p[K] * y + p[C] * vy), p[K], p[C]
'''

PIN_BRANCH = '''        elif k == pin.KIND:
            fx, fy, kp, cp = pin.link_force(x, y, rd[2 * l], rd[2 * l + 1], p)
            m = kmat[l]
            m[0, 0] = kp
            m[1, 1] = kp
            d = dmat[l]
            d[0, 0] = cp
            d[1, 1] = cp
'''

CHECK = '''
import json, sys
import numpy as np
import yaml
from rotorstudy.solver import build_system, case_from_dict, static_equilibrium
from rotorstudy.solver.linearised import linearised_links, state_matrix

out = {}
for name, path in (("pin", sys.argv[1]), ("spring", sys.argv[2])):
    s = build_system(case_from_dict(dict(engine=path, unbalance=[dict(node=3, value=1e-5)], record_nodes=[3])), 6000.0)
    q = static_equilibrium(s)
    lam = np.linalg.eigvals(state_matrix(s, linearised_links(s, q)))
    lam = lam[np.argsort(-lam.real)][:12]
    idx = s.assembly.dofs.indices([(3, "y"), (1, "y"), (5, "y")])
    out[name] = dict(q=q[idx].tolist(), lam=sorted(abs(lam).tolist()), links=s.links.names,
                     kinds=[int(k) for k in s.links.kinds], orders=s.forcing_orders())
print(json.dumps(out))
'''


def test_a_new_link_kind_is_three_files_and_behaves_as_the_spring_it_duplicates(tmp_path):
    import yaml

    pkg = tmp_path / "src" / "rotorstudy"
    shutil.copytree(ROOT / "src" / "rotorstudy", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = {p.relative_to(pkg).as_posix(): p.read_bytes() for p in pkg.rglob("*") if p.is_file()}
    (pkg / "forces" / "kinds" / "pin.py").write_text(PIN_KIND)
    (pkg / "forces" / "pin.py").write_text(PIN_KERNEL)
    links = pkg / "forces" / "links.py"
    text = links.read_text()
    anchor = "        else:\n            if k == BEARING:"
    assert text.count(anchor) == 1
    text = text.replace(anchor, PIN_BRANCH + anchor).replace("from . import bearing, kinds,", "from . import bearing, kinds, pin,")
    links.write_text(text)
    after = {p.relative_to(pkg).as_posix(): p.read_bytes() for p in pkg.rglob("*") if p.is_file()}
    changed = sorted(f for f in after if before.get(f) != after[f])
    assert changed == ["forces/kinds/pin.py", "forces/links.py", "forces/pin.py"]

    doc = yaml.safe_load((DATA / "single_rotor.yaml").read_text())
    doc["gravity"] = dict(g=9.81, source="test")
    pinned = dict(doc, pins=[dict(name="pin3", nodes=[3, "ground"], k=5e6, c=200.0, source="test")])
    sprung = dict(doc, springs=doc["springs"] + [dict(name="s3", nodes=[3, "ground"], kx=5e6, ky=5e6, cx=200.0,
                                                      cy=200.0, source="test")])
    (tmp_path / "pinned.yaml").write_text(yaml.safe_dump(pinned))
    (tmp_path / "sprung.yaml").write_text(yaml.safe_dump(sprung))
    env = {"PYTHONPATH": str(tmp_path / "src"), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path),
           "XDG_CACHE_HOME": str(tmp_path / "cache"), "OPENBLAS_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-c", CHECK, str(tmp_path / "pinned.yaml"), str(tmp_path / "sprung.yaml")],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    pin, spring = out["pin"], out["spring"]
    assert "pin3" in pin["links"] and 4 in pin["kinds"] and "pin3" not in spring["links"]
    assert pin["orders"] == spring["orders"]
    # the same engine: the pin as a link or as an assembled spring (different code paths)
    assert np.allclose(pin["q"], spring["q"], rtol=1e-7, atol=1e-13)
    assert np.allclose(pin["lam"], spring["lam"], rtol=1e-7)
    assert abs(pin["q"][0]) > 1e-7  # gravity deflects the disk: the comparison is not of zeros


def test_only_the_dispatch_switches_on_kind_codes():
    """Outside forces/links.py (the compiled dispatch) and the kinds' own modules, no code
    compares link-kind codes, but the two physical specifics that belong to a kind's physics
    in the system: the bearings' varying-compliance orders (eq 30) and the rubs' gap measured
    from the static position."""
    import re

    src = ROOT / "src" / "rotorstudy"
    found = {}
    for path in src.rglob("*.py"):
        rel = path.relative_to(src).as_posix()
        if rel == "forces/links.py" or rel.startswith("forces/kinds/"):
            continue
        hits = re.findall(r"(?:==|!=)\s*(?:BEARING|SFD|RUB|LINEAR)\b|kinds\s*==", path.read_text())
        if hits:
            found[rel] = len(hits)
    assert found == {"solver/system.py": 3}, found

"""Read, validate and represent an engine description (YAML).

The file format is documented in ``config/README.md`` and its structure is
fixed by ``engine.schema.yaml`` beside this module. :func:`load_engine` checks
the schema first and then what a schema cannot express: node references,
duplicate nodes, inner diameters below outer ones, and that every component is
connected to something. Every error names the file, the key and what is
allowed, and nothing is computed from a file that fails.
"""
from __future__ import annotations

import copy
import hashlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from ..yamlio import load_yaml, validate_against_schema, yaml_error

from ..forces import kinds as _kinds
from .elements import BeamElement, Disk, PointMass, Spring


class EngineError(ValueError):
    """An engine description that cannot be used; the message names file and key."""


def _schema() -> dict:
    """engine.schema.yaml with a section per link kind, each kind's ``ENTRY_SCHEMA``."""
    schema = load_yaml(resources.files("rotorstudy.engine").joinpath("engine.schema.yaml").read_text())
    for k in _kinds.KINDS:
        schema["properties"][k.SECTION] = {"type": "array", "items": k.ENTRY_SCHEMA}
    return schema


@dataclass
class Component:
    name: str
    nodes: list
    spool: str | None
    z: np.ndarray
    elements: list
    rayleigh_alpha: float
    rayleigh_beta: float


@dataclass
class Engine:
    """A validated engine: elements, links and spools, all in SI units."""

    name: str
    path: str
    sha256: str
    spools: dict
    components: list
    disks: list
    point_masses: list
    point_mass_names: dict
    springs: list
    links: dict  # engine-file section of each link kind (rotorstudy.forces.kinds) -> its entries
    gravity: float
    gravity_direction: tuple
    node_z: dict
    node_component: dict
    document: dict = field(repr=False)

    @property
    def bearings(self) -> list:
        return self.links.get("bearings", [])

    @property
    def sfds(self) -> list:
        return self.links.get("sfds", [])

    @property
    def rubs(self) -> list:
        return self.links.get("rubs", [])

    @property
    def linear_bearings(self) -> list:
        return self.links.get("linear_bearings", [])

    @property
    def beam_nodes(self) -> list:
        return [n for c in self.components for n in c.nodes]

    def spring(self, name: str) -> Spring:
        for s in self.springs:
            if s.name == name:
                return s
        raise KeyError(f"{self.path}: no spring named {name!r}; springs: {[s.name for s in self.springs]}")

    def spool_of_node(self, node: int) -> str | None:
        comp = self.node_component.get(node)
        return None if comp is None else comp.spool


def load_engine(path, overrides: dict | None = None) -> Engine:
    """Read and validate an engine YAML file.

    Parameters
    ----------
    path : str or Path
        The engine file.
    overrides : dict, optional
        Values that replace those of the file before validation, keyed by
        section and entry name, e.g. ``{"springs": {"cage1": {"kx": 5e7}}}``
        or ``{"bearings": {"*": {"clearance": 1e-5}}}`` (``*``: every entry).

    Returns
    -------
    Engine
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise EngineError(f"{path}: cannot read engine file: {exc}") from exc
    try:
        doc = load_yaml(raw)
    except yaml.YAMLError as exc:
        raise EngineError(yaml_error(path, exc)) from exc
    if not isinstance(doc, dict):
        raise EngineError(f"{path}: <top level>: expected a mapping of engine sections")
    if overrides:
        doc = apply_overrides(doc, overrides, str(path))
    return build_engine(doc, str(path), hashlib.sha256(raw).hexdigest())


def apply_overrides(doc: dict, overrides: dict, filename: str) -> dict:
    """Return a copy of ``doc`` with named entries' values replaced."""
    doc = copy.deepcopy(doc)
    for section, entries in overrides.items():
        items = doc.get(section)
        if not isinstance(items, list):
            raise EngineError(f"{filename}: override of {section!r}: the engine has no such list section")
        names = [it.get("name") for it in items]
        for name, values in entries.items():
            targets = items if name == "*" else [it for it in items if it.get("name") == name]
            if not targets:
                raise EngineError(
                    f"{filename}: override {section}.{name}: no such entry; allowed: {', '.join(map(str, names))}"
                )
            for it in targets:
                for k, v in values.items():
                    if k not in it:
                        raise EngineError(
                            f"{filename}: override {section}.{name}.{k}: no such key; "
                            f"allowed: {', '.join(sorted(x for x in it if x != 'source'))}"
                        )
                    it[k] = v
                    src = it.get("source")
                    note = "overridden by the case"
                    if isinstance(src, dict):
                        src[k] = note
                    else:
                        it["source"] = {"*": str(src), k: note}
    return doc


def _check_sources(doc: dict, filename: str) -> None:
    """Every entry with numbers must say where they come from."""
    sections = ["disks", "point_masses", "springs", *(k.SECTION for k in _kinds.KINDS)]
    for sec in sections:
        for i, it in enumerate(doc.get(sec, []) or []):
            _check_entry_source(it, f"{sec}[{i}]", filename)
    for ci, comp in enumerate(doc["components"]):
        _check_entry_source(comp["material"], f"components[{ci}].material", filename)
        for ei, el in enumerate(comp["elements"]):
            _check_entry_source(el, f"components[{ci}].elements[{ei}]", filename)


def _check_entry_source(entry: dict, key: str, filename: str) -> None:
    src = entry.get("source")
    if src is None:
        raise EngineError(f"{filename}: {key}.source: missing; every value must carry its source")
    if isinstance(src, dict) and "*" not in src:
        numeric = [k for k, v in entry.items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        missing = [k for k in numeric if k not in src]
        if missing:
            raise EngineError(
                f"{filename}: {key}.source: no source for {', '.join(missing)}; "
                "give a string for all values, a '*' default, or one per key"
            )


def apply_calibration(doc: dict, filename: str) -> dict:
    """Multiply the listed values by the calibration factors of the file."""
    cal = doc.get("calibration")
    if not cal:
        return doc
    return apply_factors(doc, {k: f["value"] for k, f in cal["factors"].items()}, cal["factors"], filename,
                         "calibration.factors")


def apply_factors(doc: dict, values: dict, factors: dict, filename: str, where: str) -> dict:
    """A copy of ``doc`` with the values each factor names multiplied by ``values[name]``.

    A factor (``factors[name]``, the engine file's ``calibration.factors`` format) names
    ``keys`` of the ``elements`` (indices; default all) of ``components``, of ``springs`` and of
    ``point_masses`` (by name), and may give ``bounds`` for its value. ``where`` is the factors'
    place in their file, for the messages.
    """
    doc = copy.deepcopy(doc)
    comps = {c["name"]: c for c in doc["components"]}
    sections = {"springs": {s["name"]: s for s in doc.get("springs", []) or []},
                "point_masses": {p["name"]: p for p in doc.get("point_masses", []) or [] if "name" in p}}
    for fname, factor in factors.items():
        value = values[fname]
        lo, hi = factor.get("bounds", (0.0, float("inf")))
        if not lo <= value <= hi:
            raise EngineError(f"{filename}: {where}.{fname}.value: {value!r} is outside the factor's "
                              f"own bounds; allowed: {lo} <= value <= {hi}")
        for cname in factor.get("components", []):
            if cname not in comps:
                raise EngineError(
                    f"{filename}: {where}.{fname}.components: unknown component {cname!r}; "
                    f"allowed: {', '.join(comps)}"
                )
            elements = comps[cname]["elements"]
            chosen = factor.get("elements", range(len(elements)))
            for ei in chosen:
                if not 0 <= ei < len(elements):
                    raise EngineError(
                        f"{filename}: {where}.{fname}.elements: index {ei} is not an element of "
                        f"{cname}; allowed: 0..{len(elements) - 1}")
                el = elements[ei]
                for k in factor["keys"]:
                    if k in el:
                        el[k] = el[k] * value
        for section, entries in sections.items():
            for ename in factor.get(section, []):
                if ename not in entries:
                    raise EngineError(
                        f"{filename}: {where}.{fname}.{section}: unknown entry {ename!r}; "
                        f"allowed: {', '.join(entries)}"
                    )
                for k in factor["keys"]:
                    if k in entries[ename]:
                        entries[ename][k] = entries[ename][k] * value
    return doc


class _Registry:
    """What the sections of an engine file share while they are built: the file name for the
    messages, the spools, every node with its owner, position and component, and the names seen;
    with the checks that every section makes against them."""

    def __init__(self, filename: str, spools: dict):
        self.filename = filename
        self.spools = spools
        self.owner: dict[int, str] = {}
        self.node_z: dict[int, float] = {}
        self.node_component: dict = {}
        self.names: dict[str, str] = {}
        self.edges: list = []  # what holds what, for the connectivity check

    def fail(self, key: str, message: str):
        raise EngineError(f"{self.filename}: {key}: {message}")

    def claim(self, node: int, owner: str, key: str) -> None:
        if node in self.owner:
            self.fail(key, f"node {node} is already defined by {self.owner[node]}; each node id must be unique")
        self.owner[node] = owner

    def need_beam_node(self, n, key) -> None:
        beam = self.node_component
        if n not in beam:
            self.fail(key, f"unknown node {n}; allowed: a node of a beam component ({min(beam)}..{max(beam)})")

    def need_node(self, n, key, kinds="a defined node") -> None:
        if n not in self.owner:
            self.fail(key, f"unknown node {n}; allowed: {kinds} ({', '.join(map(str, sorted(self.owner)))})")

    def unique_name(self, name, key) -> None:
        if name in self.names:
            self.fail(key, f"name {name!r} is used twice ({self.names[name]}); names must be unique")
        self.names[name] = key

    def entries(self, doc: dict, section: str):
        """``(key, entry)`` for each entry of a section of named entries, its name checked unique."""
        for i, entry in enumerate(doc.get(section, []) or []):
            key = f"{section}[{i}]"
            self.unique_name(entry["name"], f"{key}.name")
            yield key, entry

    def spool_of(self, node):
        comp = self.node_component.get(node)
        return None if comp is None else comp.spool

    def two_ends(self, nodes, key):
        """``(a, b)`` of a two-ended entry (``b`` None for ground), checked, and its edge recorded."""
        a, b = nodes
        if a == "ground":
            a, b = b, a
        if a == "ground":
            self.fail(f"{key}.nodes", "both ends are ground; allowed: at least one node")
        self.need_node(a, f"{key}.nodes")
        if b != "ground":
            self.need_node(b, f"{key}.nodes")
            if a == b:
                self.fail(f"{key}.nodes", f"both ends are node {a}; allowed: two different nodes")
        self.edges.append((a, b))
        return a, None if b == "ground" else b


def _spools(doc: dict, filename: str) -> dict:
    spools = {name: float(s["speed_ratio"]) for name, s in doc["spools"].items()}
    references = [name for name, r in spools.items() if np.isclose(r, 1.0)]
    if len(references) != 1:
        raise EngineError(f"{filename}: spools: {len(references)} spools with speed_ratio 1; allowed: exactly one "
                          "(the reference spool, whose speed the runs give)")
    for name, r in spools.items():
        if not r > 0:
            raise EngineError(f"{filename}: spools.{name}.speed_ratio: {r!r}; allowed: > 0 (spin speed over the "
                              "reference spool's; counter-rotating spools are not supported)")
    return spools


#: the shortest beam element accepted, m
MIN_ELEMENT_LENGTH = 1.0e-4


def _beam_elements(c: dict, key: str, nodes: list, spinning: bool, reg: _Registry) -> tuple:
    """The beam elements of one component and the axial positions of its nodes."""
    mat = c["material"]
    elements = []
    z = [float(c.get("z0", 0.0))]
    for ei, el in enumerate(c["elements"]):
        ekey = f"{key}.elements[{ei}]"
        if el["length"] < MIN_ELEMENT_LENGTH:
            reg.fail(f"{ekey}.length", f"{el['length']!r} m; allowed: >= {MIN_ELEMENT_LENGTH:g} m (a beam element "
                                       "shorter than that is a typo, and its stiffness overflows)")
        if not el["id"] < el["od"]:
            reg.fail(f"{ekey}.id", f"inner diameter {el['id']} m is not below the outer diameter {el['od']} m; "
                                   "allowed: 0 <= id < od")
        props = {}
        for p in ("E", "nu", "rho"):
            if p in el:
                props[p] = el[p]
            elif p in mat:
                props[p] = mat[p]
            else:
                reg.fail(f"{ekey}.{p}", "missing and no component material default")
        elements.append(BeamElement(nodes=(nodes[ei], nodes[ei + 1]), length=float(el["length"]), od=float(el["od"]),
                                    id_=float(el["id"]), E=float(props["E"]), nu=float(props["nu"]),
                                    rho=float(props["rho"]), spinning=spinning))
        z.append(z[-1] + float(el["length"]))
    return elements, z


def _components(doc: dict, reg: _Registry) -> list:
    components = []
    for ci, c in enumerate(doc["components"]):
        key = f"components[{ci}]"
        nodes = list(c["nodes"])
        if len(c["elements"]) != len(nodes) - 1:
            reg.fail(f"{key}.elements", f"{len(c['elements'])} elements for {len(nodes)} nodes; "
                                        f"allowed: exactly {len(nodes) - 1} (element i joins nodes i and i+1)")
        for ni, n in enumerate(nodes):
            reg.claim(n, f"component {c['name']}", f"{key}.nodes[{ni}]")
        spool = c.get("spool")
        if spool is not None and spool not in reg.spools:
            reg.fail(f"{key}.spool", f"unknown spool {spool!r}; allowed: {', '.join(reg.spools)}")
        elements, z = _beam_elements(c, key, nodes, spool is not None, reg)
        ray = c.get("rayleigh", {"alpha": 0.0, "beta": 0.0})
        comp = Component(name=c["name"], nodes=nodes, spool=spool, z=np.array(z), elements=elements,
                         rayleigh_alpha=float(ray["alpha"]), rayleigh_beta=float(ray["beta"]))
        components.append(comp)
        for n, zz in zip(nodes, z):
            reg.node_z[n] = zz
            reg.node_component[n] = comp
    return components


def _disks(doc: dict, reg: _Registry) -> list:
    disks, first = [], {}
    for di, d in enumerate(doc.get("disks", []) or []):
        reg.need_beam_node(d["node"], f"disks[{di}].node")
        if d["node"] in first:
            reg.fail(f"disks[{di}].node", f"node {d['node']} already has disks[{first[d['node']]}]; allowed: one disk "
                                          "per node (give the node's whole mass and inertia in one entry)")
        first[d["node"]] = di
        disks.append(Disk(node=d["node"], mass=float(d["mass"]), Id=float(d["Id"]), Ip=float(d["Ip"]),
                          spinning=reg.spool_of(d["node"]) is not None))
    return disks


def _point_masses(doc: dict, reg: _Registry) -> tuple:
    point_masses, names = [], {}
    for pi, p in enumerate(doc.get("point_masses", []) or []):
        reg.claim(p["node"], f"point mass {p['name']}", f"point_masses[{pi}].node")
        point_masses.append(PointMass(node=p["node"], mass=float(p["mass"])))
        names[p["node"]] = p["name"]
        reg.node_z[p["node"]] = float(p.get("z", np.nan))
    return point_masses, names


def _springs(doc: dict, reg: _Registry) -> list:
    springs = []
    for key, s in reg.entries(doc, "springs"):
        springs.append(Spring(nodes=reg.two_ends(s["nodes"], key), kx=float(s["kx"]), ky=float(s["ky"]),
                              cx=float(s.get("cx", 0.0)), cy=float(s.get("cy", 0.0)), name=s["name"]))
    return springs


def build_engine(doc: dict, filename: str = "<engine>", sha256: str = "", check_physical: bool = True) -> Engine:
    """Validate an engine document (already parsed) and build its elements, section by section
    over one node registry (:class:`_Registry`).

    ``check_physical=False`` skips :func:`physical_margins` (the calibration
    explores geometries that may not fit and penalises them instead).
    """
    validate_against_schema(doc, _schema(), filename, EngineError)
    _check_sources(doc, filename)
    doc = apply_calibration(doc, filename)
    reg = _Registry(filename, _spools(doc, filename))
    components = _components(doc, reg)
    disks = _disks(doc, reg)
    point_masses, pm_names = _point_masses(doc, reg)
    springs = _springs(doc, reg)
    links = {k.SECTION: [k.parse(entry, key, reg) for key, entry in reg.entries(doc, k.SECTION)] for k in _kinds.KINDS}
    bearings = links.get("bearings", [])
    edges = [(a, "ground" if b is None else b) for a, b in reg.edges]
    _check_connected(components, point_masses, pm_names, edges, filename)
    problems = [m for m in physical_margins(components, bearings, _component_index(doc)) if m.margin < 0]
    if problems and check_physical:
        raise EngineError(f"{filename}: " + "; ".join(m.message() for m in problems))

    grav = doc.get("gravity", {"g": 0.0})
    direction = tuple(float(v) for v in grav.get("direction", (0.0, -1.0)))
    norm = float(np.hypot(*direction))
    if norm == 0:
        raise EngineError(f"{filename}: gravity.direction: zero vector; allowed: a non-zero (x, y) direction")

    return Engine(
        name=doc["name"], path=filename, sha256=sha256, spools=reg.spools, components=components,
        disks=disks, point_masses=point_masses, point_mass_names=pm_names, springs=springs,
        links=links, gravity=float(grav["g"]),
        gravity_direction=(direction[0] / norm, direction[1] / norm), node_z=reg.node_z,
        node_component=reg.node_component, document=doc,
    )


#: smallest radial clearance between coaxial shafts, m (assumed: a shaft inside another
#: needs room for its whirl, thermal growth and assembly)
MIN_RADIAL_GAP = 1.0e-3
#: thinnest wall of a hollow shaft, m (assumed: below it a turbine shaft buckles in torsion)
MIN_WALL = 1.5e-3


@dataclass
class Margin:
    """One physical requirement of the geometry and how far it is met (m; negative: violated)."""

    key: str
    margin: float
    rule: str

    def message(self) -> str:
        return f"{self.key}: {self.rule} (short by {-self.margin * 1e3:.2f} mm)"


def _component_index(doc: dict) -> dict:
    return {c["name"]: i for i, c in enumerate(doc["components"])}


def physical_margins(components, bearings, index: dict) -> list:
    """Margins of the requirements that make the rotors a machine that can be built.

    - A shaft element that ends at a bearing's rotor node passes through that
      bearing: its outer diameter must fit the bore, taken as ``2 r_inner``
      (Table 4's inner-ring radius).
    - Shafts of two spools that overlap along the axis are coaxial: the inner one's
      outer diameter plus ``2 MIN_RADIAL_GAP`` must fit the outer one's inner
      diameter.
    - A hollow shaft's wall is at least ``MIN_WALL`` thick.

    Returns
    -------
    list of Margin
        One per requirement; ``margin < 0`` where it is violated.
    """
    out = []
    comps = {c.name: c for c in components}
    by_node = {}
    for c in components:
        for i, n in enumerate(c.nodes):
            by_node[n] = (c, i)
    for b in bearings:
        comp, i = by_node[b.rotor]
        for e in (i - 1, i):
            if 0 <= e < len(comp.elements):
                el = comp.elements[e]
                out.append(Margin(f"components[{index[comp.name]}].elements[{e}].od",
                                  2.0 * b.r_inner - el.od,
                                  f"outer diameter {el.od * 1e3:.1f} mm must fit the bore of {b.name} "
                                  f"(2 r_inner = {2e3 * b.r_inner:.1f} mm)"))
    spinning = [c for c in components if c.spool is not None]
    for ai, a in enumerate(spinning):
        for b in spinning[ai + 1:]:
            if a.spool == b.spool:
                continue
            for ea, el_a in enumerate(a.elements):
                for eb, el_b in enumerate(b.elements):
                    lo = max(a.z[ea], b.z[eb])
                    hi = min(a.z[ea + 1], b.z[eb + 1])
                    if hi - lo <= 1e-9:
                        continue
                    inner, outer, ki, ko = (a, b, ea, eb) if el_a.od <= el_b.od else (b, a, eb, ea)
                    el_i, el_o = inner.elements[ki], outer.elements[ko]
                    out.append(Margin(f"components[{index[outer.name]}].elements[{ko}].id",
                                      el_o.id_ - el_i.od - 2.0 * MIN_RADIAL_GAP,
                                      f"inner diameter {el_o.id_ * 1e3:.1f} mm of {outer.name} must clear "
                                      f"{inner.name}'s element {ki} (od {el_i.od * 1e3:.1f} mm) by "
                                      f"{MIN_RADIAL_GAP * 1e3:g} mm radially where they overlap "
                                      f"(z {lo:.3f}-{hi:.3f} m)"))
    for c in comps.values():
        for e, el in enumerate(c.elements):
            if el.id_ > 0:
                out.append(Margin(f"components[{index[c.name]}].elements[{e}].id",
                                  0.5 * (el.od - el.id_) - MIN_WALL,
                                  f"wall {0.5e3 * (el.od - el.id_):.2f} mm must be at least {MIN_WALL * 1e3:g} mm"))
    return out


def _check_connected(components, point_masses, pm_names, edges, filename):
    """Every component and point mass must be held to ground through springs, bearings and
    SFDs (``edges``; rubs are left out: an intermittent contact holds nothing at rest)."""
    owner = {}
    for c in components:
        for n in c.nodes:
            owner[n] = f"component {c.name}"
    for p in point_masses:
        owner[p.node] = f"point mass {pm_names[p.node]}"
    neighbours: dict[str, set] = {o: set() for o in [*dict.fromkeys(owner.values()), "ground"]}
    for a, b in edges:
        oa = owner[a]
        ob = "ground" if b == "ground" else owner[b]
        neighbours[oa].add(ob)
        neighbours[ob].add(oa)
    held, todo = {"ground"}, ["ground"]
    while todo:
        for o in neighbours[todo.pop()] - held:
            held.add(o)
            todo.append(o)
    loose = [o for o in neighbours if o not in held]
    if loose:
        lonely = [o for o in loose if not neighbours[o] - {o}]
        what = "connected to nothing" if lonely else "not held to ground"
        first = (lonely or loose)[0]
        raise EngineError(
            f"{filename}: {first}: {what} (a rub, an intermittent contact, holds nothing); allowed: a "
            "component tied to ground, directly or through other components, by springs, bearings or SFDs")

"""The claims file read and checked once, its criteria evaluated on a study's evidence, and the
conclusions table written (``conclusions.csv`` and ``conclusions.md``)."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..io import read_csv as read_table_rows  # noqa: F401 (the tables' reader, exported)
from ..io import write_csv, write_text
from ..yamlio import load_yaml
from .criteria import CRITERIA
from .evidence import Evidence, FigureSpec, study_evidence
from .verdicts import Finding, Settings, combine

#: the roles a study config may map (config `conclusions.roles`), each what its study is
ROLES = {
    "norub_stiff_small": "no rub, Group1 supports, 1 um bearing clearance",
    "norub_stiff_large": "no rub, Group1 supports, 10 um bearing clearance",
    "norub_soft_small": "no rub, Group2 supports, 1 um bearing clearance",
    "linrub_high": "rub on linear supports, the higher rub stiffness",
    "linrub_low": "rub on linear supports, the lower rub stiffness",
    "nlrub_r15_small": "rub on nonlinear supports, speed ratio 1.5, 1 um",
    "nlrub_r10_small": "rub on nonlinear supports, speed ratio 1.0, 1 um",
    "nlrub_r15_large": "rub on nonlinear supports, speed ratio 1.5, 10 um",
    "nlrub_r10_large": "rub on nonlinear supports, speed ratio 1.0, 10 um",
}

FIELDS = ["id", "source", "claim", "criterion", "measured", "verdict", "why", "numbers"]


@dataclass(frozen=True)
class Claim:
    id: str
    source: str
    claim: str
    criterion: str
    params: dict


@dataclass(frozen=True)
class Claims:
    """The claims file: its settings and claims, every criterion name and parameter checked."""

    path: str
    settings: Settings
    claims: tuple

    @classmethod
    def from_file(cls, path) -> "Claims":
        doc = load_yaml(Path(path).read_bytes()) or {}
        settings = Settings.from_mapping(doc.get("settings") or {}, str(path))
        claims, seen = [], set()
        for i, c in enumerate(doc.get("claims") or []):
            where = f"{path}: claims[{i}]"
            missing = [k for k in ("id", "source", "claim", "criterion") if k not in c]
            if missing:
                raise ValueError(f"{where}: missing {', '.join(missing)}")
            if c["criterion"] not in CRITERIA:
                raise ValueError(f"{where}.criterion: {c['criterion']!r}; allowed: {', '.join(sorted(CRITERIA))}")
            if c["id"] in seen:
                raise ValueError(f"{where}.id: {c['id']!r} appears twice")
            seen.add(c["id"])
            params = {k: v for k, v in c.items() if k not in ("id", "source", "claim", "criterion")}
            for role in (v for k, v in params.items() if k in ("study", "reference", "more", "less")):
                if role not in ROLES:
                    raise ValueError(f"{where}: {role!r} is not a role; allowed: {', '.join(ROLES)}")
            claims.append(Claim(str(c["id"]), str(c["source"]), str(c["claim"]), str(c["criterion"]), params))
        if not claims:
            raise ValueError(f"{path}: claims: none; allowed: a list of claims")
        return cls(str(path), settings, tuple(claims))


def evaluate(claims: Claims, evidence: Evidence) -> list:
    """Every claim's :class:`Finding` on the evidence, in the file's order."""
    out = []
    s = claims.settings
    for c in claims.claims:
        crit = CRITERIA[c.criterion]
        parts = crit.check(evidence, s, **c.params)
        verdict, why = combine(parts)
        numbers = {k: v for p in parts for k, v in p.numbers.items()}
        words = crit.words.format(**{**s.__dict__, **c.params})
        out.append(Finding(c.id, c.source, c.claim, words, "; ".join(p.text for p in parts), verdict, why, numbers))
    return out


def evidence_from_results(sweeps: dict, roles: dict, figures: dict, paper_regimes: dict, sfd_tables: dict | None = None,
                          critical_speeds: list | None = None) -> Evidence:
    """The evidence of a study's results.

    Parameters
    ----------
    sweeps : dict
        Study name -> gathered sweep dataset.
    roles : dict
        Role -> study name (config ``conclusions.roles``); roles whose study is absent are left out.
    figures : dict
        Figure -> ``{"study": name, "node": n, "spool": s}``.
    paper_regimes : dict
        ``config/paper_regimes.yaml``.
    sfd_tables, critical_speeds
        Rows of ``table6.csv``/``table7.csv`` by table name, and of ``critical_speeds.csv``.
    """
    from ..comparison import compare_with_paper, figure_regimes

    by_name = {name: study_evidence(ds, name) for name, ds in sweeps.items()}
    studies = {role: by_name[name] for role, name in roles.items() if name in by_name}
    agreement = {}
    for fig, f in figures.items():
        if f["study"] in sweeps:
            speeds, labels = figure_regimes(sweeps[f["study"]], f["node"], f["spool"])
            agreement[fig] = compare_with_paper(fig, speeds, labels, paper_regimes.get(fig, {}))
    role_of = {name: role for role, name in roles.items()}
    figs = {fig: FigureSpec(role_of.get(f["study"], f["study"]), int(f["node"]), str(f["spool"]))
            for fig, f in figures.items()}
    return Evidence(studies, figs, dict(sfd_tables or {}), list(critical_speeds or []), agreement)


def write_conclusions(findings: list, csv_path, md_path, title: str, provenance: str) -> None:
    """``conclusions.csv`` (one row per claim, ``numbers`` as JSON) and ``conclusions.md``."""
    rows = [dict(id=f.id, source=f.source, claim=f.claim, criterion=f.criterion, measured=f.measured,
                 verdict=f.verdict, why=f.why, numbers=json.dumps(_plain(f.numbers), sort_keys=True))
            for f in findings]
    write_csv(csv_path, rows, FIELDS, [title, provenance,
                                       "verdict: holds, fails or undecided (why: the parts that decided it); "
                                       "rotorstudy.conclusions, claims and thresholds in config/paper_conclusions.yaml"])
    counts = {v: sum(f.verdict == v for f in findings) for v in ("holds", "fails", "undecided")}
    lines = [f"# {title}", "", provenance, "",
             f"{counts['holds']} hold, {counts['fails']} fail, {counts['undecided']} undecided of {len(findings)} "
             "claims. Each claim's criterion is computed from this study's results (run-up branch); the thresholds "
             "and their sources are in config/paper_conclusions.yaml. Validation only: nothing is tuned to them.", "",
             "| id | source | claim | verdict | measured |", "| --- | --- | --- | --- | --- |"]
    for f in findings:
        lines.append(f"| {f.id} | {f.source} | {_cell(f.claim)} | **{f.verdict}** | {_cell(f.measured)} |")
    lines += ["", "## Criteria", ""]
    for f in findings:
        lines += [f"- **{f.id}** ({f.verdict}): {f.criterion}." + ("" if f.verdict == "holds" else f" Why: {f.why}.")]
    write_text(md_path, "\n".join(lines) + "\n")


def _cell(text: str) -> str:
    return text.replace("|", "/").replace("\n", " ")


def _plain(numbers: dict) -> dict:
    return {k: (round(float(v), 6) if isinstance(v, float) else v) for k, v in numbers.items()}

# Helpers shared by the rules: config validation, code dependency, output lists.
import glob
import os
import re
import sys

import numpy as np

from rotorstudy.study.config import (ConfigError, all_studies, branches, case_dict, chunk_ids, chunk_speeds, orbit_case_dict,
                              orbit_speeds, orbit_studies, results_directory, sfd_case_dict, sfd_variants, speed_grid,
                              sweep_settings, validate_config)

from rotorstudy.yamlio import numbers_as_floats

ROOT = Path(workflow.basedir)
# the project as the jobs see it: relative to the working directory, so that no path in a rule's
# inputs or params is absolute and a finished study copied or moved whole has nothing to rerun
HERE = Path(os.path.relpath(workflow.basedir, os.getcwd()))
numbers_as_floats(config)  # Snakemake reads YAML 1.1, where 1.0e8 is a string
CONFIG_FILES = [str(f) for f in workflow.overwrite_configfiles] or ["config/config.yaml"]
try:
    validate_config(config, ROOT / "workflow" / "schemas" / "config.schema.yaml",
                    filename=" + ".join(CONFIG_FILES), root=ROOT, sources=CONFIG_FILES)
except ConfigError as exc:  # a bad config is the user's to fix: the message, not a traceback
    sys.exit(f"rotorstudy: the study config has problems; nothing was run:\n{exc}")

# Every rule depends on the package code its script runs, so a change in src/rotorstudy reruns
# what it can change (numba caches are not inputs): the core (engine, forces, solver, analysis,
# study.config, study.sweep, io, yamlio) for every rule, and each leaf module (which no core module imports,
# tests/test_package.py) only for the rules whose scripts import it: an edit of plots/ redraws the
# figures and recomputes nothing.
PKG = HERE / "src" / "rotorstudy"
LEAF_MODULES = {"plots": ["plots/__init__.py", "plots/branches.py", "plots/cases.py", "plots/machine.py", "plots/output.py", "plots/sweeps.py"],
    "comparison": ["comparison.py"],
    "linear": ["linear.py", "plots/__init__.py", "plots/branches.py", "plots/cases.py", "plots/machine.py", "plots/output.py",
               "plots/sweeps.py"],
    "calibration": ["calibration.py"],
    "cli": ["cli.py", "calibration.py", "linear.py", "plots/__init__.py", "plots/branches.py", "plots/cases.py",
            "plots/machine.py", "plots/output.py", "plots/sweeps.py", "study/branches.py", "reconstruction.py", "modal_energy.py",
            "ensemble.py", "sensitivity.py"],
    "modal_energy": ["modal_energy.py", "calibration.py", "linear.py", "plots/__init__.py", "plots/branches.py",
                     "plots/cases.py", "plots/machine.py", "plots/output.py", "plots/sweeps.py"],
    "reconstruction": ["reconstruction.py", "calibration.py", "modal_energy.py", "linear.py", "plots/__init__.py",
                       "plots/branches.py", "plots/cases.py", "plots/machine.py", "plots/output.py", "plots/sweeps.py"],
    "study.sfd": ["study/sfd.py"],
    "study.branches": ["study/branches.py"],
    "study.convergence": ["study/convergence.py"],
    "conclusions": ["conclusions/__init__.py", "conclusions/criteria.py", "conclusions/ensemble.py",
                    "conclusions/evidence.py", "conclusions/measures.py", "conclusions/table.py",
                    "conclusions/verdicts.py", "comparison.py"],
    "ensemble": ["ensemble.py", "reconstruction.py", "calibration.py", "modal_energy.py", "linear.py",
                 "plots/__init__.py", "plots/branches.py", "plots/cases.py", "plots/machine.py", "plots/output.py", "plots/sweeps.py",
                 "sensitivity.py"],
    "sensitivity": ["sensitivity.py"]}
_LEAF_FILES = {str(PKG / f) for files in LEAF_MODULES.values() for f in files}
CORE_CODE = sorted(f for f in glob.glob(str(PKG / "**" / "*.py"), recursive=True)
                   + glob.glob(str(PKG / "**" / "*.yaml"), recursive=True) if f not in _LEAF_FILES)


def code(script):
    """The package files that a workflow script's results depend on."""
    text = (ROOT / "workflow" / "scripts" / f"{script}.py").read_text()
    leaves = {f for mod, files in LEAF_MODULES.items() if re.search(rf"\brotorstudy\.{re.escape(mod)}\b", text)
              for f in files}
    return CORE_CODE + sorted(str(PKG / f) for f in leaves)


ENGINE = os.path.normpath(str(HERE / config["engine"]))
RES = results_directory(config, workflow.overwrite_configfiles, ROOT)  # results/ for the paper's config alone
STUDIES = all_studies(config)  # the bifurcation studies and those the parameter maps expand into
FIGURES = [fig for spec in config["studies"].values() for fig in spec["figures"]]


ORBIT_STUDIES = list(orbit_studies(config))


def study_figures(study):
    return [f"{RES}/figures/{fig}.png" for fig in STUDIES[study]["figures"]]


def study_label(study):
    """A study as the report names it: its config name and its own description."""
    return f"{study}: {STUDIES[study].get('description', '')}".rstrip(": ")


def figure_label(wc):
    """The report subcategory of a figure (wildcard ``fig``): its study's label."""
    return study_label(figure_study(wc.fig))


def figure_study(fig):
    for name, study in config["studies"].items():
        if fig in study["figures"]:
            return name
    raise ValueError(f"no study draws {fig}")


def previous_chunk(study, branch, chunk):
    """The chunk a chained chunk starts from (the one before it in its direction), or none; a
    study or chunk that the config does not have is refused."""
    if study not in STUDIES:
        raise ValueError(f"{RES}/sweeps/{study}/...: no study {study!r}; allowed: {', '.join(STUDIES)}")
    ids = chunk_ids(config, study)
    if chunk not in ids or branch not in branches(config, study):
        raise ValueError(f"{RES}/sweeps/{study}/{branch}_chunk{chunk}.nc: no such chunk; allowed: "
                         f"{', '.join(branches(config, study))} chunks {ids[0]}-{ids[-1]}")
    if chunk == 0 or sweep_settings(config, study).get("chunk_start", "chained") != "chained":
        return []
    return [f"{RES}/sweeps/{study}/{branch}_chunk{chunk - 1}.nc"]


# Scheduling on few cores: of the jobs ready to run, those that lead the most expected work start
# first (Snakemake priority), so that the last long chain of chunks does not start late and run on
# one core while the other idles. The expected seconds per job come from the benchmark files of a
# finished study (workflow/expected_seconds.csv, written by benchmarks/expected_work.py); a job it
# does not list is expected to take DEFAULT_SECONDS_PER_SPEED per speed (or per case).
DEFAULT_SECONDS_PER_SPEED = 2.0


def _expected_seconds_table(path):
    import csv

    if not path.exists():
        return {}
    with open(path, newline="") as f:
        return {row["job"]: float(row["seconds"]) for row in csv.DictReader(line for line in f if not line.startswith("#"))}


EXPECTED_SECONDS = _expected_seconds_table(ROOT / "workflow" / "expected_seconds.csv")


def expected_seconds(job, units=1):
    """The expected seconds of ``job`` (its benchmark path under benchmarks/snakemake, without
    .tsv), or ``units`` x DEFAULT_SECONDS_PER_SPEED if the table does not list it."""
    return EXPECTED_SECONDS.get(job, units * DEFAULT_SECONDS_PER_SPEED)


def chunk_priority(wc):
    """A sweep chunk's priority: its expected seconds and those of the chunks that wait for it
    (the later chunks of its direction, when chunks are chained)."""
    chunk = int(wc.chunk)
    ids = chunk_ids(config, wc.study)
    chained = sweep_settings(config, wc.study).get("chunk_start", "chained") == "chained"
    rest = [c for c in ids if c >= chunk] if chained else [chunk]
    return int(round(sum(expected_seconds(f"sweep_chunk/{wc.study}/{wc.branch}_chunk{c}",
                                          len(chunk_speeds(config, wc.branch, c, wc.study))) for c in rest)))


def sfd_variant_names():
    return ["none" if step == "none" else f"{step}{i}" for step, i, _, _ in sfd_variants(config)]


def map_sweeps(name):
    return [f"{RES}/sweeps/{study}.nc" for study in STUDIES if study.startswith(f"{name}__")]


PAPER = config.get("paper", True)  # the outputs that compare with the paper (false for another engine)
CRITICAL_FIGURES = ("fig10a", "fig11a")  # the paper's first critical speeds are read from these
# the studies that draw them, their figure specs (with the study) and their nodes
CRITICAL_STUDIES = [s for s, spec in config["studies"].items() if any(f in spec["figures"] for f in CRITICAL_FIGURES)]
CRITICAL_FIGURE_SPECS = {f: dict(spec["figures"][f], study=s) for s, spec in config["studies"].items()
                         for f in CRITICAL_FIGURES if f in spec["figures"]}
CRITICAL_NODES = sorted({spec["node"] for spec in CRITICAL_FIGURE_SPECS.values()})


def all_outputs():
    out = [f"{RES}/figures/campbell.png", f"{RES}/figures/engine_geometry.png"]
    if PAPER:
        out += [f"{RES}/tables/table3.csv", f"{RES}/figures/fig07_modes.png", f"{RES}/tables/regimes_vs_paper.md"]
        if any(f in FIGURES for f in CRITICAL_FIGURES):
            out += [f"{RES}/tables/critical_speeds.csv", f"{RES}/tables/modal_energy.csv",
                    f"{RES}/figures/critical_modes.png"]
    out += [f"{RES}/figures/{fig}.png" for fig in config.get("vc", {"figures": {}})["figures"]]
    for study in config["studies"]:
        out.append(f"{RES}/sweeps/{study}.nc")
        out += study_figures(study)
        out += [f"{RES}/tables/regimes_{fig}.csv" for fig in config["studies"][study]["figures"]]
    out.append(f"{RES}/tables/steady_states.csv")
    if PAPER and "conclusions" in config:
        out += [f"{RES}/tables/conclusions.csv", f"{RES}/tables/conclusions.md"]
    out += [f"{RES}/figures/sweeps/{study}_{kind}.png" for study in STUDIES for kind in ("response", "waterfall")]
    for name in config.get("maps") or {}:
        out += [f"{RES}/figures/{name}.png", f"{RES}/tables/{name}.csv"]
    for target, t in config.get("sfd", {"targets": {}})["targets"].items():
        out.append(f"{RES}/tables/{t['table']}.csv")
        out += [f"{RES}/figures/{t['figure']}{step}.png" for step in config["sfd"]["steps"]]
    return out


wildcard_constraints:
    study="|".join(STUDIES),


def outcome_summary(path=f"{RES}/tables/steady_states.csv") -> str:
    """One line per study whose sweeps have diverged or unsettled speeds (from the steady-state
    table, when this run has one), or a line saying every speed has a verdict."""
    from rotorstudy.io import read_csv

    if not os.path.exists(path):
        return "rotorstudy: done"
    rows = read_csv(path)
    bad = [r for r in rows if int(r["diverged"]) or int(r["unsettled"])]
    if not bad:
        return f"rotorstudy: done; every speed of the {len(rows)} sweeps has a steady-state verdict ({path})"
    lines = [f"rotorstudy: done; {len(bad)} of {len(rows)} sweeps have speeds without a steady state ({path}):"]
    lines += [f"  {r['study']} ({r['branch']}): {r['diverged']} diverged, {r['unsettled']} unsettled of "
              f"{r['speeds']} speeds" for r in bad]
    return "\n".join(lines)

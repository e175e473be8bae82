"""The Snakemake study: a tiny config end to end, the full default config as a dry run, bad config."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from rotorstudy.io import read_dataset

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
TINY = ROOT / "tests" / "data" / "config_tiny.yaml"


def smk(*args, cwd=ROOT, snakefile=ROOT / "Snakefile"):
    return subprocess.run([*SNAKEMAKE, "-s", str(snakefile), *args], cwd=cwd, capture_output=True, text=True)


def _project_copy(dest: Path) -> Path:
    """The workflow's files (Snakefile, workflow/, config/, src/) copied to ``dest``: a project
    of its own, so that a test can move it whole."""
    import shutil

    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    for d in ("workflow", "config", "src", "profiles"):
        shutil.copytree(ROOT / d, dest / d, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    return dest


def test_full_default_config_dry_run(tmp_path):
    """The paper's study plans every rule; run in an empty directory, so that results of the
    working tree (a finished `make study`) cannot leave it nothing to do."""
    proc = smk("-n", "--quiet", "rules", "--directory", str(tmp_path), "--configfile", str(ROOT / "config" / "config.yaml"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    for rule in ("sweep_chunk", "gather_sweep", "bifurcation_figure", "sfd_cases", "sfd_resonance", "table3", "vc_run",
                 "engine_geometry", "critical_speeds", "steady_states", "map_rub_stiffness_map"):
        assert rule in out


def _planned_outputs(proc) -> list[str]:
    lines = (proc.stdout + proc.stderr).splitlines()
    return [f.strip(",") for line in lines if line.strip().startswith("output:") for f in line.split()[1:]]


def test_a_merged_config_writes_apart_from_the_papers_results(tmp_path):
    """The paper's config with a change merged over it plans every output (its summary tables
    too) under results/<changes>/, never where the paper's own study writes; the paper's config
    alone writes to results/."""
    changes = tmp_path / "changes.yaml"
    changes.write_text("defaults:\n  integration: {record_revolutions: 64}\n")
    paper = str(ROOT / "config" / "config.yaml")
    merged = _planned_outputs(smk("-n", "--directory", str(tmp_path / "w"), "--configfile", paper, str(changes)))
    assert "results/changes/tables/steady_states.csv" in merged and "results/changes/tables/regimes_vs_paper.md" in merged
    assert all(f.startswith("results/changes/") for f in merged), [f for f in merged if not f.startswith("results/changes/")]
    plain = _planned_outputs(smk("-n", "--directory", str(tmp_path / "w"), "--configfile", paper, "--allowed-rules",
                                 "steady_states", "regimes_vs_paper", "--", "results/tables/steady_states.csv"))
    assert "results/tables/steady_states.csv" in plain


def test_jobs_that_lead_the_most_expected_work_start_first(tmp_path):
    """Snakemake priorities from the expected job seconds (workflow/expected_seconds.csv): a
    chained chunk leads its own work and that of the chunks after it; a job the table does not
    list is expected to take a default per speed."""
    proj = _project_copy(tmp_path / "project")
    (proj / "workflow" / "expected_seconds.csv").write_text(
        "# a test table\njob,seconds\nsweep_chunk/norub/up_chunk0,100\nsweep_chunk/norub/up_chunk1,50\n"
        "sweep_chunk/rub/up_chunk0,10\nsweep_chunk/rub/up_chunk1,400\n")
    proc = smk("-n", "--configfile", str(TINY), "--directory", str(tmp_path / "w"), snakefile=proj / "Snakefile")
    assert proc.returncode == 0, proc.stderr[-3000:]
    prio, job = {}, None
    for line in (proc.stdout + proc.stderr).splitlines():
        if line.startswith("rule "):  # a job's lines start here (one without wildcards has no key)
            job = None
        elif line.strip().startswith("wildcards:"):
            job = line.split(":", 1)[1].strip()
        elif line.strip().startswith("priority:") and job is not None:
            prio[job] = int(line.split(":")[1])
    assert prio["study=norub, branch=up, chunk=0"] == 150 and prio["study=norub, branch=up, chunk=1"] == 50
    assert prio["study=rub, branch=up, chunk=0"] == 410  # it unlocks the longest chunk
    assert prio["study=linrub, branch=up, chunk=1"] == 2  # unlisted: one speed at the default


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """The tiny study run inside a project copy (``<copy>/run``), so that it can be moved whole;
    its Snakefile is ``tiny_run.parent / "Snakefile"`` (:func:`tiny`)."""
    proj = _project_copy(tmp_path_factory.mktemp("project"))
    work = proj / "run"
    work.mkdir()
    proc = smk("-j2", "--configfile", str(TINY), "--directory", str(work), snakefile=proj / "Snakefile")
    assert proc.returncode == 0, proc.stderr[-4000:]
    return work


def tiny(work, *args):
    """Snakemake on the tiny study in ``work`` with its project's own Snakefile."""
    return smk(*args, "--configfile", str(TINY), "--directory", str(work), snakefile=work.parent / "Snakefile")


def test_tiny_study_end_to_end(tiny_run):
    res = tiny_run / "results"
    for f in ["tables/table3.csv", "tables/table6.csv", "tables/table7.csv", "figures/fig07_modes.png",
              "tables/regimes_fig16a.csv", "tables/regimes_vs_paper.md",
              "figures/fig08.png", "figures/fig09.png", "figures/fig10a.png", "figures/fig11a.png",
              "figures/fig16a.png", "figures/fig12a.png", "figures/fig13a.png", "sweeps/norub.nc", "sweeps/rub.nc"]:
        assert (res / f).stat().st_size > 0, f
    ds = read_dataset(res / "sweeps" / "rub.nc")
    assert list(ds["rpm"].values) == [20000.0, 23000.0, 26000.0]
    assert ds["peak_to_peak"].attrs["units"] == "m"
    assert "rotorstudy_version" in ds.attrs and "case_yaml" in ds.attrs
    assert (res / "logs" / "sweep_chunk" / "rub" / "up_chunk0.log").exists()
    assert ds["regime_code"].attrs["flag_meanings"].split()[0] == "period-1"
    assert set(ds["regime_code"].values.ravel()) <= set(range(11))
    # one file of each kind the default target writes passes compliance-checker's cf:1.11 test
    from cf_check import assert_cf_clean

    assert_cf_clean(res / "sweeps" / "rub.nc", res / "sweeps" / "rub" / "up_chunk0.nc", res / "vc" / "vc.nc",
                    res / "sfd" / "rotor1" / "resonance.nc", res / "sfd" / "rotor1" / "paper" / "a0.nc")


def test_the_tiny_study_measures_the_papers_conclusions(tiny_run):
    """conclusions.csv and .md of the default target: every claim of the paper's claims file with a
    verdict; those whose studies the tiny config lacks (no 10 um study, say) undecided and saying so."""
    from rotorstudy.conclusions import Claims, read_table_rows

    rows = read_table_rows(tiny_run / "results" / "tables" / "conclusions.csv")
    claims = Claims.from_file(ROOT / "config" / "paper_conclusions.yaml")
    assert [r["id"] for r in rows] == [c.id for c in claims.claims]
    assert {r["verdict"] for r in rows} <= {"holds", "fails", "undecided"}
    by_id = {r["id"]: r for r in rows}
    assert by_id["5.2"]["verdict"] == "undecided" and "norub_soft_small" in by_id["5.2"]["why"]
    assert by_id["Fig16a"]["verdict"] in ("holds", "fails")  # drawn by the tiny study: decided
    assert "| 5.1 |" in (tiny_run / "results" / "tables" / "conclusions.md").read_text()


def test_a_tiny_ensemble_end_to_end(tiny_run, tmp_path):
    """`snakemake ensemble` on the tiny study with a one-member ensemble (tests/data/ensemble_tiny.yaml)
    on a two-speed grid: the member's engine file, its and the default engine's tables and
    conclusions, and the ensemble's tables and figures."""
    from rotorstudy.conclusions import read_table_rows

    extra = tmp_path / "ensemble.yaml"
    extra.write_text(f"ensemble: {{members: {ROOT / 'tests' / 'data' / 'ensemble_tiny.yaml'}, "
                     "sweep: {rpm_step: 6000.0}}\n")
    proc = smk("-j2", "ensemble", "--configfile", str(TINY), str(extra), "--directory", str(tiny_run),
               snakefile=tiny_run.parent / "Snakefile")
    assert proc.returncode == 0, proc.stderr[-4000:]
    ens = tiny_run / "results" / "ensemble"
    assert (ens / "m1" / "engine.yaml").read_text().startswith("# ensemble member m1")
    for member in ("default", "m1"):
        ds = read_dataset(ens / member / "sweeps" / "rub.nc")
        assert list(ds["rpm"].values) == [20000.0, 26000.0]  # the ensemble's coarse grid
        assert ds.attrs["engine_file"].endswith("m1/engine.yaml" if member == "m1" else "config/engine.yaml")
        for table in ("tables/table3.csv", "tables/conclusions.csv", "sfd/rotor1/table.csv"):
            assert (ens / member / table).stat().st_size > 0, (member, table)
    rows = read_table_rows(ens / "tables" / "ensemble_conclusions.csv")
    assert rows and all(r["members"] == "1" and r["default"] in ("holds", "fails", "undecided") for r in rows)
    quantities = {r["quantity"]: r for r in read_table_rows(ens / "tables" / "ensemble_quantities.csv")}
    t3 = quantities["table3 mode 1"]
    assert float(t3["paper"]) == 140.73 and float(t3["min"]) == float(t3["max"]) == float(t3["value_m1"])
    assert float(t3["value_m1"]) != float(t3["default"])  # another engine
    assert float(quantities["critical mode rotor1"]["default"]) > 0  # the mode the critical speed is
    for fig in ("ensemble_conclusions.png", "ensemble_quantities.png"):
        assert (ens / "figures" / fig).stat().st_size > 0
    # the report of the study and the ensemble together has the ensemble's tables
    import zipfile

    out = tmp_path / "report.zip"
    proc = smk("--report", str(out), "all", "ensemble", "--configfile", str(TINY), str(extra), "--directory",
               str(tiny_run), snakefile=tiny_run.parent / "Snakefile")
    assert proc.returncode == 0, proc.stderr[-3000:]
    with zipfile.ZipFile(out) as z:
        html = next(z.read(n).decode() for n in z.namelist() if n.endswith("report.html"))
    for table in ("tables/conclusions.csv", "ensemble/tables/ensemble_conclusions.csv", "ensemble/tables/ensemble.md"):
        assert f'"results/{table}"' in html, table


def test_the_command_says_what_the_study_reached(tiny_run):
    """The run's own output ends with the steady-state outcome (the tiny study: every sweep's
    speeds, or those without a verdict, named), read from steady_states.csv."""
    from rotorstudy.io import read_csv

    rows = read_csv(tiny_run / "results" / "tables" / "steady_states.csv")
    proc = tiny(tiny_run, "-j1", "--forcerun=steady_states", "results/tables/steady_states.csv")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    assert "rotorstudy: done" in out
    for r in rows:
        if int(r["diverged"]) or int(r["unsettled"]):
            assert f"{r['study']} ({r['branch']}): {r['diverged']} diverged, {r['unsettled']} unsettled" in out


def test_second_run_has_nothing_to_do(tiny_run):
    proc = tiny(tiny_run, "-n")
    assert proc.returncode == 0
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_a_finished_study_moved_whole_has_nothing_to_do(tiny_run, tmp_path):
    """No rule's inputs or params hold an absolute path: the project copied elsewhere, results
    and all (mtimes kept), plans no job."""
    import shutil

    moved = tmp_path / "elsewhere" / "project"
    shutil.copytree(tiny_run.parent, moved, symlinks=True)
    proc = tiny(moved / "run", "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-3000:]


@pytest.mark.parametrize("module, reruns, keeps", [
    ("study/sfd.py", ["sfd_resonance", "sfd_cases", "sfd_table"], ["sweep_chunk", "periodic_branch"]),
    ("study/branches.py", [], ["sweep_chunk", "sfd_cases", "sfd_table"]),  # its rule is not in the default target
    ("study/sweep.py", ["sweep_chunk", "sfd_cases"], []),
])
def test_an_edit_of_a_study_module_reruns_what_it_can_change(tiny_run, tmp_path, module, reruns, keeps):
    """A study module edited in a copy of the finished project: the dry run plans the rules
    whose scripts import it and no others (the SFD study and the periodic branches are leaves)."""
    import shutil

    copy = tmp_path / "project"
    shutil.copytree(tiny_run.parent, copy, symlinks=True)
    edited = copy / "src" / "rotorstudy" / module
    edited.write_text(edited.read_text() + "\n# edited\n")
    proc = tiny(copy / "run", "-n")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    import re

    planned = set(re.findall(r"^rule (\w+):", out, re.M))
    for rule in reruns:
        assert any(p == rule or p.startswith(rule + "_") for p in planned), (rule, sorted(planned))
    for rule in keeps:
        assert not any(p == rule or p.startswith(rule + "_") for p in planned), (rule, sorted(planned))


def test_the_report_has_the_tables_and_a_caption_per_figure(tiny_run, tmp_path):
    """`snakemake --report` on the finished tiny study: every table the default target writes is
    in it with its caption (Tables 3, 6, 7, the critical speeds, the modal energies, the Campbell
    crossings, each figure's regime table, the steady states, the conclusions); the categories
    are kinds and every one has named subcategories (the study, with its own description, for a
    study's figures; never Snakemake's "Other"); the captions come from the study's config."""
    import json
    import re
    import zipfile

    out = tmp_path / "report.zip"
    proc = tiny(tiny_run, "--report", str(out))
    assert proc.returncode == 0, proc.stderr[-3000:]
    with zipfile.ZipFile(out) as z:
        html = next(z.read(n).decode() for n in z.namelist() if n.endswith("report.html"))
    for table in ("table3.csv", "table6.csv", "table7.csv", "critical_speeds.csv", "steady_states.csv",
                  "conclusions.csv", "conclusions.md", "modal_energy.csv", "campbell_crossings.csv",
                  "regimes_fig10a.csv", "regimes_fig16a.csv", "verdict_explanations.csv"):
        assert f'"results/tables/{table}"' in html, table
    categories = json.loads(re.search(r"var categories = (\{.*?\});", html).group(1))
    assert all("Other" not in subs for subs in categories.values()), categories
    assert "results/figures/fig10a.png" in categories["Bifurcation diagrams"]["norub: tiny: no rub"]
    assert "results/figures/fig16a.png" in categories["Bifurcation diagrams"]["rub: tiny: nonlinear supports + rub"]
    assert "The paper's conclusions (Section 5)" in html  # the conclusions' caption
    assert "Bifurcation diagram fig10a of the study" in html and "tiny: no rub" in html
    assert "Bifurcation diagram fig16a of the study" in html and "node 5" in html
    assert "over the paper's speed range" not in html and "to 26000.0 rpm of the reference spool" in html


def test_rerunning_one_chunk_plans_exactly_that_job(tiny_run):
    """The README's command for one chunk: --force on its file plans one job, and a chunk that
    does not exist is refused."""
    proc = tiny(tiny_run, "-n", "--force", "results/sweeps/norub/up_chunk1.nc")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    import re

    assert re.search(r"^total\s+1$", out, re.M), out[-3000:]
    missing = tiny(tiny_run, "-n", "--force", "results/sweeps/norub/up_chunk7.nc")
    assert missing.returncode != 0


def test_regenerating_a_table_recomputes_nothing(tiny_run):
    (tiny_run / "results" / "tables" / "table6.csv").unlink()
    proc = tiny(tiny_run, "-n", "results/tables/table6.csv")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0
    assert "sfd_table_rotor1" in out and "sfd_cases" not in out and "sweep_chunk" not in out


def test_editing_one_study_reruns_only_that_study(tiny_run, tmp_path):
    text = TINY.read_text().replace("case: {rub: {enabled: true, k_c: 1.0e9}}", "case: {rub: {enabled: true, k_c: 5.0e8}}")
    edited = tmp_path / "edited.yaml"
    edited.write_text(text)
    proc = smk("-n", "--configfile", str(edited), "--directory", str(tiny_run), snakefile=tiny_run.parent / "Snakefile")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0
    assert "sweeps/rub/up_chunk0.nc" in out
    assert "sweeps/norub/up_chunk0.nc" not in out


@pytest.mark.parametrize("edit, key", [
    (("chunk_size: 2", "chunk_size: two"), "sweep.chunk_size"),
    (("rpm_step: 3000.0", "rpm_step: -3.0"), "sweep.rpm_step"),
    (("  norub:\n", "  norub:\n    colour: red\n"), "studies.norub"),
])
def test_bad_config_stops_before_any_job(tmp_path, edit, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(TINY.read_text().replace(*edit))
    proc = smk("-n", "--configfile", str(bad), "--directory", str(tmp_path))
    assert proc.returncode != 0
    assert key in proc.stdout + proc.stderr


def test_run_up_and_run_down_branches(tmp_path):
    """sweep.direction: both gives two branches in one gathered dataset and one figure."""
    cfg = tmp_path / "both.yaml"
    cfg.write_text(TINY.read_text().replace("first_max_transient_revolutions: 10}",
                                            "first_max_transient_revolutions: 10, direction: both}"))
    proc = smk("-j2", "--configfile", str(cfg), "--directory", str(tmp_path),
               "results/figures/fig10a.png", "results/tables/regimes_fig10a.csv")
    assert proc.returncode == 0, proc.stderr[-3000:]
    ds = read_dataset(tmp_path / "results" / "sweeps" / "norub.nc")
    assert list(ds["branch"].values) == ["up", "down"]
    assert list(ds["rpm"].values) == [20000.0, 23000.0, 26000.0]
    table = (tmp_path / "results" / "tables" / "regimes_fig10a.csv").read_text()
    assert "\nup," in table and "\ndown," in table


def _wait_for(path_glob, root, timeout):
    import time

    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if list(root.glob(path_glob)):
            return True
        time.sleep(0.2)
    return False


def test_killed_study_resumes_with_the_same_command(tiny_run, tmp_path):
    """kill -9 in the middle of the sweeps, then what `make study` runs (stale-lock check,
    snakemake): the study completes, and its results are those of the uninterrupted run."""
    import filecmp
    import os
    import signal

    cmd = [*SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "-j2", "--configfile", str(TINY), "--directory", str(tmp_path)]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        assert _wait_for("results/sweeps/*/up_chunk*.nc", tmp_path, 300), "no sweep chunk finished"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert list((tmp_path / ".snakemake" / "locks").glob("*.lock")), "the kill left no lock (nothing to test)"
    assert not (tmp_path / "results" / "tables" / "regimes_vs_paper.md").exists(), "killed too late"
    unlock = subprocess.run([sys.executable, str(ROOT / "workflow" / "unlock_if_stale.py"), str(tmp_path)],
                            capture_output=True, text=True)
    assert unlock.returncode == 0 and "stale" in unlock.stderr
    resumed = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    ref, new = tiny_run / "results", tmp_path / "results"
    for f in sorted(ref.glob("sweeps/*.nc")):
        a, b = read_dataset(f), read_dataset(new / f.relative_to(ref))
        assert set(a.data_vars) == set(b.data_vars)
        for v in a.data_vars:
            assert a[v].equals(b[v]), f"{f.name}: {v}"
    tables = [f for f in sorted(ref.glob("tables/*")) if f.is_file()]
    assert len(tables) >= 5
    for f in tables:
        assert filecmp.cmp(f, new / f.relative_to(ref), shallow=False), f.name


def test_a_running_study_keeps_its_lock(tmp_path):
    """The stale-lock check leaves the lock of a directory where Snakemake runs."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("unlock", ROOT / "workflow" / "unlock_if_stale.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    locks = tmp_path / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.input.lock").write_text("x")
    fake = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)", "snakemake"], cwd=tmp_path)
    try:
        assert mod.snakemake_running_in(tmp_path) is True
        assert not mod.unlock_if_stale(tmp_path)
        assert (locks / "0.input.lock").exists()
    finally:
        fake.kill()
        fake.wait()
    assert mod.unlock_if_stale(tmp_path)
    assert not (locks / "0.input.lock").exists()


def test_example_engine_and_study(tmp_path):
    """examples/rub_rig: an engine of its own (one spool, an SFD, a casing, a rub) and a study
    with its own figure names, a parameter map and no vc/sfd sections, end to end."""
    import csv

    proc = smk("-j2", "--configfile", str(ROOT / "examples" / "rub_rig" / "study.yaml"), "--directory", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-4000:]
    res = tmp_path / "results"
    for f in ["figures/rig_disk_no_rub.png", "figures/rig_disk_rub.png", "figures/rig_journal_rub.png",
              "figures/rig_rub_stiffness.png", "figures/engine_geometry.png", "figures/campbell.png",
              "tables/rig_rub_stiffness.csv", "tables/steady_states.csv", "sweeps/no_rub.nc", "sweeps/rub.nc"]:
        assert (res / f).stat().st_size > 0, f
    assert not (res / "tables" / "table3.csv").exists() and not (res / "tables" / "regimes_vs_paper.md").exists()
    rows = {r["study"]: r for r in csv.DictReader(l for l in open(res / "tables" / "steady_states.csv")
                                                  if not l.startswith("#"))}
    assert float(rows["no_rub"]["settled_percent"]) >= 90.0
    # the work against the least its steady-state test allows, per speed and summed per study
    for r in rows.values():
        assert 0 < int(r["least_steps"]) <= int(r["steps"]), r
    ds = read_dataset(res / "sweeps" / "rub.nc")
    assert ((0 < ds["least_steps"]) & (ds["least_steps"] <= ds["steps"])).all()
    assert int(ds["least_steps"].sum()) == int(rows["rub"]["least_steps"])
    # and benchmarks/work_bound.py reads them (it refuses a study whose least exceeds its steps)
    bound = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "work_bound.py"), "--results", str(res),
                            "--json", str(tmp_path / "work_bound.json")], capture_output=True, text=True)
    assert bound.returncode == 0, bound.stdout + bound.stderr
    total = json.loads((tmp_path / "work_bound.json").read_text())["total"]
    assert total["steps_million"] * 1e6 == pytest.approx(sum(int(r["steps"]) for r in rows.values()))
    assert total["least_million"] <= total["steps_million"]
    assert list(ds["node"].values) == [4, 1]
    assert float(ds["rpm"].values[-1]) == 12000.0


def test_the_example_case_file_runs_one_operating_point(tmp_path):
    """examples/rub_rig/case.yaml with `rotorstudy run`, as its header says: the case's engine is
    found beside the case file, the point settles, and the dataset names its case and units."""
    out = tmp_path / "case.nc"
    proc = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "run", str(ROOT / "examples" / "rub_rig" / "case.yaml"),
                           "--speed", "9000", "-o", str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    ds = read_dataset(out)
    assert ds.attrs["settling_verdict"] == "settled" and "rub_rig" in ds.attrs["engine_file"]
    assert ds["displacement"].attrs["units"] == "m"


def test_periodic_branches_target(tiny_run, tmp_path):
    """`snakemake -j2 branches` (not part of the default target) shoots the periodic orbits of
    the `orbits` studies from the gathered sweeps: a branch dataset, a bifurcation table, the
    per-speed states and a figure, and no sweep is recomputed; the paper's named routes beside the
    branch's changes; a change of the figures' code redraws them alone."""
    import csv

    proc = tiny(tiny_run, "-j2", "branches")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "sweep_chunk" not in proc.stdout + proc.stderr
    res = tiny_run / "results"
    ds = read_dataset(res / "orbits" / "linrub.nc")
    assert list(ds["rpm"].values) == [20000.0, 23000.0, 26000.0]
    assert ds["converged"].values.tolist() == [1, 1, 1]
    assert ds["multiplier_modulus"].attrs["units"] == "1"
    from cf_check import assert_cf_clean

    assert_cf_clean(res / "orbits" / "linrub.nc")
    assert "orbits converged" in (res / "tables" / "bifurcations_linrub.csv").read_text()
    states = list(csv.DictReader(l for l in open(res / "tables" / "orbit_states_linrub.csv") if not l.startswith("#")))
    assert [r["state"] for r in states] == ["stable periodic orbit"] * 3 and all(r["full_state"] == "periodic" for r in states)
    assert all(r["sweep_regimes"].startswith("node ") for r in states)
    assert (res / "figures" / "orbits_linrub.png").stat().st_size > 0
    assert (res / "figures" / "fig14a_orbits.png").stat().st_size > 0  # the branch over the bifurcation figure
    # the paper's named routes beside the branch: fig14a's Neimark-Sacker at 27600 rpm lies above
    # the tiny branch (20000-26000 rpm); the other studies have no branch
    routes = list(csv.DictReader(l for l in open(res / "tables" / "routes_vs_paper.csv") if not l.startswith("#")))
    by_fig = {(r["figure"], r["paper_route"]): r for r in routes}
    assert by_fig[("fig14a", "Neimark-Sacker")]["verdict"] == "outside the speeds of the branch"
    assert by_fig[("fig10a", "period-doubling")]["verdict"] == "no periodic branch computed for this study"
    assert {r["figure"] for r in routes} == {"fig10a", "fig11a", "fig14a", "fig16a"}
    # an edit of the branch figures' module redraws them and shoots nothing again
    import re
    import shutil

    copy = tmp_path / "project"
    shutil.copytree(tiny_run.parent, copy, symlinks=True)
    plots = copy / "src" / "rotorstudy" / "plots" / "branches.py"
    plots.write_text(plots.read_text() + "\n# edited\n")
    proc = tiny(copy / "run", "-n", "branches")
    planned = set(re.findall(r"^rule (\w+):", proc.stdout + proc.stderr, re.M))
    assert {"branch_figure", "orbits_over_bifurcation"} <= planned and "periodic_branch" not in planned, planned


def test_the_dag_builds_without_numba(tmp_path):
    """Building the paper study's DAG reads the config and the engine, never the integrator: a
    ``numba`` that refuses to be imported is put first on the path of a dry run."""
    import os

    fake = tmp_path / "fake" / "numba"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('numba imported while building the DAG')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(fake.parent), str(ROOT / "src")]))
    proc = subprocess.run([*SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "-n", "--quiet", "rules", "--directory",
                           str(tmp_path / "run"), "--configfile", str(ROOT / "config" / "config.yaml")],
                          cwd=ROOT, capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "sweep_chunk" in proc.stdout + proc.stderr

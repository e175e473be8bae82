"""Run the tiny study locally and through SLURM, compare; then inject a failing case."""
import subprocess
import sys
from pathlib import Path

import numpy as np
from rotorstudy.io import read_dataset

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "tests" / "data" / "config_tiny.yaml"
run_dir = Path(sys.argv[1])
slurm_args = sys.argv[2:]


def smk(work, *args, config=TINY):
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--configfile", str(config),
                           "--directory", str(work), *args], capture_output=True, text=True)


local, slurm = run_dir / "local", run_dir / "slurm"
local.mkdir(), slurm.mkdir()
p = smk(local, "-j2")
assert p.returncode == 0, p.stderr[-3000:]
p = smk(slurm, *slurm_args)
assert p.returncode == 0, p.stderr[-5000:]
for study in ("norub", "rub"):
    a = read_dataset(local / "results" / "sweeps" / f"{study}.nc")
    b = read_dataset(slurm / "results" / "sweeps" / f"{study}.nc")
    for var in ("peak_to_peak", "poincare_common", "regime_code"):
        np.testing.assert_array_equal(a[var].values, b[var].values)
print("SLURM and local gathered datasets are equal")

# the tiny ensemble (one hand-made member and the engine file itself, two speeds a study) through
# SLURM in the finished tiny study's directory, and the member's sweeps equal to a local run's
ensemble = run_dir / "ensemble.yaml"
ensemble.write_text(f"ensemble: {{members: {ROOT / 'tests' / 'data' / 'ensemble_tiny.yaml'}, "
                    "sweep: {rpm_step: 6000.0}}\n")


def smk_ensemble(work, *args):
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), *args, "--configfile",
                           str(TINY), str(ensemble), "--directory", str(work)], capture_output=True, text=True)


p = smk_ensemble(local, "ensemble", "-j2")
assert p.returncode == 0, p.stderr[-3000:]
p = smk_ensemble(slurm, "ensemble", *slurm_args)
assert p.returncode == 0, p.stderr[-5000:]
for member in ("default", "m1"):
    a = read_dataset(local / "results" / "ensemble" / member / "sweeps" / "rub.nc")
    b = read_dataset(slurm / "results" / "ensemble" / member / "sweeps" / "rub.nc")
    np.testing.assert_array_equal(a["peak_to_peak"].values, b["peak_to_peak"].values)
assert (slurm / "results" / "ensemble" / "tables" / "ensemble_conclusions.csv").stat().st_size > 0
print("the tiny ensemble through SLURM equals the local one")

# a failure that only a job can have: the rub study's chunks need far more than the one-minute
# time limit they are given (20000 revolutions of transient at 1024 steps each), so SLURM ends
# their jobs; the run fails and names their logs, SLURM's log says why, and the other study completes
slow = run_dir / "slow.yaml"
text = TINY.read_text()
rub_case = "case: {rub: {enabled: true, k_c: 1.0e9}}"
assert rub_case in text, "the tiny config's rub study changed: update this check"
slow.write_text(text.replace(rub_case, (
    "case: {rub: {enabled: true, k_c: 1.0e9}, integration: {steps_per_revolution: 1024, "
    "min_transient_revolutions: 20000, max_transient_revolutions: 20000}}\n"
    "    sweep: {first_max_transient_revolutions: 20000}"), 1))
work = run_dir / "slow"
work.mkdir()
p = smk(work, "--keep-going", *slurm_args, "--set-resources", "sweep_chunk:runtime=1", "--",
        "results/sweeps/norub.nc", "results/sweeps/rub.nc", config=slow)
out = p.stdout + p.stderr
assert p.returncode != 0, out[-3000:]
assert "Error in rule sweep_chunk" in out and "logs/sweep_chunk/rub" in out, out[-3000:]
assert (work / "results" / "sweeps" / "norub.nc").exists(), out[-3000:]  # the other study completes
assert not (work / "results" / "sweeps" / "rub.nc").exists()
slurm_logs = [f for f in (work / ".snakemake" / "slurm_logs").rglob("*.log") if "rub" in str(f.parent)]
assert any("TIME LIMIT" in f.read_text() for f in slurm_logs), [f.read_text()[-500:] for f in slurm_logs]
print("a job over its time limit is ended by SLURM and reported with its log; the other study completes")

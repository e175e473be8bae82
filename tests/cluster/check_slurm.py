"""Run the tiny study locally and through SLURM, compare; then inject a failing case."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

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
    a = xr.load_dataset(local / "results" / "sweeps" / f"{study}.nc")
    b = xr.load_dataset(slurm / "results" / "sweeps" / f"{study}.nc")
    for var in ("peak_to_peak", "poincare_common", "regime_code"):
        np.testing.assert_array_equal(a[var].values, b[var].values)
print("SLURM and local gathered datasets are equal")

# an injected bad case: a negative SFD clearance in one study fails its chunk jobs on SLURM
bad = run_dir / "bad.yaml"
bad.write_text(TINY.read_text().replace("case: {rub: {enabled: true, k_c: 1.0e9}}",
                                        "case: {rub: {enabled: true, k_c: 1.0e9}, sfd: {clearance: -1.0}}"))
work = run_dir / "bad"
work.mkdir()
p = smk(work, "--keep-going", *slurm_args, "results/sweeps/norub.nc", "results/sweeps/rub.nc", config=bad)
out = p.stdout + p.stderr
assert p.returncode != 0
assert "sweep_chunk" in out and "logs/sweep_chunk/rub" in out, out[-3000:]
assert (work / "results" / "sweeps" / "norub.nc").exists()  # the other study's outputs survive
assert not (work / "results" / "sweeps" / "rub.nc").exists()
print("the failing SLURM job is reported with its log path; the other jobs' outputs survive")

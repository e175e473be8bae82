"""Step convergence as an output (study/convergence.py): a sweep's speed rerun alone from the state it
started from, at the same step (the same numbers to the bit) and at a finer one (the same state,
converging), and the table that sets the two side by side."""
import numpy as np
import pytest
import yaml

from rotorstudy.study.convergence import (ConvergenceOptions, changed_speeds, convergence_markdown, convergence_rows,
                                          finer_case, read_rows, rerun_speed, sample_speeds, summary)
from rotorstudy.study.sweep import sweep_chunk

from test_jump import _case, rig_doc

SPEEDS = [6000.0, 7800.0, 9600.0, 10200.0]


@pytest.fixture(scope="module")
def jump_sweep(tmp_path_factory):
    path = tmp_path_factory.mktemp("conv") / "rig.yaml"
    path.write_text(yaml.safe_dump(rig_doc()))
    case = _case(path)
    return case, sweep_chunk(case, SPEEDS, 400.0, "jump/up").expand_dims(branch=["up"])


def test_a_speed_rerun_from_its_kept_start_at_the_same_step_is_the_sweeps_own_to_the_bit(jump_sweep):
    """The run-up's third speed (on the upper branch of the jump, reached only through the two
    before it) run alone from its kept start with the study's step gives the sweep's own record:
    the start is the state the sweep had there."""
    case, ds = jump_sweep
    alone = rerun_speed(case, ds, 9600.0, 1, "jump/again")
    for var in ("peak_to_peak", "settle_residual", "transient_revolutions", "verdict"):
        np.testing.assert_array_equal(alone[var].isel(rpm=0).values, ds[var].isel(branch=0).sel(rpm=9600.0).values)


def test_a_finer_step_from_the_same_start_keeps_the_branch_and_converges(jump_sweep):
    """At twice and four times the steps per revolution from the same start: the same class and
    verdict, the peak-to-peak within 0.1 % of the study's at both (the step error and what the
    settled test leaves of a transient), and the local error estimate falling with the step."""
    case, ds = jump_sweep
    fine = {f: rerun_speed(case, ds, 9600.0, f, "jump/fine") for f in (2, 4)}
    pp = ds["peak_to_peak"].isel(branch=0).sel(rpm=9600.0).values.max()
    change = {f: abs(fine[f]["peak_to_peak"].isel(rpm=0).values.max() / pp - 1) for f in fine}
    rows = convergence_rows("jump", ds, fine[4].expand_dims(branch=["up"]))
    assert all(r["same_class"] and r["same_verdict"] for r in rows)
    assert max(change.values()) < 1e-3, change
    assert rows[0]["local_error_fine"] < rows[0]["local_error_coarse"] / 8  # third order per step: 64-fold
    assert rows[0]["steps_fine"] == 4 * rows[0]["steps_coarse"]


def test_the_sample_and_the_options():
    import xarray as xr

    ds = xr.Dataset({"diverged": (("branch", "rpm"), np.array([[False, True, False, False, False]]))},
                    coords={"rpm": [1.0, 2.0, 3.0, 4.0, 5.0], "branch": ["up"]})
    assert sample_speeds(ds, ConvergenceOptions(every=2)) == [1.0, 3.0, 5.0]
    assert sample_speeds(ds, ConvergenceOptions(every=1)) == [1.0, 3.0, 4.0, 5.0]
    for bad in (dict(every=0), dict(factor=1), dict(every=2.5), dict(factor=True)):
        with pytest.raises(ValueError, match="convergence"):
            ConvergenceOptions(**bad)
    doc = finer_case({"engine": "e.yaml", "integration": {"steps_per_revolution": 128}}, 4)
    assert doc["integration"]["steps_per_revolution"] == 512
    assert doc["integration"]["max_time_step"] == pytest.approx(2.5e-5 / 4)


def test_the_table_says_what_changed_and_reads_back(tmp_path):
    rows = [dict(study="s", rpm=100.0, node=5, class_coarse="period-1", class_fine="period-1", same_class=True,
                 verdict_coarse="settled", verdict_fine="settled", same_verdict=True, peak_to_peak_coarse_m=1e-5,
                 peak_to_peak_fine_m=1.002e-5, peak_to_peak_change=0.002, local_error_coarse=1e-6,
                 local_error_fine=1e-8, steps_coarse=256, steps_fine=1024),
            dict(study="s", rpm=200.0, node=5, class_coarse="period-1", class_fine="chaotic", same_class=False,
                 verdict_coarse="steady_irregular", verdict_fine="settled", same_verdict=False,
                 peak_to_peak_coarse_m=1e-5, peak_to_peak_fine_m=2e-5, peak_to_peak_change=1.0,
                 local_error_coarse=1e-6, local_error_fine=1e-8, steps_coarse=256, steps_fine=1024)]
    s = summary(rows)
    assert s["same_class"] == 0.5 and s["same_verdict"] == 0.5 and s["largest_periodic_change"] == 0.002
    assert changed_speeds(rows, "s") == [200.0]
    text = convergence_markdown(rows, ["s"])
    assert "| s | 2 | 50.0 % | 50.0 % | 0.2 % | 200 |" in text
    from rotorstudy.io import write_csv
    from rotorstudy.study.convergence import CONVERGENCE_FIELDS

    write_csv(tmp_path / "t.csv", rows, CONVERGENCE_FIELDS, ["test"])
    assert read_rows(tmp_path / "t.csv") == rows

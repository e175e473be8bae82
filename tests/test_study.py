"""The study layer's helpers, without running the integrator: parameter maps, per-study grids,
resonance peaks, SFD agreement, whirl sense, the steady-state summary."""
import numpy as np
import pytest
import xarray as xr

from rotorstudy.io import read_dataset

from rotorstudy.comparison import parameter_map_rows, steady_state_rows
from rotorstudy.analysis.resonance import resonance_peak
from rotorstudy.study.config import all_studies, chunk_speeds, map_studies, speed_grid
from rotorstudy.study.sfd import sfd_agreement
from rotorstudy.study.sweep import sweep_chunk, whirl_direction

from test_steady_state import DATA

CONFIG = {
    "sweep": {"rpm_start": 6300.0, "rpm_stop": 7200.0, "rpm_step": 150.0, "chunk_size": 4,
              "first_max_transient_revolutions": 100},
    "studies": {"a": {"description": "a", "figures": {}},
                "b": {"description": "b", "figures": {}, "sweep": {"rpm_step": 300.0}}},
    "maps": {"kc": {"description": "k_c map", "parameter": {"key": "rub.k_c", "values": [1e8, 1e9], "label": "k_c"},
                    "variants": {"lin": {"group": "g2", "case": {"rub": {"enabled": True, "friction": 0.3}}}},
                    "sweep": {"rpm_step": 450.0}, "node": 5, "spool": "rotor1"}},
}


def test_maps_expand_into_one_study_per_value_and_variant():
    studies = map_studies(CONFIG)
    assert list(studies) == ["kc__lin__0", "kc__lin__1"]
    assert studies["kc__lin__1"]["case"]["rub"] == {"enabled": True, "friction": 0.3, "k_c": 1e9}
    assert studies["kc__lin__0"]["group"] == "g2" and studies["kc__lin__0"]["figures"] == {}
    assert set(all_studies(CONFIG)) == {"a", "b", "kc__lin__0", "kc__lin__1"}


def test_each_study_has_its_own_speed_grid():
    np.testing.assert_allclose(speed_grid(CONFIG, "a"), 6300.0 + 150.0 * np.arange(7))
    np.testing.assert_allclose(speed_grid(CONFIG, "b"), [6300.0, 6600.0, 6900.0, 7200.0])
    np.testing.assert_allclose(speed_grid(CONFIG, "kc__lin__0"), [6300.0, 6750.0, 7200.0])
    np.testing.assert_allclose(chunk_speeds(CONFIG, "down", 0, "a"), [7200.0, 7050.0, 6900.0, 6750.0])


def test_resonance_peak_is_the_vertex_of_a_parabola():
    speeds = np.arange(9000.0, 12001.0, 250.0)
    amplitude = 5.0 - 1e-6 * (speeds - 10430.0) ** 2
    assert resonance_peak(speeds, amplitude) == pytest.approx(10430.0, abs=1e-6)
    amplitude[3] = np.nan  # a diverged speed is skipped
    assert resonance_peak(speeds, amplitude) == pytest.approx(10430.0, abs=1e-6)


def test_sfd_agreement_counts_close_values_and_trends():
    rows = [dict(step="a", efficiency_x_percent=e, paper_efficiency_percent=p)
            for e, p in [(6.0, 5.9), (40.0, 56.1), (85.0, 90.7)]]
    rows += [dict(step="b", efficiency_x_percent=e, paper_efficiency_percent=p)
             for e, p in [(80.0, 56.2), (70.0, 77.3), (60.0, 81.2)]]
    a = sfd_agreement(rows, "x")
    assert a == dict(within_10_points=3, compared=6, trends_same_sign=1, trends=2)


def test_whirl_direction_of_circles_and_a_line():
    t = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    q = np.stack([np.cos(t), np.sin(t)], axis=1) + 3.0  # about a mean position away from the origin
    v = np.stack([-np.sin(t), np.cos(t)], axis=1)
    assert whirl_direction(q, v) == pytest.approx(1.0)
    assert whirl_direction(q[:, ::-1], v[:, ::-1]) == pytest.approx(-1.0)
    line = np.stack([np.cos(t), np.zeros_like(t)], axis=1)
    assert whirl_direction(line, np.stack([-np.sin(t), np.zeros_like(t)], axis=1)) == pytest.approx(0.0)


def _sweep(settled, diverged, transient, backward=None):
    n = len(settled)
    ds = xr.Dataset(coords={"branch": ["up"], "rpm": 6300.0 + 150.0 * np.arange(n), "node": [5]})
    ds["settled"] = (("branch", "rpm"), np.array([settled], dtype=np.int8))
    ds["diverged"] = (("branch", "rpm"), np.array([diverged], dtype=bool))
    ds["transient_revolutions"] = (("branch", "rpm"), np.array([transient], float))
    ds["settle_residual"] = (("branch", "rpm"), np.full((1, n), 0.001))
    ds["rpm_rotor1"] = (("branch", "rpm"), ds["rpm"].values[None, :])
    ds["regime_code"] = (("branch", "rpm", "node"), np.zeros((1, n, 1), dtype=np.int32))
    ds["whirl_direction"] = (("branch", "rpm", "node"), np.array(backward or [1.0] * n, float)[None, :, None])
    return ds


def test_steady_state_summary_counts_settled_speeds():
    ds = _sweep([1, 1, 0, 0], [False, False, False, True], [30.0, 50.0, 400.0, np.nan])
    (row,) = steady_state_rows({"s": ds})
    assert (row["speeds"], row["diverged"], row["settled"]) == (4, 1, 2)
    assert row["settled_percent"] == pytest.approx(100 * 2 / 3, abs=0.1)
    assert row["transient_median"] == 50.0 and row["transient_max"] == 400.0


def test_parameter_map_rows_find_divergence_and_backward_whirl():
    a = _sweep([1] * 4, [False, False, True, True], [0.0] * 4, backward=[1.0, -0.9, 0.0, 0.0])
    b = _sweep([1] * 4, [False] * 4, [0.0] * 4)
    rows = parameter_map_rows([a, b], [1e8, 1e9], ["lin", "lin"], 5, "rotor1")
    assert rows[0]["diverged"] == 2 and rows[0]["first_diverged_rpm"] == 6600.0
    assert rows[0]["backward_whirl"] == 1 and rows[0]["first_backward_rpm"] == 6450.0
    assert rows[1]["diverged"] == 0 and np.isnan(rows[1]["first_diverged_rpm"])


def test_order_spectrum_puts_a_sinusoid_at_its_order_with_its_amplitude():
    """A record of whole revolutions: a sinusoid of amplitude a at order 2.5 of a 150 Hz spool
    shows a peak of height a at 2.5 (a bin), and orders stop at the maximum asked for."""
    from rotorstudy.study.sweep import order_spectrum

    f_ref, revs, spr = 150.0, 40, 64
    t = np.arange(revs * spr) / (spr * f_ref)
    y = np.column_stack([3e-6 * np.cos(2 * np.pi * 2.5 * f_ref * t + 0.4), 1e-6 * np.sin(2 * np.pi * f_ref * t)])
    orders, amp = order_spectrum(t, y, f_ref, max_order=6.0)
    assert orders[-1] <= 6.0 + 1e-9 and np.allclose(np.diff(orders), 1.0 / revs)
    k = int(np.argmax(amp[:, 0]))
    assert orders[k] == pytest.approx(2.5) and amp[k, 0] == pytest.approx(3e-6, rel=1e-6)
    assert orders[int(np.argmax(amp[:, 1]))] == pytest.approx(1.0) and amp[:, 1].max() == pytest.approx(1e-6, rel=1e-6)


def test_operating_point_is_the_settled_run_with_its_provenance():
    """study.operating_point (the path of `rotorstudy run` and the VC and SFD scripts): a case
    mapping is validated and run to its steady state; the dataset carries the provenance of the
    case, engine and model, and the caller's attributes; the given name is the case's."""
    from pathlib import Path

    from rotorstudy.study.sweep import operating_point

    rig = Path(__file__).parent / "data" / "single_rotor.yaml"
    doc = dict(engine=str(rig), supports=dict(variant="linear"), unbalance=[dict(node=3, value=1e-5)],
               record_nodes=[3], reduction=dict(max_frequency=20000.0))
    ds, system, record = operating_point(doc, 9000.0, "probe", {"evaluation_speed": "a test"})
    assert record.settling.settled and system.case.name == "probe"
    assert float(ds["peak_to_peak"].sel(node=3, direction="y")) == pytest.approx(np.ptp(record.q[:, 1]))
    assert ds.attrs["evaluation_speed"] == "a test" and "name" not in ds.attrs
    assert ds.attrs["model"] == "reduced: fixed-interface component modes up to 20000 Hz"
    assert ds.attrs["model_coordinates"] == system.n < 20
    assert ds.attrs["case_name"] == "probe" and ds.attrs["engine_sha256"] == system.engine.sha256
    with pytest.raises(Exception, match="speed"):
        operating_point(doc, -5.0)


def test_small_things_of_a_case(tmp_path):
    """`rub: {enabled: false}` on an engine without rubs disables nothing and is accepted; the
    step actually used is recorded, and a step raised by max_time_step says so."""
    from rotorstudy.solver import build_system, case_from_dict

    doc = dict(engine=str(DATA / "single_rotor.yaml"), rub=dict(enabled=False), unbalance=[dict(node=3, value=1e-5)],
               record_nodes=[3], integration=dict(steps_per_revolution=64))
    s = build_system(case_from_dict(doc), 3000.0)  # 64 steps of a 20 ms revolution: 312 us > 25 us
    assert s.steps_per_revolution == 800 and "raised by integration.max_time_step" in s.time_step_note()
    ds = sweep_chunk(doc, [3000.0], 200.0, "small")
    assert float(ds["time_step"].values[0]) == pytest.approx(60.0 / 3000.0 / 800)
    assert ds.attrs["steps_per_revolution_requested"] == 64


def test_the_peak_of_a_run_up_that_drops_off_its_branch_is_the_last_speed_before_the_jump():
    """A hardening resonance read on a run-up: the amplitude grows to the fold and falls by more
    than JUMP_FRACTION; a parabola through the drop would put the peak below the fold."""
    speeds = np.arange(11000.0, 13001.0, 250.0)
    amplitude = np.array([10.0, 13.0, 17.0, 23.0, 31.0, 42.0, 59.0, 13.0, 11.0])
    assert resonance_peak(speeds, amplitude) == 12500.0


def test_a_sweep_dataset_is_what_its_declarations_say():
    """Every variable of a sweep chunk is declared once (rotorstudy.io.SWEEP_VARIABLES and its
    two families) with the dimensions, units and meaning it is written with, and every declared
    variable is written; the readers' names (figures, tables, calibration) are declared."""
    import re
    from pathlib import Path

    from rotorstudy.io import SWEEP_VARIABLES, poincare_variable, spool_rpm_variable

    doc = dict(engine=str(DATA / "single_rotor.yaml"), unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
               integration=dict(steps_per_revolution=64))
    ds = sweep_chunk(doc, [3000.0, 3100.0], 200.0, "small")
    for name, var in ds.data_vars.items():
        if name in SWEEP_VARIABLES:
            decl = SWEEP_VARIABLES[name]
        elif name.startswith("poincare_"):
            decl = poincare_variable(name[len("poincare_"):])
        else:
            assert name.startswith("rpm_"), name
            decl = spool_rpm_variable(name[len("rpm_"):])
        assert var.dims == decl.dims, name
        assert var.attrs.get("units") == decl.units, name
        assert var.attrs["long_name"] == decl.long_name.format(n_max=2), (name, var.attrs["long_name"])
    assert set(SWEEP_VARIABLES) <= set(ds.data_vars)
    # what the modules that read sweeps index them by is declared (or a coordinate)
    src = Path(__file__).resolve().parents[1] / "src" / "rotorstudy"
    coords = {"rpm", "node", "direction", "order", "branch", "frequency", "time"}
    for module in ("plots/sweeps.py", "plots/branches.py", "plots/cases.py", "plots/machine.py", "comparison.py",
                   "calibration.py", "study/sfd.py"):
        for name in re.findall(r'(?:sweep|sel|ds|chunk|first|fine|none|case)\["(\w+)"\]', (src / module).read_text()):
            if name in coords or name.startswith(("poincare_", "rpm_", "static_")):
                continue
            assert name in SWEEP_VARIABLES or name in {"displacement", "velocity", "spectrum", "own_order_amplitude",
                                                       "peak_to_peak"}, (module, name)


def test_written_datasets_follow_cf_conventions(tmp_path):
    """A sweep chunk, a gathered sweep and an operating point pass compliance-checker's cf:1.11
    test (no error, no warning, no crash); beyond CF: Conventions, title and history, every
    variable with a long name, and what rotorstudy reads back (:func:`rotorstudy.io.read_dataset`)
    is what it wrote: time in seconds first among its dimensions, the labelled dimensions'
    labels; a gathered sweep stores its study config."""
    from cf_check import assert_cf_clean
    import netCDF4
    import yaml

    from rotorstudy.io import gather_sweep, write_netcdf
    from rotorstudy.study.sweep import operating_point

    doc = dict(engine=str(DATA / "single_rotor.yaml"), unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
               integration=dict(steps_per_revolution=64))
    chunk = tmp_path / "up_chunk0.nc"
    write_netcdf(sweep_chunk(doc, [3000.0], 200.0, "small"), chunk)
    gathered = gather_sweep({"up": [chunk]}, study_config={"sweep": {"rpm_step": 150.0}, "studies": {}})
    write_netcdf(gathered, tmp_path / "small.nc")
    point, _, _ = operating_point(doc, 3000.0, "point")
    write_netcdf(point, tmp_path / "point.nc")
    for name in ("up_chunk0.nc", "small.nc", "point.nc"):
        with netCDF4.Dataset(tmp_path / name) as nc:
            assert nc.getncattr("Conventions") == "CF-1.11"
            assert nc.getncattr("title") and "created by rotorstudy" in nc.getncattr("history")
            for dim in nc.dimensions:
                assert dim in nc.variables, (name, dim)
            for vname, var in nc.variables.items():
                attrs = var.ncattrs()
                if vname in nc.dimensions:
                    assert "_FillValue" not in attrs, (name, vname)
                assert "long_name" in attrs, (name, vname)
                if vname not in nc.dimensions and var.dtype.kind == "f":
                    assert "units" in attrs or "flag_meanings" in attrs, (name, vname)
            if "time" in nc.variables:
                assert nc["time"].getncattr("units").startswith("seconds since ")
                assert nc["displacement"].dimensions[-1] == "time"  # CF's T, Z, Y, X order
    assert_cf_clean(*(tmp_path / name for name in ("up_chunk0.nc", "small.nc", "point.nc")))
    back = read_dataset(tmp_path / "point.nc")
    for name in ("displacement", "velocity", "peak_to_peak", "time", "direction", "node"):
        xr.testing.assert_equal(back[name], point[name])
    assert back["time"].attrs["units"] == "s" and list(back["direction"].values) == ["x", "y"]
    ds = read_dataset(tmp_path / "small.nc")
    assert list(ds["branch"].values) == ["up"] and ds["diverged"].dtype == bool
    assert ds["diverged"].attrs["flag_meanings"] == "finished diverged"
    assert yaml.safe_load(ds.attrs["study_config"])["sweep"]["rpm_step"] == 150.0
    # the chunk's final state (for the next chunk) is dropped; every speed's start is kept (study.convergence)
    assert "final_q" not in ds and ds["start_q"].dims == ("branch", "rpm", "state_dof")


def test_labelled_dimensions_and_time_round_trip_through_cf(tmp_path):
    """cf_dataset and read_dataset are inverses: a two-branch dataset with a labelled direction and
    a time series comes back with its labels, its time in seconds first and its values; a label that
    cannot be a CF flag meaning (a space in it) is refused instead of being written wrong."""
    from rotorstudy.io import cf_dataset, read_dataset, write_netcdf

    ds = xr.Dataset(coords={"branch": ["up", "down"], "time": [0.0, 0.5, 1.0], "direction": ["x", "y"]})
    ds["displacement"] = (("branch", "time", "direction"), np.arange(12.0).reshape(2, 3, 2), {"units": "m"})
    ds["diverged"] = (("branch",), np.array([False, True]))
    write_netcdf(ds, tmp_path / "d.nc")
    back = read_dataset(tmp_path / "d.nc")
    assert list(back["branch"].values) == ["up", "down"] and list(back["direction"].values) == ["x", "y"]
    assert back["displacement"].dims == ("time", "branch", "direction")
    xr.testing.assert_equal(back["displacement"], ds["displacement"].transpose("time", ...))
    assert back["time"].attrs["units"] == "s" and back["diverged"].values.tolist() == [False, True]
    with pytest.raises(ValueError, match="cannot be CF flag meanings"):
        cf_dataset(ds.assign_coords(branch=["run up", "down"]))


def test_a_single_spool_engine_is_labelled_by_its_own_spool(tmp_path):
    """The test rig's only spool is `shaft`: its datasets, sweep axis and figures name it, not
    the paper's rotor1; the waterfall's title is wrapped to the figure, not clipped."""
    from rotorstudy.io import reference_spool
    from rotorstudy.plots import waterfall_figure

    doc = dict(engine=str(DATA / "single_rotor.yaml"), unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
               integration=dict(steps_per_revolution=64))
    ds = sweep_chunk(doc, [3000.0, 3100.0], 200.0, "small")
    assert reference_spool(ds) == "shaft" and ds["rpm"].attrs["long_name"].startswith("shaft")
    gathered = ds.expand_dims(branch=["up"])
    fig = waterfall_figure(gathered, 3, "small", "a study whose description is long enough to need more than "
                                                "one line of the title at the figure's width, as the paper's do")
    ax = fig.axes[0]
    assert "shaft" in ax.get_xlabel() and "rotor1" not in ax.get_xlabel()
    assert "\n" in ax.get_title()
    fig.canvas.draw()
    title = ax.title.get_window_extent()
    assert title.x0 >= 0 and title.x1 <= fig.bbox.width


def test_a_four_speed_bifurcation_diagram_draws_and_names_every_speed():
    """A 4-speed sweep with a settled, an unsettled, a periodic_at_nodes and a diverged speed: each
    is drawn (the settled and periodic_at_nodes speeds' section points, the unsettled one's cross
    and grey points, the diverged one's cross on the axis), every kind is in the legend with
    markers of one size, the step-changed speed marked and named, and the legend lies outside
    the axes (it covers no data); the one-spool title says its spool's revolution. The response
    figure of the same sweep: a marker at every recorded speed, the unsettled one crossed, the
    diverged one a cross on the axis, each named in the legend."""
    from rotorstudy.analysis.regimes import REGIMES, VERDICTS
    from rotorstudy.plots import bifurcation_figure
    from rotorstudy.plots.sweeps import LEGEND_MARKER_SIZE, PERIODIC_AT_NODES_MARK, STEP_CHANGE_MARK, UNSETTLED_MARK

    doc = dict(engine=str(DATA / "single_rotor.yaml"), unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
               integration=dict(steps_per_revolution=64))
    ds = sweep_chunk(doc, [3000.0, 3100.0, 3200.0, 3300.0], 200.0, "small").expand_dims(branch=["up"])
    ds["regime_code"][:] = 0
    ds["verdict"][0] = [VERDICTS.index(v) for v in ("settled", "unsettled", "periodic_at_nodes", "settled")]
    ds["diverged"][0, 3] = True
    ds["regime_code"][0, 3] = REGIMES.index("diverged")
    fig = bifurcation_figure(ds, 3, "shaft", "small", "test", marked=[3100.0])
    ax = fig.axes[0]
    legend = ax.get_legend()
    names = [t.get_text() for t in legend.get_texts()]
    assert names == ["period-1", "diverged", "unsettled", UNSETTLED_MARK, PERIODIC_AT_NODES_MARK, STEP_CHANGE_MARK]
    assert all(h.get_markersize() == LEGEND_MARKER_SIZE for h in legend.legend_handles)
    drawn = {line.get_label(): line for line in ax.get_lines()}
    assert set(np.unique(drawn["period-1"].get_xdata())) == {3000.0, 3200.0}
    assert list(drawn["diverged"].get_xdata()) == [3300.0] and list(drawn[UNSETTLED_MARK].get_xdata()) == [3100.0]
    assert list(drawn[PERIODIC_AT_NODES_MARK].get_xdata()) == [3200.0]
    assert list(drawn[STEP_CHANGE_MARK].get_xdata()) == [3100.0]
    fig.canvas.draw()
    box, axes = legend.get_window_extent(), ax.get_window_extent()
    assert box.y1 <= axes.y0 + 1 and box.y0 >= 0  # below the axes and inside the figure
    # a one-spool rig's section is once per revolution of its spool, not of a "common period of the spools"
    assert "revolution of shaft" in ax.get_title() and "spools" not in ax.get_title()

    from rotorstudy.plots import response_figure

    fig = response_figure(ds, "small", "test")
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert lines["y"].get_marker() == "." and np.isfinite(lines["y"].get_ydata()[:3]).all()  # every record drawn
    assert list(lines["diverged (no record)"].get_xdata()) == [3300.0]
    assert list(lines["unsettled"].get_xdata()) == [3100.0]
    assert {"x", "y", "unsettled", "diverged (no record)"} <= {t.get_text() for t in ax.get_legend().get_texts()}


def test_an_unsettled_cell_of_a_parameter_map_is_not_coloured_as_a_regime():
    """A speed without a steady state at the cap has no regime: in the parameter map its cell is
    light grey (and in the legend as unsettled), not the colour of the regime its last record got."""
    from rotorstudy.analysis.regimes import VERDICTS
    from rotorstudy.plots import parameter_map_figure

    doc = dict(engine=str(DATA / "single_rotor.yaml"), unbalance=[dict(node=3, value=1e-5)], record_nodes=[3],
               integration=dict(steps_per_revolution=64))
    ds = sweep_chunk(doc, [3000.0, 3100.0, 3200.0], 200.0, "small").expand_dims(branch=["up"])
    ds["verdict"][:] = VERDICTS.index("settled")  # this rig's speeds, whatever they reached here
    ds["regime_code"][:] = 0
    ds["verdict"][0, 1] = VERDICTS.index("unsettled")
    spec = {"node": 3, "spool": "shaft", "parameter": {"label": "k_c (N/m)", "key": "rub.k_c"}, "description": "test"}
    fig = parameter_map_figure([ds], [1e9], ["rig"], spec)
    cells = {c.get_label(): c.patches for c in fig.axes[0].containers}
    assert [p.get_x() + p.get_width() / 2 for p in cells["unsettled"]] == pytest.approx([3100.0])
    assert np.allclose(cells["unsettled"][0].get_facecolor()[:3], 0.8)
    assert all(abs(p.get_x() + p.get_width() / 2 - 3100.0) > 1 for lab, ps in cells.items() if lab != "unsettled"
               for p in ps)


def _map_sweep(speeds, codes, verdicts, diverged=()):
    """A one-branch sweep of the single-rotor rig's shape with the given regime codes and verdicts."""
    import xarray as xr

    from rotorstudy.analysis.regimes import VERDICTS

    n = len(speeds)
    ds = xr.Dataset(coords={"branch": ["up"], "rpm": np.asarray(speeds, float), "node": [4]})
    ds["rpm_shaft"] = ("rpm", np.asarray(speeds, float))
    ds["regime_code"] = (("branch", "rpm", "node"), np.asarray(codes, np.int8).reshape(1, n, 1))
    ds["verdict"] = (("branch", "rpm"), np.array([[VERDICTS.index(v) for v in verdicts]], np.int8))
    ds["diverged"] = (("branch", "rpm"), np.isin(np.arange(n), diverged).reshape(1, n))
    return ds


@pytest.mark.parametrize("speeds", [[3000.0, 4500.0, 6000.0, 7500.0],
                                    [float(r) for r in np.arange(3000.0, 30001.0, 1500.0)]])
def test_a_parameter_map_of_any_size_draws_touching_cells_and_a_legend_off_the_axes(speeds):
    """The example rig's rub-stiffness map (19 speeds, two values) and a 4-speed variant: every
    speed is a cell spanning its speed step, neighbours touching (no gaps), 0.8 of a row high; a
    diverged speed a hatched cell with a cross, unsettled grey, each kind once in the legend with
    a swatch of the legend's own size; the legend lies below the axes and their x label, over
    neither."""
    from rotorstudy.analysis.regimes import REGIMES
    from rotorstudy.plots import parameter_map_figure

    n = len(speeds)
    codes = [REGIMES.index("period-1")] * n
    codes[1] = REGIMES.index("chaotic")
    verdicts = ["settled"] * n
    verdicts[2] = "unsettled"
    sweeps = [_map_sweep(speeds, codes, verdicts), _map_sweep(speeds, codes, verdicts, diverged=[n - 1])]
    sweeps[1]["regime_code"][0, n - 1, 0] = REGIMES.index("diverged")
    spec = {"node": 4, "spool": "shaft", "parameter": {"label": "rub stiffness k_c (N/m)", "key": "rub.k_c"},
            "description": "rub rig: rub stiffness against speed"}
    fig = parameter_map_figure(sweeps, [1e8, 1e9], ["nonlinear", "nonlinear"], spec)
    ax = fig.axes[0]
    cells = sorted((p for c in ax.containers for p in c.patches), key=lambda p: (p.get_y(), p.get_x()))
    assert len(cells) == 2 * n
    for row in (cells[:n], cells[n:]):
        for a, b in zip(row, row[1:]):
            assert a.get_x() + a.get_width() == pytest.approx(b.get_x())  # touching
        assert [p.get_x() + p.get_width() / 2 for p in row] == pytest.approx(speeds)
        assert all(p.get_height() == pytest.approx(0.8) for p in row)
    legend = fig.legends[0]
    texts = [t.get_text() for t in legend.get_texts()]
    assert {"period-1", "chaotic", "unsettled", "diverged"} <= set(texts) and len(texts) == len(set(texts))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    assert box.y1 < ax.xaxis.label.get_window_extent(renderer).y0 and box.y1 < ax.get_window_extent(renderer).y0
    assert box.y0 >= 0 and box.x0 >= 0 and box.x1 <= fig.bbox.width
    assert all(h.get_window_extent(renderer).height < 20 for h in legend.legend_handles)


def test_the_results_directory_keeps_other_configs_apart(tmp_path):
    """results/ for the paper's config alone (or none given); results/<last file's stem> for any
    other or merged config; the config's own ``results`` key wins."""
    from pathlib import Path

    from rotorstudy.study.config import results_directory

    ROOT = Path(__file__).resolve().parents[1]
    paper = ROOT / "config" / "config.yaml"
    assert results_directory({}, [], ROOT) == "results"
    assert results_directory({}, [paper], ROOT) == "results"
    assert results_directory({}, [paper, tmp_path / "changes.yaml"], ROOT) == "results/changes"
    assert results_directory({}, [tmp_path / "my_study.yaml"], ROOT) == "results/my_study"
    assert results_directory({"results": "out/a"}, [paper, tmp_path / "b.yaml"], ROOT) == "out/a"


def test_the_dominant_class_of_a_paper_interval_does_not_depend_on_the_hash_seed():
    """Fig 16a's first interval once held as many periodic as quasi-periodic speeds: the
    dominant class then came from a set's order of strings, which changes with the
    interpreter's hash seed. Both are reported, the same in every interpreter."""
    import os
    import subprocess
    import sys

    code = ("from rotorstudy.comparison import compare_with_paper\n"
            "labels = ['chaotic', 'period-1', 'quasi-periodic', 'period-2', 'quasi-periodic', 'chaotic']\n"
            "r = compare_with_paper('f', [1, 2, 3, 4, 5, 6], labels, {'intervals': [[1, 6, 'periodic']]})\n"
            "print(r['intervals'][0]['ours_dominant'], r['intervals'][0]['agreement'])\n")
    seen = set()
    for seed in range(8):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                             env={**os.environ, "PYTHONHASHSEED": str(seed)})
        seen.add(out.stdout.strip())
    assert seen == {"chaotic / periodic / quasi-periodic 0.3333333333333333"}

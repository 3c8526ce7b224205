"""Results as labelled data: Simulation.to_xarray (and netCDF), SweepResult.to_pandas,
scipy-like status and message, and sweep progress reports."""

import sys

import numpy as np
import pytest

import rwiv


# The free nodes of the 10-element Table-1 cable with its damper at 3 m.
CONFORMING_N10 = np.array([3.0, 21.0, 39.0, 57.0, 75.0, 90.0, 105.0, 120.0, 135.0])


def test_simulation_to_xarray_and_netcdf(small, tmp_path):
    xr = pytest.importorskip("xarray")
    r = rwiv.simulate(small, 9.0, control="passive")
    assert r.status == 0 and r.success and "reached its end time, t = 5 s" in r.message
    ds = r.to_xarray()
    n_t, nu, ne = len(r.t), small.cable.elements - 1, small.cable.elements
    assert dict(ds.sizes) == {"time": n_t, "node_x": nu, "element_x": ne}
    # Positions [m]: the mesh puts a node at the damper (3 m) and at midspan,
    # uniform between them: one 3 m element, four of 18 m, five of 15 m.
    nodes = np.concatenate([[0.0], CONFORMING_N10, [150.0]])
    np.testing.assert_allclose(ds.node_x, CONFORMING_N10, rtol=1e-13)
    np.testing.assert_allclose(ds.element_x, 0.5 * (nodes[1:] + nodes[:-1]), rtol=1e-13)
    for name, unit in [("midspan", "m"), ("force", "N"), ("displacement", "m"), ("velocity", "m/s"),
                       ("rivulet_angle", "rad"), ("rivulet_rate", "rad/s")]:
        assert ds[name].attrs["units"] == unit, name
    np.testing.assert_array_equal(ds.displacement.values, r.displacement)
    # The midspan of N = 10 is node 5; its velocity integrates to its displacement.
    u5 = ds.displacement.sel(node_x=75.0).values
    np.testing.assert_array_equal(u5, r.midspan)
    v5 = ds.velocity.sel(node_x=75.0).values
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (v5[1:] + v5[:-1]) * np.diff(r.t))])
    np.testing.assert_allclose(u5 - u5[0], integral, rtol=0, atol=2e-3 * np.abs(u5).max())
    assert ds.attrs["cable.tension"] == small.cable.tension
    assert ds.attrs["wind_speed_mps"] == 9.0 and ds.attrs["case"] == "passive"
    assert ds.attrs["method"] == r.method and ds.attrs["n_rhs"] == r.n_rhs
    assert ds.attrs["rwiv_version"] == rwiv.__version__
    path = tmp_path / "run.nc"
    ds.to_netcdf(path, engine="scipy")
    back = xr.open_dataset(path, engine="scipy")
    np.testing.assert_array_equal(back.rivulet_rate.values, r.rivulet_rate)
    assert back.attrs["damper.coefficient"] == "optimal"
    back.close()


def test_sweep_to_pandas_has_proper_dtypes_and_marks_failures(small):
    pd = pytest.importorskip("pandas")
    p = small.copy()
    # With DOPRI5 at N = 50 and this budget only the damped case fails.
    p.cable.elements = 50
    p.solver.method = "dopri5"
    p.solver.max_steps = 2000
    p.simulation.duration_s = 10.0
    r = rwiv.sweep(p, [9.0], ["none", "passive"], progress=False)
    assert list(r.success) == [True, False]
    df = r.to_pandas()
    assert list(df.columns) == list(rwiv.SWEEP_COLUMNS)
    assert isinstance(df["case"].dtype, pd.CategoricalDtype)
    assert str(df["n_rhs"].dtype) == "Int64" and df["n_rhs"].isna().tolist() == [False, True]
    assert str(df["settled"].dtype) == "boolean" and pd.isna(df["settled"][1])
    assert df["peak_midspan_m"].dtype == np.float64 and np.isnan(df["peak_midspan_m"][1])
    assert df["status"][1].startswith("error: more than 2000 steps")
    assert df["n_rhs"][0] == r.n_rhs[0]


def test_missing_extras_are_named(small, monkeypatch):
    r = rwiv.simulate(small, 9.0, full=False)
    t = rwiv.sweep(small, [9.0], ["none"], progress=False)
    monkeypatch.setitem(sys.modules, "xarray", None)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"pip install rwiv\[xarray\]"):
        r.to_xarray()
    with pytest.raises(ImportError, match=r"pip install rwiv\[pandas\]"):
        t.to_pandas()


def test_an_unsettled_run_says_so(small):
    p = small.copy()
    p.simulation.duration_s = 30.0
    r = rwiv.simulate(p, 9.0, full=False)
    assert r.success and not r.summary()["settled"]
    assert "has not settled" in r.message


def test_sweep_progress_is_reported_and_can_stop_it(small):
    calls = []
    r = rwiv.sweep(small, [8.0, 9.0, 10.0], ["none", "passive"], progress=lambda d, n: calls.append((d, n)))
    assert len(r) == 6
    assert calls[-1] == (6, 6) and all(n == 6 for _, n in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    # Not interactive under pytest: no bar, no calls.
    rwiv.sweep(small, [9.0], ["none"])

    class Enough(Exception):
        pass

    def stop(done, total):
        if done >= 1:
            raise Enough

    long = small.copy()
    long.simulation.duration_s = 2000.0
    long.solver.method = "dopri5"
    with pytest.raises(Enough):
        rwiv.sweep(long, [8.0, 9.0, 10.0, 11.0], ["passive"], threads=1, progress=stop)


def test_a_tqdm_bar_when_asked(small, capsys):
    pytest.importorskip("tqdm")
    rwiv.sweep(small, [9.0], ["none", "passive"], progress=True)
    err = capsys.readouterr().err
    assert "rwiv sweep" in err and "2/2" in err


def test_the_notebook_example_runs(tmp_path, monkeypatch):
    pytest.importorskip("xarray")
    pytest.importorskip("matplotlib")
    import runpy

    from conftest import ROOT

    monkeypatch.setattr(sys, "argv", ["labelled_results.py", "--out", str(tmp_path)])
    runpy.run_path(str(ROOT / "examples/labelled_results.py"), run_name="__main__")
    assert (tmp_path / "passive_9mps.nc").stat().st_size > 100_000
    assert (tmp_path / "labelled_results.png").exists()

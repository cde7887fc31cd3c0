"""flexdyn.sweep: the grid forms, results that do not depend on the back end (serial, process pool,
a Dask LocalCluster), failures that never stop a sweep, and the refusals."""
import os
import sys

import numpy as np
import pytest

import flexdyn
from flexdyn.experiments import _common as C



def seed_arm_case(stiffness, backlash, seed):
    """0.02 s of the seed arm falling from a random pose (the seed draws it); its tool's height."""
    cm, _ = C.seed_arm("8.2", backlash=backlash)
    params = {}
    for j in cm.compliant_joints:
        p = cm.params(j)
        p.K_r = np.asarray(p.K_r) * stiffness
        params[j] = p
    sm = flexdyn.SmallDeformationModel(flexdyn.CompliantModel(cm.rigid, params))
    q0 = np.random.default_rng(seed).uniform(-0.5, 0.5, 6)
    res = flexdyn.simulate(sm, sm.undeformed_state(q0), np.zeros(sm.nx), np.linspace(0, 0.02, 5), None)
    tool, _, _ = C.tool_poses(sm, res.q)
    return {"z_end": float(tool[-1, 2]), "path": tool}


def failing_case(a, seed):
    if a == 2:
        raise ValueError(f"case a = {a} is refused")
    if a == 3:
        os._exit(3)  # a worker that dies (a crash in native code)
    return a + np.random.default_rng(seed).uniform()


GRID = {"stiffness": [0.8, 1.2], "backlash": [0.0, 2e-4]}


def comparable(df):
    return df.drop(columns=["wall_time"])


def same(a, b):
    assert list(a.columns) == list(b.columns)
    for c in a.columns:
        for x, y in zip(a[c], b[c]):
            if isinstance(x, float) and np.isnan(x):
                assert isinstance(y, float) and np.isnan(y)
            else:
                assert np.array_equal(np.asarray(x), np.asarray(y)), c


def test_the_grid_forms(pandas):
    pd = pandas
    assert flexdyn.sweeps.cases({"a": [1, 2], "b": ["x", "y"]}) == [
        {"a": 1, "b": "x"}, {"a": 1, "b": "y"}, {"a": 2, "b": "x"}, {"a": 2, "b": "y"}]
    assert flexdyn.sweeps.cases([{"a": 1}, {"a": 5}]) == [{"a": 1}, {"a": 5}]
    assert flexdyn.sweeps.cases(pd.DataFrame({"a": [3, 4]})) == [{"a": 3}, {"a": 4}]
    d1 = flexdyn.random_design({"k": ("uniform", 0.8, 1.2), "b": ("loguniform", 1e-5, 1e-3), "m": [1, 2, 3],
                                "n": ("normal", 0, 1), "f": lambda rng: rng.integers(10)}, 200, seed=4)
    d2 = flexdyn.random_design({"k": ("uniform", 0.8, 1.2), "b": ("loguniform", 1e-5, 1e-3), "m": [1, 2, 3],
                                "n": ("normal", 0, 1), "f": lambda rng: rng.integers(10)}, 200, seed=4)
    assert d1.equals(d2) and len(d1) == 200
    assert d1["k"].between(0.8, 1.2).all() and d1["b"].between(1e-5, 1e-3).all()
    assert set(d1["m"]) == {1, 2, 3} and abs(d1["n"].mean()) < 0.3
    assert flexdyn.case_seed(7, 3) == flexdyn.case_seed(7, 3) != flexdyn.case_seed(7, 4) != flexdyn.case_seed(8, 3)


def test_serial_process_pool_and_local_cluster_give_the_same_numbers(distributed):
    serial = flexdyn.sweep(seed_arm_case, GRID, workers=1, progress=False, seed=11)
    pool = flexdyn.sweep(seed_arm_case, GRID, workers=2, progress=False, seed=11, chunksize=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc, \
            distributed.Client(lc) as client:
        cluster = flexdyn.sweep(seed_arm_case, GRID, client=client, progress=False, seed=11)
        by_address = flexdyn.sweep(seed_arm_case, {"stiffness": [0.8], "backlash": [0.0]},
                                   client=lc.scheduler_address, progress=False, seed=11)
    assert by_address["z_end"][0] == serial["z_end"][0]
    assert len(serial) == 4 and serial["error"].isna().all()
    assert list(serial.columns) == ["stiffness", "backlash", "z_end", "path", "seed", "wall_time", "error"]
    assert list(serial["stiffness"]) == [0.8, 0.8, 1.2, 1.2] and serial["path"][0].shape == (5, 3)
    same(comparable(serial), comparable(pool))
    same(comparable(serial), comparable(cluster))
    # the seeds are the cases' own: another sweep seed moves every case
    other = flexdyn.sweep(seed_arm_case, GRID, workers=1, progress=False, seed=12)
    assert not np.any(other["z_end"].to_numpy() == serial["z_end"].to_numpy())
    assert (serial["wall_time"] > 0).all()


def test_a_failing_case_or_a_dying_worker_never_stops_the_sweep(pandas):
    df = flexdyn.sweep(failing_case, {"a": [1, 2, 3, 4]}, workers=2, progress=False, seed=1)
    assert df["error"][1] == "ValueError: case a = 2 is refused"
    assert "ValueError" in df["traceback"][1] and "failing_case" in df["traceback"][1]
    assert "worker process died" in df["error"][2]
    ok = df[df["error"].isna()]
    assert list(ok["a"]) == [1, 4]
    assert np.allclose(ok["result"], [1 + np.random.default_rng(flexdyn.case_seed(1, 0)).uniform(),
                                      4 + np.random.default_rng(flexdyn.case_seed(1, 3)).uniform()])
    serial = flexdyn.sweep(failing_case, {"a": [1, 2, 4]}, workers=1, progress=False)
    assert serial["error"].notna().sum() == 1


def test_lambdas_and_functions_without_a_seed(pandas):
    df = flexdyn.sweep(lambda x, y: x * y, {"x": [1, 2], "y": [10]}, workers=2, progress=False)
    assert list(df["result"]) == [10, 20] and "seed" not in df.columns


def test_progress_is_shown_when_asked_and_silent_otherwise(pandas, capsys):
    flexdyn.sweep(lambda x: x, {"x": [1, 2, 3]}, workers=1, progress="always")
    err = capsys.readouterr().err
    assert "sweep" in err and "3/3" in err
    flexdyn.sweep(lambda x: x, {"x": [1, 2, 3]}, workers=1, progress=True)  # pytest: not a terminal
    flexdyn.sweep(lambda x: x, {"x": [1, 2, 3]}, workers=1, progress=False)
    assert capsys.readouterr().err == ""


def test_the_refusals(pandas):
    with pytest.raises(TypeError, match="grid must be a dict of lists"):
        flexdyn.sweep(lambda x: x, 5)
    with pytest.raises(TypeError, match=r"grid\['x'\] must be a list"):
        flexdyn.sweep(lambda x: x, {"x": 3})
    with pytest.raises(ValueError, match="workers must be a positive integer"):
        flexdyn.sweep(lambda x: x, {"x": [1]}, workers=0)
    with pytest.raises(ValueError, match="parameter 'seed'"):
        flexdyn.sweep(lambda seed: seed, [{"seed": 1}])
    with pytest.raises(TypeError, match="progress must be"):
        flexdyn.sweep(lambda x: x, {"x": [1]}, progress="sometimes")
    with pytest.raises(ValueError, match="unknown distribution 'gamma'"):
        flexdyn.random_design({"x": ("gamma", 1, 2)}, 3)


def test_a_missing_optional_dependency_names_its_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"flexdyn.sweep needs the Python package 'pandas'.*flexdyn\[sweep\]"):
        flexdyn.sweep(lambda x: x, {"x": [1]})
    monkeypatch.setitem(sys.modules, "meshcat.geometry", None)
    from flexdyn.viz import Viewer

    with pytest.raises(ImportError, match=r"flexdyn\[viz\]"):
        Viewer(flexdyn.load_urdf(flexdyn.models_dir() / "planar_2r.urdf"))

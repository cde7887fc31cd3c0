"""The wheel: `python -m build` makes one; installed into a fresh virtual environment (nothing but
pip there), flexdyn imports with numpy alone, loads a shipped URDF and simulates the compliant seed
arm, names the extra a sweep needs; with flexdyn[sweep] installed, a sweep of two cases runs on a
process pool. Slow (a compile of the extension, ccache-backed, and a pip install from PyPI)."""
import os
import pathlib
import shutil
import subprocess
import sys
import venv

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]

SMOKE_CORE = r"""
import sys, numpy as np, flexdyn
assert "pandas" not in sys.modules and "meshcat" not in sys.modules, "the core import pulled in an extra"
assert "site-packages" in flexdyn.__file__, flexdyn.__file__
cm = flexdyn.load_compliant_urdf(flexdyn.models_dir() / "seed_elbow_6dof.urdf")
sm = flexdyn.SmallDeformationModel(cm)
x0 = flexdyn.static_deflection(sm, np.zeros(6)).q
res = flexdyn.simulate(sm, x0, np.zeros(sm.nx), np.linspace(0, 0.05, 6), None)
print("simulated", res.q.shape, res.stats.method)
try:
    flexdyn.sweep(lambda a: a, {"a": [1, 2]})
except ImportError as e:
    print("needs:", e)
"""

SMOKE_SWEEP = r"""
import numpy as np, flexdyn
cm = flexdyn.load_compliant_urdf(flexdyn.models_dir() / "seed_elbow_6dof.urdf")
def case(backlash, seed):
    params = {j: cm.params(j) for j in cm.compliant_joints}
    for p in params.values():
        p.backlash = backlash
    sm = flexdyn.SmallDeformationModel(flexdyn.CompliantModel(cm.rigid, params))
    q0 = np.random.default_rng(seed).uniform(-0.3, 0.3, 6)
    res = flexdyn.simulate(sm, sm.undeformed_state(q0), np.zeros(sm.nx), np.linspace(0, 0.02, 3), None)
    return {"x_end": float(res.q[-1, 0])}
if __name__ == "__main__":
    df = flexdyn.sweep(case, {"backlash": [0.0, 1e-4]}, workers=2, progress=False)
    assert df["error"].isna().all(), df["error"].tolist()
    print("swept", len(df), "cases")
"""


def clean_env():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    ccache = shutil.which("ccache")
    if ccache:  # the same compile commands as `make python`: objects come from the cache
        env.update(CMAKE_CXX_COMPILER_LAUNCHER=ccache, CCACHE_BASEDIR=str(REPO),
                   CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime")
    return env


def run(cmd, cwd, env, timeout):
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r.stdout


def test_the_wheel_installs_into_a_fresh_environment_and_runs(tmp_path):
    if shutil.which("ccache") is None and os.environ.get("CI", "").lower() != "true":
        pytest.skip("no ccache: the wheel's compile would take minutes (CI runs it)")
    env = clean_env()
    dist = tmp_path / "dist"
    run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(dist)], REPO, env, 1800)
    wheels = list(dist.glob("flexdyn-*.whl"))
    assert len(wheels) == 1, wheels
    import zipfile

    names = zipfile.ZipFile(wheels[0]).namelist()
    for part in ("flexdyn/__init__.py", "flexdyn/sweeps.py", "flexdyn/viz/__init__.py", "flexdyn/_core.pyi",
                 "flexdyn/models/seed_elbow_6dof.urdf", "flexdyn/experiments/seed_ch8.py"):
        assert part in names, f"{part} is not in the wheel"
    assert any(n.startswith("flexdyn/_core") and n.endswith(".so") for n in names)

    where = tmp_path / "venv"
    venv.create(where, with_pip=True)
    py = str(where / "bin" / "python")
    pip = [py, "-m", "pip", "install", "-q", "--disable-pip-version-check"]
    run(pip + [str(wheels[0])], tmp_path, env, 900)
    (tmp_path / "smoke_core.py").write_text(SMOKE_CORE)
    out = run([py, "smoke_core.py"], tmp_path, env, 300)
    assert "simulated (6, 42)" in out
    assert "needs: flexdyn.sweep needs the Python package 'pandas'" in out and "flexdyn[sweep]" in out
    run(pip + [f"{wheels[0]}[sweep]"], tmp_path, env, 900)
    (tmp_path / "smoke_sweep.py").write_text(SMOKE_SWEEP)
    assert "swept 2 cases" in run([py, "smoke_sweep.py"], tmp_path, env, 300)

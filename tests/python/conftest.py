"""Shared fixtures: the reference libraries (test-only), robot paths, random URDF trees."""
import importlib
import os
import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
MODELS = REPO / "models"


from flexdyn.reference_data import example_robot_data_dir as robots_dir  # noqa: E402


def _missing(what):
    """Skip when a test-only reference is absent, except in CI (CI=true), which installs them."""
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"{what} is not installed, and CI must run the cross-checks (scripts/install-deps.sh)")
    pytest.skip(f"{what} is not installed: cross-checks skipped")


def _reference(module, what):
    """The test-only reference library `module`, or a skip (a failure in CI) naming `what`."""
    try:
        return importlib.import_module(module)
    except ImportError:  # pragma: no cover - CI installs them
        _missing(what)


@pytest.fixture(scope="session")
def pin():
    return _reference("pinocchio", "Pinocchio (pip install pin)")


@pytest.fixture(scope="session")
def mujoco():
    return _reference("mujoco", "MuJoCo (pip install mujoco)")


@pytest.fixture(scope="session")
def pandas():
    return _reference("pandas", "pandas (pip install 'flexdyn[sweep]')")


@pytest.fixture(scope="session")
def distributed():
    return _reference("distributed", "Dask's distributed (pip install 'flexdyn[sweep]')")


@pytest.fixture(scope="session")
def meshcat():
    return _reference("meshcat", "meshcat (pip install 'flexdyn[viz]')")


@pytest.fixture(scope="session")
def robots():
    d = robots_dir()
    if d is None:
        _missing("example-robot-data (pip install example-robot-data)")
    return d


def random_inertial_xml(rng, rpy=None):
    """An <inertial> with random mass, CoM and principal moments satisfying the triangle inequality."""
    a, b = rng.uniform(0.01, 0.2, 2)
    c = rng.uniform(abs(a - b) + 1e-3, a + b)
    m = rng.uniform(0.2, 3.0)
    cxyz = " ".join(f"{x:.6f}" for x in rng.uniform(-0.2, 0.2, 3))
    crpy = " ".join(f"{x:.6f}" for x in (rng.uniform(-np.pi, np.pi, 3) if rpy is None else rpy))
    return (f'<inertial><origin xyz="{cxyz}" rpy="{crpy}"/><mass value="{m:.6f}"/><inertia ixx="{a:.6f}" '
            f'ixy="0" ixz="0" iyy="{b:.6f}" iyz="0" izz="{c:.6f}"/></inertial>')


def random_tree_urdf(rng, n_links=12, name="random_tree"):
    """A random kinematic tree as URDF text: revolute, continuous, prismatic and fixed joints,
    random axes, origins and physically valid inertias."""
    links = ["base"]
    parts = [f'<robot name="{name}">', '<link name="base"><inertial><mass value="1.0"/>'
             '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>']
    kinds = ["revolute", "revolute", "continuous", "prismatic", "fixed"]
    for i in range(1, n_links + 1):
        parent = links[rng.integers(0, len(links))]
        child = f"link{i}"
        kind = kinds[rng.integers(0, len(kinds))]
        xyz = " ".join(f"{x:.6f}" for x in rng.uniform(-0.5, 0.5, 3))
        rpy = " ".join(f"{x:.6f}" for x in rng.uniform(-np.pi, np.pi, 3))
        axis = rng.normal(size=3)
        if rng.uniform() < 0.4:  # often an axis along a coordinate axis
            axis = np.eye(3)[rng.integers(0, 3)]
        axis /= np.linalg.norm(axis)
        ax = " ".join(f"{x:.9f}" for x in axis)
        parts.append(f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
                     f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{ax}"/>'
                     f'<limit lower="-2.5" upper="2.5" effort="10" velocity="5"/></joint>')
        parts.append(f'<link name="{child}">{random_inertial_xml(rng)}</link>')
        links.append(child)
    parts.append("</robot>")
    return "\n".join(parts)


def pytest_report_header(config):
    """Which flexdyn the tests import: `make test-python` puts the Release build's package first."""
    import flexdyn

    return f"flexdyn: {pathlib.Path(flexdyn._core.__file__).absolute()}"

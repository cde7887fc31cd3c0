"""The bindings as a user meets them: every public name documented with its argument names, the
type stubs shipped with the package and accepted by a type checker, array arguments of any layout
converted correctly or refused with ArgumentError."""
import importlib.util
import inspect
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import flexdyn
from conftest import MODELS

REPO = pathlib.Path(__file__).resolve().parents[3]


def public_names():
    return sorted(n for n in dir(flexdyn._core) if not n.startswith("_"))


def test_every_public_function_and_class_has_a_docstring_with_named_arguments():
    missing, unnamed = [], []
    for name in public_names():
        obj = getattr(flexdyn._core, name)
        if not (callable(obj) or inspect.isclass(obj)):
            continue
        doc = obj.__doc__ or ""
        first = doc.strip().splitlines()[0] if doc.strip() else ""
        # pybind11 puts the signature first; a docstring of its own must follow it
        body = doc.split("\n", 1)[1].strip() if "\n" in doc else ("" if first.startswith(name + "(") else doc)
        if not body:
            missing.append(name)
        if "arg0" in doc:
            unnamed.append(name)
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not callable(member):
                    continue
                mdoc = getattr(member, "__doc__", "") or ""
                if "arg0" in mdoc.replace("self", ""):
                    unnamed.append(f"{name}.{attr}")
    assert not missing, f"public names without a docstring: {missing}"
    assert not unnamed, f"arguments without names (arg0, ...): {unnamed}"


def test_type_stubs_ship_with_the_package_and_list_every_public_name():
    stub = pathlib.Path(flexdyn._core.__file__).with_name("_core.pyi")
    assert stub.is_file(), f"no stubs beside the module ({stub})"
    assert pathlib.Path(flexdyn.__file__).with_name("py.typed").is_file()
    text = stub.read_text()
    absent = [n for n in public_names() if not isinstance(getattr(flexdyn._core, n), (str, int, float))
              and f"def {n}(" not in text and f"class {n}" not in text]
    assert not absent, f"names missing from the stubs: {absent}"


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy not installed")
def test_a_type_checker_accepts_the_quickstart_and_rejects_a_wrong_call(tmp_path):
    # mypy finds packages in site-packages and MYPYPATH only: point it at the flexdyn imported here
    env = dict(os.environ, MYPYPATH=str(pathlib.Path(flexdyn.__file__).absolute().parents[1]))
    ok = subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary", "--ignore-missing-imports",
                         "--cache-dir", str(tmp_path / "cache"), str(REPO / "examples" / "python" / "quickstart.py")],
                        capture_output=True, text=True, env=env)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    bad = tmp_path / "bad.py"
    bad.write_text("import flexdyn\nm = flexdyn.load_urdf('x.urdf')\nflexdyn.crba(m)\n")
    wrong = subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary", "--cache-dir", str(tmp_path / "cache"),
                            str(bad)], capture_output=True, text=True, env=env)
    assert wrong.returncode != 0 and "crba" in wrong.stdout, wrong.stdout


# ---- array arguments: every layout converted correctly or refused with a named error ----------------

def _model():
    m = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
    return m, m.create_data()


def _variants(x):
    """The same numbers in other dtypes, byte orders, strides and flags."""
    out = {"list": list(x), "tuple": tuple(x), "float32": x.astype(np.float32), "int64": np.round(x).astype(np.int64),
           "big_endian": x.astype(">f8"), "little_endian": x.astype("<f8"), "fortran": np.asfortranarray(x)}
    wide = np.zeros(2 * len(x))
    wide[::2] = x
    out["strided"] = wide[::2]
    ro = x.copy()
    ro.setflags(write=False)
    out["read_only"] = ro
    out["reversed"] = x[::-1].copy()[::-1]
    return out


CALLS = {
    "rnea": lambda m, d, a: flexdyn.rnea(m, d, a[0], a[1], a[2]),
    "aba": lambda m, d, a: flexdyn.aba(m, d, a[0], a[1], a[2]),
    "crba": lambda m, d, a: flexdyn.crba(m, d, a[0]),
    "nonlinear_effects": lambda m, d, a: flexdyn.nonlinear_effects(m, d, a[0], a[1]),
    "generalized_gravity": lambda m, d, a: flexdyn.generalized_gravity(m, d, a[0]),
    "integrate": lambda m, d, a: flexdyn.integrate(m, a[0], a[1]),
    "frame_jacobian": lambda m, d, a: flexdyn.frame_jacobian(m, d, a[0], "tool"),
    "compute_joint_jacobians": lambda m, d, a: flexdyn.compute_joint_jacobians(m, d, a[0]),
    "rnea_derivatives": lambda m, d, a: flexdyn.rnea_derivatives(m, a[0], a[1], a[2])[0],
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_array_arguments_of_any_layout_give_the_same_result(name):
    m, d = _model()
    args = [np.array([0.3, -0.7]), np.array([0.5, 2.0]), np.array([1.0, -3.0])]
    ref = np.array(CALLS[name](m, d, args))
    for which in range(3):
        for label, variant in _variants(args[which]).items():
            a = list(args)
            a[which] = variant
            got = np.array(CALLS[name](m, d, a))
            if label in ("float32", "int64"):
                a_exact = list(args)
                a_exact[which] = np.asarray(variant, dtype=float)
                np.testing.assert_array_equal(got, np.array(CALLS[name](m, d, a_exact)), err_msg=f"{name} {label}")
            else:
                np.testing.assert_array_equal(got, ref, err_msg=f"{name}: argument {which} as {label}")


@pytest.mark.parametrize("name", sorted(CALLS))
def test_array_arguments_that_are_not_real_vectors_are_refused_by_name(name):
    m, d = _model()
    good = [np.array([0.3, -0.7]), np.array([0.5, 2.0]), np.array([1.0, -3.0])]
    bad = {"complex": good[0].astype(complex), "strings": np.array(["a", "b"]), "object": np.array([object(), 1]),
           "2-D": np.ones((2, 2)), "None": None, "nan": np.array([np.nan, 0.0]), "short": np.array([0.1])}
    for label, value in bad.items():
        a = list(good)
        a[0] = value
        with pytest.raises(flexdyn.ArgumentError, match=r"q"):
            CALLS[name](m, d, a)

#!/usr/bin/env python3
"""Python-side cost of flexdyn, measured in one process on the same random states:

- rigid algorithms (rnea, aba, crba) on UR5 (example-robot-data, when installed) and the 2-DOF arm
  (models/planar_2r.urdf): the per-call time of flexdyn in a Python loop against Pinocchio's Python
  bindings (pin.rnea, pin.aba, pin.crba on a model built from the same URDF with
  pin.buildModelFromUrdf) in the same loop; the batched call's time per state (threads=1, and
  threads=0: one thread per core) against the bare C++ call (flexdyn._core._time_rows: the same
  C++ loop over the rows, no Python, no copies);
- the compliant and small-deformation forward dynamics of the seed arm: Python loop against the
  batched call (threads=1 and threads=0).

Timing: the best (minimum) of --repeats passes over --states states, flexdyn and Pinocchio passes
interleaved (alternating which goes first) so that drift of the machine cancels; the garbage
collector is off while timing. Targets: flexdyn / Pinocchio <= 1.1 per call, batched (threads=1) /
bare C++ <= 1.1 per state. Also checked, outside the timing: flexdyn and Pinocchio agree on the
states (once per model and algorithm), and threads=0 and threads=1 give bit-identical results.
Prints a table; --json FILE writes every number (scripts/make_benchmarks.py reads it)."""
import argparse
import gc
import json
import os
import pathlib
import platform
import time

import numpy as np

import flexdyn
from flexdyn import _core
from flexdyn.reference_data import example_robot_data_dir

MODELS = pathlib.Path(__file__).resolve().parents[1] / "models"
TARGET = 1.1  # flexdyn / Pinocchio per call, and batched / bare C++ per state
ALGOS = ("rnea", "aba", "crba")


class Bare:
    """A measurement that times itself: fn() returns seconds per state (flexdyn._core._time_rows)."""

    def __init__(self, fn):
        self.fn = fn


def interleaved(fns, n_states, repeats):
    """Best seconds per state of each of fns, the runs interleaved (one pass of each per round,
    the order alternating between rounds), so that slow drift of the machine hits them alike.
    A Bare entry reports its own seconds per state; the others are timed here over n_states."""
    best = [float("inf")] * len(fns)
    for rep in range(repeats):
        order = range(len(fns)) if rep % 2 == 0 else reversed(range(len(fns)))
        for i in order:
            if isinstance(fns[i], Bare):
                best[i] = min(best[i], fns[i].fn())
                continue
            t0 = time.perf_counter()
            fns[i]()
            best[i] = min(best[i], (time.perf_counter() - t0) / n_states)
    return best


def max_rel_err(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def pinocchio_configuration(fm, pm, Q):
    """flexdyn configurations (rows of Q) in Pinocchio's layout. flexdyn follows Pinocchio's
    conventions (quaternions (x, y, z, w) of a free flyer, (cos, sin) of a continuous joint), so the
    layout is the same whenever both models have the same joints in the same order; revolute-only
    robots such as UR5 and planar_2r have q = the joint angles in both. Checked here, and by the
    comparison of the results in main()."""
    if (fm.nq, fm.nv) != (pm.nq, pm.nv) or list(fm.joint_names) != list(pm.names)[1:]:
        raise SystemExit(f"python_overhead: the flexdyn and Pinocchio models of {fm.name!r} have different joints; "
                         "write the configuration conversion first")
    return np.ascontiguousarray(Q)


def loop3(f, model, data, rows):
    """A Python loop calling f(model, data, q, v, x) on every row (each result dropped at once)."""
    def run():
        for q, v, x in rows:
            f(model, data, q, v, x)
    return run


def loop1(f, model, data, qs):
    """A Python loop calling f(model, data, q) on every configuration."""
    def run():
        for q in qs:
            f(model, data, q)
    return run


def rigid_rows(name, path, N, repeats, rng, pin):
    fm = flexdyn.load_urdf(path)
    fd = fm.create_data()
    Q = np.array([flexdyn.random_configuration(fm, k) for k in range(N)])
    V, A, TAU = rng.uniform(-1, 1, (3, N, fm.nv))
    inputs = {"rnea": A, "aba": TAU, "crba": A}  # crba ignores v and its third array (bare C++ helper)
    rows_f = {a: list(zip(list(Q), list(V), list(inputs[a]))) for a in ALGOS}
    Qs = list(Q)
    calls_f = {"rnea": flexdyn.rnea, "aba": flexdyn.aba}
    loops_f = {a: loop3(calls_f[a], fm, fd, rows_f[a]) for a in ("rnea", "aba")}
    loops_f["crba"] = loop1(flexdyn.crba, fm, fd, Qs)
    loops_p, pm, pd = {}, None, None
    if pin is not None:
        pm = pin.buildModelFromUrdf(str(path))
        pd = pm.createData()
        Qp = pinocchio_configuration(fm, pm, Q)
        rows_p = {a: list(zip(list(Qp), list(V), list(inputs[a]))) for a in ALGOS}
        Qps = list(Qp)
        calls_p = {"rnea": pin.rnea, "aba": pin.aba}
        loops_p = {a: loop3(calls_p[a], pm, pd, rows_p[a]) for a in ("rnea", "aba")}
        loops_p["crba"] = loop1(pin.crba, pm, pd, Qps)
    batch = {"rnea": flexdyn.rnea_batch, "aba": flexdyn.aba_batch}  # no batched crba in the bindings
    out = []
    for a in ALGOS:
        row = {"model": name, "nv": fm.nv, "algorithm": a, "states": N}
        # the same results (outside the timing): flexdyn against Pinocchio on a few states
        if pin is not None:
            err = 0.0
            for k in range(0, N, max(1, N // 20)):
                q, v, x = rows_f[a][k]
                if a == "crba":
                    Mp = pin.crba(pm, pd, Qps[k])
                    err = max(err, max_rel_err(np.triu(flexdyn.crba(fm, fd, q)), np.triu(Mp)))
                else:
                    err = max(err, max_rel_err(calls_f[a](fm, fd, q, v, x), calls_p[a](pm, pd, rows_p[a][k][0], v, x)))
            row["max_rel_err_vs_pinocchio"] = err
            if err > 1e-9:
                print(f"python_overhead: WARNING {name} {a}: flexdyn and Pinocchio differ by {err:.1e} (relative)")
        # batched results: every thread count gives the same bits, and the single calls' values
        if a in batch:
            b1 = batch[a](fm, fd, Q, V, inputs[a], threads=1)
            b0 = batch[a](fm, fd, Q, V, inputs[a], threads=0)
            row["threads_identical"] = bool(np.array_equal(b0, b1))
            single = np.array([calls_f[a](fm, fd, q, v, x) for q, v, x in rows_f[a][:50]])
            row["batch_equals_single_calls"] = bool(np.array_equal(b1[:50], single))
        # timing: Python loops interleaved with Pinocchio's, then the batched and the bare C++ calls
        for fn in [loops_f[a]] + ([loops_p[a]] if a in loops_p else []):
            fn()  # warm-up
        gc.disable()
        try:
            times = interleaved([loops_f[a]] + ([loops_p[a]] if a in loops_p else []), N, repeats)
            row["flexdyn_us"] = 1e6 * times[0]
            row["pinocchio_us"] = 1e6 * times[1] if len(times) > 1 else None
            row["ratio_flexdyn_pinocchio"] = times[0] / times[1] if len(times) > 1 else None
            # the bare C++ loop (one pass per round) interleaved with the batched calls
            bare_fn = Bare(lambda: _core._time_rows(a, fm, fd, Q, V, inputs[a], repeats=1))
            if a in batch:
                bare, b1, b0 = interleaved([bare_fn, lambda: batch[a](fm, fd, Q, V, inputs[a], threads=1),
                                            lambda: batch[a](fm, fd, Q, V, inputs[a], threads=0)], N, repeats)
                row["batch_us"], row["batch_threads0_us"] = 1e6 * b1, 1e6 * b0
                row["ratio_batch_bare"] = b1 / bare
                row["ratio_batch_threads0_bare"] = b0 / bare
            else:
                bare = interleaved([bare_fn], N, repeats)[0]
                row["batch_us"] = row["batch_threads0_us"] = row["ratio_batch_bare"] = None
                row["ratio_batch_threads0_bare"] = None
            row["bare_us"] = 1e6 * bare
        finally:
            gc.enable()
        out.append(row)
    return out


def compliant_rows(N, repeats, rng):
    out = []
    cm = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    cd = cm.create_data()
    q0 = cm.undeformed_configuration(np.zeros(6))
    Q = np.array([flexdyn.integrate(cm.augmented, q0, 1e-4 * rng.normal(size=cm.nv)) for _ in range(N)])
    V = 1e-3 * rng.normal(size=(N, cm.nv))
    U = rng.normal(size=(N, cm.nu))
    sm = flexdyn.SmallDeformationModel(cm)
    sd = sm.create_data()
    X = np.array([sm.undeformed_state(np.zeros(6)) for _ in range(N)]) + 1e-4 * rng.normal(size=(N, sm.nx))
    XD = 1e-3 * rng.normal(size=(N, sm.nx))
    cases = [("compliant_forward_dynamics", cm.nv, flexdyn.compliant_forward_dynamics,
              flexdyn.compliant_forward_dynamics_batch, cm, cd, Q, V, U),
             ("small_deformation_forward_dyn", sm.nx, flexdyn.small_deformation_forward_dynamics,
              flexdyn.small_deformation_forward_dynamics_batch, sm, sd, X, XD, U)]
    for name, nv, single, batched, model, data, A, B, C in cases:
        rows = list(zip(list(A), list(B), list(C)))
        loop = loop3(single, model, data, rows)
        b1 = batched(model, data, A, B, C, threads=1)
        identical = bool(np.array_equal(batched(model, data, A, B, C, threads=0), b1))
        equal_single = bool(np.array_equal(b1[:50], np.array([single(model, data, a, b, c) for a, b, c in rows[:50]])))
        loop()
        gc.disable()
        try:
            t_loop, t_b1, t_b0 = interleaved([loop, lambda: batched(model, data, A, B, C, threads=1),
                                              lambda: batched(model, data, A, B, C, threads=0)], N, repeats)
        finally:
            gc.enable()
        out.append({"name": name, "model": "seed_elbow_6dof", "nv": nv, "states": N, "loop_us": 1e6 * t_loop,
                    "batch_us": 1e6 * t_b1, "batch_threads0_us": 1e6 * t_b0, "ratio": t_loop / t_b1,
                    "threads_identical": identical, "batch_equals_single_calls": equal_single})
    return out


def fmt(x, spec):
    """x formatted by spec, or a dash of the same width when it was not measured."""
    if x is None:
        width = spec.split(".")[0]
        return format("–", ">" + width) if width.isdigit() else "–"
    return format(x, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="write every number to this file")
    ap.add_argument("--states", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=30, help="passes per measurement (the best is kept)")
    args = ap.parse_args()
    N, R = args.states, args.repeats
    rng = np.random.default_rng(0)
    try:
        import pinocchio as pin
    except ImportError:
        pin = None
        print("python_overhead: Pinocchio is not installed (pip install pin): flexdyn is timed alone")
    robots = []
    rd = example_robot_data_dir()
    if rd is not None:
        robots.append(("ur5", rd / "ur_description/urdf/ur5_robot.urdf"))
    else:
        print("python_overhead: example-robot-data is not installed: no UR5 rows")
    robots.append(("planar_2r", MODELS / "planar_2r.urdf"))
    rigid = []
    for name, path in robots:
        rigid += rigid_rows(name, path, N, R, rng, pin)
    compliant = compliant_rows(N, R, rng)
    threads_ok = all(r["threads_identical"] for r in rigid + compliant if "threads_identical" in r)
    single_ok = all(r["batch_equals_single_calls"] for r in rigid + compliant if "batch_equals_single_calls" in r)
    cores = os.cpu_count()

    print(f"flexdyn {flexdyn.__version__} and Pinocchio {pin.__version__ if pin else '(absent)'} from Python, "
          f"{N} states, best of {R} interleaved passes, {cores} cores (µs per call or per state)")
    print(f"{'model':10s} {'algo':5s} {'nv':>3s} {'flexdyn':>8s} {'Pinocchio':>9s} {'ratio':>6s} | "
          f"{'batched':>8s} {'bare C++':>8s} {'ratio':>6s} {'batched t=0':>11s} {'ratio':>6s}")
    for r in rigid:
        print(f"{r['model']:10s} {r['algorithm']:5s} {r['nv']:3d} {r['flexdyn_us']:8.3f} {fmt(r['pinocchio_us'], '9.3f')} "
              f"{fmt(r['ratio_flexdyn_pinocchio'], '6.2f')} | {fmt(r['batch_us'], '8.3f')} {r['bare_us']:8.3f} "
              f"{fmt(r['ratio_batch_bare'], '6.2f')} {fmt(r['batch_threads0_us'], '11.3f')} "
              f"{fmt(r['ratio_batch_threads0_bare'], '6.2f')}")
    print(f"Targets: flexdyn / Pinocchio <= {TARGET} per call (the same Python loop over the same states); batched "
          f"(threads=1) / bare C++ <= {TARGET} per state. threads=0 uses one thread per core (no crba_batch).")
    print()
    print(f"{'algorithm':30s} {'model':16s} {'nv':>3s} {'loop':>8s} {'batched':>8s} {'batched t=0':>11s} {'loop/batched':>12s}")
    for r in compliant:
        print(f"{r['name']:30s} {r['model']:16s} {r['nv']:3d} {r['loop_us']:8.2f} {r['batch_us']:8.2f} "
              f"{r['batch_threads0_us']:11.2f} {r['ratio']:12.1f}")
    errs = [r["max_rel_err_vs_pinocchio"] for r in rigid if "max_rel_err_vs_pinocchio" in r]
    print(f"Checks: threads=0 and threads=1 bit-identical: {'yes' if threads_ok else 'NO'}; batched rows equal the "
          f"single calls: {'yes' if single_ok else 'NO'}"
          + (f"; flexdyn vs Pinocchio max relative difference {max(errs):.1e}" if errs else ""))
    if args.json:
        doc = {"states": N, "repeats": R, "cores": cores, "machine": f"{platform.processor() or platform.machine()}",
               "flexdyn": flexdyn.__version__, "pinocchio": pin.__version__ if pin else None, "target": TARGET,
               "rigid": rigid, "compliant": compliant, "threads_identical": threads_ok,
               "batch_equals_single_calls": single_ok}
        with open(args.json, "w") as f:
            json.dump(doc, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""`make bench`: run the bench binaries and regenerate docs/benchmarks.md (the README links to
it). Figures are never typed by hand."""
import argparse
import datetime
import json
import pathlib
import platform
import shutil
import subprocess
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[1]
ALGOS = ["rnea", "aba", "crba", "fk", "jacobians"]


def machine():
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def timing_table(res):
    rows = {}
    for r in res["results"]:
        rows.setdefault((r["model"], r["nv"]), {})[r["name"]] = r
    head = "| model | nv | " + " | ".join(f"{a} flexdyn / Pinocchio (ns) | ratio" for a in ALGOS) + " |"
    sep = "|" + "---|" * (2 + 2 * len(ALGOS))
    lines = [head, sep]
    for (model, nv), algos in rows.items():
        cells = []
        for a in ALGOS:
            r = algos.get(a)
            if r is None:
                cells += ["–", "–"]
            elif r.get("pinocchio_ns") is None:
                cells += [f"{r['flexdyn_ns']:.0f} / –", "–"]
            else:
                mark = " (!)" if r["ratio"] > 1.5 else ""
                cells += [f"{r['flexdyn_ns']:.0f} / {r['pinocchio_ns']:.0f}", f"{r['ratio']:.2f}{mark}"]
        lines.append(f"| {model} | {nv} | " + " | ".join(cells) + " |")
    worst = max((r["ratio"] for r in res["results"] if r.get("ratio")), default=None)
    return "\n".join(lines), worst


def compliant_table(res):
    rows = res.get("compliant", [])
    if not rows:
        return "(no compliant rows: the timing bench ran without them)"
    ref = {r["model"]: r["ns"] for r in rows if r["name"].startswith("Pinocchio")}
    lines = ["| model | algorithm | state size | ns per call | ratio to Pinocchio ABA (six extra joints) |",
             "|---|---|---|---|---|"]
    for r in rows:
        ratio = f"{r['ns'] / ref[r['model']]:.2f}" if r["model"] in ref and r["ns"] else "–"
        lines.append(f"| {r['model']} | {r['name']} | {r['nv']} | {r['ns']:.0f} | {ratio} |")
    return "\n".join(lines)


def python_tables(po):
    """The tables of bench/python_overhead.py's JSON: flexdyn and Pinocchio side by side from Python
    (per call), the batched calls against the bare C++ call (per state), the compliant rows."""
    target = po.get("target", 1.1)

    def us(x, spec=".3f"):
        return "–" if x is None else format(x, spec)

    def ratio(x):
        return "–" if x is None else f"{x:.2f}" + (" (!)" if x > target else "")

    lines = [f"{po['states']} random states per model (the same states for both libraries), best of {po['repeats']} "
             f"passes, flexdyn and Pinocchio passes interleaved, in one Python process ({po['cores']} cores). "
             f"flexdyn {po['flexdyn']}; Pinocchio {po.get('pinocchio') or 'not installed'} (its Python bindings). "
             f"Bare C++: the same C++ loop over the rows without Python (`flexdyn._core._time_rows`). "
             f"Targets: flexdyn / Pinocchio ≤ {target} per call, batched (threads=1) / bare C++ ≤ {target} per state; "
             f"threads=0 spreads the states over the cores. (!) marks a ratio above its target.", "",
             f"| model | nv | algorithm | flexdyn (µs/call) | Pinocchio (µs/call) | flexdyn / Pinocchio (≤ {target}) "
             f"| batched, threads=1 (µs/state) | bare C++ (µs/state) | batched / bare (≤ {target}) "
             f"| batched, threads=0 (µs/state) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in po["rigid"]:
        lines.append(f"| {r['model']} | {r['nv']} | {r['algorithm']} | {us(r['flexdyn_us'])} | {us(r['pinocchio_us'])} "
                     f"| {ratio(r['ratio_flexdyn_pinocchio'])} | {us(r['batch_us'])} | {us(r['bare_us'])} "
                     f"| {ratio(r['ratio_batch_bare'])} | {us(r['batch_threads0_us'])} |")
    lines += ["", "| algorithm | model | state size | Python loop (µs/state) | batched, threads=1 | batched, threads=0 "
                  "| loop / batched |", "|---|---|---|---|---|---|---|"]
    for r in po["compliant"]:
        lines.append(f"| {r['name']} | {r['model']} | {r['nv']} | {r['loop_us']:.2f} | {r['batch_us']:.2f} "
                     f"| {r['batch_threads0_us']:.2f} | {r['ratio']:.1f} |")
    lines += ["", f"threads=0 and threads=1 give bit-identical results: {'yes' if po['threads_identical'] else 'NO'}."]
    return "\n".join(lines)


def wp_table(wp):
    """Per problem: the fastest run of each family that reaches the target error, then the verdicts."""
    target = wp["target_error_m"]
    lines = [f"The seed arm (Table 8.2) and two variants, {wp['simulated_time_s']:g} s of the ch. 8 motion, "
             f"{wp['model'].split(', ')[-1]}; error = {wp['error']} against {wp['reference']}; wall time "
             f"{wp['wall_time']}. Each row is the fastest run of that family reaching {target:g} m (the whole "
             "sweep is in the plot); RK4's step is the largest that reaches it, found by bisection.", ""]
    verdicts = []
    for p in wp["problems"]:
        lines += [f"**{p['problem']}** (RK4 unstable at {1e3 * p['rk4_smallest_step_failing_s']:.3g} ms)"
                  if p.get("rk4_smallest_step_failing_s") else f"**{p['problem']}**", "",
                  "| family | fastest run reaching the target | tool error (m) | wall time (ms) | steps | ran |",
                  "|---|---|---|---|---|---|"]
        families = []
        for r in p["runs"]:
            if r["family"] not in families:
                families.append(r["family"])
        for fam in families:
            good = [r for r in p["runs"] if r["family"] == fam and r.get("error_m", float("inf")) <= target]
            if not good:
                lines.append(f"| {fam} | none of the sweep | – | – | – | – |")
                continue
            r = min(good, key=lambda r: r["wall_time_s"])
            lines.append(f"| {fam} | {r['label']} | {r['error_m']:.1e} | {1e3 * r['wall_time_s']:.1f} | {r['steps']} "
                         f"| {r.get('ran', '')} |")
        sp, ao = p.get("speedup_vs_rk4"), p.get("auto_over_best")
        asp = p.get("auto_speedup_vs_rk4")
        lines.append("")
        verdicts.append(
            f"- {p['problem']}: the fastest adaptive run ({p['fastest_adaptive']}) is "
            + (f"{sp:.2f}× as fast as the fastest RK4 ({p['fastest_rk4']}) (target ≥ 2: {'met' if sp >= 2 else 'missed'})"
               if sp else "not comparable")
            + (f"; auto ({p['fastest_auto']}) takes {ao:.2f}× the best method's time (target ≤ 1.3: "
               f"{'met' if ao <= 1.3 else 'missed'}) and is {asp:.2f}× as fast as RK4" if ao else "") + ".")
    notes = ["", "`auto` runs one of the other families' integrators (the column *ran*), so where it and that "
             "method ran the same tolerance the two rows are one computation and their difference in wall time "
             "is this shared machine's noise (up to ~1.7× between runs of the same integration here; "
             "docs/simulation.md#targets lists a quieter run)."]
    return "\n".join(lines + verdicts + notes)


def mujoco_table(wp):
    """MuJoCo's integrators and flexdyn's exact model on the seed arm, each against its own reference."""
    mj = wp.get("mujoco")
    if not isinstance(mj, dict):
        return "MuJoCo was not measured (the mujoco wheel is not installed, so `flexdyn_bench_mujoco` was not built)."
    target = wp["target_error_m"]
    lines = [f"MuJoCo {mj['mujoco_version']} (pip `mujoco`, benchmark only) on the seed arm as MJCF "
             "(`flexdyn.experiments._mujoco_model.compliant_arm_mjcf`: per joint three slides and three hinges with "
             "the springs and dampers, the rotor a body on the parent with its own hinge, the gear spring a fixed "
             f"tendon; nq = nv = {mj['nv']}), timed in C++ by `bench/mujoco_peer.cpp` with the same PD law "
             "evaluated at every integrator stage (mjcb_control); error against MuJoCo's own reference "
             f"({mj['reference']}). flexdyn's exact compliant model is the same physics: the two converged "
             f"motions differ by {mj['motion_difference_to_exact_m']:.1g} m at the tool (MuJoCo's sequential "
             "hinges against flexdyn's rotation vector), while the small-deformation model of the study above "
             f"differs from both by {mj['exact_to_small_deformation_m']:.1g} m (its first-order rotations). "
             f"Each row: the fastest run of the family reaching {target:g} m.", "",
             "| engine, family | fastest run reaching the target | tool error (m) | wall time (ms) | steps |",
             "|---|---|---|---|---|"]
    rows = mj["runs"] + mj["flexdyn_exact_runs"]
    families = []
    for r in rows:
        if r["family"] not in families:
            families.append(r["family"])
    for fam in families:
        good = [r for r in rows if r["family"] == fam and r.get("error_m", float("inf")) <= target]
        if good:
            r = min(good, key=lambda r: r["wall_time_s"])
            lines.append(f"| {fam} | {r['label']} | {r['error_m']:.1e} | {1e3 * r['wall_time_s']:.1f} | {r['steps']} |")
            continue
        ex = mj["extrapolated_to_target"].get(fam)
        ran = [r for r in rows if r["family"] == fam and "error_m" in r]
        best = min(ran, key=lambda r: r["error_m"]) if ran else None
        lines.append(f"| {fam} | none of the sweep (best {best['label']}: {best['error_m']:.1e} m" if best else
                     f"| {fam} | none of the sweep (")
        lines[-1] += (f"; order {ex['observed_order']:.2f}: {1e6 * ex['step_s']:.2g} µs steps would take "
                      f"~{ex['wall_time_s']:.1f} s) | – | – | – |" if ex else ") | – | – | – |")
    sp, ex_sp = mj.get("speedup_vs_fastest_mujoco"), mj.get("exact_speedup_vs_fastest_mujoco")
    lines += ["", f"Target: flexdyn reaches {target:g} m faster than every MuJoCo setting. Fastest MuJoCo: "
              f"{mj['fastest_mujoco']} ({1e3 * mj['fastest_mujoco_wall_time_s']:.1f} ms). flexdyn's fastest "
              f"({mj.get('fastest_flexdyn')}, small-deformation model) is {sp:.2f}× as fast"
              + (f"; on the same physics (exact model, {mj['fastest_flexdyn_exact']}) {ex_sp:.2f}×" if ex_sp else "")
              + f": {'met' if sp and sp > 1 and (ex_sp or 2) > 1 else 'missed'}. MuJoCo's Euler and implicit "
              "integrators are first order (observed above), so they reach micrometres only at microsecond steps."]
    return "\n".join(lines)


def headline(wp):
    """The comparison a reader wants first: simulation time against the best fixed-step RK4."""
    parts = []
    for p in wp["problems"]:
        sp = p.get("speedup_vs_rk4")
        if not sp:
            continue
        best = next(r for r in p["runs"] if r["label"] == p["fastest_adaptive"])
        rk = next(r for r in p["runs"] if r["label"] == p["fastest_rk4"])
        parts.append(f"{p['problem']} {sp:.2f}× {'faster' if sp >= 1 else 'as fast (RK4 wins)'} "
                     f"({1e3 * best['wall_time_s']:.1f} ms, {p['fastest_adaptive']}, against "
                     f"{1e3 * rk['wall_time_s']:.1f} ms, {p['fastest_rk4']})")
    return ("**Headline.** Simulating {:g} s of the seed's ch. 8 motion to {:g} m of tool error, against "
            "fixed-step RK4 at the largest step that reaches it (the best a user tuning RK4 by hand can do): "
            .format(wp["simulated_time_s"], wp["target_error_m"]) + "; ".join(parts) +
            "." + mujoco_headline(wp) + " Details, and where flexdyn loses, in the work-precision section below.\n\n")


def mujoco_headline(wp):
    mj = wp.get("mujoco")
    if not isinstance(mj, dict) or not mj.get("speedup_vs_fastest_mujoco"):
        return ""
    best = next(r for r in wp["problems"][0]["runs"] if r["label"] == mj["fastest_flexdyn"])
    out = (f" Against MuJoCo {mj['mujoco_version']} on the seed arm (its best setting, {mj['fastest_mujoco']}: "
           f"{1e3 * mj['fastest_mujoco_wall_time_s']:.1f} ms): flexdyn {mj['speedup_vs_fastest_mujoco']:.2f}× faster "
           f"({1e3 * best['wall_time_s']:.1f} ms, {mj['fastest_flexdyn']})")
    if mj.get("exact_speedup_vs_fastest_mujoco"):
        out += (f", and {mj['exact_speedup_vs_fastest_mujoco']:.2f}× on the same physics (the exact model, "
                f"{mj['fastest_flexdyn_exact']}: {1e3 * mj['fastest_flexdyn_exact_wall_time_s']:.1f} ms)")
    return out + "."


def contact_table(res):
    """The constrained forward dynamics of Talos with both soles welded (two 6-D contacts, 12 rows):
    flexdyn's contact_forward_dynamics against Pinocchio's constraintDynamics (exact solve)."""
    rows = res.get("contact") or []
    if not rows:
        return "(no contact rows: the timing bench ran without Talos)"
    lines = ["Median ns per call over the same random states as above (the soles need not be on the ground: the "
             "constraint holds the accelerations), both in the same process; ratio = flexdyn / Pinocchio (target "
             "≤ 2). flexdyn: one RNEA pass (the bias forces and, with the world placements, the rows' drift), CRBA, "
             "the tree-sparse L^T D L factorization of M (RBDA §6.5), Cholesky of the 12 x 12 Delassus matrix; "
             "Pinocchio: its sparse Cholesky of the whole KKT system (ProximalSettings μ = 0).", "",
             "| model | nv | rows | flexdyn | Pinocchio | ratio | max rel. difference (a, λ) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = r.get("ratio")
        lines.append(f"| {r['model']} | {r['nv']} | {r['rows']} | {r['flexdyn_ns'] / 1e3:.1f} µs | "
                     f"{(r.get('pinocchio_ns') or float('nan')) / 1e3:.1f} µs | "
                     f"{ratio:.2f}{' (above the target)' if ratio and ratio > 2 else ''} | "
                     f"{r['max_rel_err']:.1e} |" if ratio else
                     f"| {r['model']} | {r['nv']} | {r['rows']} | {r['flexdyn_ns'] / 1e3:.1f} µs | not built | - | - |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="docs/benchmarks.md")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    exe = REPO / args.build / "bench" / "flexdyn_bench_timing"
    if not exe.exists():
        sys.exit(f"make_benchmarks: {exe} missing (cmake --build {args.build} --target bench)")
    with tempfile.TemporaryDirectory() as tmp:
        js = pathlib.Path(tmp) / "timing.json"
        cmd = [str(exe), "--json", str(js)] + (["--quick"] if args.quick else [])
        if shutil.which("taskset"):
            cmd = ["taskset", "-c", "1"] + cmd
        print("make_benchmarks: running", " ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)
        res = json.loads(js.read_text())
    table, worst = timing_table(res)
    crba = sorted((r["ratio"], r["model"]) for r in res["results"] if r["name"] == "crba" and r.get("ratio"))
    crba_range = f"{crba[0][0]:.2f}–{crba[-1][0]:.2f}× Pinocchio's, worst on {crba[-1][1]}" if crba else "not measured"
    sca = REPO / args.build / "bench" / "flexdyn_bench_scaling"
    scaling = subprocess.run((["taskset", "-c", "1"] if shutil.which("taskset") else []) + [str(sca)] +
                             (["--quick"] if args.quick else []), check=True, capture_output=True,
                             text=True).stdout if sca.exists() else "(flexdyn_bench_scaling not built)"
    with tempfile.TemporaryDirectory() as tmp:
        po_json = pathlib.Path(tmp) / "python_overhead.json"
        subprocess.run([sys.executable, str(REPO / "bench" / "python_overhead.py"), "--json", str(po_json)] +
                       (["--states", "500", "--repeats", "5"] if args.quick else []),
                       check=True, capture_output=True, text=True)
        pyo = python_tables(json.loads(po_json.read_text()))
    figures = REPO / "docs" / "figures"
    wp_out = pathlib.Path(tempfile.mkdtemp())
    mjb = REPO / args.build / "bench" / "flexdyn_bench_mujoco"
    subprocess.run((["taskset", "-c", "1"] if shutil.which("taskset") else []) +
                   [sys.executable, "-m", "flexdyn.experiments.work_precision", "--out", str(wp_out)] +
                   (["--quick"] if args.quick else []) + (["--mujoco-bench", str(mjb)] if mjb.exists() else []),
                   check=True, capture_output=True, text=True)
    wp = json.loads((wp_out / "summary.json").read_text())
    figures.mkdir(parents=True, exist_ok=True)
    shutil.copy(wp_out / "work_precision.png", figures / "work_precision.png")
    friction = subprocess.run((["taskset", "-c", "1"] if shutil.which("taskset") else []) +
                              [sys.executable, str(REPO / "bench" / "drivetrain_friction.py")] +
                              (["--repeats", "2"] if args.quick else []),
                              check=True, capture_output=True, text=True).stdout
    arm_friction = subprocess.run((["taskset", "-c", "1"] if shutil.which("taskset") else []) +
                                  [sys.executable, str(REPO / "bench" / "arm_friction.py")] +
                                  (["--repeats", "2"] if args.quick else []),
                                  check=True, capture_output=True, text=True).stdout
    calibration = subprocess.run((["taskset", "-c", "1"] if shutil.which("taskset") else []) +
                                 [sys.executable, str(REPO / "bench" / "calibration.py")] +
                                 (["--repeats", "1", "--poses", "200"] if args.quick else ["--repeats", "2"]),
                                 check=True, capture_output=True, text=True).stdout
    sweep = subprocess.run([sys.executable, str(REPO / "bench" / "sweep.py")] +  # both cores: no taskset
                           (["--cases", "200"] if args.quick else []),
                           check=True, capture_output=True, text=True).stdout
    opc = REPO / args.build / "bench" / "flexdyn_bench_opcount"
    opcount = subprocess.run([str(opc)], check=True, capture_output=True, text=True).stdout if opc.exists() else \
        "(flexdyn_bench_opcount not built)"
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    section = f"""### Rigid-body algorithms: flexdyn versus Pinocchio (`bench/timing`)

Median ns per call over {res['states']} random states (prepared outside the timed loop),
{res['batches']} interleaved batches, pinned to one core; ratio = flexdyn / Pinocchio, measured in
the same process on identical inputs and compiler flags (target ≤ 1.5, goal ≤ 0.9).
Measured {when} on {machine()}.
flexdyn: {res['flexdyn']}. Pinocchio: {res.get('pinocchio') or 'not built'}.

{table}

Worst ratio: {worst:.2f}. Regenerate with `make bench`.

Where flexdyn loses: CRBA ({crba_range}). flexdyn's `crba` returns
the whole symmetric mass matrix, Pinocchio's only its upper triangle (the lower one is left
unwritten, and the bench does not symmetrize it), so part of the gap is the lower triangle.

### Rigid contact: constrained forward dynamics of Talos on both soles (`bench/timing`)

{contact_table(res)}

### Compliant arms: the O(n) compliant algorithms versus the six-extra-joint model (`bench/timing`)

The same arm modelled as Pinocchio users model a compliant joint today: a rotor joint on the
parent and six extra joints (3 prismatic + 3 revolute, massless links between them) carrying the
link, then ABA. Only Pinocchio's ABA is timed on that model (computing its spring torques is not
counted, in Pinocchio's favour). Gear drive. UR5, Panda and Talos (floating base) have every
revolute joint compliant (Panda's prismatic fingers and Talos' free flyer stay rigid; the small
mode needs every joint compliant, so it runs on UR5, the seed arm and the chains); the chains are
the bench chains (axes alternating z and y, 0.3 m links) with every joint compliant.

{compliant_table(res)}

### Work-precision of the integrators (`python -m flexdyn.experiments.work_precision`)

{wp_table(wp)}

![work-precision](FIGDIR/work_precision.png)

#### MuJoCo as a peer (`bench/mujoco_peer.cpp`)

{mujoco_table(wp)}

### Scaling of compliant forward dynamics and of time integration (`bench/scaling`)

```
{scaling.rstrip()}
```

### Python bindings: flexdyn versus Pinocchio from Python, batched versus bare C++ (`bench/python_overhead.py`)

{pyo}

### Drivetrains: event-based stick/slip against the regularised friction switch (`bench/drivetrain_friction.py`)

One second of seed 001's wiper (models/drivetrain/wiper.drivetrain) under 8 sin(2 pi t) V, CVODE;
error = the largest blade-angle difference over 1 ms outputs from an event-based run at rtol 1e-11;
wall times the integrator's own, best of 5. The regularisation's error has a floor that falls with
epsilon (about 1e-6 rad at 1e-5 rad/s): below it only the events get there; above it the two cost
about the same.

{friction.rstrip()}

### Robot arms: what regularised rotor and bearing friction cost (`bench/arm_friction.py`)

The seed arm's small-deformation model (Table 8.2), 1 s of the ch. 8 PD motion, `method="auto"` at
rtol 1e-5; rotor friction F_c 0.02 N m (+ viscous 1e-4 N m s/rad) and Stribeck bearing friction
(F_c 5, F_s 8 N m, w_s 0.02 rad/s) on every joint; error = the largest tool-position difference
from the same model at rtol 1e-10, best of 5. The regularisation's slope g/epsilon is a stiff,
overdamped mode (`auto` then picks CVODE): the smaller epsilon, the more steps. Friction makes this
motion 3-12x as expensive as without it, and at epsilon 1e-4 rtol 1e-5 no longer reaches 1e-6 m.

{arm_friction.rstrip()}

### Calibration: the Meca500 with joint stiffness (`bench/calibration.py`)

Compliance-aware calibration (issue 18) of the seed's Meca500 (robot A of
`flexdyn.experiments.calibration`): 42 parameters (θ_offset, d, a, α of the 7 rows, β of row 2,
the tool offset, the axial and tilt stiffness of the 6 joints) from measured poses with 10 µm /
50 µrad noise, starting from the nominal table and 1500 N m/rad. The exact model refines the
linear-spring fit with the engine's static deflection at every pose (about 0.3 ms each); the
identification Jacobian is autodiff through the linear-spring model, against central differences
of the exact deflection. Measured {when} with `taskset -c 1 python3 bench/calibration.py` on
{machine()}. Most of the time goes to refits: each time a weakly loaded spring comes out ≤ 0 it is
held and the linear fit repeated; the predictions reach the noise either way.

{calibration.rstrip()}

### Sweeps

What `flexdyn.sweep` (issue 19, [sweeps.md](sweeps.md)) adds to each case, on the local process
pool and on a Dask LocalCluster, against a plain loop over the same simulations (the numbers of
every back end are checked equal to the loop's). The bare simulation time is measured inside each
case: with both cores busy it rises (the machine's shared caches and memory, and on Dask the
scheduler's, the client's and the workers' event loops on the same two cores), which is why two
workers give less than 2x; the overhead column is what the back end itself adds. Measured {when} with `python3 bench/sweep.py` on
{machine()}, both cores.

{sweep.rstrip()}

### Operation counts (`bench/opcount`)

Measured with the counting scalar on the real algorithms (`flexdyn_bench_opcount`):

```
{opcount.rstrip()}
```
"""
    doc = ("# Benchmarks\n\nGenerated by `make bench` (scripts/make_benchmarks.py); do not edit by hand.\n\n" +
           headline(wp) + section.replace("FIGDIR/", "figures/"))
    out = REPO / args.out
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(doc)
    print(f"make_benchmarks: wrote {out}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The main job (`make run`): after the build, one table row per robot (the C++ demo: the rigid
algorithms at a random configuration), the seed's operation-count tables, the seed arm's static sag
from Python, and one table row per experiment (the seed's flexible-arm simulations of chapters 7 and
8 and its closed-link arm of chapter 9: the key figures, and where the plots are: OUT/seed_ch7,
OUT/seed_ch8, OUT/seed_ch9). Everything printed is also in OUT/main_job.json.
"""
import argparse
import json
import pathlib
import subprocess
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--build", default="build", help="CMake build directory")
    ap.add_argument("--out", default="out", help="directory for the job's outputs")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    demo = REPO / args.build / "examples" / "flexdyn_demo"
    if not demo.exists():
        sys.exit(f"run_main: {demo} not found; build first (make build)")

    robots = [(REPO / "models" / "planar_2r.urdf", False)]
    from flexdyn.reference_data import example_robot_data_dir

    rd = example_robot_data_dir()
    if rd is not None:
        robots += [(rd / "ur_description/urdf/ur5_robot.urdf", False),
                   (rd / "panda_description/urdf/panda.urdf", False),
                   (rd / "talos_data/robots/talos_full_v2.urdf", True)]
    else:
        print("run_main: example-robot-data not installed; only the shipped planar arm is shown")
    log = []
    print("== Robots: the rigid algorithms at a random configuration (flexdyn_demo; --verbose for the vectors)")
    for k, (path, floating) in enumerate(robots):
        cmd = [str(demo), str(path)] + (["--floating-base"] if floating else []) + (["--header"] if k == 0 else [])
        res = subprocess.run(cmd, capture_output=True, text=True)
        print(res.stdout, end="")
        if res.returncode != 0:
            sys.exit(f"run_main: demo failed on {path}:\n{res.stderr}")
        log.append({"urdf": str(path), "floating_base": floating, "output": res.stdout})
    print("   (cond(M): mass-matrix condition number; |aba(rnea)-a|: forward dynamics inverting inverse dynamics;\n"
          "    tip s/s: smallest over largest singular value of the last frame's translational Jacobian)\n")

    opc = REPO / args.build / "bench" / "flexdyn_bench_opcount"
    if opc.exists():
        print("== Operation counts beside the seed's tables (flexdyn_bench_opcount)")
        res = subprocess.run([str(opc), "--json", str(out / "opcount.json")], capture_output=True, text=True)
        print(res.stdout)
        if res.returncode != 0:
            sys.exit(f"run_main: operation counts failed:\n{res.stderr}")

    import flexdyn  # the Python bindings, installed by `make python`
    import numpy as np

    cm = flexdyn.load_compliant_urdf(REPO / "models" / "seed_elbow_6dof.urdf")
    st = flexdyn.static_deflection(cm, np.zeros(6))
    err = flexdyn.end_effector_error(cm, st.q, "tool")
    print(f"== Python (flexdyn {flexdyn.__version__}): the seed's 6-DOF arm (Table 8.2) sags "
          f"{1e3 * np.linalg.norm(err['position']):.2f} mm at its tool under gravity at q = 0 "
          f"(static deflection, {st.iterations} Newton iterations)\n")
    log.append({"seed_arm_static_tool_error_m": err["position"].tolist(), "iterations": st.iterations})

    print("== Experiments (python -m flexdyn.experiments.NAME --out DIR; docs/experiments.md)")
    rows = []
    for name in EXPERIMENTS:
        print(f"   running {name} ...", flush=True)
        # the experiment's progress bar (stderr) shows; its own listing of files is in the table below
        res = subprocess.run([sys.executable, "-m", f"flexdyn.experiments.{name}", "--out", str(out / name)],
                             stdout=subprocess.PIPE, text=True)
        if res.returncode != 0:
            sys.exit(f"run_main: the {name} experiment failed:\n{res.stdout}")
        summary = json.loads((out / name / "summary.json").read_text())
        log.append({"experiment": name, "summary": summary})
        rows.append((name, summary))
    width = max(len(n) for n in EXPERIMENTS)
    print(f"   {'experiment':{width}s} {'reproduces':16s} {'key figures':70s} plots")
    for name, summary in rows:
        figures = "; ".join(f(summary) for f in EXPERIMENTS[name][1])
        plots = f"{len(summary.get('plots', []))} PNG in {out / name}"
        if summary.get("animations"):
            plots += f", {len(summary['animations'])} HTML animation"
        print(f"   {name:{width}s} {EXPERIMENTS[name][0]:16s} {figures:70s} {plots}")
    (out / "main_job.json").write_text(json.dumps(log, indent=1))
    print(f"\nrun_main: everything is in {out.resolve()} (main_job.json: all of the above)")


def _max(d):
    return max(d.values()) if isinstance(d, dict) else d


# experiment -> (the seed's figures it reproduces, the key figures of its summary.json)
EXPERIMENTS = {
    "seed_ch7": ("Figs 7.8-7.11", [
        lambda s: f"tool error <= {_max(s['max_end_effector_error_mm']):.2f} mm",
        lambda s: f"gear twist <= {_max(s['max_joint1_gear_twist_mrad']):.2f} mrad",
        lambda s: f"orientation error <= {_max(s['max_orientation_error_mrad']):.2f} mrad"]),
    "seed_ch8": ("Figs 8.5-8.8", [
        lambda s: f"tool error <= {s['max_actual_error_mm']:.1f} mm",
        lambda s: f"unseen by sensors <= {s['max_unseen_deformation_error_mm']:.2f} mm",
        lambda s: f"exact - small <= {s['exact_model']['max_tool_difference_exact_minus_small_um']:.0f} um"]),
    "seed_ch9": ("Figs 9.9-9.12", [
        lambda s: f"tool error <= {s['max_actual_error_mm']:.2f} mm",
        lambda s: f"unseen <= {s['max_unseen_error_mm']:.2f} mm",
        lambda s: f"final {s['final_actual_error_mm']:.2f} mm"]),
    "wiper": ("seed 001 ch. 3-5", [
        lambda s: f"optimum current -{s['trajectory_design']['optima_checked']['top']['current_reduction_percent']:.1f} %",
        lambda s: "small gain, PI, rubber 3: {:+.1f} dB".format(
            s['chatter']['small_gain_by_C2']['0.22']['rubber 3, PI']['peak_dB']),
        lambda s: f"Irev+FF -{s['friction_compensation']['results']['PI(Irev)+FF']['error_reduction_vs_PI_percent']:.1f} %"]),
    "calibration": ("seed 004 ch. 3-4", [
        lambda s: "Meca500 A max error: geometric {:.3f} mm, compliance-aware {:.3f} mm".format(
            s['meca500']['A']['errors']['geometric']['max_position_mm'],
            s['meca500']['A']['errors']['compliance-aware']['max_position_mm']),
        lambda s: "+ network {:.3f} mm".format(s['meca500']['A']['errors']['geometric + network']['max_position_mm'])]),
    "tolerance_monte_carlo": ("flexdyn.sweep", [
        lambda s: "{} cases ({} failed): tool off nominal <= {:.3f} mm, p95 {:.3f} mm".format(
            s['cases'], s['failed'], s['max_deviation_mm']['max'], s['max_deviation_mm']['p95'])]),
}


if __name__ == "__main__":
    main()

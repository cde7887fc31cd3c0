#!/usr/bin/env python3
"""The main job (`make run`): after the build, load robots from URDF and print their
dynamics quantities with the C++ demo, cross-check a few of them from Python, print the seed's
operation-count tables, and run the seed's flexible-arm simulations (chapters 7 and 8) and its
closed-link arm (chapter 9), whose plots and summaries land in OUT/seed_ch7, OUT/seed_ch8 and
OUT/seed_ch9.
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
    for path, floating in robots:
        cmd = [str(demo), str(path)] + (["--floating-base"] if floating else [])
        res = subprocess.run(cmd, capture_output=True, text=True)
        print(res.stdout, end="")
        if res.returncode != 0:
            sys.exit(f"run_main: demo failed on {path}:\n{res.stderr}")
        log.append({"urdf": str(path), "floating_base": floating, "output": res.stdout})

    opc = REPO / args.build / "bench" / "flexdyn_bench_opcount"
    if opc.exists():
        res = subprocess.run([str(opc), "--json", str(out / "opcount.json")], capture_output=True, text=True)
        print(res.stdout, end="")
        if res.returncode != 0:
            sys.exit(f"run_main: operation counts failed:\n{res.stderr}")

    import flexdyn  # the Python bindings, installed by `make python`
    import numpy as np

    m = flexdyn.load_urdf(str(robots[0][0]))
    d = m.create_data()
    q = np.array([0.3, -0.7])
    print(f"python: flexdyn {flexdyn.__version__}, {m}, gravity torque at q = {q}: "
          f"{flexdyn.generalized_gravity(m, d, q)}")
    cm = flexdyn.load_compliant_urdf(REPO / "models" / "seed_elbow_6dof.urdf")
    st = flexdyn.static_deflection(cm, np.zeros(6))
    err = flexdyn.end_effector_error(cm, st["q"], "tool")
    print(f"python: seed 6-DOF arm (Table 8.2) at q = 0: static deflection in {st['iterations']} Newton "
          f"iterations, tool error {1e3 * err['position']} mm, {1e3 * err['orientation']} mrad")
    log.append({"seed_arm_static_tool_error_m": err["position"].tolist(), "iterations": st["iterations"]})
    for name in ("seed_ch7", "seed_ch8", "seed_ch9"):
        print(f"run_main: python -m flexdyn.experiments.{name} --out {out / name}", flush=True)
        res = subprocess.run([sys.executable, "-m", f"flexdyn.experiments.{name}", "--out", str(out / name)])
        if res.returncode != 0:
            sys.exit(f"run_main: the {name} experiment failed")
        log.append({"experiment": name, "summary": json.loads((out / name / "summary.json").read_text())})
    (out / "main_job.json").write_text(json.dumps(log, indent=1))
    print(f"run_main: outputs written to {out.resolve()}")


if __name__ == "__main__":
    main()

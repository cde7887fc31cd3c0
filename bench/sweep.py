#!/usr/bin/env python3
"""What a sweep costs (issue 19): 1,000 cases of 0.1 s of the seed's Table 8.2 arm (the
small-deformation model under the ch. 8 PD law, each case a different stiffness factor and
backlash) through flexdyn.sweep on one process, on the local process pool and on a 2-worker Dask
LocalCluster, beside the same simulations in a plain loop.

Per back end: the wall time, the speed-up over the plain loop, and the overhead per case: the
wall time times the workers over the cases, less the mean time of one bare simulation (measured
inside each case), i.e. what the back end adds to a case. Prints a markdown table; --json writes
the numbers."""
import argparse
import json
import os
import time

import numpy as np

import flexdyn
from flexdyn.experiments import tolerance_monte_carlo as M


def case(k, backlash, seed):
    """One 0.1 s seed-arm simulation: every joint's stiffness times k, the same backlash on each."""
    del seed
    return M.tool_error_case(t_end=0.1, outputs=11, **{f"k{j + 1}": k for j in range(6)},
                             **{f"b{j + 1}": backlash for j in range(6)})["max_error_mm"]


def grid(n):
    return flexdyn.random_design({"k": ("uniform", 0.8, 1.2), "backlash": ("uniform", 0.0, 5e-4)}, n, seed=19)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="write the numbers here")
    args = ap.parse_args()
    cases = grid(args.cases)
    rows, numbers = [], {"cases": args.cases, "workers": args.workers, "cores": os.cpu_count()}

    t = time.perf_counter()
    loop = [case(c.k, c.backlash, 0) for c in cases.itertuples()]
    t_loop = time.perf_counter() - t
    numbers["loop_s"] = t_loop

    def measure(label, workers, client=None):
        t = time.perf_counter()
        df = flexdyn.sweep(case, cases, progress=False, workers=workers, client=client)
        wall = time.perf_counter() - t
        assert df["error"].isna().all(), df["error"].dropna().iloc[0]
        assert np.allclose(df["result"], loop, rtol=1e-9), "the back end changed the numbers"
        bare = float(df["wall_time"].mean())
        overhead = wall * workers / args.cases - bare
        numbers[label] = {"wall_s": wall, "bare_case_s": bare, "overhead_per_case_s": overhead,
                          "speedup_over_loop": t_loop / wall}
        rows.append(f"| {label} | {workers} | {wall:.2f} | {t_loop / wall:.2f}x | {bare * 1e3:.2f} | "
                    f"{overhead * 1e3:+.2f} ({100 * overhead / bare:+.0f} %) |")

    measure("sweep, 1 process", 1)
    measure("sweep, process pool", args.workers)
    import distributed

    t = time.perf_counter()
    with distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as lc, distributed.Client(lc) as client:
        client.run(lambda: __import__("flexdyn"))  # the workers' import, as a long-running cluster has done
        numbers["cluster_start_s"] = time.perf_counter() - t
        measure("sweep, Dask LocalCluster", args.workers, client)

    print(f"{args.cases} cases of 0.1 s of the seed arm (small-deformation model, ch. 8 PD law), "
          f"{os.cpu_count()} cores; a plain loop over the same simulations takes {t_loop:.2f} s "
          f"({t_loop / args.cases * 1e3:.2f} ms per case). The LocalCluster took "
          f"{numbers['cluster_start_s']:.1f} s to start (not counted).\n")
    print("| back end | workers | wall time (s) | vs the loop | bare simulation (ms per case) | "
          "overhead per case (ms) |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(numbers, f, indent=1)


if __name__ == "__main__":
    main()

"""The short deterministic run of the URDF fuzzer (tests/fuzz/urdf_fuzzer.py; issue 14).

A few thousand mutated URDF documents, the same ones on every run (seed 14), through the rigid,
compliant and closed-link loaders in worker subprocesses; every accepted model is evaluated at
random states. Any crash, hang, undocumented exception type, non-finite result or unwarned error
fails the test, naming each distinct finding and the file its input was saved to (under
fuzz-findings/short in the source tree, or $FLEXDYN_FUZZ_FINDINGS). `make fuzz` is the long run.
"""
import importlib.util
import os
import shutil
import sys

from conftest import REPO

INPUTS = int(os.environ.get("FLEXDYN_FUZZ_INPUTS", "3000"))
SEED = 14


def _fuzzer():
    spec = importlib.util.spec_from_file_location("urdf_fuzzer", REPO / "tests" / "fuzz" / "urdf_fuzzer.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["urdf_fuzzer"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_short_fuzz_run_finds_nothing():
    fuzz = _fuzzer()
    out = os.environ.get("FLEXDYN_FUZZ_FINDINGS", str(REPO / "fuzz-findings" / "short"))
    shutil.rmtree(out, ignore_errors=True)  # the findings of this run only
    # deep nesting and long chains 15x as often as in the long run (about 25 of the 3,000), chains up
    # to 30,000 links and nesting up to 60,000 levels: past the sizes that crashed the loaders
    # (issue 14: 14,000 links, 40,000 levels), short of the 100,000 of the long run
    summary = fuzz.run(INPUTS, seed=SEED, jobs=1, timeout=10.0, findings=out, report_every=1e9,
                       max_links=30_000, max_depth=60_000, heavy=0.15)
    assert summary["inputs"] == INPUTS
    # the seeds load: most inputs stay loadable, so the evaluations are exercised
    assert summary["counts"]["rigid"]["accepted"] > INPUTS // 5  # 24% (bytes that are not UTF-8 are refused)
    assert summary["counts"]["closed"]["accepted"] > INPUTS // 20
    lines = [f"{s['count']}x {sig}\n    input: {s['inputs'][0] if s['inputs'] else '(not saved)'}\n"
             f"    {s['detail'][:300]}" for sig, s in sorted(summary["findings"].items())]
    assert not lines, (f"the fuzzer found {len(lines)} distinct problems in {INPUTS} inputs (seed {SEED}); "
                       f"replay one with `python tests/fuzz/urdf_fuzzer.py --replay <input>`:\n" + "\n".join(lines))

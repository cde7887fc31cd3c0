"""Parameter sweeps: one function over a grid of cases, on a process pool or a Dask cluster.

    import flexdyn
    def tool_error(stiffness_scale, backlash, seed):
        ...                                   # build a model, simulate, measure
        return {"max_error": e, "path": xyz}  # scalars, or arrays (kept in object columns)
    df = flexdyn.sweep(tool_error, {"stiffness_scale": [0.8, 1.0, 1.2], "backlash": [0, 1e-4]})

``grid`` is a dict of lists (the full factorial, the first key varying slowest), a list of dicts,
a pandas DataFrame of cases, or a random design (``random_design``) for Monte-Carlo. ``fn`` is
called as ``fn(**case)``; when it takes a ``seed`` argument it also gets the case's seed, which
depends only on the sweep's ``seed`` and the case's index: a rerun, another back end or another
number of workers gives the same numbers.

The result is a DataFrame with one row per case, in case order: the case's parameters, what fn
returned (a dict: one column per key; anything else: a column "result"), "seed" (when fn takes
one), "wall_time" (s, fn's own) and "error" (missing, or the exception's type and message: a case
that fails, even one that kills its worker process, never stops the sweep or loses the others),
plus "traceback" when a case failed.

Back ends: ``workers=1`` runs in this process; the default is a local process pool with one
process per core (``workers=N`` for N); ``client=`` a ``dask.distributed.Client`` (a
LocalCluster's, or a real cluster's), a cluster object itself, or the scheduler's address
("tcp://host:8786"). docs/sweeps.md.
"""
import inspect
import itertools
import math
import os
import time
import traceback

import numpy as np

from . import _progress
from ._optional import require


# ---- the cases ---------------------------------------------------------------------------------

def random_design(distributions, n, seed=0):
    """n Monte-Carlo cases (a DataFrame): per parameter a ("uniform", lo, hi), ("normal", mean,
    std), ("loguniform", lo, hi), a list to choose from, or a callable rng -> value; drawn from
    numpy's default generator seeded with `seed`, parameter by parameter in the dict's order."""
    pd = require("pandas", "flexdyn.random_design")
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"random_design: n must be a positive integer, got {n!r}")
    rng = np.random.default_rng(seed)
    columns = {}
    for name, law in distributions.items():
        columns[name] = _draw(name, law, int(n), rng)
    return pd.DataFrame(columns)


def _draw(name, law, n, rng):
    if callable(law):
        return [law(rng) for _ in range(n)]
    if isinstance(law, tuple) and law and isinstance(law[0], str):
        kind, args = law[0], law[1:]
        if kind in ("uniform", "loguniform", "normal") and len(args) != 2:
            raise ValueError(f"random_design: '{name}': ('{kind}', a, b) needs two numbers, got {law!r}")
        if kind == "uniform":
            return rng.uniform(args[0], args[1], n)
        if kind == "loguniform":
            if not (args[0] > 0 and args[1] > 0):
                raise ValueError(f"random_design: '{name}': loguniform bounds must be > 0, got {law!r}")
            return np.exp(rng.uniform(np.log(args[0]), np.log(args[1]), n))
        if kind == "normal":
            return rng.normal(args[0], args[1], n)
        raise ValueError(f"random_design: '{name}': unknown distribution '{kind}' "
                         "(uniform, loguniform, normal, a list of choices or a callable rng -> value)")
    if isinstance(law, (list, np.ndarray)) and len(law) > 0:
        return [law[i] for i in rng.integers(0, len(law), n)]
    raise ValueError(f"random_design: '{name}': expected a distribution tuple, a non-empty list or a callable, "
                     f"got {law!r}")


def cases(grid):
    """The list of case dicts a grid stands for (see the module's documentation)."""
    if isinstance(grid, dict):
        names = list(grid)
        values = []
        for name in names:
            v = grid[name]
            if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
                raise TypeError(f"sweep: grid['{name}'] must be a list of values, got {v!r}")
            values.append(list(v))
        return [dict(zip(names, combo)) for combo in itertools.product(*values)]
    if hasattr(grid, "to_dict") and hasattr(grid, "columns"):  # a pandas DataFrame
        return grid.to_dict("records")
    if isinstance(grid, (list, tuple)):
        for k, c in enumerate(grid):
            if not isinstance(c, dict):
                raise TypeError(f"sweep: case {k} of the grid is a {type(c).__name__}, not a dict of parameters")
        return [dict(c) for c in grid]
    raise TypeError(f"sweep: grid must be a dict of lists, a list of dicts or a pandas DataFrame, got "
                    f"{type(grid).__name__}")


def case_seed(seed, index):
    """The seed of case `index` of a sweep seeded with `seed` (numpy's SeedSequence)."""
    return int(np.random.SeedSequence(entropy=seed, spawn_key=(int(index),)).generate_state(1)[0])


# ---- running one chunk of cases (in whichever process) ----------------------------------------

def _run_case(fn, case, takes_seed, seed):
    kwargs = dict(case)
    if takes_seed:
        kwargs["seed"] = seed
    start = time.perf_counter()
    try:
        out, error = fn(**kwargs), None
    except Exception as e:  # noqa: BLE001 (every failure is the case's result)
        out, error = None, f"{type(e).__name__}: {e}"
        return {"out": None, "wall_time": time.perf_counter() - start, "error": error,
                "traceback": "".join(traceback.format_exception(type(e), e, e.__traceback__))}
    return {"out": out, "wall_time": time.perf_counter() - start, "error": error}


def _run_chunk(fn, chunk, takes_seed):
    """chunk: [(index, case, seed)] -> [(index, row)]."""
    return [(i, _run_case(fn, case, takes_seed, s)) for i, case, s in chunk]


_worker_fn = None


def _pool_init(fn_bytes):
    global _worker_fn
    import pickle

    _worker_fn = pickle.loads(fn_bytes)


def _pool_chunk(chunk, takes_seed):
    return _run_chunk(_worker_fn, chunk, takes_seed)


def _dumps_function(fn):
    """fn as bytes for the pool's processes: cloudpickle when installed (lambdas, closures, functions
    of a script's __main__), else pickle (module-level functions only)."""
    try:
        import cloudpickle

        return cloudpickle.dumps(fn)
    except ImportError:
        import pickle

        try:
            return pickle.dumps(fn)
        except Exception as e:  # noqa: BLE001
            raise TypeError(f"sweep: fn cannot be sent to worker processes ({e}); define it at module level, "
                            "install cloudpickle (pip install 'flexdyn[sweep]'), or use workers=1") from e


# ---- back ends ---------------------------------------------------------------------------------

def _chunks(items, size):
    return [items[k:k + size] for k in range(0, len(items), size)]


def _serial(fn, work, takes_seed, tick):
    for item in work:
        tick(_run_chunk(fn, [item], takes_seed))


def _process_pool(fn, work, takes_seed, tick, workers, chunksize):
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    fn_bytes = _dumps_function(fn)
    crashed = []
    with ProcessPoolExecutor(max_workers=workers, initializer=_pool_init, initargs=(fn_bytes,)) as pool:
        futures = {pool.submit(_pool_chunk, c, takes_seed): c for c in _chunks(work, chunksize)}
        for f in as_completed(futures):
            try:
                tick(f.result())
            except BrokenProcessPool:
                crashed.extend(futures[f])
    # a case that killed its process (a crash in native code): every case the broken pool had not
    # finished is run again, each in a process of its own, so that only the guilty ones fail
    for item in crashed:
        with ProcessPoolExecutor(max_workers=1, initializer=_pool_init, initargs=(fn_bytes,)) as pool:
            try:
                tick(pool.submit(_pool_chunk, [item], takes_seed).result())
            except BrokenProcessPool as e:
                tick([(item[0], {"out": None, "wall_time": float("nan"),
                                 "error": f"the worker process died running this case ({e})"})])


def _dask(fn, work, takes_seed, tick, client, chunksize):
    distributed = require("distributed", "flexdyn.sweep(client=...)")
    if isinstance(client, str) or not isinstance(client, distributed.Client):  # an address or a cluster
        with distributed.Client(client) as own:
            return _dask(fn, work, takes_seed, tick, own, chunksize)
    futures = {}
    for c in _chunks(work, chunksize):
        futures[client.submit(_run_chunk, fn, c, takes_seed, pure=False)] = c
    for f in distributed.as_completed(list(futures)):
        try:
            tick(f.result())
        except Exception as e:  # noqa: BLE001 (a worker that died: KilledWorker and the like)
            tick([(i, {"out": None, "wall_time": float("nan"), "error": f"{type(e).__name__}: {e}"})
                  for i, _, _ in futures[f]])


# ---- the sweep ---------------------------------------------------------------------------------

def _takes_seed(fn):
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return "seed" in params


def sweep(fn, grid, *, client=None, workers=None, progress=True, seed=0, chunksize=None):
    """Runs fn(**case) for every case of `grid` and returns a pandas DataFrame (module docs)."""
    pd = require("pandas", "flexdyn.sweep")
    if not callable(fn):
        raise TypeError(f"sweep: fn must be callable, got {type(fn).__name__}")
    _progress.check(progress, "sweep")
    all_cases = cases(grid)
    n = len(all_cases)
    takes_seed = _takes_seed(fn)
    for k, c in enumerate(all_cases):
        if takes_seed and "seed" in c:
            raise ValueError(f"sweep: case {k} has a parameter 'seed', which the sweep gives fn itself "
                             "(set the sweep's seed=, or rename the parameter)")
    work = [(k, c, case_seed(seed, k)) for k, c in enumerate(all_cases)]
    if workers is not None and (not isinstance(workers, (int, np.integer)) or workers < 1):
        raise ValueError(f"sweep: workers must be a positive integer, got {workers!r}")
    nproc = workers or os.cpu_count() or 1
    if chunksize is None:  # a few chunks per worker: low overhead, and still a smooth display
        chunksize = max(1, min(32, math.ceil(n / (8 * nproc))))
    rows = [None] * n
    failures = 0
    display = _progress.bar(n, "sweep", progress, unit="case")

    def tick(done):
        nonlocal failures
        for i, row in done:
            rows[i] = row
            failures += row["error"] is not None
        display.update(len(done))
        if failures:
            display.set_postfix_str(f"{failures} failed")

    try:
        if client is not None:
            _dask(fn, work, takes_seed, tick, client, chunksize)
        elif nproc == 1 or n == 1:
            _serial(fn, work, takes_seed, tick)
        else:
            _process_pool(fn, work, takes_seed, tick, min(nproc, n), chunksize)
    finally:
        display.close()
    return _frame(pd, all_cases, rows, [w[2] for w in work] if takes_seed else None)


def _frame(pd, all_cases, rows, seeds):
    records = []
    for case, row in zip(all_cases, rows):
        rec = dict(case)
        out = row["out"]
        if isinstance(out, dict):
            for key, value in out.items():
                if key in case:
                    key = f"result_{key}"
                rec[key] = value
        elif out is not None:
            rec["result"] = out
        records.append(rec)
    df = pd.DataFrame.from_records(records) if records else pd.DataFrame()
    if seeds is not None:
        df["seed"] = seeds
    df["wall_time"] = [r["wall_time"] for r in rows]
    df["error"] = [r["error"] for r in rows]
    if any(r.get("traceback") for r in rows):  # where each failure happened (differs between back ends)
        df["traceback"] = [r.get("traceback") for r in rows]
    df.index.name = "case"
    return df

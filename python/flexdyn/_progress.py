"""Progress displays of long work: sweeps (cases done, failures, time left) and simulations
(simulated time against the end time). tqdm when it is installed (a terminal bar, or a widget in a
notebook), else a one-line text bar; silent when stderr is not interactive, unless forced.

``progress`` arguments everywhere: True (show when interactive), False or None (never),
"always" (show even when stderr is a file or a pipe), or, for simulations, a callable f(t).
"""
import sys
import time


def interactive():
    """True in a terminal (stderr is a TTY) or a Jupyter notebook."""
    try:
        if sys.stderr is not None and sys.stderr.isatty():
            return True
    except (AttributeError, ValueError):
        pass
    shell = sys.modules.get("IPython")
    if shell is not None:
        try:
            ip = shell.get_ipython()
            return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"
        except Exception:  # noqa: BLE001 (an IPython without a shell)
            return False
    return False


def check(progress, where):
    """The progress argument's meaning, or TypeError naming `where`."""
    if progress is None or progress is False:
        return False
    if progress is True or progress == "always":
        return progress
    if callable(progress):
        return progress
    raise TypeError(f"{where}: progress must be True, False, None, 'always' or a callable f(t), got {progress!r}")


class _Silent:
    def update(self, *a, **k):
        pass

    def set_postfix_str(self, *a, **k):
        pass

    def close(self):
        pass


class _TextBar:
    """A text bar on stderr for when tqdm is not installed."""

    def __init__(self, total, desc, unit):
        self.total, self.desc, self.unit, self.n, self.post = total, desc, unit, 0.0, ""
        self.start = time.perf_counter()
        self._last = 0.0

    def update(self, k=1):
        self.n += k
        now = time.perf_counter()
        if now - self._last > 0.2 or self.n >= self.total:
            self._last = now
            self._draw(now)

    def set_postfix_str(self, s, refresh=True):
        self.post = s

    def _draw(self, now):
        f = min(1.0, self.n / self.total) if self.total else 1.0
        elapsed = now - self.start
        left = elapsed * (1 - f) / f if f > 0 else float("nan")
        bar = "#" * int(30 * f) + "-" * (30 - int(30 * f))
        sys.stderr.write(f"\r{self.desc} [{bar}] {self.n:g}/{self.total:g} {self.unit} "
                         f"{elapsed:.0f} s, {left:.0f} s left {self.post}  ")
        sys.stderr.flush()

    def close(self):
        self._draw(time.perf_counter())
        sys.stderr.write("\n")


def bar(total, desc, progress, unit="it"):
    """A display with update(k), set_postfix_str(s), close(); silent when it should be."""
    progress = check(progress, desc)
    if not progress or (progress is not True and progress != "always"):
        return _Silent()
    if progress is True and not interactive():
        return _Silent()
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return _TextBar(total, desc, unit)
    return tqdm(total=total, desc=desc, unit=unit, disable=False, file=sys.stderr, dynamic_ncols=True)


class _SimulationBar:
    """Simulated time from t0 to t1 on a bar; update(t) takes the time reached."""

    def __init__(self, display, t0):
        self.display, self.t0, self.reached = display, t0, t0

    def update(self, t):
        if t > self.reached:
            self.display.update(t - self.reached)
            self.reached = t

    def close(self):
        self.display.close()


class _Callback:
    def __init__(self, f):
        self.f = f

    def update(self, t):
        self.f(t)

    def close(self):
        pass


def simulation_progress(progress, t0, t1):
    """The display simulate(..., progress=...) feeds (bindings/progress_hook.hpp), or None."""
    progress = check(progress, "simulate")
    if not progress:
        return None
    if progress is not True and progress != "always":
        return _Callback(progress)
    display = bar(t1 - t0, "simulate", progress, unit="s")
    if isinstance(display, _Silent):
        return None
    return _SimulationBar(display, t0)

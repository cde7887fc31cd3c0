#!/usr/bin/env bash
# Installs everything flexdyn needs to build, test and benchmark, idempotently.
#   Debian packages: compiler toolchain, Eigen 3.4, SUNDIALS 6.4, urdfdom 3, pybind11, Catch2 2.13,
#   Chromium (headless, for the viewer's test)
#   PyPI (into the interpreter named by $PYTHON, default python3): numpy, pytest,
#   scikit-build-core, pybind11, matplotlib, the optional extras (pandas, dask, tqdm, meshcat),
#   build, and the test/benchmark-only references
#   pin (Pinocchio), example-robot-data and the headers pin's C++ API needs.
# Runs `apt-get update` at most once and installs only what is missing.
# Usage: install-deps.sh [--system | --python]   (default: both)
#   --system  Debian packages only; --python  PyPI packages into $PYTHON only.
set -euo pipefail
PYTHON=${PYTHON:-python3}
what=${1:-all}

apt_packages=(build-essential make cmake ninja-build pkg-config ccache
  libeigen3-dev libsundials-dev libsuitesparse-dev liburdfdom-dev liburdfdom-headers-dev
  libtinyxml-dev libtinyxml2-dev libconsole-bridge-dev pybind11-dev catch2
  chromium)  # headless Chromium: the viewer's test looks at the exported animation (tests/python/viz)

if [ "$what" != "--python" ]; then
# Debian's own python3 needs pip, venv and headers from apt; pyenv/conda interpreters have them.
if ! "$PYTHON" -m pip --version >/dev/null 2>&1 || ! "$PYTHON" -m venv --help >/dev/null 2>&1; then
  apt_packages+=(python3-pip python3-venv python3-dev)
fi
missing=()
for p in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[install-deps] apt: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  log=$(mktemp /tmp/flexdyn-apt.XXXXXX.log)
  if ! { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
        --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
    cat "$log"; echo "[install-deps] apt-get failed (log above)" >&2; exit 1
  fi
  echo "[install-deps] apt: done (log: $log)"
else
  echo "[install-deps] apt: all ${#apt_packages[@]} packages present"
fi
fi
[ "$what" = "--system" ] && exit 0

# Python requirements are pinned in scripts/requirements-*.txt
here=$(cd "$(dirname "$0")" && pwd)
need_pip=0
"$PYTHON" - "$here/requirements-dev.txt" <<'PY' || need_pip=1
import sys, importlib.metadata as md, re
missing = []
for line in open(sys.argv[1]):
    line = line.split('#')[0].strip()
    if not line: continue
    m = re.match(r'([A-Za-z0-9_.\-]+)\s*(==|>=)?\s*([^\s;]*)', line)
    name, op, ver = m.group(1), m.group(2), m.group(3)
    try:
        have = md.version(name)
        num = lambda s: tuple(int(x) for x in re.findall(r'\d+', s)[:3])
        if op == '==' and have != ver: missing.append(line)
        if op == '>=' and num(have) < num(ver): missing.append(line)
    except md.PackageNotFoundError:
        missing.append(line)
if missing:
    print('[install-deps] pip: missing', ' '.join(missing)); sys.exit(1)
PY
if [ $need_pip -eq 1 ]; then
  "$PYTHON" -m pip install -q --disable-pip-version-check --root-user-action=ignore -r "$here/requirements-dev.txt"
else
  echo "[install-deps] pip: all requirements present"
fi

# Sourced by scripts/main.sh and scripts/test.sh: chooses the Python interpreter and exports
# PYTHON. The machine's python3 is used when pip may install into it (pyenv, a venv, ...);
# when it is Debian's "externally managed" system Python, a virtual environment is created
# in .venv (python3-venv and python3-dev come from scripts/install-deps.sh) and used instead.
_base=${PYTHON:-python3}
_marker=$("$_base" -c 'import sysconfig, os; print(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED"))' 2>/dev/null || true)
if [ -n "$_marker" ] && [ -f "$_marker" ] && [ -z "${VIRTUAL_ENV:-}" ]; then
  _venv="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/.venv"
  [ -x "$_venv/bin/python" ] || "$_base" -m venv "$_venv"
  export PYTHON="$_venv/bin/python"
else
  export PYTHON="$_base"
fi
echo "[python-env] using $PYTHON ($("$PYTHON" --version 2>&1))"

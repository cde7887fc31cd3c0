#!/usr/bin/env bash
# The main job: install dependencies, build, and run (see README). Needs nothing but bash and root.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3} bash scripts/install-deps.sh --system
source scripts/python-env.sh
bash scripts/install-deps.sh --python
make run PYTHON="$PYTHON"

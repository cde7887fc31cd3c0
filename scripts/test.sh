#!/usr/bin/env bash
# Every test: C++ (ctest), C++ under AddressSanitizer + UBSan, Python (pytest). See README.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3} bash scripts/install-deps.sh --system
source scripts/python-env.sh
bash scripts/install-deps.sh --python
make test PYTHON="$PYTHON"

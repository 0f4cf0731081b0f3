#!/usr/bin/env bash
# Sets up a fresh clone: a virtualenv in .venv with the Python dependencies, and the
# latticeweld package built from the Rust sources in release mode. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3.11}
command -v "$PYTHON" >/dev/null 2>&1 || PYTHON=python3
if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r requirements-dev.txt
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop --release --quiet
.venv/bin/python -c "import latticeweld; print('latticeweld', latticeweld.__version__, 'ready')"

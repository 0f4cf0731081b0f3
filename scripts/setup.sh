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
# TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu installs the CPU-only PyTorch first
# (a few hundred MB instead of the CUDA build PyPI serves, about 5 GB with its CUDA libraries).
if [ -n "${TORCH_INDEX_URL:-}" ]; then
    .venv/bin/python -m pip install --quiet torch --index-url "$TORCH_INDEX_URL"
fi
.venv/bin/python -m pip install --quiet -r requirements-dev.txt
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin develop --release --quiet
.venv/bin/python -c "import latticeweld; print('latticeweld', latticeweld.__version__, 'ready')"

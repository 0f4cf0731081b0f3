#!/usr/bin/env bash
# Formatting and lints: cargo fmt, clippy with warnings as errors (both crates), ruff.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
PYO3_PYTHON="$PWD/.venv/bin/python" cargo clippy --workspace --all-targets --release -- -D warnings
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/python -m mypy envs/latticeweld agents
# The package's floor, CPython 3.10 (abi3-py310): no stdlib name newer than 3.10. Only 3.11 is
# installed here, so this static check is what stands for a 3.10 run.
.venv/bin/python -m mypy --python-version 3.10 envs/latticeweld agents
# A user's script against SB3's types: the policies satisfy PolicyPredictor.
.venv/bin/python -m mypy tests/typing/sb3_user_script.py examples

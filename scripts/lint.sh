#!/usr/bin/env bash
# Formatting and lints: cargo fmt, clippy with warnings as errors (both crates), ruff.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
PYO3_PYTHON="$PWD/.venv/bin/python" cargo clippy --workspace --all-targets --release -- -D warnings
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/python -m mypy envs/latticeweld agents
# A user's script against SB3's types: the policies satisfy PolicyPredictor.
.venv/bin/python -m mypy tests/typing/sb3_user_script.py examples

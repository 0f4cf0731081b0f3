#!/usr/bin/env bash
# Sets up (scripts/setup.sh) and runs every test: the Rust suites, the stub check, pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== cargo test (pure-Rust crate)"
cargo test --release
echo "== stubtest (latticeweld/_core.pyi against the binary)"
.venv/bin/python -m mypy.stubtest latticeweld._core --allowlist envs/stubtest-allowlist.txt
echo "== pytest"
set +e
.venv/bin/python -m pytest -q "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    echo "pytest collected no tests: failing on purpose" >&2
    exit 1
fi
exit "$rc"

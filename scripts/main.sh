#!/usr/bin/env bash
# The main job: set up, then the learned-vs-analytic benchmark (100 seeded episodes per policy
# and scenario, with the shipped pretrained policies) and the paper's §4 reproduction.
# Extra arguments go to the benchmark, e.g. `bash scripts/main.sh --train` to retrain first.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/python -m agents.benchmark --episodes 100 --out out/benchmark "$@"
.venv/bin/latticeweld paper --out out/paper

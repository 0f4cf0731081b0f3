#!/usr/bin/env bash
# The main job: set up, then the learned-vs-analytic corner benchmark (100 seeded episodes per
# policy and scenario, with the shipped pretrained policies), the whole-cell benchmark (100
# seeded randomised cells per policy and scenario, with a top view and a GIF) and the paper's
# §4 reproduction. Both benchmarks evaluate two (policy, scenario) pairs at once, one per core
# (the results do not depend on it). Extra arguments go to the corner benchmark, e.g. `--train`
# to retrain first.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/python -m agents.benchmark --episodes 100 --out out/benchmark --jobs 2 "$@"
.venv/bin/python -m agents.cell_benchmark --episodes 100 --out out/cell_benchmark --jobs 2
.venv/bin/latticeweld paper --out out/paper

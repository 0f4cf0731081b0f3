#!/usr/bin/env bash
# The main job: set up, then reproduce the paper's §4 simulations into out/paper.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/latticeweld paper --out out/paper

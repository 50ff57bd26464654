#!/usr/bin/env bash
# The main job: the paper's simulated teaching sessions (10 runs x 1 h, Fig. 6), set-up included.
# Extra arguments go to rps-experiment (see `rps-experiment --help`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
cd "$root"
exec .venv/bin/rps-experiment --out runs/latest "$@"

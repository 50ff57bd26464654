#!/usr/bin/env bash
# The paper's simulation experiment (Fig. 6: 10 runs x 1 h, no middleware), set-up included.
# Extra arguments go to rps-experiment (see `rps-experiment --help`).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
cd "$root"
exec .venv/bin/rps-experiment --out runs/latest "$@"

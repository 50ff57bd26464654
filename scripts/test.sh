#!/usr/bin/env bash
# Lint and run the test suite, set-up included.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
bash "$root/scripts/system_packages.sh"
cd "$root"
.venv/bin/ruff check .
exec .venv/bin/python -m pytest -q "$@"

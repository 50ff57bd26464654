#!/usr/bin/env bash
# Create .venv/ from the pinned requirements and install the workspace packages (editable).
# Idempotent: does nothing when the venv already matches requirements.txt / constraints.txt.
# constraints.txt pins every transitive dependency (pip freeze of a working venv).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
py="${PYTHON:-python3}"
stamp=".venv/.rps-setup-$(cat requirements.txt constraints.txt src/*/setup.py | sha256sum | cut -c1-16)"
if [ -f "$stamp" ]; then
    exit 0
fi
echo "[setup] creating .venv and installing pinned requirements" >&2
[ -x .venv/bin/python ] || "$py" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r requirements.txt -c constraints.txt
for pkg in src/*/; do
    .venv/bin/python -m pip install --quiet --no-deps -e "$pkg"
done
rm -f .venv/.rps-setup-*
touch "$stamp"
echo "[setup] done" >&2

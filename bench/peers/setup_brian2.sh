#!/usr/bin/env bash
# The Brian2 peer of bench/learner_speed.py lives in its own venv: Brian2 2.9 (the last release
# for Python 3.11) needs numpy < 2, the project pins numpy 2.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ -x "$here/.venv-brian2/bin/python" ] || python3 -m venv "$here/.venv-brian2"
"$here/.venv-brian2/bin/pip" install --quiet numpy==1.26.4 brian2==2.9.0 setuptools

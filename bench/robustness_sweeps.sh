#!/usr/bin/env bash
# The unreliable-tutor sweeps of docs/robustness.md: 10 runs x 1 h per value, seeds 300-309
# (never used for tuning).  Usage: bash bench/robustness_sweeps.sh [OUT_DIR]  (~15 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out=${1:-runs/robustness}
sweep() { .venv/bin/rps-sweep --runs 10 --minutes 60 --seed 300 --quiet "$@"; }
sweep --factor tutor.p_missing --values 0 0.1 0.2 0.3 0.4 0.5 --out "$out/p_missing"
sweep --factor tutor.p_wrong --values 0 0.05 0.1 0.2 0.3 --out "$out/p_wrong"
sweep --factor tutor.p_wrong --values 0.1 --set tutor.p_missing=0.2 --label "20 % missing, 10 % wrong" \
  --out "$out/missing20_wrong10"
sweep --factor tutor.delay_max --values 0 2.5 5 7.5 10 12.5 15 --label "mu 0.5 %/s (paper)" --out "$out/delay"
sweep --factor tutor.delay_max --values 0 2.5 5 7.5 10 12.5 15 \
  --set learner.mu=0.25 learner.rate_high=1.25 learner.rate_low=0.05 --label "mu 0.25 %/s (rarer)" \
  --out "$out/delay_rarer"
sweep --factor tutor.intensity_spread --values 0 0.25 0.5 0.75 0.9 --out "$out/intensity"
.venv/bin/rps-sweep --plot "$out/delay/sweep.json" "$out/delay_rarer/sweep.json" --out "$out/delay_vs_rarity.png"

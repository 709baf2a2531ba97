#!/usr/bin/env bash
# Trains a task's paper-protocol recipe from scratch and evaluates it the paper's way (4 trials x 500
# episodes) on an evaluation seed that no training or selection used.
#   scripts/reproduce.sh <task> [seed] [recipe]
# The run goes to runs/<task>-<recipe>-<seed>/, its evaluation report (JSON) to
# results/<task>-<recipe>-seed<seed>-eval2024.json; rerunning the same command resumes it from its checkpoints.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
task="${1:?usage: scripts/reproduce.sh <task> [seed] [recipe]}"
seed="${2:-1}"
recipe="${3:-paper}"
out="$root/runs/$task-$recipe-$seed"
resume=()
[[ -f "$out/run.json" ]] && resume=(--resume)
"$root/skillchain" train "$task" --recipe "$recipe" --seed "$seed" --out "$out" "${resume[@]}"
mkdir -p "$root/results"
"$root/skillchain" eval "$task" --policies "$out" --trials 4 --episodes 500 --seed 2024 --json \
  > "$root/results/$task-$recipe-seed$seed-eval2024.json.tmp"
mv "$root/results/$task-$recipe-seed$seed-eval2024.json.tmp" "$root/results/$task-$recipe-seed$seed-eval2024.json"
echo "evaluation report: results/$task-$recipe-seed$seed-eval2024.json"
